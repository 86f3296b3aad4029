#!/usr/bin/python3
"""The layer rules of docs/design.md, checked on the source text: which folder may include which.

  check_layers.py SOURCE_DIR        exit 0 when every rule holds, 1 with one line per breach

Each C++ file's `#include "..."` lines name the project folders it depends on; a folder may use only
the layers below it. Beyond includes, the deterministic parts must not read a clock or name a log
format: the vehicle model (emulator/) and the HIL core (hil/*.cpp|hpp outside live/, replay/ and control/) get
a scan for clock calls, SocketCAN and the candump text.
"""

import pathlib
import re
import sys

# folder -> project folders it may include (besides itself). Longest prefix wins.
ALLOWED = {
    "common": set(),
    "can": {"common"},
    "dbc": {"common", "can"},
    "can_io": {"common", "can"},
    "realtime": {"common"},
    "emulator": {"common"},
    "hil": {"common", "can/frame.hpp", "can/timed_frame.hpp", "can/interface_name.hpp", "dbc", "emulator"},
    # The live control API: the session core (its faults too: fault.inject) and its own files; never
    # the live runner or the recorder (they use it: hil/live applies its commands, hil/replay records
    # and replays them).
    "hil/control": {"common", "can/frame.hpp", "can/timed_frame.hpp", "dbc", "emulator", "hil/control", "hil/faults"}
    | {"hil/" + name for name in ("session.hpp", "session_setup.hpp", "status_frame.hpp", "name_suggestions.hpp")},
    "hil/live": {"common", "can", "can_io", "realtime", "dbc", "emulator", "hil"},
    "hil/replay": {"common", "can", "can_io", "realtime", "dbc", "emulator", "hil"},
    # Sweeps (docs/sweeps.md): scenarios and replays of many cases; nothing below includes it.
    "sweep": {"common", "emulator", "hil"},
    "tools": {"common", "can", "can_io", "realtime", "dbc", "emulator", "hil", "sweep", "tools"},
}
PROJECT_FOLDERS = ("common/", "can/", "dbc/", "can_io/", "realtime/", "emulator/", "hil/", "sweep/", "tools/")

# What a deterministic file must not contain: a clock, a socket, the candump text, a logger.
FORBIDDEN_IN_DETERMINISTIC = [
    (re.compile(r"\b(steady_clock|system_clock|high_resolution_clock|clock_gettime|gettimeofday)\b"),
     "reads a clock"),
    (re.compile(r"\b(AF_CAN|SocketCanBus|can_io::)"), "knows SocketCAN"),
    (re.compile(r"\b(format_cansend_frame|format_log_line|parse_candump_line|CandumpRecord)\b"),
     "knows the candump log format"),
    (re.compile(r"#include <spdlog/"), "logs (the core hands notices to a sink)"),
]
COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def layer_of(relative):
    best = None
    for layer in ALLOWED:
        if relative == layer or relative.startswith(layer + "/"):
            if best is None or len(layer) > len(best):
                best = layer
    return best


def allowed(layer, target):
    if target.startswith(layer + "/") and layer not in ("hil", "hil/control"):
        return True
    if layer == "hil" and target.startswith("hil/") and not target.startswith(("hil/live/", "hil/replay/", "hil/control/")):
        return True
    for entry in ALLOWED[layer]:
        if target == entry or target.startswith(entry + "/"):
            return True
    return False


def deterministic(relative):
    if relative.startswith("emulator/"):
        return True
    return relative.startswith("hil/") and not relative.startswith(("hil/live/", "hil/replay/", "hil/control/"))


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    breaches = []
    checked = 0
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".cpp", ".hpp") or not path.is_file():
            continue
        relative = path.relative_to(root).as_posix()
        if relative.startswith(("build/", "tests/")):
            continue
        layer = layer_of(relative)
        if layer is None:
            continue
        checked += 1
        text = path.read_text(encoding="utf-8", errors="replace")
        for match in INCLUDE.finditer(text):
            target = match.group(1)
            if not target.startswith(PROJECT_FOLDERS) or allowed(layer, target):
                continue
            line = text.count("\n", 0, match.start()) + 1
            breaches.append(f"{relative}:{line}: the {layer}/ layer must not include {target}")
        if deterministic(relative):
            # Comments may name what the code must not use; blank them, keeping the line count.
            code = COMMENT.sub(lambda comment: "\n" * comment.group(0).count("\n"), text)
            for pattern, what in FORBIDDEN_IN_DETERMINISTIC:
                for match in pattern.finditer(code):
                    line = code.count("\n", 0, match.start()) + 1
                    breaches.append(f"{relative}:{line}: {what} ('{match.group(0)}'), but {layer}/ is deterministic")
    for breach in breaches:
        print(breach)
    if checked == 0:
        print(f"no C++ files under {root}")
        return 1
    print(f"{checked} files checked, {len(breaches)} breaches of the layer rules")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
