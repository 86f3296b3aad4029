"""The example ESC (tools/example_ecu.py) against hilemu on a vcan bus: what a user's test suite looks like.

Each test starts `hilemu run` in lock-step (its virtual clock waits for the ECU's frames, so the result
does not depend on how slow the machine is: python in a TCG VM), then the example ECU on its bus clock,
and asserts on what the ECU did: its brake requests, its ESC_STATUS frames on the bus, its log, and on
hilemu's verdict (exit status, summary JSON, JUnit report).

- test_the_esc_passes_fmvss126_with_brake_interventions_and_no_false_alarm: the ESC closes the loop, every
  one of its frames was waited for, and the recording of the run replays with `--check` to zero differences.
- test_without_the_esc_the_same_car_fails_fmvss126: the same series with no ECU on the bus, for the verdict
  beside the first (b_segment spins without ESC: docs/validation.md).
- test_without_a_fault_the_ecu_stays_in_normal_operation: the baseline of the fault tests.
- test_a_frozen_yaw_rate_counter_puts_the_ecu_into_its_safe_state,
  test_a_wheel_speed_sensor_stuck_at_zero_is_detected: a fault schedule (`hilemu run --faults`).
- test_a_fault_injected_live_through_the_control_api_is_detected: `hilemu run --control` and
  tools/hilemu_ctl.py.
"""

import os
import subprocess
import xml.etree.ElementTree as ElementTree


from conftest import wait_until

LOCK_STEP = ["--lock-step", "--lock-step-timeout", "120000"]  # python-can alone takes ~16 s to import in the VM
# The ESC calibrated for b_segment (docs/example_ecu.md): its A of 34.5 deg makes 28 sine-with-dwell runs.
TRACKING_ESC = ["--clock", "bus", "--esc-law", "tracking", "--vehicle", "b_segment", "--understeer-gradient", "0.272",
                "--idle-timeout", "300"]
SERIES_TIMEOUT = 1800  # s of wall time for the whole FMVSS 126 series under TCG
SHORT_RUN = ["--vehicle", "b_segment", "--speed", "80", "--duration", "3"]  # coasting at 80 km/h, 3 s simulated
SHORT_TIMEOUT = 300



def faults_file(tmp_path, text):
    """The schedule as a file; HILEMU_PYTEST_WITHOUT_FAULTS=1 writes it without its faults, to see the
    tests that need them fail (the acceptance's "fails when the fault is removed")."""
    path = tmp_path / "faults.toml"
    if os.environ.get("HILEMU_PYTEST_WITHOUT_FAULTS") == "1":
        text = "seed = 1  # HILEMU_PYTEST_WITHOUT_FAULTS: the faults removed\n"
    path.write_text(text, encoding="utf-8")
    return str(path)


def run_short(hilemu, example_ecu, *arguments):
    """A 3 s lock-step run with the example ESC; (hilemu exit status, the ECU's log)."""
    run = hilemu(*SHORT_RUN, *LOCK_STEP, *arguments)
    ecu = example_ecu(*TRACKING_ESC)
    status = run.wait(timeout=SHORT_TIMEOUT)
    ecu.wait(timeout=120)
    return status, ecu.output


def first_safe_state(esc_status):
    """(the first ESC_STATUS in the safe state, how many normal ones came before it)."""
    for index, frame in enumerate(esc_status.frames):
        if frame["SafeState"] == 1:
            return frame, index
    return None, len(esc_status.frames)


def test_the_esc_passes_fmvss126_with_brake_interventions_and_no_false_alarm(hilemu_binary, hilemu, example_ecu,
                                                                             esc_status, tmp_path):
    # The whole FMVSS 126 test driven by hilemu's built-in driver, the example ESC closing the loop over CAN,
    # recorded: a run that passed is worth keeping, and its recording must replay to the bit.
    recording = str(tmp_path / "with_esc")
    run = hilemu("--vehicle", "b_segment", "--scenario", "fmvss126", *LOCK_STEP, "--record", recording)
    ecu = example_ecu(*TRACKING_ESC)
    status = run.wait(timeout=SERIES_TIMEOUT)
    ecu.wait(timeout=300)
    summary = run.summary()
    scenario = summary["scenario"]
    print(f"with the example ESC: {scenario.get('verdict')}")
    assert status == 0, f"{scenario.get('verdict')}\n{ecu.output}"
    assert scenario["verdict"].startswith("PASS: 28 of 28"), scenario["verdict"]
    # Lock-step waited for every ECU frame once the ECU had announced itself (a timeout would make the
    # run depend on the machine's speed), and the ESC answered once per 10 ms of simulated time throughout.
    assert summary["lock_step"]["timeouts"] == 0, summary["lock_step"]
    assert summary["inputs"]["ESC_BRAKE_REQUEST"]["applied"] >= 0.99 * summary["simulated_s"] / 0.01
    # The ESC acted: active brake requests during the sine-with-dwell runs (a PASS without one would
    # be a car that needs no ESC, which b_segment is not: docs/validation.md).
    assert "SAFE STATE" not in ecu.output, ecu.output
    active = int(ecu.output.split(" active brake requests")[0].rsplit(" ", 1)[1])
    assert active > 100, ecu.output
    # Never a false alarm of its plausibility checks over some 60 s of hard manoeuvres and 34 resets.
    assert len(esc_status.frames) > 100
    assert esc_status.safe_states() == []
    # The CI's view: one JUnit test case per run, none failed.
    suite = ElementTree.parse(run.junit_path).getroot().find("testsuite")
    assert int(suite.get("tests")) == 29 and int(suite.get("failures")) == 0
    # The recording replays the ECU's frames into the same model: the same frames out, the same verdict.
    replay = subprocess.run([hilemu_binary, "replay", recording, "--check"], capture_output=True, text=True,
                            timeout=SERIES_TIMEOUT)
    assert replay.returncode == 0 and "identical" in replay.stdout, replay.stdout + replay.stderr


