#!/usr/bin/python3
"""hilemu dbc info against a reference parser (issue 13): every database the reference loads, hilemu
loads; every database hilemu refuses, it refuses with a located reason (FILE:LINE:COLUMN: error: ...).

    reference_loads.py HILEMU [--refused DIR] DIR...

The reference is Debian's python3-canmatrix (its DBC reader, as canmatrix.formats.loadp reads a file);
without it the test is skipped (exit 77). Files under --refused are ones hilemu refuses on purpose
(the database would be wrong: a 0-bit signal, an unknown byte order, an unterminated string, two
messages answering to one name), also where the lenient reference loads them; for those the check is
that the refusal is located. Prints one line per file: the reference's verdict, then hilemu's.
"""
import contextlib
import io
import logging
import pathlib
import re
import subprocess
import sys

SKIP = 77


def reference_loads(path):
    import canmatrix.formats

    noise = io.StringIO()  # canmatrix prints what it skips
    try:
        with contextlib.redirect_stdout(noise), contextlib.redirect_stderr(noise):
            databases = canmatrix.formats.loadp(str(path))
    except Exception as error:  # the reference's refusal, whatever its kind
        return False, f"{type(error).__name__}: {error}"
    return bool(databases), ""


def main():
    arguments = sys.argv[1:]
    if not arguments:
        print(__doc__)
        return 2
    hilemu = arguments.pop(0)
    refused_dirs = []
    dirs = []
    while arguments:
        argument = arguments.pop(0)
        if argument == "--refused":
            refused_dirs.append(pathlib.Path(arguments.pop(0)))
        else:
            dirs.append(pathlib.Path(argument))
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            import canmatrix.formats  # noqa: F401  (it prints the formats it lacks)
    except ImportError:
        print("skipped: python3-canmatrix (the reference DBC reader) is not installed")
        return SKIP
    logging.disable(logging.CRITICAL)  # canmatrix logs every line it does not understand

    files = [(path, False) for folder in dirs if folder.is_dir() for path in sorted(folder.glob("*.dbc"))]
    files += [(path, True) for folder in refused_dirs for path in sorted(folder.glob("*.dbc"))]
    failures = []
    counts = {"both load": 0, "refused with a located reason": 0}
    for path, deliberate in files:
        reference, reason = reference_loads(path)
        run = subprocess.run([hilemu, "dbc", "info", "--quiet", str(path)], capture_output=True, text=True,
                             errors="replace")
        located = re.search("^" + re.escape(str(path)) + r":\d+:\d+: error: .+$", run.stderr, re.MULTILINE)
        verdict = "loads" if run.returncode == 0 else (
            "refuses: " + (located.group(0)[len(str(path)) + 1:] if located else run.stderr.strip()))
        print(f"{path.name}: reference {'loads' if reference else 'refuses (' + reason + ')'}; hilemu {verdict}")
        if run.returncode == 0:
            if deliberate:
                failures.append(f"{path}: hilemu loads a file it should refuse")
            else:
                counts["both load"] += reference
            continue
        if run.returncode != 2 or not located:
            failures.append(f"{path}: hilemu refuses without a located reason (exit {run.returncode}):\n{run.stderr}")
        elif reference and not deliberate:
            failures.append(f"{path}: the reference loads it, hilemu refuses it: {located.group(0)}")
        else:
            counts["refused with a located reason"] += 1
    print(f"{len(files)} files; " + ", ".join(f"{name}: {count}" for name, count in counts.items()))
    for failure in failures:
        print("FAILED " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
