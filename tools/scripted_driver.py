#!/usr/bin/python3
"""A scripted driver for hilemu, as a canplayer log, and a summary of what the emulator answered.

  tools/scripted_driver.py write [--manoeuvre sine|step|drive] [--angle DEG] [--pedal PCT] > driver.log
      DRIVER_STEERING and DRIVER_PEDALS every 10 ms (counters and CRCs as the shipped mapping
      wants them), in `candump -l` format: play it with `canplayer -I driver.log vcan0=vcan0`.
      sine: 1 s straight, one sine period of --angle over 2.5 s (a lane change), 3 s straight.
      step: 1 s straight, then --angle held for 5 s.
      drive: 60 s from standstill (start hilemu at 0 km/h): launch, cruise, a lane change, a corner
      with an ESC brake request on the outer front wheel, a hard stop, a slalom, a stop; an ESC
      stub sends ESC_BRAKE_REQUEST every 10 ms throughout (--angle and --pedal are not used).
      tests/hilemu/data/drive_60s.log is this output.
      Two deliberately broken frames ride along (a bad CRC at 0.5 s, an unknown id at 0.6 s) so
      that the emulator's receive-error counters have something to show.
  tools/scripted_driver.py summarize bus.log [--every 0.5]
      Reads `candump -L` of the bus and prints a few decoded moments and a summary (peak yaw rate,
      lateral acceleration, speeds, the emulator's status pages).

Uses tools/example_ecu.py's encoding (python3-can, python3-crcmod; Debian's /usr/bin/python3).
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import can  # noqa: E402
import example_ecu as ecu  # noqa: E402

START = 1700000000.0


def steering_angle(manoeuvre, time, angle):
    if time < 1.0:
        return 0.0
    if manoeuvre == "step":
        return angle
    phase = (time - 1.0) / 2.5
    return angle * math.sin(2.0 * math.pi * phase) if phase < 1.0 else 0.0


def log_line(time, message):
    return f"({START + time:.6f}) vcan0 {message.arbitration_id:03X}#{bytes(message.data).hex().upper()}"


def ramp(time, start, length, value):
    """0 before start, `value` from start + length on, linear in between."""
    return value * min(max((time - start) / length, 0.0), 1.0)


def drive_inputs(time):
    """(steering deg, accelerator %, master cylinder bar, ESC FR pressure bar or None) at `time`."""
    steering = 0.0
    if 20.5 <= time < 23.5:
        steering = 60.0 * math.sin(2.0 * math.pi * (time - 20.5) / 3.0)
    elif 24.0 <= time < 32.0:
        steering = ramp(time, 24.0, 1.0, 90.0) - ramp(time, 31.0, 1.0, 90.0)
    elif 44.0 <= time < 51.5:
        steering = 120.0 * math.sin(2.0 * math.pi * (time - 44.0) / 2.5)
    if time < 2.0:
        accelerator, brake = 0.0, 20.0
    elif time < 14.0:
        accelerator, brake = ramp(time, 2.0, 0.5, 45.0), 0.0
    elif time < 40.0:
        accelerator, brake = (15.0 if time < 32.0 else 20.0), 0.0
    elif time < 44.0:
        accelerator, brake = 0.0, ramp(time, 40.0, 0.3, 80.0)
    elif time < 53.0:
        accelerator, brake = 25.0, 0.0
    else:
        accelerator, brake = 0.0, ramp(time, 53.0, 0.5, 40.0)
    esc = 25.0 if 26.0 <= time < 30.0 else None
    return steering, accelerator, brake, esc


def micro_line(microseconds, message):
    seconds, micro = divmod(int(START) * 1000000 + microseconds, 1000000)
    return f"({seconds}.{micro:06d}) vcan0 {message.arbitration_id:03X}#{bytes(message.data).hex().upper()}"


def write_drive():
    for tick in range(6000):
        time = tick / 100.0
        steering, accelerator, brake, esc = drive_inputs(time)
        microseconds = tick * 10000
        print(micro_line(microseconds, ecu.encode("DRIVER_STEERING", tick, SteeringWheelAngleCommand=steering)))
        print(micro_line(microseconds + 200, ecu.encode("DRIVER_PEDALS", tick, GearRequest=3, AcceleratorPedal=accelerator,
                                                        BrakePedalPosition=min(brake / 1.5, 100.0),
                                                        MasterCylinderPressure=brake)))
        print(micro_line(microseconds + 400, ecu.encode("ESC_BRAKE_REQUEST", tick, BrakeRequestActive=int(esc is not None),
                                                        BrakePressureRequestFR=esc or 0.0)))
        if tick == 1000:
            broken = bytearray(ecu.encode("DRIVER_STEERING", tick, SteeringWheelAngleCommand=300).data)
            broken[0] ^= 0xFF
            print(micro_line(microseconds + 600, can.Message(arbitration_id=0x100, is_extended_id=False, data=broken)))
    return 0


def write(arguments):
    if arguments.manoeuvre == "drive":
        return write_drive()
    duration = 6.5 if arguments.manoeuvre == "sine" else 6.0
    for tick in range(int(duration * 100)):
        time = tick / 100.0
        angle = steering_angle(arguments.manoeuvre, time, arguments.angle)
        print(log_line(time, ecu.encode("DRIVER_STEERING", tick, SteeringWheelAngleCommand=angle)))
        print(log_line(time + 0.0002, ecu.encode("DRIVER_PEDALS", tick, GearRequest=3, AcceleratorPedal=arguments.pedal)))
        if tick == 50:
            broken = bytearray(ecu.encode("DRIVER_STEERING", tick, SteeringWheelAngleCommand=500).data)
            broken[0] ^= 0xFF
            print(log_line(time + 0.0004, can.Message(arbitration_id=0x100, is_extended_id=False, data=broken)))
        if tick == 60:
            print(log_line(time + 0.0004, can.Message(arbitration_id=0x7AB, is_extended_id=False, data=b"\x00")))
    return 0


def parse(line):
    """(time, can.Message) of a `candump -L` line, or None."""
    parts = line.split()
    if len(parts) < 3 or not parts[0].startswith("(") or "#" not in parts[2]:
        return None
    frame_id, data = parts[2].split("#", 1)
    if data.startswith("#") or data.startswith("R"):
        return None
    return float(parts[0].strip("()")), can.Message(arbitration_id=int(frame_id, 16), data=bytes.fromhex(data))


def summarize(arguments):
    frames = []
    with open(arguments.log) as log:
        for line in log:
            parsed = parse(line)
            if parsed:
                frames.append((parsed[0], parsed[1], line.rstrip("\n")))
    if not frames:
        print("summarize: no frames in the log", file=sys.stderr)
        return 1
    start = frames[0][0]
    vehicle = ecu.Vehicle()
    peak = {"YawRate": (0.0, 0.0), "LateralAcceleration": (0.0, 0.0)}
    trough = dict(peak)
    first_speed = None
    shown_at = 0.0
    moments = []
    pages = {}
    states_seen = []
    driver_frames = 0
    for time, message, line in frames:
        if message.arbitration_id in (0x100, 0x101):
            driver_frames += 1
        name = vehicle.take(message)
        if name is None:
            continue
        relative = time - start
        if name == "EMULATOR_STATUS":
            pages[int(vehicle.status["StatusPage"])] = dict(vehicle.status)
            if "EmulatorState" in vehicle.status and (not states_seen or states_seen[-1] != vehicle.status["EmulatorState"]):
                states_seen.append(vehicle.status["EmulatorState"])
        for signal in peak:
            value = vehicle.values.get(signal)
            if value is None:
                continue
            if value > peak[signal][0]:
                peak[signal] = (value, relative)
            if value < trough[signal][0]:
                trough[signal] = (value, relative)
        if first_speed is None and "VehicleSpeed" in vehicle.values:
            first_speed = vehicle.values["VehicleSpeed"]
        if name == "YAW_ACCEL" and relative >= shown_at:
            moments.append(line)
            shown_at += arguments.every
    for line in moments:
        print(line)
    values = vehicle.values
    print()
    print(f"driver frames on the bus: {driver_frames}; emulator frames decoded: {len(frames) - driver_frames}")
    print(f"peak yaw rate        {peak['YawRate'][0]:+7.2f} deg/s at {peak['YawRate'][1]:.2f} s, "
          f"{trough['YawRate'][0]:+7.2f} deg/s at {trough['YawRate'][1]:.2f} s")
    print(f"peak lateral acc.    {peak['LateralAcceleration'][0]:+7.3f} m/s^2 at {peak['LateralAcceleration'][1]:.2f} s, "
          f"{trough['LateralAcceleration'][0]:+7.3f} m/s^2 at {trough['LateralAcceleration'][1]:.2f} s")
    print(f"vehicle speed        {first_speed or 0.0:.2f} -> {values.get('VehicleSpeed', 0.0):.2f} km/h "
          f"(wheel speeds at the end: {values.get('WheelSpeedFL', 0):.2f} {values.get('WheelSpeedFR', 0):.2f} "
          f"{values.get('WheelSpeedRL', 0):.2f} {values.get('WheelSpeedRR', 0):.2f} km/h)")
    states = {0: "Starting", 1: "Running", 2: "Degraded", 3: "Stopping"}
    if 0 in pages:
        print(f"status, timing       wake-up latency p99 {pages[0]['WakeupLatencyP99']:.0f} us, max "
              f"{pages[0]['WakeupLatencyMax']:.0f} us, overruns {pages[0]['OverrunCount']:.0f}")
    if 1 in pages:
        print(f"status, rx errors    bad CRC {pages[1]['BadCrcCount']:.0f}, bad counter {pages[1]['BadCounterCount']:.0f}, "
              f"wrong length {pages[1]['WrongLengthCount']:.0f}, unknown id {pages[1]['UnknownIdCount']:.0f}")
    if 2 in pages:
        print(f"status, states       {' -> '.join(states.get(int(state), '?') for state in states_seen)}; "
              f"inputs in fail-safe at the end {pages[2]['InputsInFailSafe']:.0f} (the driver stops before the emulator)")
    print(f"alive counter errors seen by the listener: {vehicle.counter_errors}")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    writer = commands.add_parser("write")
    writer.add_argument("--manoeuvre", choices=["sine", "step", "drive"], default="sine")
    writer.add_argument("--angle", type=float, default=60.0, help="deg at the steering wheel")
    writer.add_argument("--pedal", type=float, default=12.0, help="accelerator pedal, %%")
    summary = commands.add_parser("summarize")
    summary.add_argument("log")
    summary.add_argument("--every", type=float, default=0.5, help="s between decoded moments shown")
    arguments = parser.parse_args()
    return write(arguments) if arguments.command == "write" else summarize(arguments)


if __name__ == "__main__":
    sys.exit(main())
