#!/usr/bin/python3
"""Every fault kind of a schedule on a real bus (label vcan: run it in tools/vcan-vm; docs/faults.md).

  faults_vcan.py HILEMU

Creates its own vcan interface and runs `hilemu run --faults SCHEDULE --record DIR --duration 5` with
every kind of fault in its own window (SCHEDULE below), while one python-can peer (an error filter set,
so that it receives error frames) plays the driver (DRIVER_STEERING at 30 deg, DRIVER_PEDALS, every
10 ms) and captures everything on the bus. Then:

  1. the peer saw exactly the frames hilemu sent, in order (ids, bytes, lengths, error frames);
  2. `hilemu replay DIR --check` finds zero differences (the recording kept the schedule);
  3. `hilemu replay DIR --faults NONE.toml` gives the same run without faults (same received frames in
     the same ticks), and against it every fault had exactly its effect, by tick: inside its window
     only, the counts, the first and last tick, the values (offset +1.5 deg/s, stuck 0 km/h, ...), the
     alive counter and the CRC; the error frames and the flood at their rates; ignore_input took the
     driver's frames (the input timed out in the window).

The ticks of the frames come from the recording (their simulated time stamps): under TCG the loop
overruns and skips ticks, which the run without faults replays in the same way, so the comparison is
exact all the same.

Prints `RESULT name=value` lines; exit status 0 when every check passes, 1 when one fails, 2 when it
could not run. Prints `hilemu-test-skipped: ...` (exit 0) where no vcan interface can be created.
"""

import json
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

IFACE = "hlm-faults"
STEP = 0.001
WINDOW = 0.15  # s, every fault's duration; fault i starts at 0.5 + 0.2 i

# name -> (kind, target key, target, parameters)
FAULTS = [
    ("offset", "offset", "signal", "YAW_ACCEL.YawRate", "value = 1.5"),
    ("stuck", "stuck", "signal", "WHEEL_SPEEDS.WheelSpeedFL", "value = 0"),
    ("stuck_last", "stuck_last", "signal", "YAW_ACCEL.YawRate", ""),
    ("gain", "gain", "signal", "YAW_ACCEL.YawRate", "factor = 2"),
    ("drift", "drift", "signal", "YAW_ACCEL.YawRate", "rate = 10"),
    ("noise", "noise", "signal", "YAW_ACCEL.YawRate", "standard_deviation = 1"),
    ("quantise", "quantise", "signal", "VEHICLE_SPEED.VehicleSpeed", "step = 5"),
    ("signal_delay", "delay", "signal", "YAW_ACCEL.YawRate", "ticks = 20"),
    ("drop_every", "drop", "message", "YAW_ACCEL", "every = 3"),
    ("drop_burst", "drop", "message", "WHEEL_SPEEDS", "burst = 4"),
    ("message_delay", "delay", "message", "YAW_ACCEL", "ticks = 25"),
    ("repeat", "repeat", "message", "VEHICLE_SPEED", ""),
    ("freeze_counter", "freeze_counter", "message", "YAW_ACCEL", ""),
    ("corrupt_crc", "corrupt_crc", "message", "WHEEL_SPEEDS", ""),
    ("wrong_length", "wrong_length", "message", "YAW_ACCEL", "length = 3"),
    ("stop", "stop", "message", "STEERING_ANGLE_SENSOR", ""),
    ("drop_probability", "drop", "message", "YAW_ACCEL", "probability = 0.5"),
    ("error_frames", "error_frames", None, None, "rate = 100"),
    ("flood", "flood", None, None, "rate = 1000"),
    ("ignore_input", "ignore_input", "message", "DRIVER_STEERING", ""),
]
IDS = {"WHEEL_SPEEDS": 0x200, "YAW_ACCEL": 0x210, "STEERING_ANGLE_SENSOR": 0x220, "VEHICLE_SPEED": 0x230}
CAN_RAW_ERR_FILTER = getattr(socket, "CAN_RAW_ERR_FILTER", 2)  # linux/can/raw.h; not in every Python


