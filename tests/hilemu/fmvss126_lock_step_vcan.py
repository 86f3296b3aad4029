#!/usr/bin/python3
"""The whole FMVSS 126 test live over CAN with the example ESC in the loop, in lock-step (label vcan: run it in
tools/vcan-vm).

  fmvss126_lock_step_vcan.py HILEMU [--vehicle PRESET --understeer-gradient K]

Creates its own vcan interface and runs, on the vehicle (default b_segment, K = 0.272 deg/(m/s^2), the
understeer_gradient_origin of `hilemu scenario fmvss126 --vehicle b_segment`; its A of 34.5 deg makes 28
sine-with-dwell runs, semar_t's 19.3 deg 52):
  1. `hilemu run --scenario fmvss126 --lock-step --record DIR` with tools/example_ecu.py --clock bus
     --esc-law tracking closing the loop over CAN: the six slowly-increasing-steer runs, A, and both
     sine-with-dwell series, the vehicle reset between runs inside the one hilemu process; the ESC reads
     WHEEL_SPEEDS, YAW_ACCEL, STEERING_ANGLE_SENSOR and sends ESC_BRAKE_REQUEST once per 10 ms of simulated
     time. Must exit 0 with the verdict PASS, with no lock-step timeout after the ECU announced itself;
  2. `hilemu replay DIR --check`: zero differences (exit 0, the same PASS);
  3. the same series without an ECU on the bus: must exit 1 with FAIL (b_segment, semar_t and volvo_s90
     spin without ESC, docs/validation.md), shown beside the first.
Timing inside the TCG VM is meaningless, which is what lock-step is for: hilemu waits for each of the
ECU's frames (python-can alone takes some 20 s to import there), so the result does not depend on how
slow the machine is.

Prints `RESULT name=value` lines; exit status 0 when the checks pass, 1 when one fails, 2 when it could
not run. Prints `hilemu-test-skipped: ...` (exit 0) where no vcan interface can be created.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
IFACE = "hlm-f126"
RUN_TIMEOUT = 1800  # s of wall time for the whole series under TCG


def result(name, value):
    print(f"RESULT {name}={value}", flush=True)


def start_hilemu(hilemu, *arguments):
    """Starts `hilemu run` and returns (process, started event, collected stderr lines)."""
    process = subprocess.Popen([hilemu, "run", "--iface", IFACE, *arguments], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    started, lines = threading.Event(), []

    def read_log():
        for line in process.stderr:
            lines.append(line)
            sys.stderr.write(line)
            if line.find("hilemu run:") >= 0:  # the start line: the interface is bound
                started.set()
        started.set()

    threading.Thread(target=read_log, daemon=True).start()
    return process, started, lines


def summary_of(path):
    with open(path, encoding="utf-8") as file:
        return json.load(file)


def scenario_verdict(summary):
    scenario = summary.get("scenario", {})
    return scenario.get("verdict", "(no verdict)"), scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("hilemu")
    parser.add_argument("--vehicle", default="b_segment")
    parser.add_argument("--understeer-gradient", type=float, default=0.272,
                        help="deg/(m/s^2): understeer_gradient_origin of hilemu scenario fmvss126 --vehicle PRESET")
    arguments = parser.parse_args()
    hilemu = arguments.hilemu
    vehicle = ["--vehicle", arguments.vehicle]
    created = subprocess.run(["ip", "link", "add", "dev", IFACE, "type", "vcan"], capture_output=True, text=True)
    if created.returncode != 0:
        print(f"hilemu-test-skipped: cannot create vcan interface {IFACE}: {created.stderr.strip()}", flush=True)
        return 0
    failures = []
    ecu = emulator = None
    try:
        subprocess.run(["ip", "link", "set", IFACE, "up"], check=True)
        directory = tempfile.mkdtemp(prefix="hilemu-fmvss126-")
        recording = os.path.join(directory, "with_esc")
        with_esc_json = os.path.join(directory, "with_esc.json")
        began = time.monotonic()
        emulator, started, _ = start_hilemu(hilemu, *vehicle, "--scenario", "fmvss126", "--lock-step",
                                            "--lock-step-timeout", "120000", "--record", recording, "--summary-json", with_esc_json)
        if not started.wait(60) or emulator.poll() is not None:
            print("hilemu run did not start", file=sys.stderr)
            return 2
        ecu = subprocess.Popen(["/usr/bin/python3", os.path.join(SOURCE, "tools", "example_ecu.py"), "--iface", IFACE,
                                "--mode", "esc", "--esc-law", "tracking", *vehicle,
                                "--understeer-gradient", str(arguments.understeer_gradient), "--clock", "bus",
                                "--idle-timeout", "300"])
        try:
            emulator_output, _ = emulator.communicate(timeout=RUN_TIMEOUT)
        except subprocess.TimeoutExpired:
            print(f"hilemu run --scenario fmvss126 did not end within {RUN_TIMEOUT} s", file=sys.stderr)
            return 2
        with_esc_status = emulator.returncode
        emulator = None
        ecu.wait(timeout=300)
        result("vehicle", arguments.vehicle)
        result("wall_time_with_esc_s", f"{time.monotonic() - began:.0f}")
        print(emulator_output, flush=True)
        summary = summary_of(with_esc_json)
        verdict, scenario = scenario_verdict(summary)
        lock_step = summary.get("lock_step", {})
        esc_frames = summary["inputs"]["ESC_BRAKE_REQUEST"]["applied"]
        result("exit_status_with_esc", with_esc_status)
        result("verdict_with_esc", verdict)
        result("runs_with_esc", scenario.get("runs_finished"))
        result("lock_step_waits", lock_step.get("waits"))
        result("lock_step_timeouts", lock_step.get("timeouts"))
        result("esc_frames_applied", esc_frames)
        if with_esc_status != 0 or not verdict.startswith("PASS"):
            failures.append(f"with the example ESC over CAN: exit {with_esc_status}, {verdict}")
        if lock_step.get("timeouts") != 0:
            failures.append(f"lock-step timed out {lock_step.get('timeouts')} times: the run did not wait for every "
                            "ECU frame (not deterministic)")
        # One request per 10 ms of simulated time through the whole series.
        simulated = summary["simulated_s"]
        if not esc_frames >= 0.99 * simulated / 0.01:
            failures.append(f"{esc_frames} ESC frames applied in {simulated} s simulated, fewer than one per 10 ms")

        replay = subprocess.run([hilemu, "replay", recording, "--check"], capture_output=True, text=True)
        result("replay_check_exit_status", replay.returncode)
        identical = "identical" in replay.stdout
        result("replay_identical", identical)
        if replay.returncode != 0 or not identical:
            failures.append(f"replay --check of the live ESC run: exit {replay.returncode}\n{replay.stdout}"
                            f"{replay.stderr}")

        without_json = os.path.join(directory, "without_esc.json")
        emulator, started, _ = start_hilemu(hilemu, *vehicle, "--scenario", "fmvss126", "--lock-step",
                                            "--lock-step-timeout", "200", "--summary-json", without_json)
        emulator.communicate(timeout=RUN_TIMEOUT)
        without_status = emulator.returncode
        emulator = None
        verdict_without, _ = scenario_verdict(summary_of(without_json))
        result("exit_status_without_esc", without_status)
        result("verdict_without_esc", verdict_without)
        if without_status != 1 or not verdict_without.startswith("FAIL"):
            failures.append(f"without an ESC: exit {without_status}, {verdict_without} ({arguments.vehicle} should "
                            "fail: docs/validation.md)")
    finally:
        for process in (emulator, ecu):
            if process is not None and process.poll() is None:
                process.terminate()
                process.wait(timeout=30)
        subprocess.run(["ip", "link", "delete", IFACE], capture_output=True)
    for failure in failures:
        print(f"FAILED: {failure}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
