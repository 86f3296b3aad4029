"""A real single-node Slurm cluster (Debian's slurm-wlm and munge), started and stopped by a test.

CI machines have no systemd and may run several test suites at once, so nothing here touches /etc or a
well-known port: a private temporary folder holds the munge key, munged's socket and state, slurm.conf,
the controller's state and the node's spool; the ports are free ones picked at start-up. The daemons run
in the foreground (-D / -F) as children of the test, and leaving the `with` block (normally or through an
exception) stops them and removes the folder.

    with SlurmCluster() as cluster:
        subprocess.run(["sbatch", "--wait", ...], env=cluster.environment(), check=True)

Needs root (slurmd starts jobs as their submitting user) and the packages slurm-wlm and munge
(tools/setup installs them). `SlurmCluster.unavailable()` says why a cluster cannot be started here, for
a test that should skip rather than fail.
"""

import ctypes
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

PROGRAMS = ("munged", "mungekey", "slurmctld", "slurmd", "sinfo", "sbatch", "scancel")


def find_program(name):
    return shutil.which(name, path=os.environ.get("PATH", "") + ":/usr/sbin:/usr/bin:/sbin")


def stop_with_parent():
    """Runs in the daemon between fork and exec: the kernel sends it SIGTERM when the test dies, even by
    SIGKILL (a ctest timeout), so no daemon outlives the test that started it."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def free_port():
    """A TCP port nobody listens on now; the kernel picks it, so parallel clusters get different ones."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _raise_system_exit(signal_number, frame):
    raise SystemExit(128 + signal_number)


class SlurmClusterError(RuntimeError):
    pass


