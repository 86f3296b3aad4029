#!/usr/bin/python3
"""A tiny ECU prototype for hilemu: copy it and start your own ESC or EPS from here.

  tools/example_ecu.py --iface vcan0 --mode esc --yaw-limit 12      # ESC stub: yaw-rate limiter
  tools/example_ecu.py --iface vcan0 --mode esc --esc-law tracking --vehicle semar_t --understeer-gradient 0.1209
                                                                    # ESC example: yaw-rate tracking
  tools/example_ecu.py --iface vcan0 --mode eps --assist-gain 2.0   # EPS stub: boost on column torque
  tools/example_ecu.py --iface vcan0 --clock bus ...                # lock-step with `hilemu run --lock-step`

It reads the emulator's sensor frames (dbc/hilemu_vehicle.dbc), checks their CRC and alive counter
the way the emulator checks ours, and sends its request every 10 ms:

  ESC  (ESC_BRAKE_REQUEST)  while |yaw rate| exceeds --yaw-limit, brakes the outer front wheel with a
       PI controller on the excess (braking the outer front wheel yaws the car out of the turn).
       --esc-law tracking: the yaw-rate-tracking example ESC instead, the algorithm and figures of the
       offline stand-in `hilemu scenario fmvss126 --esc 1` (StabilityControl below, docs/example_ecu.md).
  EPS  (EPS_ASSIST_REQUEST) assist torque = --assist-gain x the torsion-bar torque the emulator
       reports (ColumnTorque), i.e. a plain boost curve; run hilemu with --steering-mode
       driver_torque and send DriverTorque to feel it.

--clock bus (software in the loop, for `hilemu run --lock-step`): the emulator's frames are the clock.
The ECU sends each request once when it starts (announcing itself: the emulator's tick 0 waits for
it), then one per YAW_ACCEL frame it receives (10 ms of simulated time), after the frames that came
before it; it stops when the emulator reports Stopping or Fault, or after --idle-timeout seconds
without a frame. However slow the machine, the emulator waits for each request, and every run is the same.

Run it with Debian's /usr/bin/python3 (python3-can, python3-crcmod; tools/setup installs both).
Debian 12 has no python3-cantools, so the few signals are packed and unpacked by hand below; all
of them are Intel (little-endian) signals, whose bits count up from bit 0 of byte 0.
"""

import argparse
import dataclasses
import math
import os
import sys
import time
import tomllib

import can
import crcmod

# --- the database, the part an ECU needs (ids, bit positions, scaling) ------------------------------
# signal: (start bit, length, signed, factor)
MESSAGES = {
    "DRIVER_STEERING": (0x100, 8, {"Counter": (8, 4, False, 1), "SteeringWheelAngleCommand": (16, 16, True, 0.1),
                                   "SteeringWheelRateCommand": (32, 16, True, 0.1), "DriverTorque": (48, 12, True, 0.01)}),
    "DRIVER_PEDALS": (0x101, 8, {"Counter": (8, 4, False, 1), "GearRequest": (12, 4, False, 1),
                                 "AcceleratorPedal": (16, 10, False, 0.1), "BrakePedalPosition": (26, 10, False, 0.1),
                                 "MasterCylinderPressure": (36, 12, False, 0.1)}),
    "ESC_BRAKE_REQUEST": (0x120, 8, {"Counter": (8, 4, False, 1), "BrakeRequestActive": (12, 1, False, 1),
                                     "BrakePressureRequestFL": (16, 12, False, 0.1),
                                     "BrakePressureRequestFR": (28, 12, False, 0.1),
                                     "BrakePressureRequestRL": (40, 12, False, 0.1),
                                     "BrakePressureRequestRR": (52, 12, False, 0.1)}),
    "EPS_ASSIST_REQUEST": (0x121, 8, {"Counter": (8, 4, False, 1), "AssistActive": (12, 1, False, 1),
                                      "AssistTorqueRequest": (16, 16, True, 0.01)}),
    "ESC_STATUS": (0x122, 8, {"Counter": (8, 4, False, 1), "SafeState": (12, 1, False, 1),
                              "FaultReason": (16, 4, False, 1), "FaultWheel": (20, 2, False, 1),
                              "FaultMessageId": (24, 11, False, 1)}),
    "WHEEL_SPEEDS": (0x200, 8, {"Counter": (8, 4, False, 1), "WheelSpeedFL": (12, 13, False, 0.05),
                                "WheelSpeedFR": (25, 13, False, 0.05), "WheelSpeedRL": (38, 13, False, 0.05),
                                "WheelSpeedRR": (51, 13, False, 0.05)}),
    "YAW_ACCEL": (0x210, 8, {"Counter": (8, 4, False, 1), "YawRate": (16, 16, True, 0.01),
                             "LateralAcceleration": (32, 16, True, 0.001),
                             "LongitudinalAcceleration": (48, 16, True, 0.001)}),
    "STEERING_ANGLE_SENSOR": (0x220, 8, {"Counter": (8, 4, False, 1), "SteeringWheelAngle": (16, 16, True, 0.1),
                                         "SteeringWheelSpeed": (32, 16, True, 0.1), "ColumnTorque": (48, 12, True, 0.01)}),
    "VEHICLE_SPEED": (0x230, 4, {"Counter": (8, 4, False, 1), "DrivingDirection": (12, 2, False, 1),
                                 "VehicleSpeed": (16, 16, False, 0.01)}),
    "EMULATOR_STATUS": (0x3F0, 8, {"Counter": (8, 4, False, 1), "StatusPage": (12, 4, False, 1)}),
}
# Multiplexed pages of EMULATOR_STATUS, selected by StatusPage.
STATUS_PAGES = {
    0: {"WakeupLatencyP99": (16, 16, False, 1), "WakeupLatencyMax": (32, 16, False, 1),
        "OverrunCount": (48, 8, False, 1), "TickCountLow": (56, 8, False, 1)},
    1: {"BadCrcCount": (16, 12, False, 1), "BadCounterCount": (28, 12, False, 1),
        "WrongLengthCount": (40, 12, False, 1), "UnknownIdCount": (52, 12, False, 1)},
    2: {"InputTimeoutDriverSteering": (16, 1, False, 1), "InputTimeoutDriverPedals": (17, 1, False, 1),
        "InputTimeoutEscBrakeRequest": (18, 1, False, 1), "InputTimeoutEpsAssistRequest": (19, 1, False, 1),
        "InputsInFailSafe": (24, 8, False, 1), "EmulatorState": (32, 3, False, 1)},
}
BY_ID = {frame_id: name for name, (frame_id, _, _) in MESSAGES.items()}

