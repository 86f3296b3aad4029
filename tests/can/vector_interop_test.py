#!/usr/bin/python3
"""Independent readers agree with hilemu's Vector ASC and BLF, frame for frame (issue 13).

    vector_interop_test.py HILEMU DATA_DIR SCRATCH_DIR

For the shipped 60 s drive and the CAN FD + error-frame sample (tests/can/data/fd_and_errors.log),
hilemu writes BLF and ASC; then
  - python-can 4.1 (Debian) reads both: ids, data, flags (extended, remote, FD, BRS, ESI, error),
    channels, direction and time stamps (to the microsecond, the candump source's resolution);
  - tshark (Debian) reads the BLF: ids, data, flags, channels, direction, times to the nanosecond
    (tshark 4.0 reads no CAN_ERROR_EXT and dissects no BRS/ESI: those are compared where it has them);
  - can-utils' asc2log reads the ASC: ids, data, flags, channels, direction, time differences (its
    date parsing needs locales this machine may lack, so it counts from the time of the run);
  - python-can writes BLF and ASC of the same frames and hilemu reads them back.
The third source (tests/can/data/two_buses_as_received.log) has times that go back, as a recording's
input.log of two buses has (each bus drained in turn): python-can and tshark read hilemu's BLF (and
python-can and asc2log its ASC) in its order, and hilemu reads python-can's own BLF of it in its order
too (python-can writes several buses' frames as they came); python-can's ASC of it is wrong (seconds
since 1970), not compared. The error frames of python-can's files carry no SocketCAN error classes
(its BLF has the CAN_ERROR_EXT of Vector's tools, its ASC a bare ErrorFrame): hilemu reads each as a
plain bus error (class 0x80, 8 zero bytes), as asc2log reads an ErrorFrame.
Dates are UTC for hilemu; python-can and asc2log take local time, so TZ=UTC is set for them.
A missing reader is a failure, not a skip: tools/setup installs them all.
"""

import os
import shutil
import subprocess
import sys

os.environ["TZ"] = "UTC"
import time  # noqa: E402

time.tzset()

import can  # noqa: E402

HILEMU, DATA, SCRATCH = sys.argv[1], sys.argv[2], sys.argv[3]
SOURCES = [os.path.join(DATA, "hilemu", "data", "drive_60s.log"), os.path.join(DATA, "can", "data", "fd_and_errors.log"),
           os.path.join(DATA, "can", "data", "two_buses_as_received.log")]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


class Frame:
    """One frame of a candump -l line, as hilemu writes it."""

    def __init__(self, line):
        fields = line.split()
        stamp = fields[0].strip("()")
        seconds, micro = stamp.split(".")
        self.micros = int(seconds) * 1_000_000 + int(micro)
        self.channel = fields[1]
        self.direction = fields[3] if len(fields) > 3 else ""
        ident, _, rest = fields[2].partition("#")
        value = int(ident, 16)
        self.extended = len(ident) == 8
        self.error = bool(value & 0x20000000)
        self.id = value & 0x1FFFFFFF
        self.fd = rest.startswith("#")
        self.remote = rest.startswith("R")
        self.brs = self.esi = False
        self.dlc = None
        if self.fd:
            flags = int(rest[1], 16)
            self.brs, self.esi = bool(flags & 1), bool(flags & 2)
            rest = rest[2:]
        if self.remote:
            self.data = b""
            self.length = int(rest[1:] or "0")
        else:
            if "_" in rest:
                rest, _, dlc = rest.partition("_")
                self.dlc = int(dlc, 16)
            self.data = bytes.fromhex(rest)
            self.length = len(self.data)

    def key(self):
        return (self.channel, self.id, self.extended, self.error, self.fd, self.remote, self.brs, self.esi, self.data)


def read_candump(path):
    with open(path) as file:
        return [Frame(line) for line in file if line.strip()]


def hilemu(*arguments):
    result = subprocess.run([HILEMU, *arguments], capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"hilemu {' '.join(arguments)} failed ({result.returncode}):\n{result.stderr}")
    return result.stdout


def goes_back(frames):
    return any(later.micros < earlier.micros for earlier, later in zip(frames, frames[1:]))


def numbers_of(frames):
    """The channel numbers hilemu gives the names: in order of first appearance, from 1."""
    numbers = {}
    for frame in frames:
        numbers.setdefault(frame.channel, len(numbers) + 1)
    return numbers


