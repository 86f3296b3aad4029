#pragma once
// The Vector ASC frame-log format (CANoe, CANalyzer, CANape's text trace), read and written so that a
// trace from the ECU team's tools decodes and replays here and a hilemu recording opens in theirs.
// Layouts and what is read, skipped and counted: docs/logs.md ("Vector ASC").
//
// Reading: one record per line (TextLineReader, bounded). The header lines (`date`, `base hex|dec
// timestamps absolute|relative`, `internal events logged`), `Begin Triggerblock <date>`, `End
// TriggerBlock` and `//` comments set the state and are records of kind other; classic frames
// (`<time> <channel> <id>[x] Rx|Tx d <dlc> <bytes>` and `r [<dlc>]`), `CANFD` lines (BRS, ESI, DLC
// and length, the flags word's EDL and RTR bits), `ErrorFrame` lines are frames; any other event
// (statistics, chip status, J1939, ...) is a record of kind other, counted. A frame line that does
// not parse is a located error at line:column (lenient: a counted skip).
// Times: exact nanoseconds, never through a double: the line's seconds added to the trigger block's
// (else the `date` line's) date taken as UTC, or to the previous frame's time when relative.
// Channels: the number as written ("1"), or the name a `// hilemu: channel N is NAME` comment gave it.
//
// Writing: the header with the first entry's second as date, 24-hour form (`date Tue Nov 14
// 22:13:20.000 2023`), hex, absolute times with 6 decimals (9 when the time has nanoseconds),
// classic lines, `CANFD` lines as python-can and CANoe write them, `ErrorFrame` lines. What ASC
// cannot carry goes in what other readers pass over, so that candump -> ASC -> candump is
// byte-identical: channel names as `// hilemu: channel N is NAME` comments (a name that is a number
// 1..65535 is that channel), an unknown direction as `Rx` under `// hilemu: direction unknown`, the
// error classes of an error frame after the word (`ErrorFrame SocketCAN 20000004#0004000000000000`;
// a bare `ErrorFrame` reads as a bus error, 20000080#0000000000000000, as can-utils' asc2log reads it).

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"

namespace hilemu::can {

// Its registration (frame_log_formats.cpp lists it).
const FrameLogFormat& asc_frame_log_format();

}  // namespace hilemu::can
