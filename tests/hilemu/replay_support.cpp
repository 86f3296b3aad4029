#include "tests/hilemu/replay_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "can/candump_format.hpp"
#include "can/frame_log_formats.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"

namespace hilemu::hil::testing {

namespace fs = std::filesystem;

ScratchDirectory::ScratchDirectory(const std::string& name) {
  std::string pattern = (fs::temp_directory_path() / ("hilemu-" + name + "-XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
  path_ = pattern;
}

ScratchDirectory::~ScratchDirectory() {
  std::error_code error;
  fs::remove_all(path_, error);
}

std::string read_file(const fs::path& file) {
  std::ifstream input(file, std::ios::binary);
  std::stringstream text;
  text << input.rdbuf();
  return text.str();
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream output(file, std::ios::binary);
  output << text;
}

CommandResult run_hilemu(const std::string& arguments, const std::string& environment) {
  const std::string command = environment + " '" HILEMU_EXECUTABLE "' " + arguments + " 2>&1";
  CommandResult result;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

fs::path shipped_drive_log() { return fs::path(HILEMU_SOURCE_DIR) / "tests" / "hilemu" / "data" / "drive_60s.log"; }

std::string replay_plain_log(const fs::path& log, const SetupOptions& options) {
  const Setup setup = load_setup(options);
  auto session = setup.make_session();
  const ReplayInput input = read_plain_log(log, *setup.database, session->step().count(), {});
  const ReplayRun run = run_replay(*session, input);
  return format_output_log(run.outputs, input.start, input.step_ns, input.interfaces);
}

OutputComparison check_recording(const fs::path& directory, const ReplayReadOptions& options) {
  const RecordingConfig config = read_config(directory / recording_config_file);
  SetupOptions setup_options;
  setup_options.vehicle = config.vehicle.path;
  setup_options.dbc = config.dbc.path;
  setup_options.mapping = config.mapping.path;
  setup_options.step = config.step_s;
  setup_options.speed_kmh = config.speed_kmh;
  setup_options.friction = config.friction;
  setup_options.steering_mode = config.steering_mode;
  setup_options.model = config.model_option;
  setup_options.scenario = config.scenario;
  setup_options.scenario_options = config.scenario_options;
  if (!config.scenario.empty()) setup_options.scenario_driver = config.scenario_driver;
  setup_options.driver_override = config.driver_override;
  if (config.road) setup_options.road = config.road->path;
  if (config.faults) setup_options.faults = (directory / config.faults->path).string();
  const Setup setup = load_setup(setup_options);
  auto session = setup.make_session();
  const ReplayInput input = read_recording_input(directory, config, options);
  const ReplayRun run = run_replay(*session, input);
  SkippedLines skipped;
  const std::vector<OutputRecord> recorded =
      read_output_log(directory / recording_logs(config).output, input.start, input.step_ns, input.finish_frames,
                      input.interfaces, options.lenient, skipped);
  return compare_outputs(recorded, run.outputs);
}

std::vector<ScheduledFrame> load_schedule(const fs::path& log, std::chrono::nanoseconds until) {
  can::FrameLogReadOptions options;
  options.lenient = true;
  const std::unique_ptr<can::FrameLogReader> reader = can::open_frame_log_reader(log, std::move(options));
  can::FrameLogRecord record;
  std::vector<ScheduledFrame> schedule;
  std::optional<std::chrono::nanoseconds> first;
  while (reader->next_frame(record)) {
    if (!record.entry.time_known) continue;
    const std::chrono::nanoseconds stamp = record.entry.timed_frame.time;
    if (!first) first = stamp;
    const std::chrono::nanoseconds at = stamp - *first;
    if (at >= until) break;
    schedule.push_back({at, record.entry.timed_frame.frame});
  }
  return schedule;
}

std::size_t PlayingBus::receive(std::span<can::TimedFrame> frames) noexcept {
  const auto now = std::chrono::steady_clock::now();
  if (!start_) start_ = now;
  timespec realtime{};
  clock_gettime(CLOCK_REALTIME, &realtime);
  const std::chrono::nanoseconds stamp(static_cast<std::int64_t>(realtime.tv_sec) * 1'000'000'000 + realtime.tv_nsec);
  std::size_t count = 0;
  while (count < frames.size() && next_ < schedule_.size() && now - *start_ >= schedule_[next_].at) {
    frames[count].frame = schedule_[next_].frame;
    frames[count].time = stamp;
    ++count;
    ++next_;
  }
  return count;
}

InProcessRun record_in_process(const fs::path& directory, std::vector<ScheduledFrame> schedule, std::uint64_t ticks,
                               std::chrono::milliseconds timing_window, const SetupOptions& options) {
  const Setup setup = load_setup(options);
  auto session = setup.make_session();
  RecorderOptions record;
  record.directory = directory;
  record.step = session->step();
  record.fault_schedule = setup.faults_bytes;
  Recorder recorder(record, make_recording_config(setup, {"vcan0"}));
  LiveOptions live;
  live.tick_limit = ticks;
  live.timing_window = timing_window;
  LiveRunner runner(*session, live, nullptr, &recorder);
  PlayingBus bus(std::move(schedule));
  InProcessRun run;
  run.live = runner.run(bus);
  run.recorded = recorder.stop("duration");
  return run;
}

}  // namespace hilemu::hil::testing
