#!/usr/bin/python3
"""The plausibility checks of tools/example_ecu.py on python-can's in-process `virtual` bus (no kernel).

  /usr/bin/python3 tests/tools/example_ecu_checks_test.py      (or /usr/bin/python3 -m pytest on this file)

A fake emulator sends the sensor frames of dbc/hilemu_vehicle.dbc cycle by cycle (WHEEL_SPEEDS,
YAW_ACCEL, STEERING_ANGLE_SENSOR, each 10 ms, with counter and CRC8H2F) to the example ECU on its bus
clock (--clock bus), which answers each cycle with ESC_BRAKE_REQUEST and every 10th with ESC_STATUS. The
car yaws at 20 deg/s, above the ESC limiter's 15 deg/s, so a healthy ECU brakes (BrakeRequestActive 1)
every cycle: the safe state shows as the first inactive request. Each fault must put the ECU into its
latched safe state with the right reason and message, exactly when its debounce qualifies it (not a cycle
earlier: a single bad frame must not cost the car its ESC), and good traffic never must.
"""

import os
import re
import sys
import unittest

import can

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(SOURCE, "tools"))

import example_ecu as ecu  # noqa: E402

DBC = os.path.join(SOURCE, "dbc", "hilemu_vehicle.dbc")
SETTINGS = ecu.PlausibilitySettings()
SPEED = 80.0  # km/h
YAW = 20.0  # deg/s: above the limiter's 15, so a healthy ESC requests pressure every cycle


class Bench:
    """The fake emulator on one end of a virtual bus, the ECU on the other (bus clock)."""

    channel_index = 0

    def __init__(self, checks=ecu.CHECKS):
        Bench.channel_index += 1
        channel = f"example-ecu-checks-{Bench.channel_index}"
        self.emulator_bus = can.Bus(interface="virtual", channel=channel)
        self.ecu_bus = can.Bus(interface="virtual", channel=channel)
        self.logged = []
        self.ecu = ecu.ExampleEcu(self.ecu_bus, "esc", ecu.YawLimiter(15.0), checks=checks, log=self.logged.append)
        self.senders = {name: ecu.Sender(self.emulator_bus, name) for name in ecu.BusClock.CLOCK_NAMES}
        self.requests, self.statuses = [], []  # decoded ECU frames, one request per cycle
        self.ecu.cycle(0.0)  # the announcement, as run_on_bus_clock sends it
        self.clock = ecu.BusClock(self.ecu)
        self.collect()

    def close(self):
        self.emulator_bus.shutdown()
        self.ecu_bus.shutdown()

    def collect(self):
        while True:
            message = self.emulator_bus.recv(timeout=0)
            if message is None:
                return
            decoded = ecu.decode(message)
            self.assert_valid = decoded is not None
            if decoded is None:
                raise AssertionError(f"the ECU sent a frame that fails its own CRC: {message}")
            name, values = decoded
            (self.requests if name == "ESC_BRAKE_REQUEST" else self.statuses).append(values)

    def cycle(self, wheels=(SPEED,) * 4, yaw=YAW, omit=(), frozen=(), bad_crc=(), counter_step=None):
        """One 10 ms cycle of sensor frames; `omit`: messages not sent, `frozen`: messages sent with the
        previous counter again, `bad_crc`: sent with a wrong CRC, `counter_step`: {name: step}."""
        values = {"WHEEL_SPEEDS": dict(zip(("WheelSpeedFL", "WheelSpeedFR", "WheelSpeedRL", "WheelSpeedRR"), wheels)),
                  "YAW_ACCEL": {"YawRate": yaw, "LateralAcceleration": 0.0},
                  "STEERING_ANGLE_SENSOR": {"SteeringWheelAngle": 0.0}}
        for name in ecu.BusClock.CLOCK_NAMES:
            sender = self.senders[name]
            if name in omit:
                continue
            if name in frozen:
                sender.counter = (sender.counter - 1) % 16
            elif counter_step and name in counter_step:
                sender.counter = (sender.counter + counter_step[name] - 1) % 16
            message = ecu.encode(name, sender.counter, **values[name])
            sender.counter = (sender.counter + 1) % 16
            if name in bad_crc:
                message.data[0] ^= 0x5A
            self.emulator_bus.send(message)
        while True:
            message = self.ecu_bus.recv(timeout=0)
            if message is None:
                break
            self.clock.frame(message)
        self.collect()

    def active(self):
        return self.requests[-1]["BrakeRequestActive"] == 1

    def fault(self):
        return self.ecu.plausibility.fault


