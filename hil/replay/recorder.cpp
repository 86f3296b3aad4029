#include "hil/replay/recorder.hpp"

#include <ctime>
#include <fstream>

#include <fmt/format.h>

#include "can/frame_log_formats.hpp"

namespace hilemu::hil {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t batch_entries = 4096;
constexpr std::size_t file_buffer_bytes = 1 << 20;

std::int64_t realtime_now_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

// input.log and output.log through the frame-log seam, in candump format: what canplayer plays.
std::unique_ptr<can::FrameLogWriter> open_log(const fs::path& path) {
  try {
    return can::open_frame_log_writer(path, "candump");
  } catch (const can::FrameLogError& error) {
    throw RecordingError(error.what());
  }
}

std::FILE* open_for_writing(const fs::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) throw RecordingError(path.string() + ": error: cannot create the file");
  std::setvbuf(file, nullptr, _IOFBF, file_buffer_bytes);
  return file;
}

}  // namespace

Recorder::Recorder(RecorderOptions options, RecordingConfig config)
    : options_(std::move(options)),
      config_(std::move(config)),
      ring_(std::max<std::size_t>(options_.buffer_entries, 16)) {
  if (config_.buses.empty()) throw RecordingError("the recording's configuration names no bus");
  std::error_code error;
  fs::create_directories(options_.directory, error);
  if (error)
    throw RecordingError(options_.directory.string() + ": error: cannot create the directory: " + error.message());
  if (!options_.overwrite) {
    for (const std::string_view name :
         {recording_config_file, recording_input_file, recording_output_file, recording_ticks_file}) {
      if (fs::exists(options_.directory / name)) {
        throw RecordingError(fmt::format("{}: error: already holds a recording ({}); record into a new directory",
                                         options_.directory.string(), name));
      }
    }
  }
  config_.buffer_entries = ring_.write_available();
  batch_.resize(batch_entries);
  write_config(std::nullopt);
  try {
    input_log_ = open_log(options_.directory / recording_input_file);
    output_log_ = open_log(options_.directory / recording_output_file);
    ticks_ = open_for_writing(options_.directory / recording_ticks_file);
  } catch (...) {
    if (ticks_ != nullptr) std::fclose(ticks_);
    throw;
  }
  writer_ = std::thread([this] { write_loop(); });
}

Recorder::~Recorder() {
  if (!stopped_) stop("aborted");
}

void Recorder::on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received,
                       std::span<const can::TimedFrame> sent, const TimingFigures* timing) noexcept {
  const std::uint64_t skipped = last_tick_seen_ ? tick - *last_tick_seen_ - 1 : tick;
  last_tick_seen_ = tick;
  ++ticks_seen_;
  const bool noteworthy = !started_ || !received.empty() || !sent.empty() || timing != nullptr || skipped != 0 ||
                          pending_dropped_ticks_ != 0;
  if (!noteworthy) return;
  const std::size_t needed = 1 + received.size() + sent.size();
  if (ring_.write_available() < needed) {
    ++pending_dropped_ticks_;
    pending_dropped_frames_ += received.size() + sent.size();
    dropped_ticks_total_.fetch_add(1, std::memory_order_relaxed);
    dropped_frames_total_.fetch_add(received.size() + sent.size(), std::memory_order_relaxed);
    return;
  }
  Entry header;
  header.kind = EntryKind::tick;
  header.tick = tick;
  header.received = static_cast<std::uint32_t>(received.size());
  header.sent = static_cast<std::uint32_t>(sent.size());
  header.skipped_before = skipped;
  header.dropped_ticks = pending_dropped_ticks_;
  header.dropped_frames = pending_dropped_frames_;
  if (!started_) header.time_ns = realtime_now_ns();
  if (timing != nullptr) {
    header.has_timing = true;
    header.timing = *timing;
  }
  ring_.push(header);
  started_ = true;
  pending_dropped_ticks_ = 0;
  pending_dropped_frames_ = 0;
  Entry entry;
  entry.kind = EntryKind::received;
  for (const can::TimedFrame& frame : received) {
    entry.frame = frame.frame;
    entry.channel = frame.channel;
    entry.time_ns = frame.time.count() != 0 ? frame.time.count() : realtime_now_ns();
    ring_.push(entry);
  }
  entry.kind = EntryKind::sent;
  for (const can::TimedFrame& frame : sent) {
    entry.frame = frame.frame;
    entry.channel = frame.channel;
    ring_.push(entry);
  }
}

