#include "hil/replay/control_log.hpp"

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

#include "common/fnv1a_hash.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil {

ControlLog::ControlLog(const std::filesystem::path& file, const Setup& setup) : file_(file), setup_(setup) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw ReplayError(file.string() + ": error: cannot open the file");
  can::TextLineReader lines(stream, max_control_log_line_bytes);
  std::uint64_t previous = 0;
  Fnv1aHash block;
  std::size_t in_block = 0;
  ReplayCommand command;
  while (read(lines, command, previous)) {
    block.add(command.tick);
    block.add(*command.command->record);
    ++count_;
    last_tick_ = command.tick;
    if (++in_block == control_log_block) {
      fingerprints_.push_back(block.value());
      block = Fnv1aHash{};
      in_block = 0;
    }
  }
  if (in_block > 0) fingerprints_.push_back(block.value());
}

bool ControlLog::read(can::TextLineReader& lines, ReplayCommand& command, std::uint64_t& previous_tick) {
  can::TextLineReader::Line line;
  while (lines.next(line)) {
    const std::uint64_t number = line.number;
    if (line.too_long) {
      throw ReplayError(
          fmt::format("{}:{}:1: error: the line is longer than {} bytes (a recorded command is a "
                      "tick and one live command line of at most {} bytes)",
                      file_.string(), number, max_control_log_line_bytes, control::max_line_bytes));
    }
    const std::string_view text = line.text;
    if (text.empty()) continue;
    const std::size_t space = text.find(' ');
    std::uint64_t tick = 0;
    const char* end = text.data() + (space == std::string_view::npos ? text.size() : space);
    const auto [parsed, status] = std::from_chars(text.data(), end, tick);
    if (space == std::string_view::npos || status != std::errc() || parsed != end) {
      throw ReplayError(fmt::format("{}:{}:1: error: a line is `<tick> <JSON command>`", file_.string(), number));
    }
    if (tick < previous_tick) {
      throw ReplayError(fmt::format("{}:{}:1: error: tick {} is before the previous line's {}", file_.string(), number,
                                    tick, previous_tick));
    }
    std::string id;
    try {
      command = {tick, static_cast<std::size_t>(number), control::parse_command(text.substr(space + 1), setup_, id)};
    } catch (const control::CommandError& error) {
      throw ReplayError(fmt::format("{}:{}:{}: error: {}", file_.string(), number, space + 2, error.what()));
    }
    if (!command.command->record) {
      throw ReplayError(fmt::format("{}:{}:{}: error: {} is a read, which changes nothing and is never recorded",
                                    file_.string(), number, space + 2, control::to_string(command.command->kind)));
    }
    previous_tick = tick;
    return true;
  }
  return false;
}

void ControlLog::fill_block() {
  if (blocks_read_ == fingerprints_.size()) return;
  if (!stream_) {
    stream_ = std::make_unique<std::ifstream>(file_, std::ios::binary);
    if (!*stream_) throw ReplayError(file_.string() + ": error: cannot open the file again");
    lines_ = std::make_unique<can::TextLineReader>(*stream_, max_control_log_line_bytes);
  }
  const std::uint64_t first = blocks_read_ * control_log_block;
  Fnv1aHash block;  // as the first pass hashed it
  try {
    ReplayCommand command;
    while (block_.size() < control_log_block && read(*lines_, command, second_previous_tick_)) {
      block.add(command.tick);
      block.add(*command.command->record);
      block_.push_back(std::move(command));
    }
  } catch (const ReplayError&) {
    block_.clear();  // a line the first pass read well: the file changed
  }
  const std::size_t expected = static_cast<std::size_t>(std::min<std::uint64_t>(control_log_block, count_ - first));
  if (block_.size() != expected || block.value() != fingerprints_[blocks_read_]) {
    block_.clear();
    throw ReplayError(
        fmt::format("{}: error: the file changed while it was replayed: commands {} to {} are not those "
                    "read first",
                    file_.string(), first + 1, first + expected));
  }
  ++blocks_read_;
}

ReplayCommand* ControlLog::peek() {
  if (block_.empty()) fill_block();
  return block_.empty() ? nullptr : &block_.front();
}

ReplayCommand ControlLog::take() {
  if (peek() == nullptr) throw std::logic_error("ControlLog::take after the last command");
  ReplayCommand command = std::move(block_.front());
  block_.pop_front();
  ++taken_;
  return command;
}

}  // namespace hilemu::hil