# --- end-to-end protection, as in dbc/hilemu_vehicle.mapping.toml ------------------------------------
# AUTOSAR CRC8H2F (poly 0x2F, init 0xFF, final XOR 0xFF; crcmod's initCrc is init XOR final XOR).
# Covered: the data id (= the message id here), low byte then high byte, then payload bytes 1..n-1.
crc8_h2f = crcmod.mkCrcFun(0x12F, initCrc=0x00, rev=False, xorOut=0xFF)


def frame_crc(frame_id, payload):
    return crc8_h2f(bytes([frame_id & 0xFF, frame_id >> 8]) + bytes(payload[1:]))


def put_bits(payload, start, length, raw):
    """Writes `raw` into an Intel signal."""
    word = int.from_bytes(payload, "little")
    mask = ((1 << length) - 1) << start
    word = (word & ~mask) | ((raw << start) & mask)
    payload[:] = word.to_bytes(len(payload), "little")


def get_bits(payload, start, length, signed=False):
    raw = (int.from_bytes(payload, "little") >> start) & ((1 << length) - 1)
    if signed and raw >> (length - 1):
        raw -= 1 << length
    return raw


def encode(name, counter, **values):
    """A protected frame of message `name`: physical values by signal name, counter, CRC."""
    frame_id, length, signals = MESSAGES[name]
    payload = bytearray(length)
    for signal, value in values.items():
        start, bits, _, factor = signals[signal]
        put_bits(payload, start, bits, int(round(value / factor)))
    put_bits(payload, 8, 4, counter % 16)
    payload[0] = frame_crc(frame_id, payload)
    return can.Message(arbitration_id=frame_id, is_extended_id=False, data=payload)


def decode(message):
    """(name, {signal: physical value}) of a valid emulator frame, None for others or bad ones."""
    name = BY_ID.get(message.arbitration_id)
    if name is None or message.is_error_frame:
        return None
    frame_id, length, signals = MESSAGES[name]
    payload = bytes(message.data)
    if len(payload) != length or payload[0] != frame_crc(frame_id, payload):
        return None
    layout = dict(signals)
    if name == "EMULATOR_STATUS":
        layout.update(STATUS_PAGES.get(get_bits(payload, 12, 4), {}))
    return name, {signal: get_bits(payload, start, bits, signed) * factor
                  for signal, (start, bits, signed, factor) in layout.items()}


class Sender:
    """One request message with its own alive counter (+1 per frame, mod 16)."""

    def __init__(self, bus, name):
        self.bus, self.name, self.counter = bus, name, 0

    def send(self, **values):
        self.bus.send(encode(self.name, self.counter, **values))
        self.counter = (self.counter + 1) % 16


