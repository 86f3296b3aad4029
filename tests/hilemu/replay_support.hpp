#pragma once
// Helpers for the record and replay tests: scratch directories, the `hilemu` program run as a user
// runs it, the replay pipeline of `hilemu replay` through the library, and a live loop recorded on
// an in-process bus that plays a candump log in real time (no kernel CAN needed).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hil/live/live_runner.hpp"
#include "hil/replay/output_comparison.hpp"
#include "hil/replay/recorder.hpp"
#include "hil/replay/replay.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil::testing {

// A fresh, empty directory under the temporary directory, removed on destruction.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& name);
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::string read_file(const std::filesystem::path& file);
void write_file(const std::filesystem::path& file, const std::string& text);

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};
// Runs HILEMU_EXECUTABLE with `arguments` (a shell string) and the environment prefix `environment`.
CommandResult run_hilemu(const std::string& arguments, const std::string& environment = "");

std::filesystem::path shipped_drive_log();  // tests/hilemu/data/drive_60s.log

// `hilemu replay LOG --out -` through the library: the output log text.
std::string replay_plain_log(const std::filesystem::path& log, const SetupOptions& options = {});

// `hilemu replay DIR --check` through the library.
OutputComparison check_recording(const std::filesystem::path& directory, const ReplayReadOptions& options = {});

// A frame of a candump log with its time since the log's first frame.
struct ScheduledFrame {
  std::chrono::nanoseconds at{};
  Frame frame;
};
std::vector<ScheduledFrame> load_schedule(const std::filesystem::path& log, std::chrono::nanoseconds until);

// The bus of an in-process live run: hands out each scheduled frame once the wall clock since the
// first receive() call has passed its time (like a canplayer peer), stamped with CLOCK_REALTIME.
class PlayingBus final : public BusPort {
 public:
  explicit PlayingBus(std::vector<ScheduledFrame> schedule) : schedule_(std::move(schedule)) {}
  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override;
  can_io::SendStatus send(const Frame&) noexcept override { return can_io::SendStatus::sent; }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }

 private:
  std::vector<ScheduledFrame> schedule_;
  std::size_t next_ = 0;
  std::optional<std::chrono::steady_clock::time_point> start_;
};

struct InProcessRun {
  LiveResult live;
  RecorderStatistics recorded;
};
// `hilemu run --record directory` on a PlayingBus for `ticks` ticks, the shipped set-up.
InProcessRun record_in_process(const std::filesystem::path& directory, std::vector<ScheduledFrame> schedule,
                               std::uint64_t ticks,
                               std::chrono::milliseconds timing_window = std::chrono::milliseconds(100),
                               const SetupOptions& options = {});

}  // namespace hilemu::hil::testing