def window(index):
    start = round((0.5 + 0.2 * index) / STEP)
    return start, start + round(WINDOW / STEP)


def schedule_text():
    text = "seed = 11\n"
    for index, (name, kind, key, target, parameters) in enumerate(FAULTS):
        start, _ = window(index)
        text += f'\n[[fault]]\nname = "{name}"\nkind = "{kind}"\nstart = {start * STEP:.3f}\nduration = {WINDOW}\n'
        if key is not None:
            text += f'{key} = "{target}"\n'
        if parameters:
            text += parameters + "\n"
    # The ignore_input window is longer than the input's 100 ms timeout, so that it times out.
    return text.replace(f'name = "ignore_input"\nkind = "ignore_input"\nstart = {window(19)[0] * STEP:.3f}\n'
                        f'duration = {WINDOW}', f'name = "ignore_input"\nkind = "ignore_input"\n'
                        f'start = {window(19)[0] * STEP:.3f}\nduration = 0.4')


# --- frames ----------------------------------------------------------------------------------------------


def crc8_h2f(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x2F) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(frame_id, payload):
    return crc8_h2f(bytes([frame_id & 0xFF, frame_id >> 8]) + bytes(payload[1:]))


def bits(payload, start, length, signed=False):
    raw = (int.from_bytes(bytes(payload).ljust(8, b"\0"), "little") >> start) & ((1 << length) - 1)
    if signed and raw >> (length - 1):
        raw -= 1 << length
    return raw


def yaw(data):
    return bits(data, 16, 16, True) * 0.01


def wheel_fl(data):
    return bits(data, 12, 13) * 0.05


def speed(data):
    return bits(data, 16, 16) * 0.01


def driver_frame(frame_id, counter, fields):
    payload = bytearray(8)
    word = 0
    for start, length, raw in fields:
        word |= (raw & ((1 << length) - 1)) << start
    word |= (counter % 16) << 8
    payload[:] = word.to_bytes(8, "little")
    payload[0] = frame_crc(frame_id, payload)
    return payload


def read_log(path, start_ns):
    """[(tick, id, error, data)] of a candump -l log, ticks from the simulated time stamps."""
    frames = []
    with open(path, encoding="ascii") as file:
        for line in file:
            stamp, _, frame = line.split()
            seconds, micro = stamp.strip("()").split(".")
            time_ns = int(seconds) * 10**9 + int(micro) * 1000
            ident, data = frame.split("#")
            value = int(ident, 16)
            error = len(ident) == 8 and bool(value & 0x20000000)
            frames.append((round((time_ns - start_ns) / (STEP * 1e9)), value & 0x1FFFFFFF, error, bytes.fromhex(data)))
    return frames


def start_of(ticks_log):
    with open(ticks_log, encoding="ascii") as file:
        first = file.readline().split()
    seconds, micro = first[1].split(".")
    return int(seconds) * 10**9 + int(micro) * 1000


def skipped_ticks(ticks_log):
    """The ticks that never ran (S records: ticks tick-count .. tick-1)."""
    skipped = set()
    with open(ticks_log, encoding="ascii") as file:
        for line in file:
            fields = line.split()
            if fields and fields[0] == "S":
                tick, count = int(fields[1]), int(fields[2])
                skipped.update(range(tick - count, tick))
    return skipped


def applied_frames(ticks_log, input_log):
    """[(tick, id)] of input.log: R records say which tick applied how many of its next lines."""
    with open(input_log, encoding="ascii") as file:
        ids = [int(line.split()[2].split("#")[0], 16) for line in file if line.strip()]
    applied, line = [], 0
    with open(ticks_log, encoding="ascii") as file:
        for record in file:
            fields = record.split()
            if fields and fields[0] == "R":
                tick, count = int(fields[1]), int(fields[2])
                applied += [(tick, ident) for ident in ids[line:line + count]]
                line += count
    return applied


# --- checks ----------------------------------------------------------------------------------------------


class Checks:
    def __init__(self):
        self.failures = []

    def expect(self, condition, text):
        if not condition:
            self.failures.append(text)
        return condition