class Vehicle:
    """What the ECU knows of the car: the latest value of every signal it received."""

    def __init__(self):
        self.values = {}
        self.status = {}
        self.last_counter = {}
        self.counter_errors = 0

    def take(self, message):
        decoded = decode(message)
        if decoded is None:
            return None
        name, values = decoded
        expected = (self.last_counter.get(name, values["Counter"] - 1) + 1) % 16
        if values["Counter"] != expected:
            self.counter_errors += 1
        self.last_counter[name] = values["Counter"]
        (self.status if name == "EMULATOR_STATUS" else self.values).update(values)
        return name

    def drain(self, bus):
        while True:
            message = bus.recv(timeout=0)
            if message is None:
                return
            self.take(message)


# --- plausibility checks: what a real ESC checks on what it receives -----------------------------------
# The cycle of each message, as the DBC's GenMsgCycleTime (s); tests/tools/example_ecu_checks_test.py
# compares them with the DBC.
CYCLES = {"WHEEL_SPEEDS": 0.01, "YAW_ACCEL": 0.01, "STEERING_ANGLE_SENSOR": 0.01, "VEHICLE_SPEED": 0.01,
          "EMULATOR_STATUS": 0.1, "ESC_BRAKE_REQUEST": 0.01, "EPS_ASSIST_REQUEST": 0.01, "ESC_STATUS": 0.1}
CHECKS = ("counter", "crc", "timeout", "wheel_speed")
# ESC_STATUS.FaultReason (the DBC's VAL_ table)
FAULT_REASONS = {"None": 0, "AliveCounter": 1, "Crc": 2, "Timeout": 3, "WheelSpeedAtZero": 4, "WheelSpeedFrozen": 5}
WHEELS = ("FL", "FR", "RL", "RR")


class Debounce:
    """Counter-based debouncing of a check, as AUTOSAR's Dem does it: +`increment` per failed check,
    -`decrement` per passed one (never below 0); the fault is qualified when the count reaches
    `threshold`. So `threshold / increment` failures in a row qualify it, a single bad frame among good
    ones never does, and a failure rate above decrement / (increment + decrement) does in the end."""

    def __init__(self, threshold, increment=1, decrement=1):
        self.threshold, self.increment, self.decrement = threshold, increment, decrement
        self.count = 0

    def report(self, failed):
        """True when this report qualifies the fault."""
        if failed:
            self.count = min(self.count + self.increment, self.threshold)
        else:
            self.count = max(self.count - self.decrement, 0)
        return self.count >= self.threshold


@dataclasses.dataclass
class PlausibilitySettings:
    """The figures of the checks (docs/example_ecu.md "Plausibility checks" says why these)."""

    # Alive counter: a step of 1 .. counter_max_delta (mod 16) is good: 2 tolerates one lost frame
    # (AUTOSAR E2E's MaxDeltaCounter; lost frames are the timeout check's business); 0 is a frozen
    # (stale) counter, more a skip. Qualified after counter_threshold bad frames in a row (50 ms).
    counter_max_delta: int = 2
    counter_threshold: int = 5
    # CRC: qualified after crc_threshold bad frames in a row (30 ms): a corrupted frame is worse news
    # than a stale one, whose data was at least right once.
    crc_threshold: int = 3
    # Timeout: no frame at all of a message for timeout_cycles of its cycles (50 ms at 10 ms), from its
    # first frame on (the emulator may start after the ECU).
    timeout_cycles: int = 5
    # Wheel-speed sensor stuck at zero: one wheel at 0 km/h while the three others show more than
    # zero_others_above, for zero_time s, while this ECU does not brake that wheel (a wheel locked by
    # its own request is a real state, not a broken sensor).
    zero_others_above: float = 10.0  # km/h
    zero_time: float = 0.5  # s
    # Frozen wheel-speed value: one wheel's value unchanged for frozen_time s while every other wheel's
    # changed by at least frozen_others_change (the car's wheels turn together: all four cannot stay
    # still at speed while three change), and this ECU does not brake it.
    frozen_time: float = 1.0  # s
    frozen_others_change: float = 2.0  # km/h


