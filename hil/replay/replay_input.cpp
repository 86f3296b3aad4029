#include "hil/replay/replay_input.hpp"

#include "can/candump_log.hpp"
#include "can/frame_log_formats.hpp"
#include "can/interface_name.hpp"
#include "can/text_line_reader.hpp"
#include "can/time_ordered_frames.hpp"
#include "common/fnv1a_hash.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <utility>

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

// A duration in seconds, as short as exact to the nanosecond: 1, 0.5, 0.084145069.
std::string seconds_text(std::chrono::nanoseconds duration) {
  return fmt::format("{}", static_cast<double>(duration.count()) / 1e9);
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

// The most ticks and frames of a block: the unit the first pass fingerprints and the walk reads
// ahead and checks before it applies any of it.
constexpr std::size_t block_max_ticks = 1024;
constexpr std::size_t block_max_frames = 4096;

// The fingerprint of a tick as the session gets it: every field of every frame that reaches it.
void add_to(Fnv1aHash& hash, const ReplayTick& entry) {
  hash.add(entry.tick);
  hash.add(entry.skipped_before);
  hash.add(entry.timing ? 1U : 0U);
  if (entry.timing) {
    hash.add(std::bit_cast<std::uint64_t>(entry.timing->wakeup_latency_p99));
    hash.add(std::bit_cast<std::uint64_t>(entry.timing->wakeup_latency_max));
    hash.add(entry.timing->overruns);
    hash.add(entry.timing->skipped_ticks);
  }
  hash.add(entry.frames.size());
  for (const can::TimedFrame& timed : entry.frames) {
    const Frame& frame = timed.frame;
    hash.add(static_cast<std::uint64_t>(timed.time.count()));
    hash.add(frame.id);
    hash.add(std::uint64_t{timed.channel} | std::uint64_t{frame.length} << 16 | std::uint64_t{frame.extended} << 24 |
             std::uint64_t{frame.fd} << 25 | std::uint64_t{frame.bitrate_switch} << 26 |
             std::uint64_t{frame.remote} << 27 | std::uint64_t{timed.error_state_indicator} << 28 |
             std::uint64_t{timed.error_frame} << 29 | std::uint64_t(timed.timestamp_source) << 32 |
             std::uint64_t(timed.origin) << 40 | std::uint64_t(timed.direction) << 48);
    for (std::size_t index = 0; index < frame.length; ++index) hash.add_byte(frame.data[index]);
  }
}

// A block of ticks being read: closed after the tick that fills it.
struct Block {
  Fnv1aHash hash;
  std::size_t ticks = 0;
  std::size_t frames = 0;
  void add(const ReplayTick& entry) {
    add_to(hash, entry);
    ++ticks;
    frames += entry.frames.size();
  }
  bool full() const noexcept { return ticks >= block_max_ticks || frames >= block_max_frames; }
};

// The entries a pass has built and not handed out: the open one, whose tick later records may still
// add to, and, once a record of a later tick has come, that one's too (the first is then complete).
class OpenTicks {
 public:
  // The entry of `tick`: the open one if it is of that tick, else a new one (closing the open one).
  ReplayTick& of(std::uint64_t tick) {
    if (count_ != 0 && slots_[count_ - 1].tick == tick) return slots_[count_ - 1];
    ReplayTick& entry = slots_[count_++];
    entry.tick = tick;
    entry.skipped_before = 0;
    entry.timing.reset();
    entry.frames.clear();
    last_opened_ = tick;
    return entry;
  }
  const ReplayTick* open() const noexcept { return count_ == 0 ? nullptr : &slots_[count_ - 1]; }
  std::optional<std::uint64_t> last_opened() const noexcept { return last_opened_; }
  void end() noexcept { ended_ = true; }  // no record follows: the open entry is complete
  bool ended() const noexcept { return ended_; }
  bool complete() const noexcept { return count_ == 2 || (ended_ && count_ == 1); }
  void take(ReplayTick& out) {  // the complete one
    std::swap(out, slots_[0]);
    if (--count_ == 1) std::swap(slots_[0], slots_[1]);
  }

 private:
  std::array<ReplayTick, 2> slots_;
  std::size_t count_ = 0;
  std::optional<std::uint64_t> last_opened_;
  bool ended_ = false;
};

// A pass over a file: records read until a tick is complete.
class TickPass {
 public:
  virtual ~TickPass() = default;
  bool next(ReplayTick& out) {
    while (!ticks_.complete()) {
      if (ticks_.ended()) return false;
      if (!read_record()) {
        finish();
        ticks_.end();
      }
    }
    ticks_.take(out);
    return true;
  }

 protected:
  virtual bool read_record() = 0;  // one record (line, frame); false at the end of the file
  virtual void finish() = 0;       // after the last record: what must hold of the whole
  OpenTicks ticks_;
};

// One pass over a recording: the ticks of ticks.log with the frames its R records take from
// input.log, in order. The summary (where the run ends, warnings, skipped lines) is written into
// `summary` as the pass goes and is complete when next() has returned false.
class RecordingPass final : public TickPass {
 public:
  RecordingPass(const fs::path& directory, const RecordingConfig& config, const ReplayReadOptions& options,
                ReplayInput& summary)
      : summary_(summary),
        options_(options),
        problems_(options.lenient, summary.skipped),
        ticks_path_((directory / recording_ticks_file).string()),
        ticks_stream_(directory / recording_ticks_file, std::ios::binary),
        ticks_log_(ticks_stream_, max_ticks_log_line_bytes),
        step_ns_(config.step_ns),
        max_ticks_(max_replay_ticks(options, config.step_ns)) {
    // ticks.log line by line, each at most max_ticks_log_line_bytes (a record is under 200 bytes): the
    // file is a record per tick that ran anything, hundreds of MB for hours, and is not held.
    if (!ticks_stream_) {
      throw ReplayError(
          fmt::format("{}: error: {}", ticks_path_,
                      fs::exists(directory / recording_ticks_file) ? "cannot read the file" : "no such file"));
    }
    logs_ = find_recording_logs(config.log_format);
    if (logs_ == nullptr)
      throw ReplayError(fmt::format("{}: error: log format '{}' is none of {}",
                                    (directory / recording_config_file).string(), config.log_format,
                                    recording_log_format_names()));
    received_.emplace(directory / logs_->input, options.lenient);
    for (const RecordedBus& bus : config.buses) summary_.interfaces.push_back(bus.interface);
    summary_.step_ns = config.step_ns;
    summary_.ended = false;
    summary_.finish = false;
  }

 private:
  // One line of ticks.log.
  bool read_record() override {
    can::TextLineReader::Line line;
    if (!ticks_log_.next(line)) return false;
    ++summary_.lines_read;
    if (line.too_long) {
      problems_.report(fmt::format("{}: error: a line longer than {} bytes (a ticks.log record is under 200)",
                                   at(ticks_path_, line, 1), max_ticks_log_line_bytes));
      return true;
    }
    const std::string_view text = line.text;
    if (text.find_first_not_of(" \t") == std::string_view::npos) return true;
    if (summary_.ended) {
      problems_.report(fmt::format("{}: error: a record after END", at(ticks_path_, line)));
      return true;
    }
    const TickRecordParse parsed = parse_tick_record(text);
    if (!parsed.record) {
      const std::string truncated = line.terminated ? "" : "truncated last line (no line end): ";
      problems_.report(fmt::format("{}: error: {}{}", at(ticks_path_, line, parsed.column), truncated, parsed.error));
      return true;
    }
    const TickRecord& record = *parsed.record;
    if (!started_) {
      if (record.kind != TickRecordKind::start) {
        throw ReplayError(fmt::format("{}: error: ticks.log must start with its START record", at(ticks_path_, line)));
      }
      if (record.step_ns != step_ns_) {
        throw ReplayError(fmt::format("{}: error: step {} ns, but config.toml says options.step_ns = {}",
                                      at(ticks_path_, line), record.step_ns, step_ns_));
      }
      summary_.start = record.start;
      started_ = true;
      return true;
    }
    if (record.kind == TickRecordKind::start) {
      problems_.report(fmt::format("{}: error: a second START record", at(ticks_path_, line)));
      return true;
    }
    if (previous_tick_ && record.tick < *previous_tick_) {
      problems_.report(fmt::format("{}: error: tick {} after tick {}: ticks.log goes backwards", at(ticks_path_, line),
                                   record.tick, *previous_tick_));
      return true;
    }
    if (record.tick > max_ticks_) {
      problems_.report(fmt::format("{}: error: tick {} {}", at(ticks_path_, line, tick_column(text)), record.tick,
                                   beyond_limit(record.tick, max_ticks_, step_ns_)));
      return true;
    }
    if (!simulated_time_ns(summary_.start, step_ns_, record.tick)) {
      problems_.report(fmt::format("{}: error: tick {} {}", at(ticks_path_, line, tick_column(text)), record.tick,
                                   past_time_range(summary_.start, step_ns_)));
      return true;
    }
    previous_tick_ = record.tick;
    switch (record.kind) {
      case TickRecordKind::start:
        break;
      case TickRecordKind::dropped:
        problems_.report(fmt::format(
            "{}: error: the recorder dropped {} ticks ({} frames) before tick {} (its buffer was full): this recording "
            "cannot be replayed exactly{}",
            at(ticks_path_, line), record.count, record.frames, record.tick,
            options_.lenient ? "" : "; --lenient replays it anyway, without them"));
        break;
      case TickRecordKind::skipped:
        if (record.count > record.tick ||
            (ticks_.last_opened() && *ticks_.last_opened() >= record.tick - record.count &&
             *ticks_.last_opened() != record.tick)) {
          problems_.report(fmt::format("{}: error: {} skipped ticks before tick {} overlap ticks that ran",
                                       at(ticks_path_, line), record.count, record.tick));
          break;
        }
        ticks_.of(record.tick).skipped_before = record.count;
        break;
      case TickRecordKind::timing:
        ticks_.of(record.tick).timing = record.timing;
        break;
      case TickRecordKind::received:
        receive(record, line);
        break;
      case TickRecordKind::end:
        summary_.ended = true;
        summary_.finish = true;
        summary_.finish_frames = record.count;
        summary_.last_tick = record.tick;
        break;
    }
    return true;
  }

  // An R record: its frames out of input.log.
  void receive(const TickRecord& record, const can::TextLineReader::Line& line) {
    ReplayTick& entry = ticks_.of(record.tick);
    if (record.count >
        max_replay_frames_per_tick - entry.frames.size()) {  // no overflow: the size is at most the limit
      // The frames are passed over in input.log, so that the next record takes its own.
      problems_.report(fmt::format(
          "{}: error: tick {} applies {} frames{}, more than the {} a replay takes in one tick (the live loop "
          "drains at most 4096)",
          at(ticks_path_, line), record.tick, record.count,
          entry.frames.empty() ? "" : fmt::format(" after the {} of its earlier records", entry.frames.size()),
          max_replay_frames_per_tick));
      for (std::uint64_t count = 0; count < record.count && received_->next() != nullptr; ++count) {
        ++summary_.lines_read;
      }
      return;
    }
    for (std::uint64_t count = 0; count < record.count; ++count) {
      const can::FrameLogRecord* frame = received_->next();
      if (frame == nullptr) {
        problems_.report(fmt::format("{}: error: {} ends after {} {}, but this record applies {} more ({} truncated?)",
                                     at(ticks_path_, line), logs_->input, received_->records_read(),
                                     logs_->format == candump_recording_logs.format ? "lines" : "frames",
                                     record.count - count, logs_->input));
        break;
      }
      ++summary_.lines_read;
      if (frame->kind == can::FrameLogRecordKind::skipped) {
        problems_.report(fmt::format("{}: error: {}", received_->location(*frame), frame->problem));
        continue;
      }
      const std::optional<can::Channel> channel = channel_of_interface(summary_.interfaces, frame->entry.channel_name);
      if (!channel) {
        problems_.report(fmt::format("{}: error: interface '{}' is none of the recording's buses ({})",
                                     received_->location(*frame), frame->entry.channel_name,
                                     fmt::join(summary_.interfaces, ", ")));
        continue;
      }
      can::TimedFrame& timed = entry.frames.emplace_back();
      timed.frame = frame->entry.timed_frame.frame;
      timed.channel = *channel;
      timed.timestamp_source = can::TimestampSource::log;
      if (frame->entry.time_known) timed.time = frame->entry.timed_frame.time;
    }
  }

  void finish() override {
    if (ticks_stream_.bad()) throw ReplayError(fmt::format("{}: error: cannot read the file further", ticks_path_));
    if (!started_) throw ReplayError(fmt::format("{}: error: no START record (an empty ticks.log?)", ticks_path_));
    if (!summary_.ended) {
      problems_.report(
          fmt::format("{}: error: no END record: the recording did not end cleanly (hilemu run was killed or "
                      "crashed; what its writer had not flushed, at most the last buffer, is lost){}",
                      ticks_path_, options_.lenient ? "" : "; --lenient replays what was recorded"));
      summary_.last_tick = previous_tick_.value_or(0);
    }
    if (const auto [extra, first_line] = received_->count_rest(); extra != 0) {
      const std::string message =
          first_line != 0 ? fmt::format("{}:{}: error: {} line{} of {} that no R record of ticks.log applies",
                                        received_->path(), first_line, extra, extra == 1 ? "" : "s", logs_->input)
                          : fmt::format("{}: error: {} frame{} of {} that no R record of ticks.log applies",
                                        received_->path(), extra, extra == 1 ? "" : "s", logs_->input);
      if (summary_.ended) {
        problems_.report(message);
      } else {
        summary_.warnings.push_back(message + " (received after the last recorded tick)");
      }
    }
    if (ticks_.last_opened() && *ticks_.last_opened() > summary_.last_tick) {
      problems_.report(fmt::format("{}: error: tick {} is after the END tick {}", ticks_path_, *ticks_.last_opened(),
                                   summary_.last_tick));
    }
  }

  ReplayInput& summary_;
  const ReplayReadOptions& options_;
  Problems problems_;
  std::string ticks_path_;
  std::ifstream ticks_stream_;
  can::TextLineReader ticks_log_;
  std::int64_t step_ns_;
  std::uint64_t max_ticks_;
  const RecordingLogs* logs_ = nullptr;
  std::optional<RecordedInputLog> received_;
  bool started_ = false;
  std::optional<std::uint64_t> previous_tick_;
};

// One pass over a plain log of input frames (any format of the frame-log seam): each frame in the
// tick of its time stamp, in order. The summary as for RecordingPass.
class PlainLogPass final : public TickPass {
 public:
  PlainLogPass(const fs::path& log, const dbc::Database& database, std::int64_t step_ns,
               const ReplayReadOptions& options, ReplayInput& summary)
      : summary_(summary),
        database_(database),
        options_(options),
        problems_(options.lenient, summary.skipped),
        path_(log.string()),
        step_ns_(step_ns),
        max_ticks_(max_replay_ticks(options, step_ns)) {
    if (!fs::exists(log)) throw ReplayError(fmt::format("{}: error: no such file", path_));
    summary_.step_ns = step_ns;
    if (options.tick_count && *options.tick_count > 0 && *options.tick_count - 1 > max_ticks_) {
      throw UsageError(
          fmt::format("--duration: {} s of simulated time, more than the limit of {} s (--max-duration S "
                      "to allow more)",
                      simulated_seconds(*options.tick_count, step_ns), simulated_seconds(max_ticks_, step_ns)));
    }
    // Any format of the frame-log seam (chosen by content, then extension); its own problems (a bad
    // line) come back located, or, when lenient, as skipped records with the reason.
    can::FrameLogReadOptions read_options;
    read_options.lenient = options.lenient;
    try {
      reader_ = can::open_frame_log_reader(log, std::move(read_options));
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
    stamp_column_ = reader_->format_name() == can::candump_frame_log_format().name ? 2 : 0;
    ordered_.emplace(*reader_, options.reorder_window);
  }

 private:
  std::string here(const can::FrameLogRecord& record) const { return where(record.location); }
  std::string first_of_log() const {
    return first_location_.line != 0 ? fmt::format("line {}", first_location_.line)
                                     : fmt::format("byte offset {}", first_location_.byte_offset);
  }
  // The record's time stamp: "in.log:12:2" (candump -l: after the '('), "in.asc:12", "in.blf: byte offset 144".
  std::string stamp_of(const can::FrameLogRecord& record) const {
    return can::format_location(path_, {.line = record.location.line,
                                        .column = record.location.line == 0 ? 0 : stamp_column_,
                                        .byte_offset = record.location.byte_offset});
  }
  std::string where(const can::FrameLogLocation& location) const {
    return can::format_location(path_, {.line = location.line, .byte_offset = location.byte_offset});
  }

  // One record of the log.
  bool read_record() override {
    std::optional<can::TimeOrderedFrames::Late> late;
    try {
      if (!ordered_->next(record_, late)) return false;
    } catch (const can::FrameLogError& error) {
      throw ReplayError(error.what());
    }
    ++summary_.lines_read;
    if (record_.kind == can::FrameLogRecordKind::skipped) {
      summary_.skipped.add(
          fmt::format("{}: error: {}", can::format_location(path_, record_.location), record_.problem));
      return true;
    }
    if (record_.kind != can::FrameLogRecordKind::frame) return true;
    const can::FrameLogEntry& entry = record_.entry;
    if (!entry.time_known) {
      problems_.report(
          fmt::format("{}:1: error: no numeric timestamp '(seconds.microseconds)': replay needs "
                      "`candump -l` lines (or candump -ta)",
                      here(record_)));
      return true;
    }
    if (record_.unterminated) {
      summary_.warnings.push_back(
          fmt::format("{}: warning: the last line has no line end (the file may be truncated)", here(record_)));
    }
    const std::int64_t stamp = entry.timed_frame.time.count();
    if (late) {
      const std::chrono::nanoseconds earlier = late->applied_time - entry.timed_frame.time;
      problems_.report(fmt::format(
          "{}: error: timestamp {} is {} s earlier than {} of a frame before it, already applied ({}): the log "
          "goes back in time further than the reorder window of {} s (--reorder-window S puts frames up to S "
          "seconds out of order back in order)",
          stamp_of(record_), can::format_timestamp(from_nanoseconds(stamp)), seconds_text(earlier),
          can::format_timestamp(from_nanoseconds(late->applied_time.count())), where(late->applied_location),
          seconds_text(options_.reorder_window)));
      return true;
    }
    if (entry.timed_frame.error_frame) {
      ++summary_.error_frames;  // live, the bus turns these into events; the session never sees them
      return true;
    }
    // The interface names the output lines too (one bus): it must be one, as in a recording's config,
    // and one a candump line can carry (the kernel allows '#' and a leading '(', candump -l does not).
    if (const std::optional<std::string> problem = can::interface_name_problem(entry.channel_name)) {
      problems_.report(fmt::format("{}: error: interface '{}' {}: not a CAN interface name", here(record_),
                                   entry.channel_name, *problem));
      return true;
    }
    if (entry.channel_name.find('#') != std::string::npos || entry.channel_name.front() == '(') {
      problems_.report(
          fmt::format("{}: error: interface '{}' has a '#' or starts with '(': an output line (candump "
                      "-l) cannot name it",
                      here(record_), entry.channel_name));
      return true;
    }
    const std::optional<can::Channel> channel = channel_of_interface(options_.interfaces, entry.channel_name);
    if (!channel) {
      problems_.report(fmt::format("{}: error: interface '{}' is none of the buses' ({}): give --iface BUS=IFACE",
                                   here(record_), entry.channel_name, fmt::join(options_.interfaces, ", ")));
      return true;
    }
    const Frame& frame = entry.timed_frame.frame;
    if (!options_.accept_invalid_frames) {
      const dbc::Message* message = database_.find_message(frame);
      if (message == nullptr) {
        problems_.report(
            fmt::format("{}: error: id {} is not in the database (give the DBC the log was made with, or "
                        "--accept-invalid-frames to feed it as a live bus would)",
                        here(record_), hex_id(frame)));
        return true;
      }
      if (frame.remote || frame.length != message->length()) {
        problems_.report(fmt::format("{}: error: {} ({}) has {} bytes, the database says {}{}", here(record_),
                                     message->name(), hex_id(frame), frame.length, message->length(),
                                     frame.remote ? " (a remote request)" : ""));
        return true;
      }
    }
    if (!first_ns_) {
      first_location_ = record_.location;
      first_ns_ = stamp;
      summary_.start = from_nanoseconds(stamp);
      summary_.interfaces = options_.interfaces.size() > 1 ? options_.interfaces : std::vector{entry.channel_name};
    }
    const std::int64_t since = stamp - *first_ns_;
    // ceil(since / step), without the sum since + step - 1 (which could overflow)
    const auto tick = static_cast<std::uint64_t>(since / step_ns_ + (since % step_ns_ != 0 ? 1 : 0));
    if (options_.tick_count && tick >= *options_.tick_count) {
      ++beyond_duration_;
      return true;
    }
    if (tick > max_ticks_) {
      problems_.report(fmt::format("{}: error: this frame is at tick {}: the log (from {}) {}", stamp_of(record_), tick,
                                   first_of_log(), beyond_limit(tick, max_ticks_, step_ns_)));
      return true;
    }
    const ReplayTick* open = ticks_.open();
    if (open != nullptr && open->tick == tick && open->frames.size() >= max_replay_frames_per_tick) {
      problems_.report(fmt::format(
          "{}: error: more than {} frames stamped within tick {} ({} ns): more than a replay applies in one "
          "tick (the live loop drains at most 4096; a log without real time stamps?)",
          stamp_of(record_), max_replay_frames_per_tick, tick, step_ns_));
      return true;
    }
    can::TimedFrame& timed = ticks_.of(tick).frames.emplace_back();
    timed.frame = frame;
    timed.channel = *channel;
    timed.timestamp_source = can::TimestampSource::log;
    timed.time = std::chrono::nanoseconds(stamp);
    return true;
  }

  void finish() override {
    if (!first_ns_) {
      // A log of error frames only (ids with CAN_ERR_FLAG, candump's 2000xxxx) says so: they are bus
      // events, not inputs, and a user who logged with the flag set by mistake must see why.
      const std::string why =
          summary_.error_frames == 0
              ? std::string()
              : fmt::format(
                    ": its {} frames are all CAN error frames (id with CAN_ERR_FLAG 0x20000000), which are bus "
                    "events, never inputs of the session",
                    summary_.error_frames);
      throw ReplayError(fmt::format("{}: error: no frame to replay{}", path_, why));
    }
    if (options_.tick_count) {
      summary_.last_tick = *options_.tick_count == 0 ? 0 : *options_.tick_count - 1;
    } else {
      summary_.last_tick = ticks_.last_opened().value_or(0);
    }
    if (!simulated_time_ns(summary_.start, step_ns_, summary_.last_tick)) {
      // Every output stamp is start + tick * step: the last one must still be a time stamp.
      throw ReplayError(fmt::format("{}: error: the replay's last tick {} {}{}", where(first_location_),
                                    summary_.last_tick, past_time_range(summary_.start, step_ns_),
                                    options_.tick_count ? " (--duration)" : ""));
    }
    if (beyond_duration_ != 0) {
      summary_.warnings.push_back(fmt::format("{}: {} frames after --duration not replayed", path_, beyond_duration_));
    }
    if (summary_.error_frames != 0) {
      summary_.warnings.push_back(fmt::format("{}: {} CAN error frames skipped (live, they are bus events, not inputs)",
                                              path_, summary_.error_frames));
    }
    if (ordered_->reordered() != 0) {
      summary_.warnings.push_back(fmt::format(
          "{}: {} frames are stamped earlier than a frame before them (by at most {} s; a log of several buses "
          "written as they came?): applied in time order",
          path_, ordered_->reordered(), seconds_text(ordered_->most_reordered())));
    }
  }

  ReplayInput& summary_;
  const dbc::Database& database_;
  const ReplayReadOptions& options_;
  Problems problems_;
  std::string path_;
  std::int64_t step_ns_;
  std::uint64_t max_ticks_;
  std::unique_ptr<can::FrameLogReader> reader_;
  can::FrameLogRecord record_;
  std::optional<can::TimeOrderedFrames> ordered_;  // of reader_
  std::optional<std::int64_t> first_ns_;
  can::FrameLogLocation first_location_;  // of the first frame
  std::size_t stamp_column_ = 0;          // of the time stamp in a line, 0: not known
  std::uint64_t beyond_duration_ = 0;
};

using PassFactory = std::function<std::unique_ptr<TickPass>(ReplayInput& summary, const ReplayReadOptions& options)>;

// The ticks of a file read again, for a walk: a block ahead, each block checked against the first
// pass's fingerprint of it before any of its ticks is handed out. Its own pass reports the same
// problems again (a scratch summary takes them): a problem the first pass did not meet stops it.
class VerifiedTicks final : public ReplayTickReader {
 public:
  VerifiedTicks(const PassFactory& make_pass, const ReplayReadOptions& options,
                std::shared_ptr<const std::vector<std::uint64_t>> blocks, std::string file)
      : options_(options), blocks_(std::move(blocks)), file_(std::move(file)), pass_(make_pass(scratch_, options_)) {}

  bool next(ReplayTick& out) override {
    if (next_ == filled_ && !read_block()) return false;
    std::swap(out, block_[next_++]);
    return true;
  }

 private:
  bool read_block() {
    next_ = 0;
    filled_ = 0;
    Block fingerprint;
    while (!fingerprint.full()) {
      if (filled_ == block_.size()) block_.emplace_back();
      if (!read(block_[filled_])) break;
      fingerprint.add(block_[filled_++]);
    }
    const std::vector<std::uint64_t>& blocks = *blocks_;
    if (filled_ == 0 && blocks_read_ == blocks.size()) return false;
    if (filled_ == 0) {
      throw ReplayError(fmt::format(
          "{}: error: the input changed while it was replayed: it ends before the ticks that were read first", file_));
    }
    if (blocks_read_ == blocks.size() || fingerprint.hash.value() != blocks[blocks_read_]) {
      throw ReplayError(
          fmt::format("{}: error: the input changed while it was replayed: ticks {} to {} are not those read first",
                      file_, block_[0].tick, block_[filled_ - 1].tick));
    }
    ++blocks_read_;
    return true;
  }

  bool read(ReplayTick& tick) {
    try {
      return pass_->next(tick);
    } catch (const ReplayError& error) {
      throw ReplayError(
          fmt::format("{} (the input changed while it was replayed: its first read had no such error)", error.what()));
    }
  }

  ReplayReadOptions options_;
  std::shared_ptr<const std::vector<std::uint64_t>> blocks_;
  std::string file_;
  ReplayInput scratch_;  // the second pass's summary: the first pass's has been taken
  std::unique_ptr<TickPass> pass_;
  std::vector<ReplayTick> block_;  // the block being handed out, filled_ of them
  std::size_t filled_ = 0;
  std::size_t next_ = 0;
  std::size_t blocks_read_ = 0;
};

class FileTicks final : public ReplayTickSource {
 public:
  FileTicks(PassFactory make_pass, ReplayReadOptions options, std::vector<std::uint64_t> blocks, std::string file)
      : make_pass_(std::move(make_pass)),
        options_(std::move(options)),
        blocks_(std::make_shared<const std::vector<std::uint64_t>>(std::move(blocks))),
        file_(std::move(file)) {}
  std::unique_ptr<ReplayTickReader> open() const override {
    return std::make_unique<VerifiedTicks>(make_pass_, options_, blocks_, file_);
  }

 private:
  PassFactory make_pass_;
  ReplayReadOptions options_;
  std::shared_ptr<const std::vector<std::uint64_t>> blocks_;
  std::string file_;
};

// The first pass: every line checked, the summary written, the blocks fingerprinted, nothing held.
ReplayInput read_input(const PassFactory& make_pass, const ReplayReadOptions& options, std::string file) {
  ReplayInput input;
  std::vector<std::uint64_t> blocks;
  {
    const std::unique_ptr<TickPass> pass = make_pass(input, options);
    ReplayTick entry;
    Block block;
    while (pass->next(entry)) {
      input.frame_count += entry.frames.size();
      block.add(entry);
      if (block.full()) {
        blocks.push_back(block.hash.value());
        block = Block{};
      }
    }
    if (block.ticks != 0) blocks.push_back(block.hash.value());
  }
  input.ticks = std::make_shared<FileTicks>(make_pass, options, std::move(blocks), std::move(file));
  return input;
}

// A ReplayTickList's ticks, copied out one at a time.
class ListedTicks final : public ReplayTickReader {
 public:
  explicit ListedTicks(const std::vector<ReplayTick>& ticks) : ticks_(ticks) {}
  bool next(ReplayTick& out) override {
    if (next_ == ticks_.size()) return false;
    out = ticks_[next_++];
    return true;
  }

 private:
  const std::vector<ReplayTick>& ticks_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<ReplayTickReader> ReplayTickList::open() const { return std::make_unique<ListedTicks>(ticks_); }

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
  const PassFactory make_pass = [directory, config](ReplayInput& summary, const ReplayReadOptions& read) {
    return std::make_unique<RecordingPass>(directory, config, read, summary);
  };
  return read_input(make_pass, options, directory.string());
}

ReplayInput read_plain_log(const fs::path& log, const dbc::Database& database, std::int64_t step_ns,
                           const ReplayReadOptions& options) {
  const PassFactory make_pass = [log, &database, step_ns](ReplayInput& summary, const ReplayReadOptions& read) {
    return std::make_unique<PlainLogPass>(log, database, step_ns, read, summary);
  };
  return read_input(make_pass, options, log.string());
}

}  // namespace hilemu::hil
