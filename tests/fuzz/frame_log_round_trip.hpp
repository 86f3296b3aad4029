#pragma once
// What the frame-log fuzz targets check of a reader (frame_log_fuzzer: every registered one;
// asc_log_fuzzer, blf_log_fuzzer: one each): reading any bytes must never crash nor throw anything
// but FrameLogError, strict or lenient; every frame the lenient reader gives must write in the same
// format (or be refused with a FrameLogError) and read back as the same frame, channel name, time
// and flags.

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"

namespace hilemu::fuzz {

inline can::FrameLogReadOptions fuzz_read_options(bool lenient) {
  can::FrameLogReadOptions options;
  options.lenient = lenient;
  options.max_line_length = 256;  // reaches the over-long path within libFuzzer's default max_len
  options.max_listed_problems = 8;
  return options;
}

inline bool same_entry(const can::FrameLogEntry& a, const can::FrameLogEntry& b) {
  return a.timed_frame.frame == b.timed_frame.frame && a.channel_name == b.channel_name &&
         a.time_known == b.time_known && (!a.time_known || a.timed_frame.time == b.timed_frame.time) &&
         a.timed_frame.error_frame == b.timed_frame.error_frame && a.timed_frame.direction == b.timed_frame.direction &&
         a.classic_dlc == b.classic_dlc &&
         (!a.timed_frame.frame.fd || a.timed_frame.error_state_indicator == b.timed_frame.error_state_indicator);
}

// Reads `bytes` to the end in `format` ("" : the detected one); a strict reader may stop at the first error.
inline void read_all(const std::string& bytes, std::string_view format, bool lenient) {
  std::istringstream input(bytes);
  try {
    const auto reader = can::open_frame_log_reader(input, "fuzz.log", fuzz_read_options(lenient), format);
    can::FrameLogRecord record;
    while (reader->next(record)) {
    }
  } catch (const can::FrameLogError&) {
  }
}

// The first 64 frames of `bytes` (lenient), each written alone in `format` and read back.
inline void read_and_write_back(const can::FrameLogFormat& format, const std::string& bytes) {
  std::istringstream input(bytes);
  std::vector<can::FrameLogEntry> entries;
  try {
    const auto reader = can::open_frame_log_reader(input, "fuzz", fuzz_read_options(true), format.name);
    can::FrameLogRecord record;
    while (reader->next_frame(record) && entries.size() < 64) entries.push_back(record.entry);
  } catch (const can::FrameLogError&) {
    return;  // an input a lenient reader cannot read any further
  }
  for (const can::FrameLogEntry& entry : entries) {
    std::ostringstream output;
    try {
      const auto writer = can::open_frame_log_writer(output, "fuzz", format.name);
      writer->write(entry);
      writer->close();
    } catch (const can::FrameLogError&) {
      continue;  // not expressible in the format: refused, which is fine
    }
    std::istringstream again(output.str());
    const auto reader = can::open_frame_log_reader(again, "fuzz", {}, format.name);
    can::FrameLogRecord record;
    if (!reader->next_frame(record) || !same_entry(record.entry, entry)) __builtin_trap();
  }
}

}  // namespace hilemu::fuzz