def test_without_the_esc_the_same_car_fails_fmvss126(hilemu):
    # No ECU on the bus: lock-step finds none to wait for, and the car's own stability decides.
    run = hilemu("--vehicle", "b_segment", "--scenario", "fmvss126", "--lock-step", "--lock-step-timeout", "200")
    status = run.wait(timeout=SERIES_TIMEOUT)
    verdict = run.summary()["scenario"]["verdict"]
    print(f"without an ESC: {verdict}")
    assert status == 1 and verdict.startswith("FAIL"), verdict


def test_without_a_fault_the_ecu_stays_in_normal_operation(hilemu, example_ecu, esc_status):
    status, log = run_short(hilemu, example_ecu)
    assert status == 0
    assert "SAFE STATE" not in log, log
    assert len(esc_status.frames) >= 25  # every 100 ms of the 3 s
    assert esc_status.safe_states() == []


def test_a_frozen_yaw_rate_counter_puts_the_ecu_into_its_safe_state(hilemu_binary, hilemu, example_ecu, esc_status,
                                                                    tmp_path):
    schedule = faults_file(tmp_path, """
[[fault]]
name = "frozen_yaw_counter"
kind = "freeze_counter"
message = "YAW_ACCEL"
start = 1.0
""")
    status, log = run_short(hilemu, example_ecu, "--faults", schedule)
    assert status == 0
    assert "SAFE STATE: AliveCounter on YAW_ACCEL (0x210)" in log, log
    frame, normal_before = first_safe_state(esc_status)
    assert frame is not None, esc_status.frames
    assert esc_status.reason_name(frame) == "AliveCounter"
    assert frame["FaultMessageId"] == 0x210
    assert normal_before >= 10, "normal until the fault at 1.0 s (one ESC_STATUS per 100 ms)"
    assert all(later["SafeState"] == 1 for later in esc_status.frames[normal_before:]), "latched"


def test_a_wheel_speed_sensor_stuck_at_zero_is_detected(hilemu_binary, hilemu, example_ecu, esc_status, tmp_path):
    schedule = faults_file(tmp_path, """
[[fault]]
name = "front_left_sensor_dead"
kind = "stuck"
signal = "WHEEL_SPEEDS.WheelSpeedFL"
value = 0
start = 1.0
""")
    status, log = run_short(hilemu, example_ecu, "--faults", schedule)
    assert status == 0
    assert "SAFE STATE: WheelSpeedAtZero on WHEEL_SPEEDS (0x200) wheel FL" in log, log
    frame, normal_before = first_safe_state(esc_status)
    assert frame is not None, esc_status.frames
    assert esc_status.reason_name(frame) == "WheelSpeedAtZero"
    assert frame["FaultWheel"] == 0 and frame["FaultMessageId"] == 0x200
    # Debounced: 0.5 s at zero before it is a fault (a wheel may lock for a moment), so normal until 1.5 s.
    assert normal_before >= 15, f"safe state after {normal_before} normal ESC_STATUS frames, before 1.5 s"


def test_a_fault_injected_live_through_the_control_api_is_detected(hilemu_binary, hilemu, example_ecu, esc_status,
                                                                   control_client, tmp_path):
    socket = str(tmp_path / "control.sock")
    run = hilemu("--vehicle", "b_segment", "--speed", "80", "--duration", "30", *LOCK_STEP, "--control", socket)
    ecu = example_ecu(*TRACKING_ESC)
    control = control_client(socket, timeout=60)  # lock-step: answered at the next tick boundary
    try:
        assert wait_until(lambda: control.status()["tick"] > 500, timeout=180), "the run did not get going"
        injected = control.inject_fault({"name": "dead_sensor", "kind": "stuck", "signal": "WHEEL_SPEEDS.WheelSpeedFL",
                                         "value": 0})
        assert wait_until(lambda: esc_status.safe_states() != [], timeout=180), esc_status.frames
        assert esc_status.reason_name(esc_status.safe_states()[0]) == "WheelSpeedAtZero"
        control.stop()
    finally:
        control.close()
    assert run.wait(timeout=SHORT_TIMEOUT) == 0
    ecu.wait(timeout=120)
    assert "SAFE STATE: WheelSpeedAtZero on WHEEL_SPEEDS (0x200) wheel FL" in ecu.output, ecu.output
    # Debounced from the tick the fault took effect: ESC_STATUS goes out every 100 ticks (100 ms of
    # simulated time), so the first in the safe state is at least 0.5 s = 500 ticks after it.
    frame, normal_before = first_safe_state(esc_status)
    assert normal_before >= (injected["tick"] + 500) // 100 - 1, (injected["tick"], normal_before)