def of_id(frames, frame_id):
    return [(tick, data) for tick, ident, error, data in frames if ident == frame_id and not error]


def message_of(fault):
    _, _, key, target, _ = fault
    return None if key is None else target.split(".")[0]


def check_faults(checks, faulted, baseline, summary, skipped, applied):
    all_faulted, all_baseline = faulted, baseline
    affected = {name: entry["frames_affected"] for name, entry in summary["faults"].items()
                if isinstance(entry, dict)}
    for index, (name, kind, key, target, _) in enumerate(FAULTS):
        start, end = window(index)
        inside = lambda tick: start <= tick < end  # noqa: E731
        # The frames of this fault's message in the windows of the others on it (and 30 ticks after,
        # for delays) are theirs: left out here.
        others = [window(other) for other, fault in enumerate(FAULTS)
                  if other != index and message_of(fault) is not None and message_of(fault) == message_of(FAULTS[index])]
        theirs = lambda tick: any(a <= tick < b + 30 for a, b in others)  # noqa: E731
        faulted = [frame for frame in all_faulted if not theirs(frame[0])]
        baseline = [frame for frame in all_baseline if not theirs(frame[0])]
        if key == "signal":
            message = target.split(".")[0]
            base, fault = of_id(baseline, IDS[message]), of_id(faulted, IDS[message])
            pairs = [(b, f) for b, f in zip(base, fault) if inside(b[0])]
            checks.expect(len(base) == len(fault) and all(b[0] == f[0] for b, f in zip(base, fault)),
                          f"{name}: a signal fault changed which frames of {message} went out")
            checks.expect(all(b[1] == f[1] for b, f in zip(base, fault) if not inside(b[0])),
                          f"{name}: frames of {message} outside the window differ")
            checks.expect(all(frame_crc(IDS[message], f[1]) == f[1][0] for _, f in pairs),
                          f"{name}: a frame with a bad CRC (a signal fault keeps it valid)")
            checks.expect(len(pairs) == affected.get(name, -1),
                          f"{name}: {len(pairs)} frames in the window, the summary says {affected.get(name)}")
            values = {"offset": lambda b, f, t: abs(yaw(f) - yaw(b) - 1.5) <= 0.0101,
                      "stuck": lambda b, f, t: wheel_fl(f) == 0.0,
                      "stuck_last": lambda b, f, t: yaw(f) == yaw(pairs[0][0][1]),
                      "gain": lambda b, f, t: abs(yaw(f) - 2 * yaw(b)) <= 0.0201,
                      "drift": lambda b, f, t: abs(yaw(f) - yaw(b) - 10 * (t - start) * STEP) <= 0.0101,
                      "noise": lambda b, f, t: True,
                      "quantise": lambda b, f, t: abs(speed(f) / 5 - round(speed(f) / 5)) < 1e-6,
                      "delay": lambda b, f, t: t < start + 20 or t - 20 not in dict(base) or yaw(f) == yaw(dict(base)[t - 20])}
            wrong = [b[0] for b, f in pairs if not values[kind](b[1], f[1], b[0])]
            if kind == "noise":  # a draw may round to no change at 0.01 deg/s (about 1 in 250)
                unchanged = sum(1 for b, f in pairs if yaw(f[1]) == yaw(b[1]))
                checks.expect(unchanged <= 1 and pairs, f"{name}: {unchanged} of {len(pairs)} frames unchanged")
            checks.expect(not wrong, f"{name}: wrong values at ticks {wrong[:5]}")
            result(f"{name}_frames", len(pairs))
            continue
        if key is None:  # bus faults
            added = [tick for tick, ident, error, _ in faulted
                     if (error if kind == "error_frames" else (ident == 0x7FF and not error))]
            # Each tick run sends the frames due within its step; those of skipped ticks are lost.
            interval = round(1e9 / (100 if kind == "error_frames" else 1000))
            step_ns = round(STEP * 1e9)
            due = lambda k: -(-k * step_ns // interval)  # noqa: E731  ceil(k step / interval)
            expected = [tick for tick in range(start, end) if tick not in skipped
                        for _ in range(due(tick - start + 1) - due(tick - start))]
            checks.expect(added == expected, f"{name}: {len(added)} frames at ticks {added[:3]}..{added[-2:]}, "
                          f"scheduled {len(expected)} at {expected[:3]}..{expected[-2:]}")
            checks.expect(len(added) == affected.get(name, -1), f"{name}: the summary says {affected.get(name)}")
            result(f"{name}_frames", len(added))
            continue
        if kind == "ignore_input":
            # Every DRIVER_STEERING frame of input.log that a tick of the window applied, none other.
            window_end = start + round(0.4 / STEP)
            expected = sum(1 for tick, ident in applied if ident == 0x100 and start <= tick < window_end)
            checks.expect(expected > 0 and affected.get(name, 0) == expected,
                          f"{name}: {affected.get(name)} driver frames ignored, {expected} received in the window")
            result(f"{name}_frames", affected.get(name, 0))
            continue
        frame_id = IDS[target]
        base, fault = of_id(baseline, frame_id), of_id(faulted, frame_id)
        base_in = [(t, d) for t, d in base if inside(t)]
        fault_out = [(t, d) for t, d in fault if not (start <= t < end + 30)]
        checks.expect(fault_out == [(t, d) for t, d in base if not (start <= t < end + 30)],
                      f"{name}: frames of {target} outside the window differ")
        fault_in = [(t, d) for t, d in fault if inside(t)]
        if kind in ("stop",):
            ok = not fault_in
        elif kind == "drop" and "every" in name:
            ok = fault_in == [frame for number, frame in enumerate(base_in, 1) if number % 3 != 0]
        elif kind == "drop" and "burst" in name:
            ok = fault_in == base_in[4:]
        elif kind == "drop":
            ok = set(fault_in) <= set(base_in) and len(base_in) - len(fault_in) == affected.get(name, -1)
        elif kind == "delay":
            delayed = [(t, d) for t, d in fault if start <= t < end + 25]
            # Each frame of the window 25 ticks late with its bytes; after the window the message goes on.
            # (A frame due in a skipped tick goes out in the first tick run after it.)
            late = lambda tick: next(t for t in range(tick, tick + 10**6) if t not in skipped)  # noqa: E731
            expected = [(late(t + 25), d) for t, d in base_in] + [(t, d) for t, d in base if end <= t < end + 25]
            delayed = [(t, d) for t, d in fault if start <= t < max([end + 25] + [t for t, _ in expected]) + 1]
            ok = sorted(delayed) == sorted(expected)
        elif kind == "repeat":
            before = [d for t, d in base if t < start][-1]
            ok = len(fault_in) == len(base_in) and all(d == before for _, d in fault_in)
        elif kind == "freeze_counter":
            counters = {bits(d, 8, 4) for _, d in fault_in}
            ok = (len(counters) == 1 and all(frame_crc(frame_id, d) == d[0] for _, d in fault_in)
                  and all(f[2:] == b[2:] for (_, f), (_, b) in zip(fault_in, base_in)))
        elif kind == "corrupt_crc":
            ok = len(fault_in) == len(base_in) and all(
                f[0] == b[0] ^ 0xFF and f[1:] == b[1:] for (_, f), (_, b) in zip(fault_in, base_in))
        elif kind == "wrong_length":
            ok = len(fault_in) == len(base_in) and all(
                len(f) == 3 and f == b[:3] for (_, f), (_, b) in zip(fault_in, base_in))
        else:
            ok = False
        checks.expect(ok, f"{name}: the frames of {target} in the window are not as scheduled "
                      f"({len(fault_in)} sent, {len(base_in)} without the fault)")
        result(f"{name}_frames_in_window", len(fault_in))


def result(name, value):
    print(f"RESULT {name}={value}", flush=True)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    hilemu = sys.argv[1]
    created = subprocess.run(["ip", "link", "add", "dev", IFACE, "type", "vcan"], capture_output=True, text=True)
    if created.returncode != 0:
        print(f"hilemu-test-skipped: cannot create vcan interface {IFACE}: {created.stderr.strip()}", flush=True)
        return 0
    directory = tempfile.mkdtemp(prefix="hilemu-faults-")
    schedule = os.path.join(directory, "faults.toml")
    with open(schedule, "w", encoding="utf-8") as file:
        file.write(schedule_text())
    none = os.path.join(directory, "none.toml")
    with open(none, "w", encoding="utf-8") as file:
        file.write("seed = 11\n")
    recording = os.path.join(directory, "recording")
    summary_file = os.path.join(directory, "summary.json")
    captured = []
    try:
        subprocess.run(["ip", "link", "set", IFACE, "up"], check=True)
        import can
        with can.Bus(interface="socketcan", channel=IFACE) as bus:
            bus.socket.setsockopt(socket.SOL_CAN_RAW, CAN_RAW_ERR_FILTER, struct.pack("=I", 0x1FFFFFFF))
            bus.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
            stop = threading.Event()

            def drive():
                counter = 0
                next_cycle = time.monotonic()
                while not stop.is_set():
                    bus.send(can.Message(arbitration_id=0x100, is_extended_id=False,
                                         data=driver_frame(0x100, counter, [(16, 16, 300)])))
                    bus.send(can.Message(arbitration_id=0x101, is_extended_id=False,
                                         data=driver_frame(0x101, counter, [(12, 4, 3), (16, 10, 50)])))
                    counter += 1
                    next_cycle += 0.01
                    time.sleep(max(0.0, next_cycle - time.monotonic()))

            driver = threading.Thread(target=drive)
            driver.start()
            emulator = subprocess.Popen([hilemu, "run", "--iface", IFACE, "--speed", "40", "--duration", "5",
                                         "--faults", schedule, "--record", recording,
                                         "--summary-json", summary_file])
            while True:
                message = bus.recv(timeout=0.5)
                if message is None:
                    if emulator.poll() is not None:
                        break
                    continue
                captured.append((message.arbitration_id, message.is_error_frame, bytes(message.data)))
            stop.set()
            driver.join()
            if emulator.returncode != 0:
                print(f"hilemu run exited with {emulator.returncode}", file=sys.stderr)
                return 2
    finally:
        subprocess.run(["ip", "link", "delete", IFACE], capture_output=True)
    checks = Checks()
    start_ns = start_of(os.path.join(recording, "ticks.log"))
    faulted = read_log(os.path.join(recording, "output.log"), start_ns)
    sent = [(ident, error, data) for _, ident, error, data in faulted]
    result("frames_sent", len(sent))
    result("frames_seen_by_the_peer", len(captured))
    result("error_frames_seen_by_the_peer", sum(1 for _, error, _ in captured if error))
    checks.expect(captured == sent, "the peer did not see exactly the frames hilemu sent (and recorded)")
    check = subprocess.run([hilemu, "replay", recording, "--check"], capture_output=True, text=True)
    result("replay_check_exit", check.returncode)
    checks.expect(check.returncode == 0, "replay --check of the faulted recording: " + check.stdout + check.stderr)
    baseline_log = os.path.join(directory, "baseline.log")
    base = subprocess.run([hilemu, "replay", recording, "--faults", none, "--out", baseline_log],
                          capture_output=True, text=True)
    if base.returncode != 0:
        print("the replay without faults failed: " + base.stdout + base.stderr, file=sys.stderr)
        return 2
    with open(summary_file, encoding="utf-8") as file:
        summary = json.load(file)
    skipped = skipped_ticks(os.path.join(recording, "ticks.log"))
    result("skipped_ticks", len(skipped))
    limit = window(len(FAULTS) - 1)[0]  # ignore_input changes the vehicle: compare before it
    baseline = [frame for frame in read_log(baseline_log, start_ns) if frame[0] < limit]
    applied = applied_frames(os.path.join(recording, "ticks.log"), os.path.join(recording, "input.log"))
    check_faults(checks, [frame for frame in faulted if frame[0] < limit], baseline, summary, skipped, applied)
    for failure in checks.failures:
        print(f"FAIL: {failure}", flush=True)
    return 1 if checks.failures else 0


if __name__ == "__main__":
    sys.exit(main())
