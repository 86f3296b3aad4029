"""`hilemu sweep slurm --submit` on a real single-node Slurm cluster (slurm_cluster.py) against the local
pool (`hilemu sweep run --jobs 2`): a 20-case sweep whose case 13 cannot run (a sprung mass of 10 kg,
below the loader's 50 kg: exit 2 with a located message in its result). The Slurm job array must give
a merged report byte-identical to the local one, list case 13 as the one to re-run, and the command
it prints must run case 13 alone as a new one-task array.

Usage: slurm_sweep_test.py HILEMU. Exit 77 (skipped) when no cluster can be started here (not root, or
slurm-wlm/munge missing: tools/setup installs them)."""

import filecmp
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slurm_cluster import SlurmCluster  # noqa: E402

HILEMU = None
FAILING_CASE = 13
MASSES = [800.0 + 20.0 * i for i in range(20)]
MASSES[FAILING_CASE] = 10.0  # below sprung_mass_kg's 50 kg: the vehicle loader refuses it

SWEEP = """\
[sweep]
name = "slurm-check"
description = "20 short step steers of b_segment, one with an impossible sprung mass"
design = "factorial"

[base]
scenario = "step_steer"
vehicle = "b_segment"
model = "bicycle"
options = { duration = 2.0, steer = 30.0 }

[[parameter]]
name = "chassis.sprung_mass_kg"
values = [%s]
""" % ", ".join(repr(mass) for mass in MASSES)

REPORT_FILES = ("report.csv", "report.json", "summary.md")


def run(argv, **kwargs):
    return subprocess.run(argv, capture_output=True, text=True, timeout=600, **kwargs)


class SlurmSweep(unittest.TestCase):
    def test_a_job_array_reports_what_the_local_pool_reports_and_reruns_the_failed_case_alone(self):
        with tempfile.TemporaryDirectory(prefix="hilemu-slurm-sweep-") as folder:
            sweep_file = os.path.join(folder, "sweep.toml")
            with open(sweep_file, "w", encoding="utf-8") as sweep:
                sweep.write(SWEEP)
            local = os.path.join(folder, "local")
            cluster_out = os.path.join(folder, "on slurm")  # a space: paths must survive sbatch and sh

            begin = time.monotonic()
            local_run = run([HILEMU, "sweep", "run", sweep_file, "--jobs", "2", "--out", local])
            local_seconds = time.monotonic() - begin
            self.assertEqual(local_run.returncode, 1, local_run.stdout + local_run.stderr)

            with SlurmCluster() as cluster:
                begin = time.monotonic()
                submitted = run([HILEMU, "sweep", "slurm", sweep_file, "--out", cluster_out, "--submit",
                                 "--partition", cluster.partition, "--time", "00:05:00"],
                                env=cluster.environment())
                slurm_seconds = time.monotonic() - begin
                output = submitted.stdout + submitted.stderr
                self.assertEqual(submitted.returncode, 1, output + cluster.logs())
                with open(os.path.join(cluster_out, "slurm", "job.sh"), encoding="utf-8") as script:
                    self.assertIn("#SBATCH --array=0-19\n", script.read())

                # Byte-identical reports: the tasks ran the very command the local pool runs.
                for name in REPORT_FILES:
                    self.assertTrue(filecmp.cmp(os.path.join(local, name), os.path.join(cluster_out, name),
                                                shallow=False), name + " differs between the local and the Slurm run")
                plots = os.path.join(local, "plots")
                if os.path.isdir(plots):
                    comparison = filecmp.dircmp(plots, os.path.join(cluster_out, "plots"))
                    self.assertEqual(comparison.left_only + comparison.right_only + comparison.diff_files, [])
                with open(os.path.join(cluster_out, "cases", "%06d" % FAILING_CASE, "result.json"),
                          encoding="utf-8") as result:
                    self.assertIn('"error"', result.read())

                # The failed case is listed with a command that re-runs it alone.
                lines = [line.strip() for line in submitted.stdout.splitlines()]
                marker = [i for i, line in enumerate(lines) if line.startswith("re-run only the case that failed")]
                self.assertEqual(len(marker), 1, output)
                rerun = shlex.split(lines[marker[0] + 1])
                self.assertEqual(rerun[:2], [os.path.realpath(HILEMU), "sweep"], rerun)
                self.assertIn("--indices", rerun)
                self.assertEqual(rerun[rerun.index("--indices") + 1], str(FAILING_CASE))
                self.assertEqual(rerun[rerun.index("--partition") + 1], cluster.partition)

                untouched = os.path.join(cluster_out, "cases", "000000", "result.json")
                before = os.stat(untouched).st_mtime_ns
                again = run(rerun, env=cluster.environment())
                self.assertEqual(again.returncode, 1, again.stdout + again.stderr)
                job = re.search(r"submitted job array (\d+) \(1 task\)", again.stdout)
                self.assertIsNotNone(job, again.stdout)
                logs = sorted(name for name in os.listdir(os.path.join(cluster_out, "slurm", "logs"))
                              if name.startswith(job.group(1) + "_"))
                self.assertEqual(logs, ["%s_%d.out" % (job.group(1), FAILING_CASE)])
                self.assertEqual(os.stat(untouched).st_mtime_ns, before, "a case that passed was run again")
                for name in REPORT_FILES:
                    self.assertTrue(filecmp.cmp(os.path.join(local, name), os.path.join(cluster_out, name),
                                                shallow=False), name + " differs after the re-run")
            print("cluster start-up %.1f s, local run %.1f s, Slurm run %.1f s"
                  % (cluster.start_seconds, local_seconds, slurm_seconds))


if __name__ == "__main__":
    HILEMU = sys.argv.pop(1)
    reason = SlurmCluster.unavailable()
    if reason is not None:
        print("skipped: " + reason)
        sys.exit(77)
    unittest.main(verbosity=2)