class Plausibility:
    """The checks of one ECU on the frames it receives, and its latched safe state.

    receive(message, now) checks a frame (CRC, counter; wheel speeds) and returns (name, values) when
    its data may be used, None otherwise; tick(now) runs the time-based checks (timeouts). `now` is s on
    the ECU's clock: wall time (the frames' kernel timestamps) or, with --clock bus, the bus cycles. The
    first qualified fault latches the safe state (`fault`: reason, message id, wheel); nothing clears
    it but a restart, as in a real ECU, whose fault memory then holds it.
    """

    def __init__(self, watched, checks=CHECKS, settings=None, log=None):
        self.settings = settings or PlausibilitySettings()
        self.checks = set(checks)
        self.watched = tuple(watched)  # names of the messages whose timeout is watched
        self.log = log or (lambda text: None)
        s = self.settings
        self.counter_debounce = {name: Debounce(s.counter_threshold) for name in MESSAGES}
        self.crc_debounce = {name: Debounce(s.crc_threshold) for name in MESSAGES}
        self.last_counter = {}
        self.last_seen = {}  # name: now of its last frame, good or bad
        self.braked = set()  # wheels this ECU requests pressure on (set by the ECU each cycle)
        self.zero_since = {}
        self.unchanged = {}  # wheel: (since, its value, the others' values then)
        self.fault = None  # None, or {"reason", "message", "message_id", "wheel"}
        self.counts = {"bad_crc": 0, "bad_counter": 0}

    @property
    def safe_state(self):
        return self.fault is not None

    def enter_safe_state(self, reason, name, wheel=None, detail=""):
        if self.fault is not None:
            return
        self.fault = {"reason": reason, "message": name, "message_id": MESSAGES[name][0], "wheel": wheel}
        where = f"{name} (0x{MESSAGES[name][0]:03X})" + (f" wheel {wheel}" if wheel else "")
        self.log(f"example_ecu: SAFE STATE: {reason} on {where}{': ' + detail if detail else ''}; "
                 "no brake intervention from now on (latched)")

    def receive(self, message, now):
        name = BY_ID.get(message.arbitration_id)
        if name is None or message.is_error_frame or message.is_remote_frame:
            return None
        frame_id, length, signals = MESSAGES[name]
        payload = bytes(message.data)
        if len(payload) != length:
            return None
        self.last_seen[name] = now
        # Only the sensor frames the laws use can put the ECU into its safe state; the others (the
        # emulator's status) are checked too, and a bad one is dropped.
        watched = name in self.watched
        if payload[0] != frame_crc(frame_id, payload):
            self.counts["bad_crc"] += 1
            if "crc" in self.checks and watched:
                if self.crc_debounce[name].report(True):
                    self.enter_safe_state("Crc", name, detail=f"{self.settings.crc_threshold} bad CRCs in a row")
            if "crc" in self.checks:
                return None
        elif "crc" in self.checks:
            self.crc_debounce[name].report(False)
        counter = get_bits(payload, 8, 4)
        previous = self.last_counter.get(name)
        self.last_counter[name] = counter
        if previous is not None:
            delta = (counter - previous) % 16
            good = 1 <= delta <= self.settings.counter_max_delta
            if not good:
                self.counts["bad_counter"] += 1
            if "counter" in self.checks:
                if self.counter_debounce[name].report(not good) and watched:
                    self.enter_safe_state("AliveCounter", name, detail=(
                        f"{'frozen' if delta == 0 else 'skipping'} alive counter ({previous} -> {counter}), "
                        f"{self.settings.counter_threshold} bad frames in a row"))
                if not good:
                    return None
        layout = dict(signals)
        if name == "EMULATOR_STATUS":
            layout.update(STATUS_PAGES.get(get_bits(payload, 12, 4), {}))
        values = {signal: get_bits(payload, start, bits, signed) * factor
                  for signal, (start, bits, signed, factor) in layout.items()}
        if name == "WHEEL_SPEEDS" and "wheel_speed" in self.checks:
            self.check_wheel_speeds(values, now)
        return name, values

    def check_wheel_speeds(self, values, now):
        s = self.settings
        speeds = {wheel: values[f"WheelSpeed{wheel}"] for wheel in WHEELS}
        for wheel in WHEELS:
            others = [speeds[other] for other in WHEELS if other != wheel]
            if wheel in self.braked:
                self.zero_since.pop(wheel, None)
                self.unchanged[wheel] = (now, speeds[wheel], others)
                continue
            if speeds[wheel] == 0.0 and min(others) > s.zero_others_above:
                since = self.zero_since.setdefault(wheel, now)
                if now - since >= s.zero_time - 1e-9:
                    self.enter_safe_state("WheelSpeedAtZero", "WHEEL_SPEEDS", wheel, detail=(
                        f"0 km/h for {now - since:.2f} s while the others show {min(others):.1f} km/h or more"))
            else:
                self.zero_since.pop(wheel, None)
            since, value, others_then = self.unchanged.get(wheel, (now, None, others))
            if value != speeds[wheel]:
                self.unchanged[wheel] = (now, speeds[wheel], others)
            elif (now - since >= s.frozen_time - 1e-9
                  and all(abs(a - b) >= s.frozen_others_change for a, b in zip(others, others_then))):
                self.enter_safe_state("WheelSpeedFrozen", "WHEEL_SPEEDS", wheel, detail=(
                    f"{value:.2f} km/h unchanged for {now - since:.2f} s while the other wheels changed"))

    def tick(self, now):
        """The time-based checks at `now`: a watched message without any frame for timeout_cycles."""
        if "timeout" not in self.checks:
            return
        for name in self.watched:
            seen = self.last_seen.get(name)
            limit = self.settings.timeout_cycles * CYCLES[name]
            if seen is not None and now - seen > limit + 1e-9:
                self.enter_safe_state("Timeout", name, detail=f"no frame for {now - seen:.3f} s (limit {limit:.3f} s)")


