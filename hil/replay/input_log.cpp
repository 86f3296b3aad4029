#include "hil/replay/input_log.hpp"

#include <optional>

#include "hil/input_monitor.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/tick_walk.hpp"

namespace hilemu::hil {

emulator::manoeuvres::InputSeries decode_input_frames(const Setup& setup, const ReplayInput& input) {
  const std::chrono::nanoseconds step{input.step_ns};
  InputMonitor monitor(*setup.database, *setup.mapping, step);
  // The session's base inputs (Session::Session): steering mode and friction from the options.
  emulator::VehicleInputs base;
  base.steering_mode = setup.session_options.steering_mode.value_or(setup.mapping->steering_mode);
  if (setup.session_options.friction_coefficient) {
    const double mu = *setup.session_options.friction_coefficient;
    base.road.friction_coefficient = {mu, mu, mu, mu};
  }
  const double dt = static_cast<double>(input.step_ns) * 1e-9;
  emulator::manoeuvres::InputSeries series;
  series.time.reserve(input.last_tick + 1);
  series.inputs.reserve(input.last_tick + 1);
  // As Session::tick: the tick's frames through the monitor, the health as of the tick, then the
  // base inputs with every mapped input applied.
  TickWalk walk(input);
  while (const std::optional<TickWalk::Step> walked = walk.next()) {
    const std::uint64_t ran = walked->tick;
    for (const can::TimedFrame& frame : walked->frames) monitor.receive(frame, ran, nullptr);
    monitor.update_health(ran, nullptr);
    emulator::VehicleInputs inputs = base;
    monitor.apply(inputs);
    for (std::uint64_t tick = ran - walked->skipped_before; tick <= ran; ++tick) {
      series.time.push_back(static_cast<double>(tick) * dt);
      series.inputs.push_back(inputs);
    }
  }
  series.end_time = static_cast<double>(input.last_tick + 1) * dt;
  return series;
}

emulator::manoeuvres::InputSeries read_input_log(const Setup& setup, const std::filesystem::path& source,
                                                 std::vector<std::string>& warnings,
                                                 std::optional<double> max_duration) {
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
  return decode_input_frames(setup, input);
}

}  // namespace hilemu::hil
