// libFuzzer target: any bytes as a recording's ticks.log (hil/replay/recording.hpp). Each line
// through parse_tick_record: a record that parses must format back into a line that parses to the
// same record. The whole text, with a fixed config.toml and a small input.log (five frames and a bad
// line), through read_recording_input, strict and lenient, as `hilemu replay DIR` reads a recording:
// a problem must be a hilemu::Error (located) or, lenient, a listed skip; a crash, undefined
// behaviour or any other exception is a finding, and so is an input the session could not run
// (ticks not ascending, frames out of range, a tick after the last).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "common/error.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"

using namespace hilemu;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& file, std::string_view text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

struct Recording {
  fs::path directory;
  hil::RecordingConfig config;
};

// One directory per fuzzing process (libFuzzer's -jobs run several in the same directory).
const Recording& recording() {
  static const Recording made = [] {
    Recording result;
    result.directory = fs::temp_directory_path() / ("hilemu-fuzz-ticks-" + std::to_string(getpid()));
    fs::create_directories(result.directory);
    result.config = hil::make_recording_config(hil::load_setup({}), {"vcan0"});
    write(result.directory / hil::recording_config_file, hil::format_config(result.config));
    write(result.directory / hil::recording_input_file,
          "(1700000000.000100) vcan0 100#8500000000000000\n"
          "(1700000000.000200) vcan0 101#12300014820C0000\n"
          "(1700000000.001100) vcan0 100#8600000000000000\n"
          "(1700000000.001150) vcan0 XYZ#00\n"
          "(1700000000.002100) vcan0 120#A407000000000000\n"
          "(1700000000.003100) vcan0 100#8700000000000000\n");
    return result;
  }();
  return made;
}

void check_records(std::string_view text) {
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    const hil::TickRecordParse parsed = hil::parse_tick_record(line);
    if (!parsed.record) {
      if (parsed.error.empty() || parsed.column == 0 || parsed.column > line.size() + 1) __builtin_trap();
      continue;
    }
    const std::string formatted = hil::format_tick_record(*parsed.record);
    const hil::TickRecordParse again = hil::parse_tick_record(formatted);
    if (!again.record || hil::format_tick_record(*again.record) != formatted) __builtin_trap();
  }
}

void check_input(const hil::ReplayInput& input, bool lenient) {
  // The walk's second pass over the unchanged files gives what the first counted, in ascending ticks.
  const std::unique_ptr<hil::ReplayTickReader> reader = input.ticks->open();
  hil::ReplayTick tick;
  std::optional<std::uint64_t> previous;
  std::uint64_t frames = 0;
  while (reader->next(tick)) {
    if (previous && tick.tick <= *previous) __builtin_trap();
    if (tick.skipped_before > tick.tick) __builtin_trap();
    if (tick.frames.size() > hil::max_replay_frames_per_tick) __builtin_trap();
    previous = tick.tick;
    frames += tick.frames.size();
  }
  if (frames != input.frame_count) __builtin_trap();
  if (!lenient && previous && *previous > input.last_tick) __builtin_trap();
  // Every output stamp of the replay must exist (start + tick * step, issue 10 point 9).
  if (!hil::simulated_time_ns(input.start, input.step_ns, input.last_tick)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_records(text);
  const Recording& fixed = recording();
  write(fixed.directory / hil::recording_ticks_file, text);
  for (const bool lenient : {false, true}) {
    hil::ReplayReadOptions options;
    options.lenient = lenient;
    try {
      check_input(hil::read_recording_input(fixed.directory, fixed.config, options), lenient);
    } catch (const Error&) {
    }
  }
  return 0;
}