# --- the control laws ----------------------------------------------------------------------------------
class YawLimiter:
    """ESC stub: keeps |yaw rate| below `limit` (deg/s) by braking the outer front wheel (PI, bar)."""

    def __init__(self, limit, gain=6.0, integral_gain=20.0, max_pressure=80.0):
        self.limit, self.gain, self.integral_gain, self.max_pressure = limit, gain, integral_gain, max_pressure
        self.integral = 0.0

    def request(self, yaw_rate, dt):
        excess = abs(yaw_rate) - self.limit
        self.integral = min(max(self.integral + self.integral_gain * excess * dt, 0.0), self.max_pressure)
        pressure = min(max(self.gain * excess + self.integral, 0.0), self.max_pressure)
        # Left turn (positive yaw rate): the outer wheel is the front right.
        outer = "BrakePressureRequestFR" if yaw_rate > 0 else "BrakePressureRequestFL"
        return {"BrakeRequestActive": 1 if pressure > 0.0 else 0, outer: pressure}


# The reference model's gravity, as emulator/vehicle_parameters.hpp's standard_gravity.
STANDARD_GRAVITY = 9.80665  # m/s^2
PRESETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "emulator", "presets")


@dataclasses.dataclass
class StabilityControlSettings:
    """The figures of the yaw-rate-tracking ESC, in SI units.

    The controller's figures (friction .. minimum_speed) are those of the C++ stand-in's
    StabilityControlSettings (emulator/manoeuvres/stability_control.hpp), the one place they are
    documented and tuned; tests/tools/example_esc_test.py fails when the two disagree.
    """

    # The vehicle's reference model, calibrated per car as a real ESC is (from_preset fills them).
    wheelbase: float = 0.0  # m, L
    steering_ratio: float = 0.0  # -, i_s
    understeer_gradient: float = 0.0  # rad/(m/s^2), K (road-wheel based, compliance included)
    # The controller.
    friction: float = 1.0  # -, mu of the yaw-rate bound (assumed dry road)
    dead_band: float = 0.035  # rad/s (2 deg/s): excess yaw rate tolerated
    pressure_gain: float = 400.0e5  # Pa per rad/s of excess beyond the dead band (~7 bar per deg/s)
    max_pressure: float = 120.0e5  # Pa, capped further by the preset's brakes.max_pressure
    minimum_speed: float = 5.0  # m/s, below which it does not intervene

    @classmethod
    def from_preset(cls, vehicle, understeer_gradient):
        """L, i_s and the pressure cap from the preset `vehicle` (a name or a TOML file), the file hilemu
        itself reads; K (rad/(m/s^2)) is given: it is the model's linear understeer gradient, which
        `hilemu scenario fmvss126 --vehicle NAME` prints as understeer_gradient_origin (in deg)."""
        path = vehicle if vehicle.endswith(".toml") else os.path.join(PRESETS, vehicle + ".toml")
        with open(path, "rb") as file:
            preset = tomllib.load(file)
        settings = cls()
        settings.wheelbase = preset["chassis"]["cg_to_front_axle_m"] + preset["chassis"]["cg_to_rear_axle_m"]
        settings.steering_ratio = preset["steering"]["ratio"]
        settings.understeer_gradient = understeer_gradient
        settings.max_pressure = min(settings.max_pressure, preset["brakes"]["max_pressure_bar"] * 1.0e5)
        return settings