void Recorder::on_finish(std::uint64_t tick, std::span<const can::TimedFrame> sent) noexcept {
  if (!last_tick_seen_) return;  // no tick ran: nothing to replay
  // The finish frames must not be lost: wait for the writer to make room (the loop has ended).
  const std::size_t needed = 1 + sent.size();
  for (int attempt = 0; ring_.write_available() < needed && attempt < 1000; ++attempt) {
    wake_.notify_one();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (ring_.write_available() < needed) {
    dropped_frames_total_.fetch_add(sent.size(), std::memory_order_relaxed);
    return;
  }
  Entry header;
  header.kind = EntryKind::finish;
  header.tick = tick;
  header.sent = static_cast<std::uint32_t>(sent.size());
  header.dropped_ticks = pending_dropped_ticks_;
  header.dropped_frames = pending_dropped_frames_;
  ring_.push(header);
  Entry entry;
  entry.kind = EntryKind::sent;
  for (const can::TimedFrame& frame : sent) {
    entry.frame = frame.frame;
    entry.channel = frame.channel;
    ring_.push(entry);
  }
}

void Recorder::write_loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, options_.flush_interval);
    lock.unlock();
    drain();
    lock.lock();
  }
  lock.unlock();
  drain();
}

void Recorder::drain() {
  for (;;) {
    const std::size_t count = ring_.pop(batch_.data(), batch_.size());
    if (count == 0) break;
    for (std::size_t index = 0; index < count; ++index) consume(batch_[index]);
  }
  on_logs(&can::FrameLogWriter::flush);
  if (std::fflush(ticks_) != 0) ++statistics_.write_errors;
}

void Recorder::consume(const Entry& entry) {
  const auto tick_line = [this](const TickRecord& record) { write_line(ticks_, format_tick_record(record)); };
  switch (entry.kind) {
    case EntryKind::tick:
    case EntryKind::finish: {
      if (!statistics_.start_time) {
        start_ = from_nanoseconds(entry.time_ns - static_cast<std::int64_t>(entry.tick) * options_.step.count());
        statistics_.start_time = start_;
        TickRecord start;
        start.kind = TickRecordKind::start;
        start.start = start_;
        start.step_ns = options_.step.count();
        tick_line(start);
      }
      if (entry.dropped_ticks != 0) {
        TickRecord dropped;
        dropped.kind = TickRecordKind::dropped;
        dropped.tick = entry.tick;
        dropped.count = entry.dropped_ticks;
        dropped.frames = entry.dropped_frames;
        tick_line(dropped);
        statistics_.dropped_ticks += entry.dropped_ticks;
        statistics_.dropped_frames += entry.dropped_frames;
      }
      current_tick_ = entry.tick;
      received_left_ = entry.received;
      sent_left_ = entry.sent;
      statistics_.last_tick = entry.tick;
      if (entry.kind == EntryKind::finish) {
        TickRecord end;
        end.kind = TickRecordKind::end;
        end.tick = entry.tick;
        end.count = entry.sent;
        tick_line(end);
        final_written_ = true;
        break;
      }
      if (entry.skipped_before != 0) {
        TickRecord skipped;
        skipped.kind = TickRecordKind::skipped;
        skipped.tick = entry.tick;
        skipped.count = entry.skipped_before;
        tick_line(skipped);
      }
      if (entry.has_timing) {
        TickRecord timing;
        timing.kind = TickRecordKind::timing;
        timing.tick = entry.tick;
        timing.timing = entry.timing;
        tick_line(timing);
      }
      if (entry.received != 0) {
        TickRecord received;
        received.kind = TickRecordKind::received;
        received.tick = entry.tick;
        received.count = entry.received;
        tick_line(received);
      }
      break;
    }
    case EntryKind::received:
      write_entry(*input_log_, entry, std::chrono::nanoseconds(to_nanoseconds(from_nanoseconds(entry.time_ns))));
      ++statistics_.frames_received;
      break;
    case EntryKind::sent:
      write_entry(
          *output_log_, entry,
          std::chrono::nanoseconds(to_nanoseconds(tick_timestamp(start_, options_.step.count(), current_tick_))));
      ++statistics_.frames_sent;
      break;
  }
}

