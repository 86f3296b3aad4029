"""Fixtures of the example pytest suite: hilemu on a vcan bus with the example ECU, as a user writes them.

  /usr/bin/python3 -m pytest examples/pytest                       (needs a vcan interface: tools/vcan-vm)
  HILEMU=/path/to/hilemu HILEMU_PYTEST_IFACE=vcan1 /usr/bin/python3 -m pytest examples/pytest

- `iface`:       the vcan interface (HILEMU_PYTEST_IFACE, default vcan0); the tests skip when it is absent.
- `hilemu`:      starts `hilemu run --iface IFACE ...` (HILEMU, default build/release/tools/hilemu/hilemu) and
                 waits for its start line; the run's exit status, summary JSON and JUnit report afterwards.
- `example_ecu`: starts tools/example_ecu.py on the same bus (HILEMU_PYTEST_ECU_ARGS adds options, e.g.
                 `--no-check counter` to see a test fail without the check); its log afterwards.
  (HILEMU_PYTEST_WITHOUT_FAULTS=1 removes the faults from the tests' schedules, to see those tests fail.)
- `esc_status`:  a python-can listener that collects the ECU's ESC_STATUS frames (decoded).
- `control`:     a client of the run's control socket (tools/hilemu_ctl.py, docs/control.md), imported when a
                 test asks for it.
Everything a test starts is stopped when the test ends, whatever happened.
"""

import json
import os
import shlex
import subprocess
import sys
import threading
import time

import pytest

SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "tools"))


@pytest.fixture(scope="session")
def hilemu_binary():
    path = os.environ.get("HILEMU", os.path.join(SOURCE, "build", "release", "tools", "hilemu", "hilemu"))
    if not os.access(path, os.X_OK):
        pytest.skip(f"no hilemu executable at {path} (build it, or set HILEMU)")
    return path


@pytest.fixture(scope="session")
def iface():
    name = os.environ.get("HILEMU_PYTEST_IFACE", "vcan0")
    if not os.path.exists(f"/sys/class/net/{name}"):
        pytest.skip(f"no CAN interface {name} on this kernel (run the suite in tools/vcan-vm, or set HILEMU_PYTEST_IFACE)")
    return name


class HilemuRun:
    def __init__(self, binary, iface, directory, arguments):
        self.summary_path = os.path.join(directory, "summary.json")
        self.junit_path = os.path.join(directory, "junit.xml")
        command = [binary, "run", "--iface", iface, "--summary-json", self.summary_path, *arguments]
        if "--scenario" in arguments:
            command += ["--junit", self.junit_path]
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.started = threading.Event()
        self.log = []
        self.output = ""
        threading.Thread(target=self._read_log, daemon=True).start()
        if not self.started.wait(60) or self.process.poll() is not None:
            self.process.wait(timeout=30)
            raise RuntimeError(f"hilemu run did not start: {''.join(self.log)}")

    def _read_log(self):
        for line in self.process.stderr:
            self.log.append(line)
            if "hilemu run:" in line:  # the start line: the interface is bound
                self.started.set()
        self.started.set()

    def wait(self, timeout):
        """The exit status, once the run ended by itself (a scenario's end, --duration)."""
        self.output, _ = self.process.communicate(timeout=timeout)
        return self.process.returncode

    def summary(self):
        with open(self.summary_path, encoding="utf-8") as file:
            return json.load(file)

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=30)


@pytest.fixture
def hilemu(hilemu_binary, iface, tmp_path):
    runs = []

    def start(*arguments):
        run = HilemuRun(hilemu_binary, iface, str(tmp_path), list(arguments))
        runs.append(run)
        return run

    yield start
    for run in runs:
        run.stop()


class EcuProcess:
    def __init__(self, iface, arguments):
        extra = shlex.split(os.environ.get("HILEMU_PYTEST_ECU_ARGS", ""))
        self.process = subprocess.Popen(
            ["/usr/bin/python3", os.path.join(SOURCE, "tools", "example_ecu.py"), "--iface", iface, *arguments, *extra],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.output = ""

    def wait(self, timeout):
        self.output, _ = self.process.communicate(timeout=timeout)
        return self.process.returncode

    def stop(self):
        if self.process.poll() is None:
            self.process.terminate()
            self.output, _ = self.process.communicate(timeout=30)


@pytest.fixture
def example_ecu(iface):
    processes = []

    def start(*arguments):
        process = EcuProcess(iface, list(arguments))
        processes.append(process)
        return process

    yield start
    for process in processes:
        process.stop()


class EscStatusListener:
    """Every ESC_STATUS frame on the bus, decoded ({signal: value}), in arrival order."""

    def __init__(self, iface):
        import can
        import example_ecu as ecu

        self.ecu = ecu
        status_id = ecu.MESSAGES["ESC_STATUS"][0]
        self.bus = can.Bus(interface="socketcan", channel=iface,
                           can_filters=[{"can_id": status_id, "can_mask": 0x7FF, "extended": False}])
        self.frames = []
        self.notifier = can.Notifier(self.bus, [self._received])

    def _received(self, message):
        decoded = self.ecu.decode(message)
        if decoded is not None:
            self.frames.append(decoded[1])

    def safe_states(self):
        return [frame for frame in self.frames if frame["SafeState"] == 1]

    def reason_name(self, frame):
        return {value: name for name, value in self.ecu.FAULT_REASONS.items()}[int(frame["FaultReason"])]

    def close(self):
        self.notifier.stop()
        self.bus.shutdown()


@pytest.fixture
def esc_status(iface):
    listener = EscStatusListener(iface)
    yield listener
    listener.close()


@pytest.fixture
def control_client():
    """Control(path) of tools/hilemu_ctl.py, imported lazily: the suite runs without the control part."""
    try:
        from hilemu_ctl import Control
    except ImportError:
        pytest.skip("needs tools/hilemu_ctl.py (issue 12 section B)")
    return Control


def wait_until(predicate, timeout, interval=0.1):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()
