// libFuzzer target: any bytes as a frame log, to the format detection and to every registered reader
// (lenient, so that it reads to the end). Reading must never crash nor throw anything but
// FrameLogError; every frame a reader gives must write in its format (or be refused with a
// FrameLogError) and read back as the same frame, channel name, time and flags.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"

using namespace hilemu::can;

namespace {

FrameLogReadOptions fuzz_options() {
  FrameLogReadOptions options;
  options.lenient = true;
  options.max_line_length = 256;  // reaches the over-long path within libFuzzer's default max_len
  options.max_listed_problems = 8;
  return options;
}

bool same(const FrameLogEntry& a, const FrameLogEntry& b) {
  return a.timed_frame.frame == b.timed_frame.frame && a.channel_name == b.channel_name &&
         a.time_known == b.time_known && (!a.time_known || a.timed_frame.time == b.timed_frame.time) &&
         a.timed_frame.error_frame == b.timed_frame.error_frame && a.timed_frame.direction == b.timed_frame.direction &&
         a.classic_dlc == b.classic_dlc &&
         (!a.timed_frame.frame.fd || a.timed_frame.error_state_indicator == b.timed_frame.error_state_indicator);
}

void read_and_write_back(const FrameLogFormat& format, const std::string& bytes) {
  std::istringstream input(bytes);
  std::vector<FrameLogEntry> entries;
  try {
    const auto reader = open_frame_log_reader(input, "fuzz", fuzz_options(), format.name);
    FrameLogRecord record;
    while (reader->next_frame(record) && entries.size() < 64) entries.push_back(record.entry);
  } catch (const FrameLogError&) {
    return;  // an input a lenient reader cannot read any further
  }
  for (const FrameLogEntry& entry : entries) {
    std::ostringstream output;
    try {
      const auto writer = open_frame_log_writer(output, "fuzz", format.name);
      writer->write(entry);
      writer->close();
    } catch (const FrameLogError&) {
      continue;  // not expressible in the format: refused, which is fine
    }
    std::istringstream again(output.str());
    const auto reader = open_frame_log_reader(again, "fuzz", {}, format.name);
    FrameLogRecord record;
    if (!reader->next_frame(record) || !same(record.entry, entry)) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    std::istringstream input(bytes);
    const auto reader = open_frame_log_reader(input, "fuzz.log", fuzz_options());
    FrameLogRecord record;
    while (reader->next(record)) {
    }
  } catch (const FrameLogError&) {
  }
  for (const FrameLogFormat* format : frame_log_formats()) read_and_write_back(*format, bytes);
  return 0;
}
