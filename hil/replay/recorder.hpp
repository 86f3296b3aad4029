#pragma once
// `hilemu run --record DIR`: a TickObserver that writes the recording (recording.hpp) without ever
// blocking the loop. On the loop thread, on_tick() only copies the tick's received and sent frames
// into a preallocated single-producer/single-consumer ring (boost::lockfree::spsc_queue), all or
// nothing per tick; a writer thread wakes every `flush_interval`, formats what the ring holds and
// writes and flushes the files (input and output in the recording's log format: candump, or BLF
// with --record-format blf, each in the order the loop took the frames). When the ring cannot take
// a whole tick, the tick is dropped and counted, and the next recorded tick carries a `D` record:
// the recording says it is incomplete (and so do stop(), config.toml and the exit summary) instead
// of silently missing frames.
//
// What a crash can lose: the ring's content and the writer's unflushed text, at most one
// flush_interval of ticks; on a power loss, also what the kernel had not yet written to disk (each
// file is fsynced when it is closed, and the directory after config.toml is renamed into place).
//
// The files are created, never followed: the directory is opened with O_DIRECTORY|O_NOFOLLOW and
// each file with openat(O_CREAT|O_EXCL|O_NOFOLLOW) on it, so a link (even a dangling one) named
// like a file of the recording makes the recorder refuse instead of writing outside the directory.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

#include "can/frame_log.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/replay/recording.hpp"

namespace hilemu::hil {

struct RecorderOptions {
  std::filesystem::path directory;  // created if missing; must not be a link, nor hold any file (or
                                    // link) named like one of the recording's (config.toml.tmp too)
  std::chrono::nanoseconds step{1'000'000};
  std::size_t buffer_entries = 1 << 16;   // one entry per frame plus one per tick that has frames
  std::size_t control_entries = 1 << 14;  // control commands between two writes (20 ms)
  std::chrono::milliseconds flush_interval{20};
  bool overwrite = false;      // remove (unlink, never follow) those names first instead of refusing
  std::string fault_schedule;  // the run's fault schedule, written as faults.toml ("" for none)
  // Set when the loop has no deadline (lock-step, tests): a tick that does not fit waits for the
  // writer to make room instead of being dropped, so a loaded machine cannot make the recording
  // incomplete. Unset (real time): never block the loop; drop, count and mark the recording.
  bool wait_when_full = false;
};

struct RecorderStatistics {
  std::uint64_t ticks = 0;            // ticks run (seen by on_tick)
  std::uint64_t frames_received = 0;  // written to input.log
  std::uint64_t frames_sent = 0;      // written to output.log
  std::uint64_t dropped_ticks = 0;
  std::uint64_t dropped_frames = 0;
  std::uint64_t write_errors = 0;  // dropped control commands included (dropped_commands)
  std::uint64_t commands = 0;      // written to control.log
  std::uint64_t dropped_commands = 0;
  std::optional<can::CandumpTimestamp> start_time;
  std::optional<std::uint64_t> last_tick;
};

class Recorder final : public TickObserver {
 public:
  // Creates the directory and the files, writes config.toml (without [result]) and starts the
  // writer thread. `config.buses` name each channel's interface in the log lines. Throws RecordingError.
  Recorder(RecorderOptions options, RecordingConfig config);
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // The loop thread (one only): no blocking, no allocation.
  void on_tick(std::uint64_t tick, std::span<const can::TimedFrame> received, std::span<const can::TimedFrame> sent,
               const TimingFigures* timing) noexcept override;
  void on_finish(std::uint64_t tick, std::span<const can::TimedFrame> sent) noexcept override;
  // The loop thread: takes the command's record (control.log), freed by the writer thread. A full
  // ring (control_entries) drops it and counts it: the recording is then incomplete.
  void on_command(std::uint64_t tick, std::unique_ptr<std::string>& record) noexcept override;

  // Drains the ring, closes the files and rewrites config.toml with its [result]. Call after the
  // loop has returned; idempotent. `stop_reason`: "signal", "duration".
  RecorderStatistics stop(const std::string& stop_reason);

  // Readable from any thread while recording.
  std::uint64_t dropped_ticks() const noexcept { return dropped_ticks_total_.load(std::memory_order_relaxed); }
  std::uint64_t dropped_frames() const noexcept { return dropped_frames_total_.load(std::memory_order_relaxed); }

 private:
  enum class EntryKind : std::uint8_t { tick, received, sent, finish };
  struct Entry {
    EntryKind kind = EntryKind::tick;
    bool has_timing = false;
    std::uint32_t received = 0;  // tick: received frames that follow
    std::uint32_t sent = 0;      // tick, finish: sent frames that follow
    std::uint64_t tick = 0;
    std::uint64_t skipped_before = 0;  // tick: ticks that never ran right before it
    std::uint64_t dropped_ticks = 0;   // tick: ticks not recorded since the previous entry
    std::uint64_t dropped_frames = 0;
    std::int64_t time_ns = 0;  // received: kernel stamp; first tick: CLOCK_REALTIME now
    TimingFigures timing;
    Frame frame;
    can::Channel channel = 0;  // received, sent: the frame's bus
    bool error_frame = false;  // an error frame (received: from the bus; sent: an injected fault)
  };

  void write_loop();
  void drain();
  void consume(const Entry& entry);
  // flush() or close() on input.log and output.log; a failure counts as a write error.
  void on_logs(void (can::FrameLogWriter::*action)());
  void write_entry(can::FrameLogWriter& log, const Entry& entry, std::chrono::nanoseconds time);
  const std::string& interface_of(can::Channel channel) const noexcept;
  void write_line(std::FILE* file, const std::string& line);
  void write_config(const std::optional<RecordingOutcome>& outcome);
  // The file `name` created in the directory (O_CREAT|O_EXCL|O_NOFOLLOW); throws RecordingError.
  int create_file(std::string_view name) const;
  // fsync of a file; a failure counts as a write error.
  void sync(int fd);

  RecorderOptions options_;
  RecordingConfig config_;
  int directory_fd_ = -1;  // the recording's directory, opened once; every file is made through it
  boost::lockfree::spsc_queue<Entry> ring_;
  struct CommandEntry {
    std::uint64_t tick = 0;
    std::string* record = nullptr;  // owned by the entry
  };
  boost::lockfree::spsc_queue<CommandEntry> commands_;
  std::atomic<std::uint64_t> dropped_commands_{0};
  std::FILE* control_ = nullptr;
  std::vector<Entry> batch_;  // the writer's

  // loop thread
  std::optional<std::uint64_t> last_tick_seen_;
  std::uint64_t ticks_seen_ = 0;
  std::uint64_t pending_dropped_ticks_ = 0;
  std::uint64_t pending_dropped_frames_ = 0;
  bool started_ = false;
  std::atomic<std::uint64_t> dropped_ticks_total_{0};
  std::atomic<std::uint64_t> dropped_frames_total_{0};

  // writer thread (and stop() after it ended)
  std::unique_ptr<can::FrameLogWriter> input_log_;
  std::unique_ptr<can::FrameLogWriter> output_log_;
  std::FILE* ticks_ = nullptr;
  int input_fd_ = -1;  // owned by input_log_'s stream, kept for fsync
  int output_fd_ = -1;
  std::uint32_t received_left_ = 0;  // frames of the current tick still to come
  std::uint32_t sent_left_ = 0;
  std::uint64_t current_tick_ = 0;
  can::CandumpTimestamp start_{};
  RecorderStatistics statistics_;
  bool final_written_ = false;

  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool stopped_ = false;
  std::thread writer_;
};

}  // namespace hilemu::hil
