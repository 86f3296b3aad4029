#pragma once
// A recording's control.log (docs/control.md), read as the replay takes its commands: nothing of the
// file is held but a fingerprint per block. A soak run scripted for a day (friction every 100 ms) is
// close to a million commands; held parsed, 2 KB each, they were gigabytes. Read as replay inputs are
// (replay_input.hpp): a first pass checks every line before the first tick, so a bad line still stops
// the replay before it starts; the second pass reads a block ahead and applies no command of a block
// that is not what the first pass read.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "can/text_line_reader.hpp"
#include "hil/control/command.hpp"

namespace hilemu::hil {

struct Setup;

// A command of control.log, applied before its tick.
struct ReplayCommand {
  std::uint64_t tick = 0;
  std::size_t line = 0;
  std::unique_ptr<control::Command> command;
};

// A line is a tick and the command the live endpoint accepted (at most control::max_line_bytes,
// re-written compact): a longer one is refused at its line without being kept.
inline constexpr std::size_t max_control_log_line_bytes = 2 * control::max_line_bytes;
// Commands per fingerprint (and held at most, read ahead, in the second pass).
inline constexpr std::size_t control_log_block = 256;

class ControlLog {
 public:
  // The first pass: every line parsed with the live parser (scenario.start builds its drive from
  // `setup`); a bad line or a tick before the previous one is a ReplayError at file:line:column.
  ControlLog(const std::filesystem::path& file, const Setup& setup);

  std::uint64_t size() const noexcept { return count_; }
  std::uint64_t last_tick() const noexcept { return last_tick_; }  // 0 without commands
  // The next command not yet taken, or null after the last; take() hands it over.
  ReplayCommand* peek();
  ReplayCommand take();
  std::uint64_t taken() const noexcept { return taken_; }

 private:
  // The next command of `lines`, or false at the end.
  bool read(can::TextLineReader& lines, ReplayCommand& command, std::uint64_t& previous_tick);
  void fill_block();

  std::filesystem::path file_;
  const Setup& setup_;
  std::uint64_t count_ = 0, last_tick_ = 0, taken_ = 0;
  std::vector<std::uint64_t> fingerprints_;  // per block of control_log_block commands
  // The second pass.
  std::unique_ptr<std::ifstream> stream_;
  std::unique_ptr<can::TextLineReader> lines_;
  std::uint64_t second_previous_tick_ = 0;
  std::size_t blocks_read_ = 0;
  std::deque<ReplayCommand> block_;
};

}  // namespace hilemu::hil