class StabilityControl:
    """ESC example: yaw-rate tracking, the algorithm of emulator/manoeuvres/stability_control.cpp.

    An example to copy, not a production controller (no sideslip or friction estimation, no
    understeer intervention, no engine-torque request). Each call, from what a real ESC reads:
      v       = the fastest wheel's circumferential speed (a braked wheel reads slow)
      r_ref   = v delta / (L + K v^2), delta = steering-wheel angle / i_s, saturated at +-mu g / v
      excess  = sign(r) (r - r_ref)     (> 0: the car yaws more, in its own direction, than wanted)
      p       = clamp(gain (excess - dead_band), 0, max_pressure) on the front wheel on the outside of
                the yaw (r > 0, a left yaw: front right), the master-cylinder pressure on the other three.
    It has no state: the same inputs give the same request, whatever the cycle time.
    """

    def __init__(self, settings):
        self.settings = settings

    def reference_yaw_rate(self, speed, steering_wheel_angle):
        """rad/s at wheel speed `speed` (m/s) and steering-wheel angle `steering_wheel_angle` (rad)."""
        s = self.settings
        v = max(speed, 0.1)
        linear = v * (steering_wheel_angle / s.steering_ratio) / (s.wheelbase + s.understeer_gradient * v * v)
        bound = s.friction * STANDARD_GRAVITY / v
        return min(max(linear, -bound), bound)

    def update(self, wheel_speeds, yaw_rate, steering_wheel_angle, master_cylinder_pressure=0.0):
        """[FL, FR, RL, RR] pressures (Pa) from wheel speeds (m/s), yaw rate (rad/s) and steering-wheel
        angle (rad), or None while it does not intervene."""
        s = self.settings
        speed = max(wheel_speeds)
        if speed < s.minimum_speed:
            return None
        excess = (1.0 if yaw_rate >= 0.0 else -1.0) * (yaw_rate - self.reference_yaw_rate(speed, steering_wheel_angle))
        pressure = min(max(s.pressure_gain * (excess - s.dead_band), 0.0), s.max_pressure)
        if not pressure > 0.0:
            return None
        driver = master_cylinder_pressure if math.isfinite(master_cylinder_pressure) else 0.0
        pressures = [max(0.0, driver)] * 4
        outer_front = 1 if yaw_rate >= 0.0 else 0  # front right for a left (positive) yaw
        pressures[outer_front] = max(pressures[outer_front], pressure)
        return pressures

    def request(self, values):
        """ESC_BRAKE_REQUEST signals from the bus values of Vehicle (km/h, deg/s, deg; bar out).

        This DBC carries no master-cylinder pressure from the car (a real ESC has its own sensor), so
        while it intervenes the other three wheels get 0 bar: the same as the stand-in with the pedals
        released, as in the sine with dwell."""
        wheel_speeds = [values[f"WheelSpeed{w}"] / 3.6 for w in ("FL", "FR", "RL", "RR")]
        pressures = self.update(wheel_speeds, math.radians(values["YawRate"]),
                                math.radians(values["SteeringWheelAngle"]))
        if pressures is None:
            return {"BrakeRequestActive": 0}
        return {"BrakeRequestActive": 1,
                **{f"BrakePressureRequest{w}": p / 1.0e5 for w, p in zip(("FL", "FR", "RL", "RR"), pressures)}}

    # What request() reads: the last value of each must have arrived before the first request.
    SIGNALS = ("WheelSpeedFL", "WheelSpeedFR", "WheelSpeedRL", "WheelSpeedRR", "YawRate", "SteeringWheelAngle")


class Boost:
    """EPS stub: assist = gain x column torque (Nm at the column), limited."""

    def __init__(self, gain, limit=40.0):
        self.gain, self.limit = gain, limit

    def request(self, column_torque):
        assist = min(max(self.gain * column_torque, -self.limit), self.limit)
        return {"AssistActive": 1, "AssistTorqueRequest": assist}


# The emulator's frames this ECU reads (the kernel filters out the rest: fewer wake-ups in a slow VM).
INPUT_NAMES = ("WHEEL_SPEEDS", "YAW_ACCEL", "STEERING_ANGLE_SENSOR", "EMULATOR_STATUS")
# The sensor frames its laws use: their timeouts are watched, and their faults lead to the safe state.
SENSOR_NAMES = ("WHEEL_SPEEDS", "YAW_ACCEL", "STEERING_ANGLE_SENSOR")
BUS_CLOCK_TRIGGER = "YAW_ACCEL"
STOPPING_STATES = (3, 4)  # EmulatorState Stopping, Fault
STATUS_EVERY = round(CYCLES["ESC_STATUS"] / 0.01)  # ESC_STATUS every 10th request cycle (100 ms)


