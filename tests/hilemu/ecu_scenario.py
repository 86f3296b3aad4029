#!/usr/bin/python3
"""The python-can ECU of the hilemu vcan tests (Debian's /usr/bin/python3).

  ecu_scenario.py IFACE

Drives `hilemu run` like a test bench plus an ESC under test, using the example ECU's encoding and
control laws (tools/example_ecu.py), and prints `RESULT name=value` lines for the C++ test:

  1. straight at 60 km/h (a P controller on VehicleSpeed holds the speed), then a 40 deg steering
     step; steady yaw rate r0 averaged over the last 0.5 s of 4 s
  2. ESC stub, open loop: 30 bar on the front right (outer) wheel for 2.5 s: yaw rate r1
  3. ESC stub, closed loop: the example's YawLimiter at 0.7 r0 for 4 s: yaw rate r2, its pressure
  4. ESC silent for 1.5 s: the emulator must report the ESC input timed out (status page 2)
  5. injected garbage: 5 bad CRCs, 5 repeated counters, 3 short frames, 4 unknown ids, all carrying
     an 80 deg steering command that must never be applied; then the receive-error page

One process for everything: `import can` alone takes some 20 s under qemu's TCG.
"""

import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

import can  # noqa: E402
import example_ecu as ecu  # noqa: E402

TARGET_SPEED = 60.0  # km/h
STEER = 40.0  # deg


class Bench:
    def __init__(self, bus):
        self.bus = bus
        self.vehicle = ecu.Vehicle()
        self.steering = ecu.Sender(bus, "DRIVER_STEERING")
        self.pedals = ecu.Sender(bus, "DRIVER_PEDALS")
        self.esc = ecu.Sender(bus, "ESC_BRAKE_REQUEST")
        self.angle = 0.0
        self.esc_request = None  # dict of ESC signals, or None: do not send
        self.samples = []
        self.pages = {}

    def cycle(self):
        """One 10 ms cycle: read, drive, request."""
        while True:
            message = self.bus.recv(timeout=0)
            if message is None:
                break
            name = self.vehicle.take(message)
            if name == "EMULATOR_STATUS":
                self.pages[int(self.vehicle.status["StatusPage"])] = dict(self.vehicle.status)
            elif name == "YAW_ACCEL":
                self.samples.append((time.monotonic(), self.vehicle.values["YawRate"]))
        speed = self.vehicle.values.get("VehicleSpeed", TARGET_SPEED)
        pedal = min(max(8.0 * (TARGET_SPEED - speed) + 8.0, 0.0), 100.0)
        self.steering.send(SteeringWheelAngleCommand=self.angle)
        self.pedals.send(GearRequest=3, AcceleratorPedal=pedal)
        if callable(self.esc_request):
            self.esc.send(**self.esc_request(self.vehicle.values.get("YawRate", 0.0)))
        elif self.esc_request is not None:
            self.esc.send(**self.esc_request)

    def run(self, seconds):
        end = time.monotonic() + seconds
        next_cycle = time.monotonic()
        while time.monotonic() < end:
            self.cycle()
            next_cycle += 0.01
            time.sleep(max(0.0, next_cycle - time.monotonic()))

    def mean_yaw(self, seconds):
        since = time.monotonic() - seconds
        values = [value for stamp, value in self.samples if stamp >= since]
        return sum(values) / len(values) if values else float("nan")

    def wait_for_page(self, page, seconds=10.0):
        self.pages.pop(page, None)
        end = time.monotonic() + seconds
        while time.monotonic() < end and page not in self.pages:
            self.run(0.05)
        return self.pages.get(page, {})


def result(name, value):
    print(f"RESULT {name}={value}", flush=True)


def main():
    with can.Bus(interface="socketcan", channel=sys.argv[1]) as bus:
        bench = Bench(bus)
        print("ready", flush=True)
        # Wait for the emulator to broadcast.
        deadline = time.monotonic() + 60
        while "YawRate" not in bench.vehicle.values and time.monotonic() < deadline:
            bench.run(0.1)
        if "YawRate" not in bench.vehicle.values:
            print("the emulator sends nothing", file=sys.stderr)
            return 1
        bench.run(2.0)
        result("speed_before_steer", bench.vehicle.values["VehicleSpeed"])

        bench.angle = STEER
        bench.run(4.0)
        result("r0", bench.mean_yaw(0.5))
        result("speed_r0", bench.vehicle.values["VehicleSpeed"])
        result("steering_angle_sensor", bench.vehicle.values["SteeringWheelAngle"])

        bench.esc_request = {"BrakeRequestActive": 1, "BrakePressureRequestFR": 30.0}
        bench.run(2.5)
        result("r1", bench.mean_yaw(0.5))
        result("speed_r1", bench.vehicle.values["VehicleSpeed"])

        bench.esc_request = None
        bench.run(3.0)
        result("r0_again", bench.mean_yaw(0.5))
        limiter = ecu.YawLimiter(0.7 * bench.mean_yaw(0.5))
        result("r2_target", limiter.limit)
        bench.esc_request = lambda yaw_rate: limiter.request(yaw_rate, 0.01)
        bench.run(4.0)
        result("r2", bench.mean_yaw(0.5))
        result("r2_pressure", limiter.integral)

        bench.esc_request = None
        bench.run(1.5)
        health = bench.wait_for_page(2)
        result("esc_timeout_flag", health.get("InputTimeoutEscBrakeRequest", -1))
        result("steering_timeout_flag", health.get("InputTimeoutDriverSteering", -1))
        result("emulator_state", health.get("EmulatorState", -1))

        # Garbage, each frame commanding 80 deg, none of which may be applied.
        good = ecu.encode("DRIVER_STEERING", bench.steering.counter, SteeringWheelAngleCommand=80.0)
        for index in range(5):  # bad CRC
            data = bytearray(good.data)
            data[0] ^= 0x5A
            bus.send(can.Message(arbitration_id=0x100, is_extended_id=False, data=data))
        last = (bench.steering.counter - 1) % 16
        for index in range(5):  # repeats the counter of the last valid frame
            bus.send(ecu.encode("DRIVER_STEERING", last, SteeringWheelAngleCommand=80.0))
        for index in range(3):  # 6 bytes instead of 8
            bus.send(can.Message(arbitration_id=0x100, is_extended_id=False, data=bytes(good.data[:6])))
        for frame_id in (0x0AB, 0x1FF, 0x5A5, 0x7FE):
            bus.send(can.Message(arbitration_id=frame_id, is_extended_id=False, data=b"\x01\x02"))
        bench.run(0.5)
        result("steering_after_garbage", bench.vehicle.values["SteeringWheelAngle"])
        errors = bench.wait_for_page(1)
        for name in ("BadCrcCount", "BadCounterCount", "WrongLengthCount", "UnknownIdCount"):
            result(name, errors.get(name, -1))
        result("counter_errors_seen_by_ecu", bench.vehicle.counter_errors)
        print("done", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