class SlurmCluster:
    partition = "test"

    def __init__(self, start_timeout=60.0):
        self.start_timeout = start_timeout
        self.folder = None
        self.processes = []
        self.start_seconds = None

    @staticmethod
    def unavailable():
        """None when a cluster can be started here, else the reason (for a skip message)."""
        if os.geteuid() != 0:
            return "needs root (slurmd runs jobs as the submitting user)"
        missing = [name for name in PROGRAMS if find_program(name) is None]
        if missing:
            return "missing " + ", ".join(missing) + " (Debian packages slurm-wlm and munge; tools/setup installs them)"
        return None

    def environment(self):
        """The environment a Slurm client (sbatch, sinfo, squeue, hilemu sweep slurm) needs to reach this cluster."""
        environment = dict(os.environ)
        environment["SLURM_CONF"] = self.path("slurm.conf")
        return environment

    def path(self, *parts):
        return os.path.join(self.folder, *parts)

    def __enter__(self):
        begin = time.monotonic()
        # A SIGTERM to the test (ctest, CI) unwinds through __exit__ like an exception.
        self.previous_sigterm = signal.signal(signal.SIGTERM, _raise_system_exit)
        self.folder = tempfile.mkdtemp(prefix="hilemu-slurm-")
        try:
            self._start_munge()
            self._write_configuration()
            self._start(["slurmctld", "-D", "-i", "-f", self.path("slurm.conf")], "slurmctld.out")
            self._start(["slurmd", "-D", "-N", self.node, "-f", self.path("slurm.conf")], "slurmd.out")
            self._wait_for_idle_node()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        self.start_seconds = time.monotonic() - begin
        return self

    def __exit__(self, kind, value, traceback):
        if self.processes and self.processes[-1].poll() is None:
            # Jobs left by a failing test: their slurmstepd would outlive slurmd otherwise.
            subprocess.run(["scancel", "--user=" + str(os.geteuid()), "--full"], env=self.environment(),
                           capture_output=True, timeout=30)
        for process in reversed(self.processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for process in reversed(self.processes):
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        self.processes = []
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None
        signal.signal(signal.SIGTERM, self.previous_sigterm)
        return False

    def logs(self):
        """Every daemon log, for a failing test's message."""
        text = []
        for name in ("munged.log", "slurmctld.log", "slurmd.log", "slurmctld.out", "slurmd.out"):
            try:
                with open(self.path(name), encoding="utf-8", errors="replace") as log:
                    text.append("==> " + name + " <==\n" + log.read()[-4000:])
            except OSError:
                pass
        return "\n".join(text)

    def _start(self, argv, output_name):
        output = open(self.path(output_name), "wb")
        environment = dict(os.environ, SLURM_CONF=self.path("slurm.conf"))
        # Its own process group, so a Ctrl-C to the test does not reach the daemons before __exit__ does.
        process = subprocess.Popen(
            argv, stdin=subprocess.DEVNULL, stdout=output, stderr=subprocess.STDOUT, env=environment,
            start_new_session=True, preexec_fn=stop_with_parent)
        output.close()
        self.processes.append(process)
        return process

    def _start_munge(self):
        os.makedirs(self.path("munge"), mode=0o700)
        key = self.path("munge", "munge.key")
        subprocess.run(["mungekey", "--create", "--keyfile", key], check=True, capture_output=True)
        self.munge_socket = self.path("munge", "munge.socket")
        self._start(
            ["munged", "--foreground", "--force", "--socket", self.munge_socket, "--key-file", key,
             "--log-file", self.path("munged.log"), "--pid-file", self.path("munge", "munged.pid"),
             "--seed-file", self.path("munge", "munged.seed")], "munged.out")
        self._wait(lambda: os.path.exists(self.munge_socket), "munged to create its socket")

    def _write_configuration(self):
        # "localhost" for both daemons (slurmctld takes it as its own name whatever the host is called):
        # no dependence on the machine's host name or on its resolution.
        self.node = "localhost"
        for folder in ("state", "spool"):
            os.makedirs(self.path(folder), mode=0o755)
        settings = {
            "ClusterName": "hilemutest",
            "SlurmctldHost": "localhost(127.0.0.1)",
            "SlurmctldPort": free_port(),
            "SlurmdPort": free_port(),
            "SlurmUser": "root",
            "SlurmdUser": "root",
            "AuthType": "auth/munge",
            "CredType": "cred/munge",
            "AuthInfo": "socket=" + self.munge_socket,
            "StateSaveLocation": self.path("state"),
            "SlurmdSpoolDir": self.path("spool"),
            "SlurmctldPidFile": self.path("slurmctld.pid"),
            "SlurmdPidFile": self.path("slurmd.pid"),
            "SlurmctldLogFile": self.path("slurmctld.log"),
            "SlurmdLogFile": self.path("slurmd.log"),
            "ProctrackType": "proctrack/linuxproc",
            "TaskPlugin": "task/none",
            "SelectType": "select/cons_tres",
            "SelectTypeParameters": "CR_CPU",
            "SchedulerType": "sched/backfill",
            # A test's tasks take well under a second: start the next ones as soon as CPUs free up
            # (batch_sched_delay, default 3 s between waves) and let `sbatch --wait` poll every 2 s (it
            # backs off up to 32 s unless MinJobAge, the time a finished job stays visible, is short).
            "SchedulerParameters": "batch_sched_delay=0",
            "MpiDefault": "none",
            "ReturnToService": 2,
            "JobAcctGatherType": "jobacct_gather/none",
            "AccountingStorageType": "accounting_storage/none",
            "JobCompType": "jobcomp/none",
            "MailProg": "/bin/true",
            "SlurmctldTimeout": 30,
            "SlurmdTimeout": 30,
            "MessageTimeout": 20,
            "InactiveLimit": 0,
            "MinJobAge": 4,
            "KillWait": 5,
            "Waittime": 0,
        }
        lines = [key + "=" + str(value) for key, value in settings.items()]
        lines.append("NodeName=%s NodeAddr=127.0.0.1 CPUs=%d State=UNKNOWN" % (self.node, os.cpu_count()))
        lines.append("PartitionName=%s Nodes=%s Default=YES MaxTime=INFINITE State=UP" % (self.partition, self.node))
        with open(self.path("slurm.conf"), "w", encoding="utf-8") as configuration:
            configuration.write("\n".join(lines) + "\n")

    def _wait_for_idle_node(self):
        def idle():
            result = subprocess.run(
                ["sinfo", "--noheader", "--format=%t"], capture_output=True, text=True, env=self.environment())
            return result.returncode == 0 and result.stdout.split() == ["idle"]

        self._wait(idle, "the node to be idle in sinfo")

    def _wait(self, condition, what):
        deadline = time.monotonic() + self.start_timeout
        while not condition():
            for process in self.processes:
                if process.poll() is not None:
                    raise SlurmClusterError(
                        "%s exited with status %d while waiting for %s\n%s"
                        % (process.args[0], process.returncode, what, self.logs()))
            if time.monotonic() > deadline:
                raise SlurmClusterError("timed out after %.0f s waiting for %s\n%s"
                                        % (self.start_timeout, what, self.logs()))
            time.sleep(0.1)