class ExampleEcu:
    """The ECU: its inputs (through the plausibility checks), its laws, its requests every 10 ms and
    its ESC_STATUS every 100 ms. Drive it with take(message, now) per received frame and cycle(now)
    per 10 ms; run_on_bus_clock and run_on_wall_clock do that from a bus."""

    def __init__(self, bus, mode="esc", law=None, boost=None, checks=CHECKS, settings=None, log=None):
        self.bus, self.mode, self.law, self.boost = bus, mode, law, boost
        self.log = log or (lambda text: print(text, flush=True))
        self.values = {}
        self.status = {}
        self.plausibility = Plausibility(SENSOR_NAMES, checks, settings, self.log)
        self.esc = Sender(bus, "ESC_BRAKE_REQUEST")
        self.eps = Sender(bus, "EPS_ASSIST_REQUEST")
        self.esc_status = Sender(bus, "ESC_STATUS")
        self.cycles = 0
        self.active_requests = 0  # ESC_BRAKE_REQUEST frames sent with BrakeRequestActive 1

    @property
    def safe_state(self):
        return self.plausibility.safe_state

    def take(self, message, now):
        """Name of the message whose data was taken, None for a frame not used (foreign or failed)."""
        taken = self.plausibility.receive(message, now)
        if taken is None:
            return None
        name, values = taken
        (self.status if name == "EMULATOR_STATUS" else self.values).update(values)
        return name

    def esc_request(self):
        if self.safe_state:
            return {"BrakeRequestActive": 0}  # the safe state: no intervention, every pressure 0
        if isinstance(self.law, StabilityControl):
            if not all(name in self.values for name in self.law.SIGNALS):
                return {"BrakeRequestActive": 0}
            return self.law.request(self.values)
        return self.law.request(self.values.get("YawRate", 0.0), 0.01)

    def cycle(self, now):
        """One 10 ms cycle at `now`: the time-based checks, then the requests (and every 10th cycle
        ESC_STATUS)."""
        self.plausibility.tick(now)
        if self.mode in ("esc", "both"):
            request = self.esc_request()
            active = request.get("BrakeRequestActive", 0) == 1
            self.plausibility.braked = {wheel for wheel in WHEELS
                                        if active and request.get(f"BrakePressureRequest{wheel}", 0.0) > 0.0}
            self.active_requests += 1 if active else 0
            self.esc.send(**request)
        if self.mode in ("eps", "both"):
            known = "ColumnTorque" in self.values and not self.safe_state
            self.eps.send(**(self.boost.request(self.values["ColumnTorque"]) if known else {"AssistActive": 0}))
        if self.mode in ("esc", "both") and self.cycles % STATUS_EVERY == 0:
            self.send_status()
        self.cycles += 1

    def send_status(self):
        fault = self.plausibility.fault
        if fault is None:
            self.esc_status.send(SafeState=0, FaultReason=0, FaultWheel=0, FaultMessageId=0)
        else:
            self.esc_status.send(SafeState=1, FaultReason=FAULT_REASONS[fault["reason"]],
                                 FaultWheel=WHEELS.index(fault["wheel"]) if fault["wheel"] else 0,
                                 FaultMessageId=fault["message_id"])


class BusClock:
    """--clock bus: the emulator's 10 ms frames are the ECU's clock. A cycle ends with its YAW_ACCEL
    frame (the request answers it, computed from the frames before it), or, when that frame is
    missing (lost, or a fault stopped it), with its STEERING_ANGLE_SENSOR frame, or at the latest when
    the next cycle begins (a WHEEL_SPEEDS frame, or a frame seen twice). So a lost sensor message costs
    the ECU neither its clock nor its timeout check; `now` counts the cycles (10 ms each)."""

    CLOCK_NAMES = ("WHEEL_SPEEDS", "YAW_ACCEL", "STEERING_ANGLE_SENSOR")
    ANSWERED_BY = ("YAW_ACCEL", "STEERING_ANGLE_SENSOR")

    def __init__(self, ecu):
        self.ecu = ecu
        self.seen, self.answered = set(), False
        self.index = 0  # the cycle the frames now arriving belong to

    @property
    def now(self):
        return self.index * 0.01

    def frame(self, message):
        """Takes one received frame; sends the cycle's requests when it ends a cycle. Its name or None."""
        name = BY_ID.get(message.arbitration_id)
        if name in self.CLOCK_NAMES:
            if name in self.seen or (name == "WHEEL_SPEEDS" and self.seen):
                if not self.answered:
                    self.ecu.cycle(self.now)  # late: the cycle before had neither of ANSWERED_BY
                self.seen, self.answered = set(), False
                self.index += 1
            self.seen.add(name)
        taken = self.ecu.take(message, self.now)
        if name in self.ANSWERED_BY and not self.answered:
            self.ecu.cycle(self.now)
            self.answered = True
        return taken


