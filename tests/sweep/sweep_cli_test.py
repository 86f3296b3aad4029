#!/usr/bin/python3
"""`hilemu sweep` as a user (and a cluster) runs it: the merged report does not depend on who ran the
cases or in what order, an interrupted run resumes without redoing what finished, and a directory
never mixes two sweeps.

  sweep_cli_test.py HILEMU

Short cases: the ISO 4138 circle with a 5 s ramp (15 s simulated, well under a second each).
"""

import filecmp
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

HILEMU = None

SWEEP = """
[sweep]
name = "short"
design = "factorial"

[base]
scenario = "steady_state_circular"
vehicle = "b_segment"
metrics = ["understeer_gradient_at_origin", "roll_gradient", "final_speed"]

[base.options]
duration = {duration}
mu = 0.9

[[parameter]]
name = "chassis.cg_height_m"
values = [0.45, 0.52, 0.6]

[[parameter]]
name = "options.speed-end"
values = [40, 50]
"""


def hilemu(*arguments, timeout=120):
    return subprocess.run([HILEMU, *arguments], capture_output=True, text=True, timeout=timeout)


def report_files(directory):
    names = ["report.csv", "report.json", "summary.md"]
    names += sorted("plots/" + name for name in os.listdir(os.path.join(directory, "plots")))
    return names


class SweepReport(unittest.TestCase):
    def setUp(self):
        self.scratch = tempfile.TemporaryDirectory(prefix="hilemu_sweep_")
        self.root = self.scratch.name
        self.file = os.path.join(self.root, "short.toml")
        with open(self.file, "w") as handle:
            handle.write(SWEEP.format(duration=5))

    def tearDown(self):
        self.scratch.cleanup()

    def assert_same_report(self, first, second):
        names = report_files(first)
        self.assertEqual(names, report_files(second))
        self.assertGreater(len(names), 3, "plots were written")
        for name in names:
            self.assertTrue(filecmp.cmp(os.path.join(first, name), os.path.join(second, name), shallow=False),
                            f"{name} differs between {first} and {second}")

    def test_the_report_is_byte_identical_for_one_job_two_jobs_and_cases_run_in_reverse_order(self):
        one, two, reverse = (os.path.join(self.root, name) for name in ("one", "two", "reverse"))
        result = hilemu("sweep", "run", self.file, "--jobs", "1", "--out", one)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertNotIn("ETA", result.stderr, "no progress bar when stderr is not a terminal")
        result = hilemu("sweep", "run", self.file, "--jobs", "2", "--out", two)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        count = int(hilemu("sweep", "plan", self.file, "--count").stdout)
        self.assertEqual(count, 6)
        for index in reversed(range(count)):  # as a cluster might finish them
            result = hilemu("sweep", "case", self.file, "--index", str(index), "--out", reverse)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        result = hilemu("sweep", "report", reverse)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assert_same_report(one, two)
        self.assert_same_report(one, reverse)
        # The cases really differ: a higher CG rolls more (the report is not six copies of one case).
        with open(os.path.join(one, "report.csv")) as handle:
            rows = [line.split(",") for line in handle.read().splitlines()]
        roll = rows[0].index("roll_gradient [deg/(m/s^2)]")
        self.assertLess(float(rows[1][roll]), float(rows[5][roll]))

    def test_a_missing_case_is_listed_and_the_report_exits_one(self):
        out = os.path.join(self.root, "partial")
        result = hilemu("sweep", "run", self.file, "--jobs", "2", "--out", out, "--indices", "0,2-3")
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        self.assertIn("missing: --indices 1,4-5", result.stdout)
        with open(os.path.join(out, "summary.md")) as handle:
            self.assertIn("Missing: `--indices 1,4-5`", handle.read())

    def test_a_case_that_cannot_run_records_why_and_the_report_lists_it(self):
        # 9 m is no CG height (the preset loader's range is 0.1-4 m): that case cannot run, the others can.
        with open(self.file, "w") as handle:
            handle.write(SWEEP.format(duration=5).replace("[0.45, 0.52, 0.6]", "[0.52, 9.0]"))
        out = os.path.join(self.root, "out")
        result = hilemu("sweep", "case", self.file, "--index", "2", "--out", out)
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        with open(os.path.join(out, "cases", "000002", "result.json")) as handle:
            case = json.load(handle)
        self.assertEqual(case["status"], "error")
        self.assertIn("chassis.cg_height_m", case["message"])
        self.assertIn("not physically possible", case["message"])
        result = hilemu("sweep", "run", self.file, "--jobs", "2", "--out", out)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        self.assertIn("could not run: --indices 2-3", result.stdout)

    def test_another_sweep_file_into_the_same_directory_is_refused(self):
        out = os.path.join(self.root, "out")
        self.assertEqual(hilemu("sweep", "case", self.file, "--index", "0", "--out", out).returncode, 0)
        other = os.path.join(self.root, "other.toml")
        with open(other, "w") as handle:
            handle.write(SWEEP.format(duration=6))
        result = hilemu("sweep", "case", other, "--index", "1", "--out", out)
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        self.assertIn("holds the results of another sweep", result.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "cases", "000001")))

    def test_a_bad_sweep_file_is_a_located_error_with_exit_status_two(self):
        with open(self.file, "a") as handle:
            handle.write('[[parameter]]\nname = "chassis.cg_heigth_m"\nvalues = [0.5]\n')
        result = hilemu("sweep", "plan", self.file)
        self.assertEqual(result.returncode, 2)
        self.assertIn(self.file + ":23:8: error: unknown parameter 'chassis.cg_heigth_m'; did you mean "
                      "'chassis.cg_height_m'?", result.stderr)

    def test_an_interrupted_run_resumes_without_redoing_the_finished_cases(self):
        # Longer cases (40 s ramp), one at a time, so the interruption falls in the middle of the sweep.
        with open(self.file, "w") as handle:
            handle.write(SWEEP.format(duration=40))
        out = os.path.join(self.root, "resumed")
        results = [os.path.join(out, "cases", f"{index:06d}", "result.json") for index in range(6)]
        run = subprocess.Popen([HILEMU, "sweep", "run", self.file, "--jobs", "1", "--out", out],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while sum(os.path.exists(path) for path in results) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        run.send_signal(signal.SIGINT)  # as Ctrl-C does (to the pool; it stops its children)
        stdout, stderr = run.communicate(timeout=60)
        self.assertEqual(run.returncode, 2, stdout + stderr)
        self.assertIn("interrupted", stderr)
        finished = {path: os.stat(path) for path in results if os.path.exists(path)}
        self.assertGreaterEqual(len(finished), 2)
        self.assertLess(len(finished), 6, "the run was stopped before the end")
        leftovers = [name for name in os.listdir(os.path.join(out, "cases")) for name in
                     os.listdir(os.path.join(out, "cases", name)) if name.startswith(".")]
        self.assertEqual([name for name in leftovers if name.startswith(".result")], [],
                         "no half-written result")
        result = hilemu("sweep", "run", self.file, "--jobs", "2", "--out", out)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        for path, before in finished.items():
            after = os.stat(path)
            # A re-run writes a new file and renames it over the old one: another inode, another mtime.
            self.assertEqual((after.st_ino, after.st_mtime_ns), (before.st_ino, before.st_mtime_ns),
                             f"{path} was run again")
        self.assertTrue(all(os.path.exists(path) for path in results))


if __name__ == "__main__":
    HILEMU = sys.argv.pop(1)
    unittest.main(verbosity=2)
