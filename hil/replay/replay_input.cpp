#include "hil/replay/replay_input.hpp"

#include "can/frame_log_formats.hpp"
#include "can/interface_name.hpp"
#include "can/text_line_reader.hpp"

#include <cmath>
#include <fstream>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

// Stops at the first problem, or (lenient) collects them all.
class Problems {
 public:
  Problems(bool lenient, SkippedLines& skipped) : lenient_(lenient), skipped_(skipped) {}
  void report(std::string message) {
    if (!lenient_) throw ReplayError(message);
    skipped_.add(std::move(message));
  }

 private:
  bool lenient_;
  SkippedLines& skipped_;
};

// "file:line" or "file:line:column" of a ticks.log line.
std::string at(const std::string& path, const can::TextLineReader::Line& line, std::size_t column = 0) {
  return column == 0 ? fmt::format("{}:{}", path, line.number) : fmt::format("{}:{}:{}", path, line.number, column);
}

std::string hex_id(const Frame& frame) {
  return frame.extended ? fmt::format("0x{:08X}", frame.id) : fmt::format("0x{:03X}", frame.id);
}

// The input log of a recording (input.log, input.blf), read through the frame-log seam one frame at
// a time, as ticks.log's R records ask for them. Problems of a line come back as skipped records
// (the caller reports them).
class RecordedInputLog {
 public:
  RecordedInputLog(const fs::path& file, bool lenient) : path_(file.string()) {
    if (!fs::exists(file)) throw ReplayError(fmt::format("{}: error: no such file", path_));
    can::FrameLogReadOptions options;
    options.lenient = true;  // every bad line becomes a record; the caller decides (Problems)
    options.max_listed_problems = lenient ? options.max_listed_problems : 1;
    try {
      reader_ = can::open_frame_log_reader(file, std::move(options), recording_log_format_of(file));
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
  }

  // The next frame (or bad line); nullptr at the end.
  const can::FrameLogRecord* next() {
    while (read()) {
      if (record_.kind == can::FrameLogRecordKind::other) continue;
      ++records_read_;
      return &record_;
    }
    return nullptr;
  }
  // How many frames (or bad lines) are left, and the line of the first.
  std::pair<std::uint64_t, std::uint64_t> count_rest() {
    std::uint64_t count = 0;
    std::uint64_t first_line = 0;
    while (const can::FrameLogRecord* left = next()) {
      if (count++ == 0) first_line = left->location.line;
    }
    return {count, first_line};
  }
  std::string location(const can::FrameLogRecord& record) const { return can::format_location(path_, record.location); }
  std::uint64_t records_read() const noexcept { return records_read_; }
  const std::string& path() const noexcept { return path_; }

 private:
  bool read() {
    try {
      return reader_->next(record_);
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
  }

  std::string path_;
  std::unique_ptr<can::FrameLogReader> reader_;
  can::FrameLogRecord record_;
  std::uint64_t records_read_ = 0;
};

// Seconds of simulated time, as short as exact: 10000, 0.5, 100000000000.
std::string simulated_seconds(std::uint64_t ticks, std::int64_t step_ns) {
  return fmt::format("{}", static_cast<double>(ticks) * static_cast<double>(step_ns) / 1e9);
}

// "spans N s of simulated time, more than the limit of L s (--max-duration S to allow more)"
std::string beyond_limit(std::uint64_t tick, std::uint64_t max_ticks, std::int64_t step_ns) {
  return fmt::format("spans {} s of simulated time, more than the limit of {} s (--max-duration S to allow more)",
                     simulated_seconds(tick, step_ns), simulated_seconds(max_ticks, step_ns));
}

// "is at simulated time past 2262-04-11 ..." for a tick whose start + tick * step is out of range.
std::string past_time_range(const can::CandumpTimestamp& start, std::int64_t step_ns) {
  return fmt::format(
      "at a step of {} ns from the start {} is past {}.999999 s (2262-04-11, the end of 64-bit "
      "nanoseconds): its output stamps cannot be written",
      step_ns, can::format_timestamp(start), max_timestamp_seconds);
}

// The 1-based column of the tick of a ticks.log record (the field after the record's letter).
std::size_t tick_column(std::string_view text) {
  const std::size_t kind = text.find_first_not_of(" \t");
  const std::size_t gap = text.find_first_of(" \t", kind);
  const std::size_t field = gap == std::string_view::npos ? gap : text.find_first_not_of(" \t", gap);
  return field == std::string_view::npos ? 1 : field + 1;
}

}  // namespace

std::uint64_t max_ticks_of_seconds(double seconds, std::int64_t step_ns) {
  if (!std::isfinite(seconds) || seconds <= 0) {
    throw UsageError(fmt::format("--max-duration must be a positive number of seconds, not {}", seconds));
  }
  const double ticks = std::floor(seconds * 1e9 / static_cast<double>(step_ns));
  if (ticks >= 1.8e19) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(ticks);
}

std::uint64_t max_replay_ticks(const ReplayReadOptions& options, std::int64_t step_ns) {
  return options.max_ticks ? *options.max_ticks : max_ticks_of_seconds(default_max_replay_seconds, step_ns);
}

std::optional<can::Channel> channel_of_interface(std::span<const std::string> interfaces, std::string_view interface) {
  if (interfaces.size() <= 1) return can::Channel{0};
  for (std::size_t channel = 0; channel < interfaces.size(); ++channel) {
    if (interfaces[channel] == interface) return static_cast<can::Channel>(channel);
  }
  return std::nullopt;
}

ReplayInput read_recording_input(const fs::path& directory, const RecordingConfig& config,
                                 const ReplayReadOptions& options) {
  ReplayInput input;
  Problems problems(options.lenient, input.skipped);
  // ticks.log line by line, each at most max_ticks_log_line_bytes (a record is under 200 bytes): the
  // file is a record per tick that ran anything, hundreds of MB for hours, and is not held.
  const fs::path ticks_file = directory / recording_ticks_file;
  const std::string ticks_path = ticks_file.string();
  std::ifstream ticks_stream(ticks_file, std::ios::binary);
  if (!ticks_stream) {
    throw ReplayError(
        fmt::format("{}: error: {}", ticks_path, fs::exists(ticks_file) ? "cannot read the file" : "no such file"));
  }
  can::TextLineReader ticks(ticks_stream, max_ticks_log_line_bytes);
  const RecordingLogs* logs = find_recording_logs(config.log_format);
  if (logs == nullptr)
    throw ReplayError(fmt::format("{}: error: log format '{}' is none of {}",
                                  (directory / recording_config_file).string(), config.log_format,
                                  recording_log_format_names()));
  RecordedInputLog received(directory / logs->input, options.lenient);
  for (const RecordedBus& bus : config.buses) input.interfaces.push_back(bus.interface);
  input.step_ns = config.step_ns;
  const std::uint64_t max_ticks = max_replay_ticks(options, config.step_ns);
  input.ended = false;
  input.finish = false;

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

  can::TextLineReader::Line line;
  while (ticks.next(line)) {
    ++input.lines_read;
    if (line.too_long) {
      problems.report(fmt::format("{}: error: a line longer than {} bytes (a ticks.log record is under 200)",
                                  at(ticks_path, line, 1), max_ticks_log_line_bytes));
      continue;
    }
    const std::string_view text = line.text;
    if (text.find_first_not_of(" \t") == std::string_view::npos) continue;
    if (input.ended) {
      problems.report(fmt::format("{}: error: a record after END", at(ticks_path, line)));
      continue;
    }
    const TickRecordParse parsed = parse_tick_record(text);
    if (!parsed.record) {
      const std::string truncated = line.terminated ? "" : "truncated last line (no line end): ";
      problems.report(fmt::format("{}: error: {}{}", at(ticks_path, line, parsed.column), truncated, parsed.error));
      continue;
    }
    const TickRecord& record = *parsed.record;
    if (!started) {
      if (record.kind != TickRecordKind::start) {
        throw ReplayError(fmt::format("{}: error: ticks.log must start with its START record", at(ticks_path, line)));
      }
      if (record.step_ns != config.step_ns) {
        throw ReplayError(fmt::format("{}: error: step {} ns, but config.toml says options.step_ns = {}",
                                      at(ticks_path, line), record.step_ns, config.step_ns));
      }
      input.start = record.start;
      started = true;
      continue;
    }
    if (record.kind == TickRecordKind::start) {
      problems.report(fmt::format("{}: error: a second START record", at(ticks_path, line)));
      continue;
    }
    if (previous_tick && record.tick < *previous_tick) {
      problems.report(fmt::format("{}: error: tick {} after tick {}: ticks.log goes backwards", at(ticks_path, line),
                                  record.tick, *previous_tick));
      continue;
    }
    if (record.tick > max_ticks) {
      problems.report(fmt::format("{}: error: tick {} {}", at(ticks_path, line, tick_column(text)), record.tick,
                                  beyond_limit(record.tick, max_ticks, config.step_ns)));
      continue;
    }
    if (!simulated_time_ns(input.start, config.step_ns, record.tick)) {
      problems.report(fmt::format("{}: error: tick {} {}", at(ticks_path, line, tick_column(text)), record.tick,
                                  past_time_range(input.start, config.step_ns)));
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
            at(ticks_path, line), record.count, record.frames, record.tick,
            options.lenient ? "" : "; --lenient replays it anyway, without them"));
        break;
      case TickRecordKind::skipped: {
        if (record.count > record.tick ||
            (!input.ticks.empty() && input.ticks.back().tick >= record.tick - record.count &&
             input.ticks.back().tick != record.tick)) {
          problems.report(fmt::format("{}: error: {} skipped ticks before tick {} overlap ticks that ran",
                                      at(ticks_path, line), record.count, record.tick));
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
          const can::FrameLogRecord* frame = received.next();
          if (frame == nullptr) {
            problems.report(fmt::format(
                "{}: error: {} ends after {} {}, but this record applies {} more "
                "({} truncated?)",
                at(ticks_path, line), logs->input, received.records_read(),
                logs->format == candump_recording_logs.format ? "lines" : "frames", record.count - count, logs->input));
            break;
          }
          ++input.lines_read;
          if (frame->kind == can::FrameLogRecordKind::skipped) {
            problems.report(fmt::format("{}: error: {}", received.location(*frame), frame->problem));
            continue;
          }
          const std::optional<can::Channel> channel = channel_of_interface(input.interfaces, frame->entry.channel_name);
          if (!channel) {
            problems.report(fmt::format("{}: error: interface '{}' is none of the recording's buses ({})",
                                        received.location(*frame), frame->entry.channel_name,
                                        fmt::join(input.interfaces, ", ")));
            continue;
          }
          can::TimedFrame timed;
          timed.frame = frame->entry.timed_frame.frame;
          timed.channel = *channel;
          timed.timestamp_source = can::TimestampSource::log;
          if (frame->entry.time_known) timed.time = frame->entry.timed_frame.time;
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
  if (ticks_stream.bad()) throw ReplayError(fmt::format("{}: error: cannot read the file further", ticks_path));
  if (!started) throw ReplayError(fmt::format("{}: error: no START record (an empty ticks.log?)", ticks_path));
  if (!input.ended) {
    problems.report(
        fmt::format("{}: error: no END record: the recording did not end cleanly (hilemu run was killed or "
                    "crashed; what its writer had not flushed, at most the last buffer, is lost){}",
                    ticks_path, options.lenient ? "" : "; --lenient replays what was recorded"));
    input.last_tick = previous_tick.value_or(0);
  }
  if (const auto [extra, first_line] = received.count_rest(); extra != 0) {
    const std::string message =
        first_line != 0 ? fmt::format("{}:{}: error: {} line{} of {} that no R record of ticks.log applies",
                                      received.path(), first_line, extra, extra == 1 ? "" : "s", logs->input)
                        : fmt::format("{}: error: {} frame{} of {} that no R record of ticks.log applies",
                                      received.path(), extra, extra == 1 ? "" : "s", logs->input);
    if (input.ended) {
      problems.report(message);
    } else {
      input.warnings.push_back(message + " (received after the last recorded tick)");
    }
  }
  if (!input.ticks.empty() && input.ticks.back().tick > input.last_tick) {
    problems.report(fmt::format("{}: error: tick {} is after the END tick {}", ticks_path, input.ticks.back().tick,
                                input.last_tick));
  }
  return input;
}

ReplayInput read_plain_log(const fs::path& log, const dbc::Database& database, std::int64_t step_ns,
                           const ReplayReadOptions& options) {
  ReplayInput input;
  Problems problems(options.lenient, input.skipped);
  const std::string path = log.string();
  if (!fs::exists(log)) throw ReplayError(fmt::format("{}: error: no such file", path));
  input.step_ns = step_ns;
  const std::uint64_t max_ticks = max_replay_ticks(options, step_ns);
  if (options.tick_count && *options.tick_count > 0 && *options.tick_count - 1 > max_ticks) {
    throw UsageError(
        fmt::format("--duration: {} s of simulated time, more than the limit of {} s (--max-duration S "
                    "to allow more)",
                    simulated_seconds(*options.tick_count, step_ns), simulated_seconds(max_ticks, step_ns)));
  }
  std::optional<std::int64_t> first_ns;
  std::int64_t previous_ns = 0;
  std::uint64_t previous_line = 0;
  std::uint64_t first_line = 0;
  std::uint64_t beyond_duration = 0;

  // Any format of the frame-log seam (chosen by content, then extension); its own problems (a bad
  // line) come back located, or, when lenient, as skipped records with the reason.
  can::FrameLogReadOptions read_options;
  read_options.lenient = options.lenient;
  std::unique_ptr<can::FrameLogReader> reader;
  try {
    reader = can::open_frame_log_reader(log, std::move(read_options));
  } catch (const can::FrameLogError& error) {
    throw ReplayError(error.what());
  }
  can::FrameLogRecord record;
  const auto here = [&path](const can::FrameLogRecord& at) {
    return can::format_location(path, {.line = at.location.line, .byte_offset = at.location.byte_offset});
  };
  for (;;) {
    try {
      if (!reader->next(record)) break;
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
    ++input.lines_read;
    if (record.kind == can::FrameLogRecordKind::skipped) {
      input.skipped.add(fmt::format("{}: error: {}", can::format_location(path, record.location), record.problem));
      continue;
    }
    if (record.kind != can::FrameLogRecordKind::frame) continue;
    const can::FrameLogEntry& entry = record.entry;
    if (!entry.time_known) {
      problems.report(
          fmt::format("{}:1: error: no numeric timestamp '(seconds.microseconds)': replay needs "
                      "`candump -l` lines (or candump -ta)",
                      here(record)));
      continue;
    }
    if (record.unterminated) {
      input.warnings.push_back(
          fmt::format("{}: warning: the last line has no line end (the file may be truncated)", here(record)));
    }
    const std::int64_t stamp = entry.timed_frame.time.count();
    if (first_ns && stamp < previous_ns) {
      problems.report(
          fmt::format("{}:2: error: timestamp {} is earlier than line {}'s {}: the log goes backwards in time",
                      here(record), can::format_timestamp(from_nanoseconds(stamp)), previous_line,
                      can::format_timestamp(from_nanoseconds(previous_ns))));
      continue;
    }
    if (entry.timed_frame.error_frame) {
      ++input.error_frames;  // live, the bus turns these into events; the session never sees them
      continue;
    }
    // The interface names the output lines too (one bus): it must be one, as in a recording's config,
    // and one a candump line can carry (the kernel allows '#' and a leading '(', candump -l does not).
    if (const std::optional<std::string> problem = can::interface_name_problem(entry.channel_name)) {
      problems.report(fmt::format("{}: error: interface '{}' {}: not a CAN interface name", here(record),
                                  entry.channel_name, *problem));
      continue;
    }
    if (entry.channel_name.find('#') != std::string::npos || entry.channel_name.front() == '(') {
      problems.report(
          fmt::format("{}: error: interface '{}' has a '#' or starts with '(': an output line (candump "
                      "-l) cannot name it",
                      here(record), entry.channel_name));
      continue;
    }
    const std::optional<can::Channel> channel = channel_of_interface(options.interfaces, entry.channel_name);
    if (!channel) {
      problems.report(fmt::format("{}: error: interface '{}' is none of the buses' ({}): give --iface BUS=IFACE",
                                  here(record), entry.channel_name, fmt::join(options.interfaces, ", ")));
      continue;
    }
    const Frame& frame = entry.timed_frame.frame;
    if (!options.accept_invalid_frames) {
      const dbc::Message* message = database.find_message(frame);
      if (message == nullptr) {
        problems.report(
            fmt::format("{}: error: id {} is not in the database (give the DBC the log was made with, or "
                        "--accept-invalid-frames to feed it as a live bus would)",
                        here(record), hex_id(frame)));
        continue;
      }
      if (frame.remote || frame.length != message->length()) {
        problems.report(fmt::format("{}: error: {} ({}) has {} bytes, the database says {}{}", here(record),
                                    message->name(), hex_id(frame), frame.length, message->length(),
                                    frame.remote ? " (a remote request)" : ""));
        continue;
      }
    }
    if (!first_ns) {
      first_line = record.location.line;
      first_ns = stamp;
      input.start = from_nanoseconds(stamp);
      input.interfaces = options.interfaces.size() > 1 ? options.interfaces : std::vector{entry.channel_name};
    }
    const std::int64_t since = stamp - *first_ns;
    // ceil(since / step), without the sum since + step - 1 (which could overflow)
    const auto tick = static_cast<std::uint64_t>(since / step_ns + (since % step_ns != 0 ? 1 : 0));
    if (options.tick_count && tick >= *options.tick_count) {
      previous_ns = stamp;
      previous_line = record.location.line;
      ++beyond_duration;
      continue;
    }
    if (tick > max_ticks) {
      problems.report(fmt::format("{}:2: error: this frame is at tick {}: the log (from line {}) {}", here(record),
                                  tick, first_line, beyond_limit(tick, max_ticks, step_ns)));
      continue;
    }
    previous_ns = stamp;
    previous_line = record.location.line;
    if (input.ticks.empty() || input.ticks.back().tick != tick) {
      ReplayTick tick_entry;
      tick_entry.tick = tick;
      tick_entry.first_frame = static_cast<std::uint32_t>(input.frames.size());
      input.ticks.push_back(tick_entry);
    }
    can::TimedFrame timed;
    timed.frame = frame;
    timed.channel = *channel;
    timed.timestamp_source = can::TimestampSource::log;
    timed.time = std::chrono::nanoseconds(stamp);
    input.frames.push_back(timed);
    ++input.ticks.back().frame_count;
  }
  if (!first_ns) {
    // A log of error frames only (ids with CAN_ERR_FLAG, candump's 2000xxxx) says so: they are bus
    // events, not inputs, and a user who logged with the flag set by mistake must see why.
    const std::string why =
        input.error_frames == 0
            ? std::string()
            : fmt::format(
                  ": its {} frames are all CAN error frames (id with CAN_ERR_FLAG 0x20000000), which are bus "
                  "events, never inputs of the session",
                  input.error_frames);
    throw ReplayError(fmt::format("{}: error: no frame to replay{}", path, why));
  }
  if (options.tick_count) {
    input.last_tick = *options.tick_count == 0 ? 0 : *options.tick_count - 1;
  } else {
    input.last_tick = input.ticks.empty() ? 0 : input.ticks.back().tick;
  }
  if (!simulated_time_ns(input.start, step_ns, input.last_tick)) {
    // Every output stamp is start + tick * step: the last one must still be a time stamp.
    throw ReplayError(fmt::format("{}:{}: error: the replay's last tick {} {}{}", path, first_line, input.last_tick,
                                  past_time_range(input.start, step_ns), options.tick_count ? " (--duration)" : ""));
  }
  if (beyond_duration != 0) {
    input.warnings.push_back(fmt::format("{}: {} frames after --duration not replayed", path, beyond_duration));
  }
  if (input.error_frames != 0) {
    input.warnings.push_back(fmt::format("{}: {} CAN error frames skipped (live, they are bus events, not inputs)",
                                         path, input.error_frames));
  }
  return input;
}

}  // namespace hilemu::hil