def compare_python_can(label, expected, messages, numbers, with_error_details):
    check(len(messages) == len(expected), f"{label}: python-can read {len(messages)} frames, expected {len(expected)}")
    asc = label.endswith(".asc")
    for index, (want, got) in enumerate(zip(expected, messages)):
        where = f"{label}: frame {index + 1}"
        check(got.channel + 1 == numbers[want.channel], f"{where}: channel {got.channel + 1} != {numbers[want.channel]}")
        check(round(got.timestamp * 1e6) == want.micros, f"{where}: time {got.timestamp!r} != {want.micros} us")
        check(got.is_error_frame == want.error, f"{where}: error frame {got.is_error_frame}")
        if want.error:
            if with_error_details:
                check(got.arbitration_id == want.id and bytes(got.data) == want.data, f"{where}: error classes/data")
            continue
        check(got.arbitration_id == want.id and got.is_extended_id == want.extended, f"{where}: id {got.arbitration_id:X}")
        # python-can's ASC reader takes a CANFD line of length 0 for a remote frame (there are none in CAN FD).
        if not (asc and want.fd and want.length == 0):
            check(got.is_remote_frame == want.remote, f"{where}: remote {got.is_remote_frame}")
        check(got.is_fd == want.fd, f"{where}: fd {got.is_fd}")
        if want.fd:
            check(got.bitrate_switch == want.brs and got.error_state_indicator == want.esi, f"{where}: BRS/ESI")
        check(got.is_rx == (want.direction != "T"), f"{where}: direction rx={got.is_rx}")
        if not want.remote:
            check(bytes(got.data) == want.data, f"{where}: data {bytes(got.data).hex()} != {want.data.hex()}")


def compare_tshark(label, expected, blf, numbers):
    fields = ["frame.time_epoch", "frame.interface_name", "can.id", "can.flags.xtd", "can.flags.rtr", "can.len",
              "data.data", "frame.p2p_dir"]
    command = ["tshark", "-r", blf, "-T", "fields", "-E", "separator=|"]
    for field in fields:
        command += ["-e", field]
    result = subprocess.run(command, capture_output=True, text=True)
    if not check(result.returncode == 0, f"{label}: tshark failed: {result.stderr}"):
        return
    rows = [line.split("|") for line in result.stdout.splitlines()]
    frames = [frame for frame in expected if not frame.error]  # tshark 4.0 reads no CAN_ERROR_EXT
    check(len(rows) == len(frames), f"{label}: tshark read {len(rows)} frames, expected {len(frames)}")
    for index, (want, row) in enumerate(zip(frames, rows)):
        where = f"{label}: tshark frame {index + 1}"
        seconds, _, fraction = row[0].partition(".")
        nanos = int(seconds) * 1_000_000_000 + int(fraction.ljust(9, "0")[:9])
        check(nanos == want.micros * 1000, f"{where}: time {row[0]} != {want.micros} us")
        check(row[1] == f"CAN-{numbers[want.channel]}", f"{where}: interface {row[1]}")
        check(int(row[2]) == want.id and (row[3] in ("1", "True")) == want.extended, f"{where}: id {row[2]}")
        check((row[4] in ("1", "True")) == want.remote, f"{where}: remote {row[4]}")
        check(int(row[5]) == want.length, f"{where}: length {row[5]} != {want.length}")
        if not want.remote:
            check(bytes.fromhex(row[6]) == want.data, f"{where}: data {row[6]}")
        check(row[7] == ("0" if want.direction == "T" else "1"), f"{where}: direction {row[7]}")


def compare_asc2log(label, expected, asc, numbers):
    result = subprocess.run(["asc2log", "-I", asc], capture_output=True, text=True)
    if not check(result.returncode == 0, f"{label}: asc2log failed: {result.stderr}"):
        return
    frames = [Frame(line) for line in result.stdout.splitlines() if line.strip()]
    # asc2log 2020.11 reads no classic line with a DLC over 8 (the frame is left out).
    expected = [frame for frame in expected if frame.dlc is None]
    check(len(frames) == len(expected), f"{label}: asc2log read {len(frames)} frames, expected {len(expected)}")
    if not frames:
        return
    for index, (want, got) in enumerate(zip(expected, frames)):
        where = f"{label}: asc2log frame {index + 1}"
        check(got.micros - frames[0].micros == want.micros - expected[0].micros, f"{where}: time difference")
        check(got.channel == f"can{numbers[want.channel] - 1}", f"{where}: channel {got.channel}")
        check(got.error == want.error, f"{where}: error frame")
        if want.error:
            continue  # asc2log gives every ErrorFrame as a bus error
        check((got.id, got.extended, got.remote, got.fd, got.brs, got.esi) ==
              (want.id, want.extended, want.remote, want.fd, want.brs, want.esi), f"{where}: id or flags")
        check(got.data == want.data, f"{where}: data {got.data.hex()} != {want.data.hex()}")
        check(got.direction == ("T" if want.direction == "T" else "R"), f"{where}: direction {got.direction}")


