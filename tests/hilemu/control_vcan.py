#!/usr/bin/python3
"""The live control API on a real kernel bus (label vcan: run it in tools/vcan-vm).

  control_vcan.py HILEMU

Creates its own vcan interface, starts `hilemu run --control SOCKET --faults SCHEDULE --record DIR` on
it, drives it with tools/hilemu_ctl.py as a test script would (status, set_friction, a marker, a
scenario started at 72 km/h whose speed `state` then shows, a live fault injected and cleared, a bad
command and a bad fault refused, stop), checks the run ended by the stop command, then
`hilemu replay DIR --check` three times at once beside a busy loop (replay under load): each zero
differences, with the marker in its summary (issue 12, acceptance 2: a run with a fault schedule and
live commands replays exactly).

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
# From the first ticks on, so that they act within the short run: seeded noise on the yaw rate,
# every third wheel-speed frame dropped.
SCHEDULE = """seed = 7
[[fault]]
name = "yaw_noise"
kind = "noise"
signal = "YAW_ACCEL.YawRate"
start = 0.05
standard_deviation = 0.5

[[fault]]
name = "wheel_drop"
kind = "drop"
message = "WHEEL_SPEEDS"
start = 0.1
every = 3
"""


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
    schedule = os.path.join(directory, "faults.toml")
    with open(schedule, "w", encoding="utf-8") as file:
        file.write(SCHEDULE)
    try:
        subprocess.run(["ip", "link", "set", IFACE, "up"], check=True)
        emulator = subprocess.Popen([hilemu, "run", "--iface", IFACE, "--control", socket_path, "--faults", schedule,
                                     "--record", recording],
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
            injected = control.inject_fault({"name": "speed_offset", "kind": "offset",
                                             "signal": "VEHICLE_SPEED.VehicleSpeed", "value": 5})
            print("fault.inject", injected, flush=True)
            names = [fault["name"] for fault in control.status()["faults"]]
            if names != ["yaw_noise", "wheel_drop", "speed_offset"]:
                failures.append(f"status lists the faults {names}")
            try:
                control.inject_fault({"kind": "stuck", "signal": "VEHICLE_SPEED.VehicleSped", "value": 0})
                failures.append("a fault on an unknown signal was accepted")
            except hilemu_ctl.ControlError as error:
                if "VehicleSpeed" not in str(error):
                    failures.append(f"a fault on an unknown signal: {error} (no closest name)")
            time.sleep(0.3)
            control.clear_fault("speed_offset")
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
        if len(lines) != 6:
            failures.append(f"control.log has {len(lines)} lines, not 6 (friction, marker, scenario, inject, clear, "
                            "stop)")
        # Three replays at once beside a busy loop: a replay runs on ticks, not on a clock, so load
        # changes nothing of what it computes.
        busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        try:
            replays = [subprocess.Popen([hilemu, "replay", recording, "--check"], stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True) for _ in range(3)]
            results = [(replay.communicate(timeout=600)[0], replay.returncode) for replay in replays]
        finally:
            busy.kill()
            busy.wait()
        for index, (output, status) in enumerate(results):
            print(f"replay {index + 1}:", output)
            if status != 0 or "identical to the recording" not in output:
                failures.append(f"hilemu replay --check {index + 1} of 3 exited {status}")
            if "wet from here" not in output:
                failures.append(f"replay {index + 1}: the summary does not show the marker")
            if "speed_offset" not in output or "wheel_drop" not in output:
                failures.append(f"replay {index + 1}: the summary does not list the schedule's and the live fault")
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
