#include "hil/replay/replay_input.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

// Stops at the first problem, or (lenient) collects them all.
class Problems {
 public:
  Problems(bool lenient, std::vector<std::string>& skipped) : lenient_(lenient), skipped_(skipped) {}
  void report(std::string message) {
    if (!lenient_) throw ReplayError(message);
    skipped_.push_back(std::move(message));
  }

 private:
  bool lenient_;
  std::vector<std::string>& skipped_;
};

std::string at(const TextLines& file, const TextLines::Line& line, std::size_t column = 0) {
  return column == 0 ? fmt::format("{}:{}", file.path, line.number)
                     : fmt::format("{}:{}:{}", file.path, line.number, column);
}

std::string hex_id(const Frame& frame) {
  return frame.extended ? fmt::format("0x{:08X}", frame.id) : fmt::format("0x{:03X}", frame.id);
}

// The candump line of an input log, or a problem reported (nullopt).
std::optional<can::CandumpRecord> parse_input_line(const TextLines& file, const TextLines::Line& line,
                                                   Problems& problems) {
  const std::string_view text = file.view(line);
  can::CandumpParseResult parsed = can::parse_candump_line(text);
  if (!parsed) {
    const std::string truncated = line.terminated ? "" : "truncated last line (no line end): ";
    problems.report(fmt::format("{}: error: {}{}", at(file, line, parsed.column), truncated, parsed.error));
    return std::nullopt;
  }
  return std::move(*parsed.record);
}

}  // namespace

std::optional<can::Channel> channel_of_interface(std::span<const std::string> interfaces, std::string_view interface) {
  if (interfaces.size() <= 1) return can::Channel{0};
  for (std::size_t channel = 0; channel < interfaces.size(); ++channel) {
    if (interfaces[channel] == interface) return static_cast<can::Channel>(channel);
  }
  return std::nullopt;
}

TextLines read_text_lines(const fs::path& file) {
  TextLines lines;
  lines.path = file.string();
  std::ifstream input(file, std::ios::binary);
  if (!input) {
    throw ReplayError(
        fmt::format("{}: error: {}", lines.path, fs::exists(file) ? "cannot read the file" : "no such file"));
  }
  std::ostringstream content;
  content << input.rdbuf();
  lines.text = std::move(content).str();
  std::size_t offset = 0;
  std::size_t number = 0;
  while (offset < lines.text.size()) {
    const std::size_t end = lines.text.find('\n', offset);
    TextLines::Line line;
    line.number = ++number;
    line.offset = offset;
    line.terminated = end != std::string::npos;
    line.length = (line.terminated ? end : lines.text.size()) - offset;
    if (line.length > 0 && lines.text[offset + line.length - 1] == '\r') --line.length;
    lines.lines.push_back(line);
    offset = line.terminated ? end + 1 : lines.text.size();
  }
  return lines;
}