def python_can_messages(expected, numbers):
    for frame in expected:
        yield can.Message(timestamp=frame.micros / 1e6, arbitration_id=frame.id, is_extended_id=frame.extended,
                          is_remote_frame=frame.remote, is_error_frame=frame.error, is_fd=frame.fd,
                          bitrate_switch=frame.brs, error_state_indicator=frame.esi,
                          is_rx=frame.direction != "T", channel=numbers[frame.channel] - 1,
                          dlc=frame.length if frame.remote else (frame.dlc or len(frame.data)),
                          data=None if frame.remote else frame.data)


def compare_hilemu_reads(label, expected, path, numbers):
    got = [Frame(line) for line in hilemu("log", "convert", path, "-", "--format", "candump").splitlines()]
    check(len(got) == len(expected), f"{label}: hilemu read {len(got)} frames, expected {len(expected)}")
    for index, (want, frame) in enumerate(zip(expected, got)):
        where = f"{label}: hilemu frame {index + 1}"
        # python-can's BLF start date is the first time to the millisecond, its objects count from
        # the exact first time; its ASC writes microseconds: differences to 1 us, times within 1 ms.
        # python-can truncates (time - start) * 1e9 to whole nanoseconds: a microsecond may come out one less.
        # Its BLF writer counts from the first frame, unsigned: an earlier frame is written at that time.
        wanted = max(want.micros, expected[0].micros) if path.endswith(".blf") else want.micros
        check(abs((frame.micros - got[0].micros) - (wanted - expected[0].micros)) <= 1, f"{where}: time difference")
        check(abs(frame.micros - wanted) < 1000, f"{where}: time {frame.micros} vs {wanted}")
        # python-can's ASC writer puts every error frame on its default channel 1.
        if not (want.error and path.endswith(".asc")):
            check(frame.channel == str(numbers[want.channel]), f"{where}: channel {frame.channel}")
        check(frame.error == want.error, f"{where}: error frame")
        if want.error:
            check((frame.id, frame.data) == (0x80, bytes(8)), f"{where}: not a plain bus error: {vars(frame)}")
            continue
        check(frame.key()[1:] == want.key()[1:], f"{where}: frame {vars(frame)} != {vars(want)}")
        check(frame.direction == ("T" if want.direction == "T" else "R"), f"{where}: direction")


def main():
    os.makedirs(SCRATCH, exist_ok=True)
    for source in SOURCES:
        name = os.path.splitext(os.path.basename(source))[0]
        expected = read_candump(source)
        numbers = numbers_of(expected)
        blf = os.path.join(SCRATCH, name + ".blf")
        asc = os.path.join(SCRATCH, name + ".asc")
        hilemu("log", "convert", source, blf)
        hilemu("log", "convert", source, asc)
        compare_python_can(name + ".blf", expected, list(can.BLFReader(blf)), numbers, True)
        compare_python_can(name + ".asc", expected, list(can.ASCReader(asc, relative_timestamp=False)), numbers,
                           False)
        compare_tshark(name + ".blf", expected, blf, numbers)
        compare_asc2log(name + ".asc", expected, asc, numbers)
        for extension, writer_class in (("blf", can.BLFWriter), ("asc", can.ASCWriter)):
            written = os.path.join(SCRATCH, f"{name}.python-can.{extension}")
            writer = writer_class(written)
            for message in python_can_messages(expected, numbers):
                writer.on_message_received(message)
            writer.stop()
            if goes_back(expected) and extension == "asc":
                # python-can 4.1's ASC writer writes a time earlier than the one before as seconds since
                # 1970 (not since the trigger block): nothing to compare.
                continue
            compare_hilemu_reads(f"python-can's {name}.{extension}", expected, written, numbers)
        print(f"{name}: {len(expected)} frames agree (python-can BLF and ASC, tshark BLF, asc2log ASC, "
              + ("hilemu reads python-can's BLF in its order)" if goes_back(expected)
                 else "hilemu reads python-can's BLF and ASC)"))
    for failure in failures[:40]:
        print("FAIL:", failure)
    if failures:
        print(f"{len(failures)} disagreements")
        return 1
    shutil.rmtree(SCRATCH, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