def run_on_bus_clock(bus, ecu, idle_timeout):
    """Lock-step: announce, then one request per cycle of the emulator's frames, until it stops."""
    ecu.cycle(0.0)
    clock = BusClock(ecu)
    while True:
        message = bus.recv(timeout=idle_timeout)
        if message is None:
            ecu.log(f"example_ecu: no frame for {idle_timeout:g} s, stopping")
            return
        name = clock.frame(message)
        if name == "EMULATOR_STATUS" and ecu.status.get("EmulatorState") in STOPPING_STATES:
            return


def run_on_wall_clock(bus, ecu, duration):
    """A request every 10 ms of wall time; the checks' clock is the frames' kernel timestamps."""
    start = next_send = time.monotonic()
    while duration <= 0 or time.monotonic() - start < duration:
        while True:
            message = bus.recv(timeout=0)
            if message is None:
                break
            ecu.take(message, message.timestamp)
        ecu.cycle(time.time())
        next_send += 0.01
        time.sleep(max(0.0, next_send - time.monotonic()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iface", default="vcan0")
    parser.add_argument("--interface", default="socketcan",
                        help="python-can interface (socketcan; virtual for tests without a kernel bus)")
    parser.add_argument("--mode", choices=["esc", "eps", "both"], default="esc")
    parser.add_argument("--yaw-limit", type=float, default=15.0, help="ESC limiter: deg/s")
    parser.add_argument("--esc-law", choices=["limiter", "tracking"], default="limiter",
                        help="ESC: the yaw-rate limiter stub or the yaw-rate-tracking example (StabilityControl)")
    parser.add_argument("--vehicle", default="semar_t",
                        help="ESC tracking: preset name or TOML file for L, i_s and the pressure cap (hilemu run's default)")
    parser.add_argument("--understeer-gradient", type=float,
                        help="ESC tracking: K in deg/(m/s^2), hilemu scenario fmvss126's understeer_gradient_origin "
                             "(required with --esc-law tracking)")
    parser.add_argument("--assist-gain", type=float, default=2.0, help="EPS: assist per Nm of column torque")
    parser.add_argument("--duration", type=float, default=0.0, help="stop after S seconds (0: run until Ctrl-C)")
    parser.add_argument("--clock", choices=["wall", "bus"], default="wall",
                        help="wall: a request every 10 ms of wall time; bus: one per cycle of the emulator's frames, "
                             "for hilemu run --lock-step (announced once at start)")
    parser.add_argument("--idle-timeout", type=float, default=60.0,
                        help="--clock bus: stop after S seconds without a frame from the emulator")
    parser.add_argument("--no-check", action="append", choices=CHECKS, default=[],
                        help="switch one plausibility check off (repeatable), e.g. to show that a test fails without it")
    arguments = parser.parse_args()
    if arguments.esc_law == "tracking" and arguments.understeer_gradient is None:
        parser.error("--esc-law tracking needs --understeer-gradient (deg/(m/s^2)): run "
                     f"`hilemu scenario fmvss126 --vehicle {arguments.vehicle}` and take understeer_gradient_origin")
    filters = [{"can_id": MESSAGES[name][0], "can_mask": 0x7FF, "extended": False} for name in INPUT_NAMES]
    checks = [check for check in CHECKS if check not in arguments.no_check]
    with can.Bus(interface=arguments.interface, channel=arguments.iface, can_filters=filters) as bus:
        if arguments.esc_law == "tracking":
            law = StabilityControl(StabilityControlSettings.from_preset(
                arguments.vehicle, math.radians(arguments.understeer_gradient)))
        else:
            law = YawLimiter(arguments.yaw_limit)
        ecu = ExampleEcu(bus, arguments.mode, law, Boost(arguments.assist_gain), checks)
        ecu.log(f"example_ecu: {arguments.mode} on {arguments.iface}, {arguments.clock} clock, checks "
                f"{', '.join(checks) if checks else 'none'}")
        try:
            if arguments.clock == "bus":
                run_on_bus_clock(bus, ecu, arguments.idle_timeout)
            else:
                run_on_wall_clock(bus, ecu, arguments.duration)
        except KeyboardInterrupt:
            pass
        fault = ecu.plausibility.fault
        counts = ecu.plausibility.counts
        ecu.log(f"example_ecu: stopped; yaw rate {ecu.values.get('YawRate', 0.0):.2f} deg/s, "
                f"{ecu.active_requests} active brake requests, bad CRCs seen {counts['bad_crc']}, "
                f"counter errors seen {counts['bad_counter']}, "
                + (f"SAFE STATE ({fault['reason']} on {fault['message']})" if fault else "no fault"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
