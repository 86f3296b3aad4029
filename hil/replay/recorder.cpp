#include "hil/replay/recorder.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <ostream>

#include <ext/stdio_filebuf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

constexpr std::string_view temporary_config_file = recording_file_names[1];

std::string reason(int error) { return std::strerror(error); }

// An output stream on a file descriptor it owns (closed with the stream).
class FdStream final : public std::ostream {
 public:
  explicit FdStream(int fd) : std::ostream(nullptr), buffer_(fd, std::ios::out | std::ios::binary, file_buffer_bytes) {
    rdbuf(&buffer_);
  }

 private:
  __gnu_cxx::stdio_filebuf<char> buffer_;
};

// The input and output logs through the frame-log seam, in the recording's format (candump: what
// canplayer plays; BLF). Takes the descriptor (closed on failure too).
std::unique_ptr<can::FrameLogWriter> open_log(int fd, const fs::path& path, std::string_view format) {
  auto stream = std::make_unique<FdStream>(fd);
  try {
    std::unique_ptr<can::FrameLogWriter> writer = can::open_frame_log_writer(*stream, path.string(), format);
    writer->own_output(std::move(stream));
    return writer;
  } catch (const can::FrameLogError& error) {
    throw RecordingError(error.what());
  }
}

bool write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t written = ::write(fd, text.data(), text.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(written));
  }
  return true;
}

}  // namespace

