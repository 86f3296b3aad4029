#include "hil/replay/input_log.hpp"

#include <optional>

#include "hil/replay/recording.hpp"

namespace hilemu::hil {

namespace {

// The session's base inputs (Session::Session): steering mode and friction from the options.
emulator::VehicleInputs session_base_inputs(const Setup& setup) {
  emulator::VehicleInputs base;
  base.steering_mode = setup.session_options.steering_mode.value_or(setup.mapping->steering_mode);
  if (setup.session_options.friction_coefficient) {
    const double mu = *setup.session_options.friction_coefficient;
    base.road.friction_coefficient = {mu, mu, mu, mu};
  }
  return base;
}

}  // namespace

LogInputSource::LogInputSource(const Setup& setup, ReplayInput input)
    : input_(std::move(input)),
      step_s_(static_cast<double>(input_.step_ns) * 1e-9),
      monitor_(*setup.database, *setup.mapping, std::chrono::nanoseconds{input_.step_ns}),
      base_(session_base_inputs(setup)),
      walk_(input_) {}

double LogInputSource::end_time() const { return static_cast<double>(input_.last_tick + 1) * step_s_; }

bool LogInputSource::next(double& time, emulator::VehicleInputs& inputs) {
  if (next_tick_ > input_.last_tick) return false;
  if (!walked_any_ || next_tick_ > walked_tick_) {
    // As Session::tick: the tick's frames through the monitor, the health as of the tick, then the
    // base inputs with every mapped input applied. The ticks a recording skipped before it (if any)
    // take these inputs too.
    const std::optional<TickWalk::Step> walked = walk_.next();
    if (!walked) return false;
    for (const can::TimedFrame& frame : walked->frames) monitor_.receive(frame, walked->tick, nullptr);
    monitor_.update_health(walked->tick, nullptr);
    current_ = base_;
    monitor_.apply(current_);
    walked_tick_ = walked->tick;
    walked_any_ = true;
  }
  time = static_cast<double>(next_tick_) * step_s_;
  inputs = current_;
  ++next_tick_;
  return true;
}

std::unique_ptr<LogInputSource> open_input_log(const Setup& setup, const std::filesystem::path& source,
                                               std::vector<std::string>& warnings, std::optional<double> max_duration) {
  const std::int64_t step_ns = setup.make_session()->step().count();
  ReplayReadOptions options;
  if (max_duration) options.max_ticks = max_ticks_of_seconds(*max_duration, step_ns);
  ReplayInput input;
  if (std::filesystem::is_directory(source)) {
    const RecordingConfig config = read_config(source / recording_config_file);
    if (config.step_ns != step_ns) {
      throw ReplayError((source / recording_config_file).string() +
                        ": error: the recording's step differs from --step; give the recording's step");
    }
    input = read_recording_input(source, config, options);
  } else {
    input = read_plain_log(source, *setup.database, step_ns, options);
  }
  for (const std::string& warning : input.warnings) warnings.push_back(warning);
  return std::make_unique<LogInputSource>(setup, std::move(input));
}

}  // namespace hilemu::hil