ReplayInput read_recording_input(const fs::path& directory, const RecordingConfig& config,
                                 const ReplayReadOptions& options) {
  ReplayInput input;
  Problems problems(options.lenient, input.skipped);
  const TextLines ticks = read_text_lines(directory / recording_ticks_file);
  const TextLines received = read_text_lines(directory / recording_input_file);
  for (const RecordedBus& bus : config.buses) input.interfaces.push_back(bus.interface);
  input.step_ns = config.step_ns;
  input.ended = false;
  input.finish = false;

  std::size_t next_input = 0;
  bool started = false;
  std::optional<std::uint64_t> previous_tick;
  const auto tick_entry = [&input](std::uint64_t tick) -> ReplayTick& {
    if (input.ticks.empty() || input.ticks.back().tick != tick) {
      ReplayTick entry;
      entry.tick = tick;
      entry.first_frame = static_cast<std::uint32_t>(input.frames.size());
      input.ticks.push_back(entry);
    }
    return input.ticks.back();
  };

  for (const TextLines::Line& line : ticks.lines) {
    ++input.lines_read;
    const std::string_view text = ticks.view(line);
    if (text.find_first_not_of(" \t") == std::string_view::npos) continue;
    if (input.ended) {
      problems.report(fmt::format("{}: error: a record after END", at(ticks, line)));
      continue;
    }
    const TickRecordParse parsed = parse_tick_record(text);
    if (!parsed.record) {
      const std::string truncated = line.terminated ? "" : "truncated last line (no line end): ";
      problems.report(fmt::format("{}: error: {}{}", at(ticks, line, parsed.column), truncated, parsed.error));
      continue;
    }
    const TickRecord& record = *parsed.record;
    if (!started) {
      if (record.kind != TickRecordKind::start) {
        throw ReplayError(fmt::format("{}: error: ticks.log must start with its START record", at(ticks, line)));
      }
      if (record.step_ns != config.step_ns) {
        throw ReplayError(fmt::format("{}: error: step {} ns, but config.toml says options.step_ns = {}",
                                      at(ticks, line), record.step_ns, config.step_ns));
      }
      input.start = record.start;
      started = true;
      continue;
    }
    if (record.kind == TickRecordKind::start) {
      problems.report(fmt::format("{}: error: a second START record", at(ticks, line)));
      continue;
    }
    if (previous_tick && record.tick < *previous_tick) {
      problems.report(fmt::format("{}: error: tick {} after tick {}: ticks.log goes backwards", at(ticks, line),
                                  record.tick, *previous_tick));
      continue;
    }
    previous_tick = record.tick;
    switch (record.kind) {
      case TickRecordKind::start:
        break;
      case TickRecordKind::dropped:
        problems.report(fmt::format(
            "{}: error: the recorder dropped {} ticks ({} frames) before tick {} (its buffer was full): this recording "
            "cannot be replayed exactly{}",
            at(ticks, line), record.count, record.frames, record.tick,
            options.lenient ? "" : "; --lenient replays it anyway, without them"));
        break;
      case TickRecordKind::skipped: {
        if (record.count > record.tick ||
            (!input.ticks.empty() && input.ticks.back().tick >= record.tick - record.count &&
             input.ticks.back().tick != record.tick)) {
          problems.report(fmt::format("{}: error: {} skipped ticks before tick {} overlap ticks that ran",
                                      at(ticks, line), record.count, record.tick));
          break;
        }
        tick_entry(record.tick).skipped_before = record.count;
        break;
      }
      case TickRecordKind::timing:
        tick_entry(record.tick).timing = record.timing;
        break;
      case TickRecordKind::received: {
        ReplayTick& entry = tick_entry(record.tick);
        for (std::uint64_t count = 0; count < record.count; ++count) {
          if (next_input >= received.lines.size()) {
            problems.report(
                fmt::format("{}: error: input.log ends after {} lines, but this record applies {} more "
                            "(input.log truncated?)",
                            at(ticks, line), received.lines.size(), record.count - count));
            break;
          }
          const TextLines::Line& input_line = received.lines[next_input++];
          ++input.lines_read;
          std::optional<can::CandumpRecord> frame = parse_input_line(received, input_line, problems);
          if (!frame) continue;
          const std::optional<can::Channel> channel = channel_of_interface(input.interfaces, frame->interface);
          if (!channel) {
            problems.report(fmt::format("{}: error: interface '{}' is none of the recording's buses ({})",
                                        at(received, input_line), frame->interface, fmt::join(input.interfaces, ", ")));
            continue;
          }
          can::TimedFrame timed;
          timed.frame = frame->frame;
          timed.channel = *channel;
          timed.timestamp_source = can::TimestampSource::log;
          if (frame->timestamp) timed.time = std::chrono::nanoseconds(to_nanoseconds(*frame->timestamp));
          input.frames.push_back(timed);
          ++entry.frame_count;
        }
        break;
      }
      case TickRecordKind::end:
        input.ended = true;
        input.finish = true;
        input.finish_frames = record.count;
        input.last_tick = record.tick;
        break;
    }
  }
  if (!started) throw ReplayError(fmt::format("{}: error: no START record (an empty ticks.log?)", ticks.path));
  if (!input.ended) {
    problems.report(
        fmt::format("{}: error: no END record: the recording did not end cleanly (hilemu run was killed or "
                    "crashed; what its writer had not flushed, at most the last buffer, is lost){}",
                    ticks.path, options.lenient ? "" : "; --lenient replays what was recorded"));
    input.last_tick = previous_tick.value_or(0);
  }
  if (next_input < received.lines.size()) {
    const std::size_t extra = received.lines.size() - next_input;
    const std::string message =
        fmt::format("{}:{}: error: {} line{} of input.log that no R record of ticks.log applies", received.path,
                    received.lines[next_input].number, extra, extra == 1 ? "" : "s");
    if (input.ended) {
      problems.report(message);
    } else {
      input.warnings.push_back(message + " (received after the last recorded tick)");
    }
  }
  if (!input.ticks.empty() && input.ticks.back().tick > input.last_tick) {
    problems.report(fmt::format("{}: error: tick {} is after the END tick {}", ticks.path, input.ticks.back().tick,
                                input.last_tick));
  }
  return input;
}

