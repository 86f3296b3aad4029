#!/usr/bin/python3
"""The live control API on a real kernel bus (label vcan: run it in tools/vcan-vm).

  control_vcan.py HILEMU

Creates its own vcan interface, starts `hilemu run --control SOCKET --record DIR` on it, drives it
with tools/hilemu_ctl.py as a test script would (status, set_friction, a marker, a scenario started
at 72 km/h whose speed `state` then shows, a bad command refused, stop), checks the run ended by the
stop command, then `hilemu replay DIR --check`: zero differences, with the marker in its summary.

Exit status 0 when the checks pass, 1 when one fails, 2 when it could not run. Prints
`hilemu-test-skipped: ...` (exit 0) where no vcan interface can be created.
"""

import os
import subprocess
import sys
import tempfile
import time

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(SOURCE, "tools"))
import hilemu_ctl  # noqa: E402

IFACE = "hlm-ctl"


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    hilemu = sys.argv[1]
    created = subprocess.run(["ip", "link", "add", "dev", IFACE, "type", "vcan"], capture_output=True, text=True)
    if created.returncode != 0:
        print(f"hilemu-test-skipped: cannot create vcan interface {IFACE}: {created.stderr.strip()}", flush=True)
        return 0
    failures = []
    emulator = None
    directory = tempfile.mkdtemp(prefix="hilemu-control-")
    socket_path = os.path.join(directory, "control.sock")
    recording = os.path.join(directory, "run")
    try:
        subprocess.run(["ip", "link", "set", IFACE, "up"], check=True)
        emulator = subprocess.Popen([hilemu, "run", "--iface", IFACE, "--control", socket_path, "--record", recording],
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 60
        while not os.path.exists(socket_path) and time.monotonic() < deadline and emulator.poll() is None:
            time.sleep(0.1)
        if not os.path.exists(socket_path):
            print("hilemu run did not open its control socket", file=sys.stderr)
            return 2
        mode = os.stat(socket_path).st_mode & 0o777
        if mode != 0o600:
            failures.append(f"the socket has mode {mode:o}, not 600")
        with hilemu_ctl.Control(socket_path, timeout=30) as control:
            print("status", control.status(), flush=True)
            friction = control.set_friction(0.4, wheels=["FL", "RL"])
            print("set_friction", friction, flush=True)
            control.marker("wet from here")
            started = control.start_scenario("step_steer", {"speed": 72})
            time.sleep(0.5)
            state = control.state()
            print("state", state, flush=True)
            if not (state["tick"] > started["tick"] and 15.0 < state["speed"] < 25.0):
                failures.append(f"after scenario.start at 72 km/h the state says {state['speed']} m/s")
            try:
                control.set_friction(9)
                failures.append("set_friction value=9 was accepted")
            except hilemu_ctl.ControlError as error:
                if "outside (0, 2]" not in str(error):
                    failures.append(f"set_friction value=9: {error}")
            stopped = control.stop()
            print("stop", stopped, flush=True)
        output, _ = emulator.communicate(timeout=60)
        print(output)
        emulator = None
        if "control (a stop command)" not in output:
            failures.append("the run's summary does not say a stop command ended it")
        with open(os.path.join(recording, "control.log"), encoding="utf-8") as file:
            lines = file.read().splitlines()
        print("control.log:", *lines, sep="\n  ")
        if len(lines) != 4:
            failures.append(f"control.log has {len(lines)} lines, not 4 (friction, marker, scenario, stop)")
        replay = subprocess.run([hilemu, "replay", recording, "--check"], capture_output=True, text=True)
        print(replay.stdout, replay.stderr)
        if replay.returncode != 0 or "identical to the recording" not in replay.stdout:
            failures.append(f"hilemu replay --check exited {replay.returncode}")
        if "wet from here" not in replay.stdout:
            failures.append("the replay's summary does not show the marker")
    except (hilemu_ctl.ControlError, OSError, subprocess.SubprocessError) as error:
        print(f"could not run: {error}", file=sys.stderr)
        return 2
    finally:
        if emulator is not None:
            emulator.terminate()
            emulator.wait(timeout=30)
        subprocess.run(["ip", "link", "delete", IFACE], capture_output=True)
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
