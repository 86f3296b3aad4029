// Lateral-dynamics scenarios: ISO 7401 step steer and sine sweep, seed 000's step steer, double lane
// change (ISO 3888-1) and slalom, ISO 4138 steady-state circular driving (constant radius and constant
// steering-wheel angle methods).

#include <algorithm>
#include <cmath>
#include <memory>

#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres::definitions {

using namespace support;

namespace {

constexpr double lead_time = 2.0;  // s of straight driving before the steering input

std::vector<OptionSpec> join(std::initializer_list<std::vector<OptionSpec>> parts) {
  std::vector<OptionSpec> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

double speed_option(const ScenarioContext& context, std::string_view name = "speed") {
  const double speed = context.option(name) * km_per_h;
  require(speed > 0.0 && speed < 120.0, name, "be within (0, 432) km/h");
  return speed;
}

// Steering amplitude: --steer if set, else calibrated for --lateral-acceleration.
double steering_amplitude(const ScenarioContext& context, double speed, Manoeuvre& manoeuvre) {
  if (context.is_set("steer")) {
    const double steer = context.option("steer") * degree;
    require(steer != 0.0 && std::abs(steer) <= 10.0, "steer", "be non-zero and within +-573 deg");
    return steer;
  }
  const double target = context.option("lateral-acceleration");
  require(target != 0.0 && std::abs(target) <= 15.0, "lateral-acceleration", "be non-zero and within +-15 m/s^2");
  return calibrated_steering(context, speed, target, manoeuvre);
}

std::vector<OptionSpec> amplitude_options(double lateral_acceleration) {
  return {
      {"steer", "deg", unset, "steering-wheel angle amplitude (positive = left); default: from --lateral-acceleration"},
      {"lateral-acceleration", "m/s^2", lateral_acceleration,
       "steady-state lateral acceleration the amplitude is calibrated for when --steer is not given"}};
}

double path_preview(const ScenarioContext& context) {
  const double preview = context.option("preview");
  require(preview >= 0.1 && preview <= 3.0, "preview", "be within [0.1, 3] s");
  return preview;
}

// ---------------------------------------------------------------------------------------------------
// Step steer (ISO 7401)

Manoeuvre build_step_steer(const ScenarioContext& context) {
  const double speed = speed_option(context);
  const double rise = context.option("rise");
  const double duration = context.option("duration");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  require(duration >= 2.0 && duration <= 600.0, "duration", "be within [2, 600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "step steer";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  const double steer = steering_amplitude(context, speed, manoeuvre);
  manoeuvre.phases.push_back(cruise("straight", speed, lead_time));
  Phase step = cruise("step", speed, duration);
  step.steering = SteeringProfile{Profile::ramp(0.0, rise, 0.0, steer)};
  manoeuvre.phases.push_back(std::move(step));
  if (0.8 * rise > 0.15) {
    manoeuvre.notes.push_back("steering rise time (10-90 %) " + number(0.8 * rise) + " s exceeds ISO 7401's 0.15 s");
  }
  manoeuvre.notes.push_back("speed held by the speed controller during the step (ISO 7401 allows a fixed throttle)");
  return manoeuvre;
}

void add_step_response(Summary& summary, const std::string& name, const StepResponse& response, double scale,
                       const std::string& unit) {
  summary.add(name + "_steady_state", response.steady_state * scale, unit);
  summary.add(name + "_response_time", response.response_time, "s",
              "ISO 7401: from 50 % of the steering input to 90 % of the steady-state value");
  summary.add(name + "_rise_time", response.rise_time, "s", "10 % -> 90 % of the steady-state value");
  summary.add(name + "_peak", response.peak_value * scale, unit);
  summary.add(name + "_peak_response_time", response.peak_response_time, "s", "from 50 % of the steering input");
  summary.add(name + "_overshoot", 100.0 * response.overshoot, "%", "(peak - steady state) / steady state");
}

void analyse_step_steer(const ScenarioContext&, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const SampleRange range = phase_range(recording, "step");
  const SampleRange steady = tail(recording, range, 1.0);
  const StepResponse yaw =
      step_response(recording.time, recording.steering_wheel_angle, recording.yaw_rate, range, steady);
  const StepResponse lateral =
      step_response(recording.time, recording.steering_wheel_angle, recording.lateral_acceleration, range, steady);
  const StepResponse roll =
      step_response(recording.time, recording.steering_wheel_angle, recording.roll_angle, range, steady);
  const double steer = yaw.input_steady_state;
  const double speed = mean(recording.speed, steady);
  summary.add("steering_wheel_angle", to_degrees(steer), "deg", "steady-state steering-wheel angle");
  summary.add("steering_rise_time", yaw.input_rise_time, "s",
              "10 % -> 90 % of the steering input (ISO 7401: <= 0.15 s)");
  summary.add("speed", speed / km_per_h, "km/h", "mean over the last second");
  add_step_response(summary, "yaw_rate", yaw, 1.0 / degree, "deg/s");
  add_step_response(summary, "lateral_acceleration", lateral, 1.0, "m/s^2");
  add_step_response(summary, "roll_angle", roll, 1.0 / degree, "deg");
  summary.add("sideslip_angle_steady_state", to_degrees(mean(recording.sideslip_angle, steady)), "deg");
  summary.add("yaw_rate_gain", yaw.steady_state / steer, "1/s", "steady-state yaw rate per steering-wheel angle");
  summary.add("lateral_acceleration_gain", lateral.steady_state / to_degrees(steer), "(m/s^2)/deg",
              "steady-state lateral acceleration per degree of steering-wheel angle");
  summary.add("roll_per_lateral_acceleration", to_degrees(roll.steady_state) / lateral.steady_state, "deg/(m/s^2)",
              "steady-state roll over steady-state lateral acceleration");
  summary.add("kinematic_consistency", lateral.steady_state / (yaw.steady_state * speed), "-",
              "steady-state ay / (r v): 1 on a steady circle");
}

std::vector<OptionSpec> step_steer_options(double speed, double lateral_acceleration) {
  return join({{{"speed", "km/h", speed, "test speed"}},
               amplitude_options(lateral_acceleration),
               {{"rise", "s", 0.1, "steering ramp time 0 -> 100 % (10-90 % = 0.8 x rise)"},
                {"duration", "s", 6.0, "time from the step to the end of the run"}},
               road_options()});
}

// ---------------------------------------------------------------------------------------------------
// Sine sweep (ISO 7401 sinusoidal input, stepped in frequency)

struct SweepBlock {
  double frequency = 0.0;  // Hz
  double start = 0.0;      // s, phase time
  double duration = 0.0;   // s
};

std::vector<SweepBlock> sweep_blocks(const ScenarioContext& context) {
  const double first = context.option("frequency-start");
  const double last = context.option("frequency-end");
  const double count = context.option("frequencies");
  const double cycles = context.option("cycles");
  require(first > 0.0 && first <= 10.0, "frequency-start", "be within (0, 10] Hz");
  require(last >= first && last <= 10.0, "frequency-end", "be within [--frequency-start, 10] Hz");
  require(count >= 1.0 && count <= 50.0 && count == std::floor(count), "frequencies",
          "be a whole number within [1, 50]");
  require(cycles >= 1.0 && cycles <= 50.0 && cycles == std::floor(cycles), "cycles",
          "be a whole number within [1, 50]");
  std::vector<SweepBlock> blocks;
  double start = 0.0;
  const int n = static_cast<int>(count);
  for (int k = 0; k < n; ++k) {
    const double frequency = n == 1 ? first : first * portable::pow(last / first, static_cast<double>(k) / (n - 1));
    blocks.push_back({frequency, start, cycles / frequency});
    start += cycles / frequency;
  }
  return blocks;
}

Manoeuvre build_sine_sweep(const ScenarioContext& context) {
  const double speed = speed_option(context);
  Manoeuvre manoeuvre;
  manoeuvre.name = "sine sweep";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  const double amplitude = steering_amplitude(context, speed, manoeuvre);
  const std::vector<SweepBlock> blocks = sweep_blocks(context);
  manoeuvre.phases.push_back(cruise("straight", speed, lead_time));
  Phase sweep = cruise("sweep", speed, blocks.back().start + blocks.back().duration + 2.0);
  sweep.steering = SteeringProfile{Profile::function([blocks, amplitude](double time) {
    for (const SweepBlock& block : blocks) {
      if (time >= block.start && time < block.start + block.duration) {
        return amplitude * portable::sin(2.0 * std::numbers::pi * block.frequency * (time - block.start));
      }
    }
    return 0.0;
  })};
  manoeuvre.phases.push_back(std::move(sweep));
  manoeuvre.notes.push_back("stepped sine: whole cycles at each frequency, gains and phases fitted on the last cycle");
  return manoeuvre;
}

// Interpolates y at x in log-frequency; NaN outside the table.
double interpolate_log(const std::vector<double>& frequency, const std::vector<double>& y, double at) {
  for (std::size_t i = 1; i < frequency.size(); ++i) {
    if (at >= frequency[i - 1] && at <= frequency[i]) {
      const double w = portable::log(at / frequency[i - 1]) / portable::log(frequency[i] / frequency[i - 1]);
      return y[i - 1] + w * (y[i] - y[i - 1]);
    }
  }
  if (frequency.size() == 1 && at == frequency.front()) return y.front();
  return std::numeric_limits<double>::quiet_NaN();
}

void analyse_sine_sweep(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                        Summary& summary) {
  const std::vector<SweepBlock> blocks = sweep_blocks(context);
  const PhaseSpan* sweep = recording.find_phase("sweep");
  if (!sweep) return;
  SummaryTable table;
  table.name = "frequency_response";
  table.columns = {"frequency[Hz]",
                   "steering_wheel_angle_amplitude[deg]",
                   "yaw_rate_gain[1/s]",
                   "yaw_rate_phase[deg]",
                   "lateral_acceleration_gain[(m/s^2)/deg]",
                   "lateral_acceleration_phase[deg]",
                   "roll_angle_gain[deg/deg]",
                   "roll_angle_phase[deg]"};
  std::vector<double> frequencies, yaw_gain, yaw_phase, lateral_phase, lateral_gain;
  auto lag = [](const SineFit& output, const SineFit& input) {
    return to_degrees(std::remainder(output.phase - input.phase, 2.0 * std::numbers::pi));
  };
  for (const SweepBlock& block : blocks) {
    const double end = sweep->start_time + block.start + block.duration;
    const SampleRange range = time_range(recording, end - 1.0 / block.frequency, end);
    const SineFit steer = fit_sine(recording.time, recording.steering_wheel_angle, block.frequency, range);
    const SineFit yaw = fit_sine(recording.time, recording.yaw_rate, block.frequency, range);
    const SineFit lateral = fit_sine(recording.time, recording.lateral_acceleration, block.frequency, range);
    const SineFit roll = fit_sine(recording.time, recording.roll_angle, block.frequency, range);
    const double steer_degrees = to_degrees(steer.amplitude);
    table.rows.push_back({block.frequency, steer_degrees, yaw.amplitude / steer.amplitude, lag(yaw, steer),
                          lateral.amplitude / steer_degrees, lag(lateral, steer), roll.amplitude / steer.amplitude,
                          lag(roll, steer)});
    frequencies.push_back(block.frequency);
    yaw_gain.push_back(yaw.amplitude / steer.amplitude);
    yaw_phase.push_back(lag(yaw, steer));
    lateral_gain.push_back(lateral.amplitude / steer_degrees);
    lateral_phase.push_back(lag(lateral, steer));
  }
  const auto peak = std::max_element(yaw_gain.begin(), yaw_gain.end());
  const std::size_t peak_index = static_cast<std::size_t>(peak - yaw_gain.begin());
  summary.add("yaw_rate_gain_lowest_frequency", yaw_gain.front(), "1/s", "at the first frequency of the sweep");
  summary.add("yaw_rate_gain_peak_ratio", *peak / yaw_gain.front(), "-",
              "largest yaw-rate gain / gain at the first frequency");
  summary.add("yaw_rate_gain_peak_frequency", frequencies[peak_index], "Hz", "");
  summary.add("yaw_rate_phase_at_1_hz", interpolate_log(frequencies, yaw_phase, 1.0), "deg", "negative = lag");
  summary.add("lateral_acceleration_gain_lowest_frequency", lateral_gain.front(), "(m/s^2)/deg", "");
  summary.add("lateral_acceleration_phase_at_1_hz", interpolate_log(frequencies, lateral_phase, 1.0), "deg",
              "negative = lag");
  summary.tables.push_back(std::move(table));
}

// ---------------------------------------------------------------------------------------------------
// Double lane change (ISO 3888-1), path following

// A manoeuvre of one cruise phase at `speed` whose driver follows the lateral profile of `track` (a
// lane change, a slalom), for --duration or the track's length plus a second.
template <typename Track>
Manoeuvre follow_track(const ScenarioContext& context, const char* name, const char* phase_name, double speed,
                       const Track& track) {
  Manoeuvre manoeuvre;
  manoeuvre.name = name;
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  Phase phase = cruise(phase_name, speed,
                       context.is_set("duration") ? context.option("duration") : track.total_length() / speed + 1.0);
  require(phase.duration > 0.0 && phase.duration <= 600.0, "duration", "be within (0, 600] s");
  PathFollowerSettings driver;
  driver.preview_time = path_preview(context);
  phase.steering = FollowPath{
      PolylinePath::from_lateral_profile([track](double x) { return track.lateral(x); }, track.total_length()), driver};
  manoeuvre.phases.push_back(std::move(phase));
  return manoeuvre;
}

DoubleLaneChangeTrack lane_change_track(const ScenarioContext& context, double speed) {
  DoubleLaneChangeTrack track;
  track.approach = std::max(30.0, 2.0 * speed);
  track.offset = context.option("offset");
  require(std::abs(track.offset) > 0.0 && std::abs(track.offset) <= 10.0, "offset", "be non-zero and within +-10 m");
  return track;
}

Manoeuvre build_double_lane_change(const ScenarioContext& context) {
  const double speed = speed_option(context);
  Manoeuvre manoeuvre =
      follow_track(context, "double lane change", "lane change", speed, lane_change_track(context, speed));
  manoeuvre.notes.push_back(
      "ISO 3888-1 sections 15/30/25/25/15/15 m; the driver follows the centreline, shifted by --offset in section 3 "
      "with half-cosine transitions (the standard fixes cones, not a path); speed held by the speed controller");
  return manoeuvre;
}

void analyse_double_lane_change(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                                Summary& summary) {
  const double speed = context.option("speed") * km_per_h;
  const DoubleLaneChangeTrack track = lane_change_track(context, speed);
  const ChassisParameters& chassis = context.parameters().chassis;
  const double width = std::max(chassis.track_front, chassis.track_rear) + 0.2;  // assumption: tire width
  struct Lane {
    const char* name;
    int section;
    double width_factor;
    double length;
  };
  const Lane lanes[] = {{"lane_1", 1, 1.1, 15.0}, {"lane_3", 3, 1.2, 25.0}, {"lane_5", 5, 1.3, 30.0}};
  int kept = 0;
  for (const Lane& lane : lanes) {
    const double start = track.section_start(lane.section);
    double deviation = 0.0;
    for (std::size_t i = 0; i < recording.size(); ++i) {
      const double x = recording.position_x[i];
      if (x >= start && x < start + lane.length && std::isfinite(recording.path_lateral_offset[i])) {
        deviation = std::max(deviation, std::abs(recording.path_lateral_offset[i]));
      }
    }
    const double allowed = 0.5 * ((lane.width_factor * width + 0.25) - width);
    if (deviation <= allowed) ++kept;
    summary.add(std::string{lane.name} + "_deviation", deviation, "m", "largest |CG offset| from the lane centre");
    summary.add(std::string{lane.name} + "_allowed", allowed, "m",
                "half of (lane width - vehicle width), vehicle width = track + 0.2 m (assumption)");
  }
  summary.add("lanes_kept", kept, "-", "of 3 (CG offset within the allowance; body yaw not checked)");
  const SampleRange all{0, recording.size()};
  summary.add("path_offset_rms", root_mean_square(recording.path_lateral_offset, all), "m", "");
  summary.add("steering_wheel_angle_peak", to_degrees(peak(recording.time, recording.steering_wheel_angle, all).value),
              "deg");
  summary.add("lateral_acceleration_peak", peak(recording.time, recording.lateral_acceleration, all).value, "m/s^2");
  summary.add("yaw_rate_peak", to_degrees(peak(recording.time, recording.yaw_rate, all).value), "deg/s");
  summary.add("roll_angle_peak", to_degrees(peak(recording.time, recording.roll_angle, all).value), "deg");
  summary.add("exit_speed", recording.speed.back() / km_per_h, "km/h");
}

// ---------------------------------------------------------------------------------------------------
// Slalom, path following

SlalomTrack slalom_track(const ScenarioContext& context, double speed) {
  SlalomTrack track;
  track.approach = std::max(30.0, 2.0 * speed);
  track.spacing = context.option("spacing");
  track.amplitude = context.option("amplitude");
  const double cones = context.option("cones");
  require(track.spacing >= 5.0 && track.spacing <= 200.0, "spacing", "be within [5, 200] m");
  require(std::abs(track.amplitude) > 0.0 && std::abs(track.amplitude) <= 10.0, "amplitude",
          "be non-zero and within +-10 m");
  require(cones >= 4.0 && cones <= 100.0 && cones == std::floor(cones), "cones", "be a whole number within [4, 100]");
  track.cones = static_cast<int>(cones);
  return track;
}

Manoeuvre build_slalom(const ScenarioContext& context) {
  const double speed = speed_option(context);
  const SlalomTrack track = slalom_track(context, speed);
  Manoeuvre manoeuvre = follow_track(context, "slalom", "slalom", speed, track);
  const double wave = std::numbers::pi / track.spacing;
  manoeuvre.notes.push_back(
      "sine path y = A sin(pi x / spacing) with a smooth envelope over the first and last "
      "half-wave; its kinematic peak lateral acceleration v^2 A (pi/spacing)^2 is " +
      number(speed * speed * std::abs(track.amplitude) * wave * wave) + " m/s^2");
  return manoeuvre;
}

void analyse_slalom(const ScenarioContext& context, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const double speed = context.option("speed") * km_per_h;
  const SlalomTrack track = slalom_track(context, speed);
  // The steady part: without the first and last two half-waves.
  const double begin = track.approach + 2.0 * track.spacing;
  const double end = track.approach + (track.cones - 2) * track.spacing;
  auto amplitude = [&](const std::vector<double>& series) {
    double high = -std::numeric_limits<double>::infinity(), low = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < recording.size(); ++i) {
      if (recording.position_x[i] < begin || recording.position_x[i] > end) continue;
      high = std::max(high, series[i]);
      low = std::min(low, series[i]);
    }
    return high > low ? 0.5 * (high - low) : std::numeric_limits<double>::quiet_NaN();
  };
  const double lateral = amplitude(recording.lateral_acceleration);
  const double yaw = amplitude(recording.yaw_rate);
  const double roll = amplitude(recording.roll_angle);
  const double steer = amplitude(recording.steering_wheel_angle);
  const double wave = std::numbers::pi / track.spacing;
  summary.add("course_lateral_acceleration", speed * speed * std::abs(track.amplitude) * wave * wave, "m/s^2",
              "kinematic peak lateral acceleration of the path at the test speed");
  summary.add("lateral_acceleration_amplitude", lateral, "m/s^2", "half peak-to-peak, steady part of the course");
  summary.add("yaw_rate_amplitude", to_degrees(yaw), "deg/s", "");
  summary.add("roll_angle_amplitude", to_degrees(roll), "deg", "");
  summary.add("steering_wheel_angle_amplitude", to_degrees(steer), "deg", "");
  summary.add("sideslip_angle_amplitude", to_degrees(amplitude(recording.sideslip_angle)), "deg", "");
  summary.add("roll_per_lateral_acceleration", to_degrees(roll) / lateral, "deg/(m/s^2)", "amplitude ratio");
  summary.add("path_offset_max", peak(recording.time, recording.path_lateral_offset, {0, recording.size()}).value, "m",
              "");
}

// ---------------------------------------------------------------------------------------------------
// Steady-state circular driving, constant radius (ISO 4138 method 1)

Manoeuvre build_steady_state_circular(const ScenarioContext& context) {
  const double radius = context.option("radius");
  require(std::abs(radius) >= 5.0 && std::abs(radius) <= 1000.0, "radius",
          "be within 5..1000 m in magnitude (negative = right)");
  const double start = speed_option(context, "speed");
  const double end = speed_option(context, "speed-end");
  const double duration = context.option("duration");
  require(duration >= 5.0 && duration <= 3600.0, "duration", "be within [5, 3600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "steady-state circular driving";
  manoeuvre.initial_speed = start;
  manoeuvre.road = context.road();
  PathFollowerSettings driver;
  driver.preview_time = path_preview(context);
  driver.offset_integral_gain = 0.01;
  const auto circle = std::make_shared<CirclePath>(radius);
  Phase settle = cruise("settle", start, 10.0);
  settle.steering = FollowPath{circle, driver};
  Phase ramp;
  ramp.name = "speed ramp";
  ramp.duration = duration;
  ramp.longitudinal = SpeedTracking{Profile::ramp(0.0, duration, start, end)};
  ramp.steering = FollowPath{circle, driver};
  ramp.end.path_offset_above = 3.0;
  manoeuvre.phases.push_back(std::move(settle));
  manoeuvre.phases.push_back(std::move(ramp));
  manoeuvre.notes.push_back(
      "ISO 4138 constant-radius method: the path follower keeps the circle while the speed "
      "ramps slowly; the run stops early if the car leaves the circle by more than 3 m");
  return manoeuvre;
}

void analyse_steady_state_circular(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                                   Summary& summary) {
  const SampleRange range = phase_range(recording, "speed ramp");
  add_steady_state_gradients(context, recording, range, summary);
  double best = 0.0;
  double speed_at_best = 0.0;
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (std::abs(recording.path_lateral_offset[i]) > 1.0) continue;
    if (std::abs(recording.lateral_acceleration[i]) > std::abs(best)) {
      best = recording.lateral_acceleration[i];
      speed_at_best = recording.speed[i];
    }
  }
  summary.add("lateral_acceleration_max_on_circle", best, "m/s^2", "largest |ay| while within 1 m of the circle");
  summary.add("speed_at_lateral_acceleration_max", speed_at_best / km_per_h, "km/h", "");
  summary.add("path_offset_rms", root_mean_square(recording.path_lateral_offset, range), "m", "");
  const double reached = recording.speed[range.last - 1];
  summary.add("final_speed", reached / km_per_h, "km/h", "");
  const PhaseSpan* ramp = recording.find_phase("speed ramp");
  if (ramp && ramp->end_time - ramp->start_time < context.option("duration") - 1e-6) {
    summary.notes.push_back("left the circle (offset > 3 m) at " + number(reached / km_per_h) +
                            " km/h, t = " + number(ramp->end_time) + " s: the limit of the vehicle on this radius");
  }
}

// ---------------------------------------------------------------------------------------------------
// Constant steering-wheel angle, speed ramp (ISO 4138 method 2)

Manoeuvre build_constant_steer_ramp(const ScenarioContext& context) {
  const double steer = context.option("steer") * degree;
  require(steer != 0.0 && std::abs(steer) <= 10.0, "steer", "be non-zero and within +-573 deg");
  const double start = speed_option(context, "speed");
  const double end = speed_option(context, "speed-end");
  const double duration = context.option("duration");
  require(duration >= 5.0 && duration <= 3600.0, "duration", "be within [5, 3600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "constant steering-wheel angle, speed ramp";
  manoeuvre.initial_speed = start;
  manoeuvre.road = context.road();
  Phase settle = cruise("settle", start, 5.0);
  settle.steering = SteeringProfile{Profile::ramp(0.0, 0.5, 0.0, steer)};
  Phase ramp;
  ramp.name = "speed ramp";
  ramp.duration = duration;
  ramp.longitudinal = SpeedTracking{Profile::ramp(0.0, duration, start, end)};
  ramp.steering = SteeringProfile{Profile::constant(steer)};
  manoeuvre.phases.push_back(std::move(settle));
  manoeuvre.phases.push_back(std::move(ramp));
  return manoeuvre;
}

void analyse_constant_steer_ramp(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                                 Summary& summary) {
  const SampleRange range = phase_range(recording, "speed ramp");
  const YawGainPeak gain =
      yaw_rate_gain_peak(recording.speed, recording.yaw_rate, recording.steering_wheel_angle, range);
  summary.add("yaw_rate_gain_peak_speed", gain.found ? gain.speed : std::numeric_limits<double>::quiet_NaN(), "m/s",
              "speed of the largest steady yaw-rate gain: the characteristic speed measured directly");
  summary.add("yaw_rate_gain_peak", gain.gain, "1/s", "");
  if (!gain.found) {
    summary.notes.push_back("the yaw-rate gain still rises at the end of the speed range (" + number(gain.speed) +
                            " m/s): the characteristic speed lies beyond it");
  }
  add_steady_state_gradients(context, recording, range, summary);
  summary.add("final_speed", recording.speed[range.last - 1] / km_per_h, "km/h", "");
}

}  // namespace

ScenarioDefinition step_steer() {
  return {"step_steer",
          "ISO 7401 step steer at constant speed",
          "ISO 7401; seed 002 section 5.3",
          step_steer_options(80.0, 4.0),
          &build_step_steer,
          &analyse_step_steer};
}

ScenarioDefinition seed000_step_steer() {
  return {"seed000_step_steer",
          "step steer to the right at 50 km/h (seed 000 Fig. 2)",
          "seed 000 section IV.A, Fig. 2",
          step_steer_options(50.0, -7.0),
          &build_step_steer,
          &analyse_step_steer};
}

ScenarioDefinition sine_sweep() {
  return {"sine_sweep",
          "ISO 7401 sinusoidal steering, stepped frequency sweep: yaw-rate and ay frequency response",
          "ISO 7401; seed 002 section 5.2",
          join({{{"speed", "km/h", 80.0, "test speed"}},
                amplitude_options(4.0),
                {{"frequency-start", "Hz", 0.2, "first frequency"},
                 {"frequency-end", "Hz", 2.0, "last frequency"},
                 {"frequencies", "-", 8.0, "number of frequencies (geometric steps)"},
                 {"cycles", "-", 3.0, "whole cycles per frequency"}},
                road_options()}),
          &build_sine_sweep,
          &analyse_sine_sweep};
}

ScenarioDefinition double_lane_change() {
  return {"double_lane_change",
          "ISO 3888-1 double lane change with the path-following driver (seed 000 Fig. 3)",
          "ISO 3888-1; seed 000 section IV.A, Fig. 3",
          join({{{"speed", "km/h", 80.0, "test speed"},
                 {"offset", "m", 3.5, "lateral offset of the lane-3 centreline (negative = to the right)"},
                 {"preview", "s", 0.6, "driver preview time"},
                 {"duration", "s", unset, "run time; default: the track length at the test speed"}},
                road_options()}),
          &build_double_lane_change,
          &analyse_double_lane_change};
}

ScenarioDefinition slalom() {
  return {"slalom",
          "slalom through evenly spaced cones with the path-following driver (seed 000 Fig. 4)",
          "seed 000 section IV.A, Fig. 4; seed 002 section 5.1 (cones 20 m apart)",
          join({{{"speed", "km/h", 30.0, "test speed"},
                 {"spacing", "m", 20.0, "distance between cones"},
                 {"amplitude", "m", 3.0, "peak lateral offset of the path (negative = first turn to the right)"},
                 {"cones", "-", 8.0, "number of cones (half-waves)"},
                 {"preview", "s", 0.6, "driver preview time"},
                 {"duration", "s", unset, "run time; default: the course length at the test speed"}},
                road_options()}),
          &build_slalom,
          &analyse_slalom};
}

ScenarioDefinition steady_state_circular() {
  return {"steady_state_circular",
          "ISO 4138 constant-radius circle, slow speed ramp: understeer, roll and sideslip gradients",
          "ISO 4138 method 1; seed 002 section 5.4 (12 m: 4.5 -> 11 m/s, 45.5 m: 5 -> 22 m/s)",
          join({{{"radius", "m", 45.5, "circle radius (negative = turning right)"},
                 {"speed", "km/h", 18.0, "speed at the start of the ramp"},
                 {"speed-end", "km/h", 79.2, "speed at the end of the ramp"},
                 {"duration", "s", 60.0, "ramp time"},
                 {"preview", "s", 0.6, "driver preview time"}},
                gradient_window_options(),
                road_options()}),
          &build_steady_state_circular,
          &analyse_steady_state_circular};
}

ScenarioDefinition constant_steer_ramp() {
  return {"constant_steer_ramp",
          "ISO 4138 constant steering-wheel angle, speed ramp: yaw-rate gain against speed, characteristic speed",
          "ISO 4138 method 2; seed 001 section 4.1 (yaw rate against speed)",
          join({{{"steer", "deg", 20.0, "steering-wheel angle (positive = left)"},
                 {"speed", "km/h", 20.0, "speed at the start of the ramp"},
                 {"speed-end", "km/h", 150.0, "speed at the end of the ramp"},
                 {"duration", "s", 90.0, "ramp time"}},
                gradient_window_options(),
                road_options()}),
          &build_constant_steer_ramp,
          &analyse_constant_steer_ramp};
}

}  // namespace hilemu::emulator::manoeuvres::definitions