void Recorder::on_logs(void (can::FrameLogWriter::*action)()) {
  for (can::FrameLogWriter* log : {input_log_.get(), output_log_.get()}) {
    try {
      (log->*action)();
    } catch (const can::FrameLogError&) {
      ++statistics_.write_errors;
    }
  }
}

void Recorder::write_entry(can::FrameLogWriter& log, const Entry& entry, std::chrono::nanoseconds time) {
  can::FrameLogEntry written;
  written.timed_frame.frame = entry.frame;
  written.timed_frame.channel = entry.channel;
  written.timed_frame.time = time;
  written.time_known = true;
  written.channel_name = interface_of(entry.channel);
  try {
    log.write(written);
  } catch (const can::FrameLogError&) {
    ++statistics_.write_errors;
  }
}

const std::string& Recorder::interface_of(can::Channel channel) const noexcept {
  return config_.buses[std::min<std::size_t>(channel, config_.buses.size() - 1)].interface;
}

void Recorder::write_line(std::FILE* file, const std::string& line) {
  if (std::fwrite(line.data(), 1, line.size(), file) != line.size() || std::fputc('\n', file) == EOF) {
    ++statistics_.write_errors;
  }
}

void Recorder::write_config(const std::optional<RecordingOutcome>& outcome) {
  RecordingConfig config = config_;
  config.outcome = outcome;
  const fs::path path = options_.directory / recording_config_file;
  const fs::path temporary = options_.directory / (std::string(recording_config_file) + ".tmp");
  {
    std::ofstream file(temporary);
    file << format_config(config);
    if (!file.flush()) throw RecordingError(temporary.string() + ": error: cannot write the file");
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw RecordingError(path.string() + ": error: cannot write the file: " + error.message());
}

RecorderStatistics Recorder::stop(const std::string& stop_reason) {
  if (stopped_) return statistics_;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  writer_.join();
  stopped_ = true;
  on_logs(&can::FrameLogWriter::close);
  if (std::fclose(ticks_) != 0) ++statistics_.write_errors;
  ticks_ = nullptr;
  // Ticks dropped at the very end (after the last recorded one) have no later entry to carry them.
  statistics_.dropped_ticks = dropped_ticks();
  statistics_.dropped_frames = dropped_frames();
  statistics_.ticks = ticks_seen_;
  RecordingOutcome outcome;
  outcome.complete = final_written_ && statistics_.dropped_ticks == 0 && statistics_.dropped_frames == 0 &&
                     statistics_.write_errors == 0;
  outcome.start_time = statistics_.start_time ? can::format_timestamp(*statistics_.start_time) : "";
  outcome.stop_reason = stop_reason;
  outcome.ticks_run = statistics_.ticks;
  outcome.last_tick = statistics_.last_tick.value_or(0);
  outcome.frames_received = statistics_.frames_received;
  outcome.frames_sent = statistics_.frames_sent;
  outcome.dropped_ticks = statistics_.dropped_ticks;
  outcome.dropped_frames = statistics_.dropped_frames;
  outcome.write_errors = statistics_.write_errors;
  try {
    write_config(outcome);
  } catch (const RecordingError&) {
    ++statistics_.write_errors;
  }
  return statistics_;
}

}  // namespace hilemu::hil