Recorder::Recorder(RecorderOptions options, RecordingConfig config)
    : options_(std::move(options)),
      config_(std::move(config)),
      ring_(std::max<std::size_t>(options_.buffer_entries, 16)),
      commands_(std::max<std::size_t>(options_.control_entries, 16)) {
  if (config_.buses.empty()) throw RecordingError("the recording's configuration names no bus");
  const RecordingLogs& logs = recording_logs(config_);
  const std::string directory = options_.directory.string();
  std::error_code error;
  fs::create_directories(options_.directory, error);
  if (error) throw RecordingError(directory + ": error: cannot create the directory: " + error.message());
  directory_fd_ = ::open(options_.directory.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (directory_fd_ < 0) {
    const int open_error = errno;
    throw RecordingError(directory + ": error: cannot open the directory" +
                         (open_error == ELOOP || open_error == ENOTDIR ? " (it must be a directory, not a link)" : "") +
                         ": " + reason(open_error));
  }
  try {
    for (const std::string_view name : recording_file_names) {
      struct stat status {};
      if (::fstatat(directory_fd_, std::string(name).c_str(), &status, AT_SYMLINK_NOFOLLOW) != 0) {
        if (errno == ENOENT) continue;
        throw RecordingError(fmt::format("{}: error: cannot inspect {}: {}", directory, name, reason(errno)));
      }
      const bool link = S_ISLNK(status.st_mode);
      if (!options_.overwrite || !(link || S_ISREG(status.st_mode))) {
        throw RecordingError(fmt::format("{}: error: already holds {} ({}); record into a new directory", directory,
                                         link ? "a link named " + std::string(name) : std::string(name),
                                         link ? "never followed" : "a recording"));
      }
      if (::unlinkat(directory_fd_, std::string(name).c_str(), 0) != 0) {
        throw RecordingError(fmt::format("{}/{}: error: cannot remove: {}", directory, name, reason(errno)));
      }
    }
    config_.buffer_entries = ring_.write_available();
    batch_.resize(batch_entries);
    write_config(std::nullopt);
    if (!options_.fault_schedule.empty()) {
      const int fd = create_file(recording_faults_file);
      int write_error = 0;
      if (!write_all(fd, options_.fault_schedule) || ::fsync(fd) != 0) write_error = errno;
      if (::close(fd) != 0 && write_error == 0) write_error = errno;
      if (write_error != 0) {
        throw RecordingError((options_.directory / recording_faults_file).string() +
                             ": error: cannot write the file: " + reason(write_error));
      }
    }
    input_fd_ = create_file(logs.input);
    input_log_ = open_log(input_fd_, options_.directory / logs.input, logs.format);
    output_fd_ = create_file(logs.output);
    output_log_ = open_log(output_fd_, options_.directory / logs.output, logs.format);
    const int ticks_fd = create_file(recording_ticks_file);
    ticks_ = ::fdopen(ticks_fd, "w");
    if (ticks_ == nullptr) {
      const int open_error = errno;
      ::close(ticks_fd);
      throw RecordingError(fmt::format("{}: error: cannot open the file: {}",
                                       (options_.directory / recording_ticks_file).string(), reason(open_error)));
    }
    std::setvbuf(ticks_, nullptr, _IOFBF, file_buffer_bytes);
    const int control_fd = create_file(recording_control_file);
    control_ = ::fdopen(control_fd, "w");
    if (control_ == nullptr) {
      const int open_error = errno;
      ::close(control_fd);
      throw RecordingError(fmt::format("{}: error: cannot open the file: {}",
                                       (options_.directory / recording_control_file).string(), reason(open_error)));
    }
  } catch (...) {
    if (ticks_ != nullptr) std::fclose(ticks_);
    ticks_ = nullptr;
    input_log_.reset();
    output_log_.reset();
    ::close(directory_fd_);
    directory_fd_ = -1;
    throw;
  }
  writer_ = std::thread([this] { write_loop(); });
}

Recorder::~Recorder() {
  if (!stopped_) stop("aborted");
  CommandEntry entry;
  while (commands_.pop(entry)) delete entry.record;
  if (directory_fd_ >= 0) ::close(directory_fd_);
}

int Recorder::create_file(std::string_view name) const {
  const int fd =
      ::openat(directory_fd_, std::string(name).c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int error = errno;
    throw RecordingError(fmt::format(
        "{}: error: cannot create the file{}: {}", (options_.directory / name).string(),
        error == EEXIST || error == ELOOP ? " (it exists, or is a link: never followed)" : "", reason(error)));
  }
  return fd;
}

void Recorder::sync(int fd) {
  if (fd >= 0 && ::fsync(fd) != 0) ++statistics_.write_errors;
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
  if (options_.wait_when_full && needed <= config_.buffer_entries) {
    // No deadline to keep (lock-step): the loop waits for the writer instead of losing the tick.
    while (ring_.write_available() < needed) {
      wake_.notify_one();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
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
    entry.error_frame = frame.error_frame;
    entry.time_ns = frame.time.count() != 0 ? frame.time.count() : realtime_now_ns();
    ring_.push(entry);
  }
  entry.kind = EntryKind::sent;
  for (const can::TimedFrame& frame : sent) {
    entry.frame = frame.frame;
    entry.channel = frame.channel;
    entry.error_frame = frame.error_frame;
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
    entry.error_frame = frame.error_frame;
    ring_.push(entry);
  }
}

void Recorder::on_command(std::uint64_t tick, std::unique_ptr<std::string>& record) noexcept {
  if (!commands_.push({tick, record.get()})) {
    dropped_commands_.fetch_add(1, std::memory_order_relaxed);
    return;  // the command keeps its record (freed with it, on the endpoint's thread)
  }
  record.release();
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
  CommandEntry command;
  while (commands_.pop(command)) {
    const std::unique_ptr<std::string> record(command.record);
    if (std::fprintf(control_, "%llu ", static_cast<unsigned long long>(command.tick)) < 0) ++statistics_.write_errors;
    write_line(control_, *record);
    ++statistics_.commands;
  }
  if (std::fflush(control_) != 0) ++statistics_.write_errors;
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
  written.timed_frame.error_frame = entry.error_frame;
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
  const fs::path temporary = options_.directory / temporary_config_file;
  const std::string text = format_config(config);
  const int fd = create_file(temporary_config_file);
  int error = 0;
  if (!write_all(fd, text) || ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) throw RecordingError(temporary.string() + ": error: cannot write the file: " + reason(error));
  if (::renameat(directory_fd_, std::string(temporary_config_file).c_str(), directory_fd_,
                 std::string(recording_config_file).c_str()) != 0) {
    throw RecordingError(path.string() + ": error: cannot write the file: " + reason(errno));
  }
  if (::fsync(directory_fd_) != 0) {
    throw RecordingError(options_.directory.string() + ": error: cannot sync the directory: " + reason(errno));
  }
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
  sync(input_fd_);
  sync(output_fd_);
  input_log_.reset();  // closes the descriptors
  output_log_.reset();
  input_fd_ = output_fd_ = -1;
  if (std::fflush(ticks_) != 0) ++statistics_.write_errors;
  sync(::fileno(ticks_));
  if (std::fclose(ticks_) != 0) ++statistics_.write_errors;
  ticks_ = nullptr;
  if (std::fflush(control_) != 0) ++statistics_.write_errors;
  sync(::fileno(control_));
  if (std::fclose(control_) != 0) ++statistics_.write_errors;
  control_ = nullptr;
  statistics_.dropped_commands = dropped_commands_.load(std::memory_order_relaxed);
  statistics_.write_errors += statistics_.dropped_commands;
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
