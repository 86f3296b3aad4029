"""`candump vcan0 | hilemu dbc decode db.dbc` must show each frame as it arrives, not at the end of
the input: write one line, expect its decoded output while standard input is still open."""
import subprocess
import sys
import threading

hilemu, database = sys.argv[1], sys.argv[2]
process = subprocess.Popen([hilemu, "dbc", "decode", "--single-line", database],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
lines = []
reader = threading.Thread(target=lambda: lines.append(process.stdout.readline()))
reader.start()
process.stdin.write(b"(1700000000.000000) vcan0 101#0430B80B13000000\n")
process.stdin.flush()
reader.join(timeout=10)
if not lines:
    process.kill()
    sys.exit("no output within 10 s while the input stayed open: decode does not stream")
if b"DRIVER_PEDALS(" not in lines[0] or b"GearRequest: 'D'" not in lines[0]:
    process.kill()
    sys.exit("unexpected output: %r" % lines[0])
process.stdin.close()
process.wait(timeout=10)
sys.exit(process.returncode)