ReplayInput read_plain_log(const fs::path& log, const dbc::Database& database, std::int64_t step_ns,
                           const ReplayReadOptions& options) {
  ReplayInput input;
  Problems problems(options.lenient, input.skipped);
  const TextLines file = read_text_lines(log);
  input.step_ns = step_ns;
  std::optional<std::int64_t> first_ns;
  std::int64_t previous_ns = 0;
  std::size_t previous_line = 0;
  std::uint64_t beyond_duration = 0;

  for (const TextLines::Line& line : file.lines) {
    ++input.lines_read;
    const std::string_view text = file.view(line);
    if (text.find_first_not_of(" \t") == std::string_view::npos) continue;
    std::optional<can::CandumpRecord> record = parse_input_line(file, line, problems);
    if (!record) continue;
    if (!record->timestamp) {
      problems.report(
          fmt::format("{}:1: error: no numeric timestamp '(seconds.microseconds)': replay needs "
                      "`candump -l` lines (or candump -ta)",
                      at(file, line)));
      continue;
    }
    if (!line.terminated) {
      input.warnings.push_back(
          fmt::format("{}: warning: the last line has no line end (the file may be truncated)", at(file, line)));
    }
    const std::int64_t stamp = to_nanoseconds(*record->timestamp);
    if (first_ns && stamp < previous_ns) {
      problems.report(fmt::format(
          "{}:2: error: timestamp {} is earlier than line {}'s {}: the log goes backwards in time", at(file, line),
          record->timestamp_text, previous_line, can::format_timestamp(from_nanoseconds(previous_ns))));
      continue;
    }
    if (record->error_frame) {
      ++input.error_frames;  // live, the bus turns these into events; the session never sees them
      continue;
    }
    const std::optional<can::Channel> channel = channel_of_interface(options.interfaces, record->interface);
    if (!channel) {
      problems.report(fmt::format("{}: error: interface '{}' is none of the buses' ({}): give --iface BUS=IFACE",
                                  at(file, line), record->interface, fmt::join(options.interfaces, ", ")));
      continue;
    }
    const Frame& frame = record->frame;
    if (!options.accept_invalid_frames) {
      const dbc::Message* message = database.find_message(frame);
      if (message == nullptr) {
        problems.report(
            fmt::format("{}: error: id {} is not in the database (give the DBC the log was made with, or "
                        "--accept-invalid-frames to feed it as a live bus would)",
                        at(file, line), hex_id(frame)));
        continue;
      }
      if (frame.remote || frame.length != message->length()) {
        problems.report(fmt::format("{}: error: {} ({}) has {} bytes, the database says {}{}", at(file, line),
                                    message->name(), hex_id(frame), frame.length, message->length(),
                                    frame.remote ? " (a remote request)" : ""));
        continue;
      }
    }
    if (!first_ns) {
      first_ns = stamp;
      input.start = *record->timestamp;
      input.interfaces = options.interfaces.size() > 1 ? options.interfaces : std::vector{record->interface};
    }
    previous_ns = stamp;
    previous_line = line.number;
    const std::int64_t since = stamp - *first_ns;
    const auto tick = static_cast<std::uint64_t>((since + step_ns - 1) / step_ns);
    if (options.tick_count && tick >= *options.tick_count) {
      ++beyond_duration;
      continue;
    }
    if (input.ticks.empty() || input.ticks.back().tick != tick) {
      ReplayTick entry;
      entry.tick = tick;
      entry.first_frame = static_cast<std::uint32_t>(input.frames.size());
      input.ticks.push_back(entry);
    }
    can::TimedFrame timed;
    timed.frame = frame;
    timed.channel = *channel;
    timed.timestamp_source = can::TimestampSource::log;
    timed.time = std::chrono::nanoseconds(stamp);
    input.frames.push_back(timed);
    ++input.ticks.back().frame_count;
  }
  if (!first_ns) throw ReplayError(fmt::format("{}: error: no frame to replay", file.path));
  if (options.tick_count) {
    input.last_tick = *options.tick_count == 0 ? 0 : *options.tick_count - 1;
  } else {
    input.last_tick = input.ticks.empty() ? 0 : input.ticks.back().tick;
  }
  if (beyond_duration != 0) {
    input.warnings.push_back(fmt::format("{}: {} frames after --duration not replayed", file.path, beyond_duration));
  }
  if (input.error_frames != 0) {
    input.warnings.push_back(fmt::format("{}: {} CAN error frames skipped (live, they are bus events, not inputs)",
                                         file.path, input.error_frames));
  }
  return input;
}

}  // namespace hilemu::hil
