#pragma once
// The candump frame-log format (can-utils): `candump -l` / `-L` lines and candump's listing are read,
// `candump -l` lines are written, so that hilemu's recordings play in canplayer and what candump
// prints decodes and replays. The text of one line (parsing, formatting) stays in
// can/candump_format.hpp; this is the frame-log reader and writer on it.
//
// Reading:
//   - one record per line; a blank line is a record of kind other; a line over max_line_length bytes
//     is an error at the column past the limit, found without keeping the line;
//   - the channel name is the interface field (vcan0); time stamps `(seconds.microseconds)` become
//     exact nanoseconds (an entry without one, or with a -tA date, has time_known false); a stamp
//     past the nanosecond range of int64 (year 2262) is an error, not an overflow;
//   - an 8-digit id with bit 29 set (CAN_ERR_FLAG, 0x20000000) is an error frame as can-utils writes
//     it: a record of kind frame with timed_frame.error_frame set and frame.id = the error class bits,
//     counted in statistics().error_frames. The reader never drops one; a consumer that takes data
//     frames only must skip them itself, and should say how many it skipped.
// Writing: `(seconds.microseconds) NAME ID#DATA` with ` R` / ` T` for a known direction, exactly
// format_log_line's text (the recording's output.log depends on it byte for byte); times are
// truncated to the microsecond; an entry without a time is written without a stamp.

#include <string>
#include <string_view>

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"

namespace hilemu::can {

// Its registration (frame_log_formats.cpp lists it).
const FrameLogFormat& candump_frame_log_format();

// The `candump -l` line of an entry (no line end). Throws FrameLogError naming `destination` when
// the entry cannot be written: a negative time, a channel name that is empty, starts with '(' or
// holds a space or '#', a frame CAN cannot carry (remote CAN FD, a classic frame over 8 bytes, ...).
std::string format_candump_log_line(const FrameLogEntry& entry, std::string_view channel_name,
                                    std::string_view destination = "candump log");

}  // namespace hilemu::can