class Case(unittest.TestCase):
    def bench(self, checks=ecu.CHECKS):
        bench = Bench(checks)
        self.addCleanup(bench.close)
        for _ in range(20):  # settle: two ESC_STATUS cycles of good traffic
            bench.cycle()
        self.assertTrue(bench.active() and bench.fault() is None)
        return bench

    def assert_safe_state(self, bench, reason, message):
        fault = bench.fault()
        self.assertIsNotNone(fault, "the ECU should be in its safe state")
        self.assertEqual((fault["reason"], fault["message"]), (reason, message))
        self.assertFalse(bench.active())
        request = bench.requests[-1]
        self.assertTrue(all(request[f"BrakePressureRequest{w}"] == 0.0 for w in ecu.WHEELS), request)
        self.assertTrue(any(reason in line and "SAFE STATE" in line for line in bench.logged), bench.logged)
        for _ in range(10):  # reported in the next ESC_STATUS (every 100 ms), with reason and message id
            bench.cycle()
        status = bench.statuses[-1]
        self.assertEqual(status["SafeState"], 1)
        self.assertEqual(status["FaultReason"], ecu.FAULT_REASONS[reason])
        self.assertEqual(status["FaultMessageId"], ecu.MESSAGES[message][0])


class GoodTraffic(Case):
    def test_ten_seconds_of_good_frames_and_tolerated_glitches_never_reach_the_safe_state(self):
        bench = self.bench()
        for step in range(1000):
            speed = SPEED - step * 0.02  # braking, all wheels together
            glitch = step % 100
            bench.cycle(wheels=(speed, speed + 0.3, speed - 0.2, speed),
                        omit=("STEERING_ANGLE_SENSOR",) if glitch == 10 else (),       # one lost frame
                        frozen=("YAW_ACCEL",) if glitch == 30 else (),                  # one repeated frame
                        bad_crc=("WHEEL_SPEEDS",) if glitch in (50, 52) else (),        # two bad CRCs, apart
                        counter_step={"WHEEL_SPEEDS": 2} if glitch == 70 else None)     # one counter skip of 2
            self.assertIsNone(bench.fault(), f"cycle {step}: {bench.logged}")
        self.assertEqual(len(bench.requests), 1 + 20 + 1000, "one request per cycle, the announcement first")
        self.assertTrue(all(status["SafeState"] == 0 for status in bench.statuses))
        self.assertEqual(len(bench.statuses), 1 + (20 + 1000) // 10, "ESC_STATUS every 10th cycle (100 ms)")
        self.assertEqual(bench.ecu.plausibility.counts["bad_crc"], 20)


class AliveCounter(Case):
    def test_a_frozen_yaw_rate_counter_is_qualified_at_the_fifth_frozen_frame(self):
        bench = self.bench()
        for frame in range(1, SETTINGS.counter_threshold):
            bench.cycle(frozen=("YAW_ACCEL",))
            self.assertIsNone(bench.fault(), f"{frame} frozen frames: still debouncing")
        bench.cycle(frozen=("YAW_ACCEL",))
        self.assert_safe_state(bench, "AliveCounter", "YAW_ACCEL")

    def test_the_safe_state_is_latched_when_the_counter_runs_again(self):
        bench = self.bench()
        for _ in range(SETTINGS.counter_threshold):
            bench.cycle(frozen=("YAW_ACCEL",))
        for _ in range(100):
            bench.cycle()
        self.assert_safe_state(bench, "AliveCounter", "YAW_ACCEL")

    def test_a_skipping_counter_is_qualified_too(self):
        bench = self.bench()
        for _ in range(SETTINGS.counter_threshold - 1):
            bench.cycle(counter_step={"WHEEL_SPEEDS": 4})
            self.assertIsNone(bench.fault())
        bench.cycle(counter_step={"WHEEL_SPEEDS": 4})
        self.assert_safe_state(bench, "AliveCounter", "WHEEL_SPEEDS")

    def test_without_the_check_a_frozen_counter_goes_unnoticed(self):
        bench = self.bench(checks=[check for check in ecu.CHECKS if check != "counter"])
        for _ in range(50):
            bench.cycle(frozen=("YAW_ACCEL",))
        self.assertIsNone(bench.fault())
        self.assertTrue(bench.active())


class Crc(Case):
    def test_bad_wheel_speed_crcs_are_qualified_at_the_third_in_a_row(self):
        bench = self.bench()
        for _ in range(SETTINGS.crc_threshold - 1):
            bench.cycle(bad_crc=("WHEEL_SPEEDS",))
            self.assertIsNone(bench.fault())
        bench.cycle(bad_crc=("WHEEL_SPEEDS",))
        self.assert_safe_state(bench, "Crc", "WHEEL_SPEEDS")

    def test_the_data_of_a_frame_with_a_bad_crc_is_not_used(self):
        bench = self.bench()
        bench.cycle(yaw=0.0, bad_crc=("YAW_ACCEL",))  # would end the intervention if it were believed
        self.assertTrue(bench.active())
        self.assertEqual(bench.ecu.values["YawRate"], YAW)

    def test_without_the_check_bad_crcs_are_believed(self):
        bench = self.bench(checks=[check for check in ecu.CHECKS if check != "crc"])
        for _ in range(20):
            bench.cycle(bad_crc=("WHEEL_SPEEDS",))
        self.assertIsNone(bench.fault())


class Timeout(Case):
    def test_a_missing_steering_angle_message_times_out_after_five_cycles(self):
        bench = self.bench()
        for missing in range(1, SETTINGS.timeout_cycles + 1):
            bench.cycle(omit=("STEERING_ANGLE_SENSOR",))
            self.assertIsNone(bench.fault(), f"{missing} cycles without a frame: within the timeout")
        bench.cycle(omit=("STEERING_ANGLE_SENSOR",))
        self.assert_safe_state(bench, "Timeout", "STEERING_ANGLE_SENSOR")

    def test_a_missing_yaw_rate_message_times_out_and_the_bus_clock_goes_on(self):
        bench = self.bench()
        requests = len(bench.requests)
        for _ in range(SETTINGS.timeout_cycles):
            bench.cycle(omit=("YAW_ACCEL",))
            self.assertIsNone(bench.fault())
        bench.cycle(omit=("YAW_ACCEL",))
        self.assertEqual(len(bench.requests), requests + SETTINGS.timeout_cycles + 1, "still one request per cycle")
        self.assert_safe_state(bench, "Timeout", "YAW_ACCEL")

    def test_without_the_check_a_silent_message_goes_unnoticed(self):
        bench = self.bench(checks=[check for check in ecu.CHECKS if check != "timeout"])
        for _ in range(50):
            bench.cycle(omit=("STEERING_ANGLE_SENSOR",))
        self.assertIsNone(bench.fault())


class StuckWheelSpeed(Case):
    def test_a_wheel_at_zero_while_the_others_show_80_kmh_is_qualified_after_half_a_second(self):
        bench = self.bench()
        cycles = round(SETTINGS.zero_time / 0.01)
        for cycle in range(cycles):
            bench.cycle(wheels=(0.0, SPEED, SPEED, SPEED))
            self.assertIsNone(bench.fault(), f"{(cycle + 1) * 10} ms at zero: still debouncing")
        bench.cycle(wheels=(0.0, SPEED, SPEED, SPEED))
        self.assert_safe_state(bench, "WheelSpeedAtZero", "WHEEL_SPEEDS")
        self.assertEqual(bench.fault()["wheel"], "FL")
        self.assertEqual(bench.statuses[-1]["FaultWheel"], 0)

    def test_a_wheel_at_zero_is_no_fault_at_walking_pace_or_while_this_esc_brakes_it(self):
        bench = self.bench()
        for _ in range(200):
            bench.cycle(wheels=(0.0, 8.0, 8.0, 8.0), yaw=0.0)  # others below 10 km/h
        self.assertIsNone(bench.fault())
        for _ in range(200):
            bench.cycle(wheels=(SPEED, 0.0, SPEED, SPEED))  # a left yaw: the ESC brakes FR, it may lock
        self.assertTrue(bench.active())
        self.assertIsNone(bench.fault())

    def test_a_wheel_speed_frozen_while_the_others_change_is_qualified_after_one_second(self):
        bench = self.bench()
        cycles = round(SETTINGS.frozen_time / 0.01)
        bench.cycle(wheels=(SPEED, SPEED, SPEED + 1.0, SPEED))  # RL's last change
        for cycle in range(cycles - 1):
            others = SPEED - 0.05 * (cycle + 1)  # 5 km/h in 1 s
            bench.cycle(wheels=(others, others, SPEED + 1.0, others))
            self.assertIsNone(bench.fault(), f"cycle {cycle}")
        bench.cycle(wheels=(70.0, 70.0, SPEED + 1.0, 70.0))
        self.assert_safe_state(bench, "WheelSpeedFrozen", "WHEEL_SPEEDS")
        self.assertEqual(bench.fault()["wheel"], "RL")

    def test_without_the_check_a_stuck_wheel_goes_unnoticed(self):
        bench = self.bench(checks=[check for check in ecu.CHECKS if check != "wheel_speed"])
        for _ in range(200):
            bench.cycle(wheels=(0.0, SPEED, SPEED, SPEED))
        self.assertIsNone(bench.fault())


def dbc_text():
    with open(DBC, encoding="utf-8") as file:
        return file.read()


class TheDatabaseAgrees(unittest.TestCase):
    def test_esc_status_is_laid_out_as_in_the_dbc_and_sent_by_the_esc(self):
        text = dbc_text()
        block = re.search(r"^BO_ 290 ESC_STATUS: 8 ESC\n((?: SG_ .*\n)+)", text, re.M)
        self.assertIsNotNone(block, "BO_ 290 ESC_STATUS: 8 ESC")
        layout = {}
        for name, start, length in re.findall(r"SG_ (\w+) : (\d+)\|(\d+)@1\+", block.group(1)):
            layout[name.replace("ESC_STATUS_", "")] = (int(start), int(length))
        frame_id, length, signals = ecu.MESSAGES["ESC_STATUS"]
        self.assertEqual((frame_id, length), (290, 8))
        self.assertEqual(layout.pop("CRC"), (0, 8))
        self.assertEqual(layout, {name: (start, bits) for name, (start, bits, _, _) in signals.items()})
        table = re.search(r'^VAL_ 290 FaultReason (.*);', text, re.M).group(1)
        self.assertEqual({name: int(value) for value, name in re.findall(r'(\d+) "(\w+)"', table)}, ecu.FAULT_REASONS)

    def test_the_cycles_the_checks_use_are_the_dbcs(self):
        text = dbc_text()
        for name, cycle in ecu.CYCLES.items():
            frame_id = ecu.MESSAGES[name][0]
            found = re.search(rf'^BA_ "GenMsgCycleTime" BO_ {frame_id} (\d+);', text, re.M)
            self.assertIsNotNone(found, name)
            self.assertAlmostEqual(int(found.group(1)) / 1000.0, cycle, msg=name)


if __name__ == "__main__":
    unittest.main(verbosity=1)
