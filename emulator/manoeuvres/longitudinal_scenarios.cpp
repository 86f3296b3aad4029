// Longitudinal scenarios: seed 000's sudden braking (60 km/h) and sudden acceleration (20 km/h), seed
// 002's 0-100 km/h acceleration and 100-0 km/h full braking.

#include <algorithm>
#include <cmath>

#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"

namespace hilemu::emulator::manoeuvres::definitions {

using namespace support;

namespace {

constexpr double lead_time = 1.0;    // s of cruising before the pedal input
constexpr double standstill = 0.01;  // m/s

std::vector<OptionSpec> join(std::initializer_list<std::vector<OptionSpec>> parts) {
  std::vector<OptionSpec> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

double brake_gain(const VehicleParameters& parameters) {
  return 2.0 * (parameters.brakes.torque_per_pressure_front + parameters.brakes.torque_per_pressure_rear);
}

// --pressure (bar) if given, else the master pressure whose brake torque decelerates the whole vehicle
// at --deceleration on level ground (static estimate, no load transfer, no resistances).
double brake_pressure(const ScenarioContext& context, Manoeuvre& manoeuvre) {
  const VehicleParameters& parameters = context.parameters();
  if (context.is_set("pressure")) {
    const double pressure = context.option("pressure") * bar;
    require(pressure > 0.0 && pressure <= parameters.brakes.max_pressure, "pressure",
            "be within (0, " + number(parameters.brakes.max_pressure / bar) + "] bar (the preset's maximum)");
    return pressure;
  }
  const double deceleration = context.option("deceleration");
  require(deceleration > 0.0 && deceleration <= 15.0, "deceleration", "be within (0, 15] m/s^2");
  const double torque = parameters.total_mass() * deceleration * parameters.wheels.radius;
  const double pressure = std::min(parameters.brakes.max_pressure, torque / brake_gain(parameters));
  manoeuvre.notes.push_back("master-cylinder pressure " + number(pressure / bar) + " bar: brake torque of " +
                            number(deceleration) + " m/s^2 for the whole mass (static estimate)");
  return pressure;
}

// --abs 0/1: the ideal ABS stand-in of anti_lock_brake.hpp.
bool anti_lock(const ScenarioContext& context, Manoeuvre& manoeuvre) {
  const double value = context.option("abs");
  require(value == 0.0 || value == 1.0, "abs", "be 0 (no ABS) or 1 (the ideal ABS stand-in)");
  if (value == 1.0) {
    manoeuvre.notes.push_back(
        "ideal ABS stand-in active: each wheel's brake torque capped at 0.95 mu Fz R through the "
        "ESC pressure request (a best-case bound, not a model of the car's ABS)");
  }
  return value == 1.0;
}

void add_stopping(Summary& summary, const Recording& recording, SampleRange range) {
  const StoppingPerformance stop = stopping_performance(recording.time, recording.speed, range, 0.05);
  summary.add("braking_initial_speed", stop.initial_speed / km_per_h, "km/h", "");
  summary.add("stopping_time", stop.time, "s", "from the start of the brake application to 0.05 m/s");
  summary.add("stopping_distance", stop.distance, "m", "");
  summary.add("mean_deceleration", stop.mean_deceleration, "m/s^2", "v0^2 / (2 distance)");
}

// Brake phase: pedal off, pressure on; ends `hold` seconds after standstill.
Phase brake_phase(std::string name, double pressure, double rise, double duration, double hold, bool anti_lock) {
  Phase phase;
  phase.name = std::move(name);
  phase.duration = duration;
  phase.longitudinal = PedalStep{0.0, pressure, rise, anti_lock};
  phase.steering = SteeringProfile{Profile::constant(0.0)};
  phase.end.speed_at_most = standstill;
  phase.end.hold = hold;
  return phase;
}

// ---------------------------------------------------------------------------------------------------
// Sudden braking (seed 000 Fig. 5)

Manoeuvre build_sudden_braking(const ScenarioContext& context) {
  const double speed = context.option("speed") * km_per_h;
  require(speed > 0.0 && speed < 120.0, "speed", "be within (0, 432) km/h");
  const double rise = context.option("rise");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  const double duration = context.option("duration");
  require(duration > 0.5 && duration <= 600.0, "duration", "be within (0.5, 600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "sudden braking";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  const double pressure = brake_pressure(context, manoeuvre);
  manoeuvre.phases.push_back(cruise("cruise", speed, lead_time));
  manoeuvre.phases.push_back(brake_phase("braking", pressure, rise, duration, 2.0, anti_lock(context, manoeuvre)));
  return manoeuvre;
}

void analyse_sudden_braking(const ScenarioContext&, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const SampleRange range = phase_range(recording, "braking");
  add_stopping(summary, recording, range);
  const StoppingPerformance stop = stopping_performance(recording.time, recording.speed, range, 0.05);
  const double start = recording.time[range.first];
  // Plateau: from 0.5 s after the application to 0.3 s before standstill.
  const SampleRange plateau = time_range(recording, start + 0.5, stop.stopped ? start + stop.time - 0.3 : start + 3.0);
  summary.add("longitudinal_acceleration_plateau", mean(recording.longitudinal_acceleration, plateau), "m/s^2",
              "mean while braking steadily");
  summary.add("longitudinal_acceleration_peak",
              minimum(recording.time, recording.longitudinal_acceleration, range).value, "m/s^2", "");
  summary.add("pitch_rate_peak", to_degrees(maximum(recording.time, recording.pitch_rate, range).value), "deg/s",
              "positive = nose diving");
  summary.add("pitch_angle_plateau", to_degrees(mean(recording.pitch_angle, plateau)), "deg", "");
  const double front = std::min(minimum(recording.time, recording.slip_ratio[wheel::front_left], plateau).value,
                                minimum(recording.time, recording.slip_ratio[wheel::front_right], plateau).value);
  const double rear = std::min(minimum(recording.time, recording.slip_ratio[wheel::rear_left], plateau).value,
                               minimum(recording.time, recording.slip_ratio[wheel::rear_right], plateau).value);
  summary.add("slip_ratio_front_plateau", mean(recording.slip_ratio[wheel::front_left], plateau), "-", "");
  summary.add("slip_ratio_rear_plateau", mean(recording.slip_ratio[wheel::rear_left], plateau), "-", "");
  summary.add("slip_ratio_front_peak", front, "-", "most negative while braking steadily");
  summary.add("slip_ratio_rear_peak", rear, "-", "");
}

// ---------------------------------------------------------------------------------------------------
// Sudden acceleration (seed 000 Fig. 6)

Manoeuvre build_sudden_acceleration(const ScenarioContext& context) {
  const double speed = context.option("speed") * km_per_h;
  require(speed >= 0.0 && speed < 120.0, "speed", "be within [0, 432) km/h");
  const double pedal = context.option("pedal");
  require(pedal > 0.0 && pedal <= 1.0, "pedal", "be within (0, 1]");
  const double rise = context.option("rise");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  const double duration = context.option("duration");
  require(duration > 0.5 && duration <= 600.0, "duration", "be within (0.5, 600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "sudden acceleration";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  manoeuvre.phases.push_back(cruise("cruise", speed, lead_time));
  Phase accelerate;
  accelerate.name = "acceleration";
  accelerate.duration = duration;
  accelerate.longitudinal = PedalStep{pedal, 0.0, rise};
  accelerate.steering = SteeringProfile{Profile::constant(0.0)};
  manoeuvre.phases.push_back(std::move(accelerate));
  return manoeuvre;
}

void analyse_sudden_acceleration(const ScenarioContext&, const Manoeuvre&, const Recording& recording,
                                 Summary& summary) {
  const SampleRange range = phase_range(recording, "acceleration");
  const double start = recording.time[range.first];
  const SampleRange early = time_range(recording, start + 0.5, start + 3.0);
  summary.add("longitudinal_acceleration_peak",
              maximum(recording.time, recording.longitudinal_acceleration, range).value, "m/s^2", "");
  summary.add("longitudinal_acceleration_early", mean(recording.longitudinal_acceleration, early), "m/s^2",
              "mean from 0.5 s to 3 s after the pedal step");
  summary.add("pitch_rate_peak", to_degrees(minimum(recording.time, recording.pitch_rate, range).value), "deg/s",
              "negative = nose rising (squat)");
  summary.add("pitch_angle_early", to_degrees(mean(recording.pitch_angle, early)), "deg", "");
  summary.add("slip_ratio_front_early", mean(recording.slip_ratio[wheel::front_left], early), "-", "");
  summary.add("slip_ratio_rear_early", mean(recording.slip_ratio[wheel::rear_left], early), "-", "");
  summary.add("final_speed", recording.speed.back() / km_per_h, "km/h", "");
}

// ---------------------------------------------------------------------------------------------------
// 0-100 km/h (seed 002 sections 5.5, 6.2)

Manoeuvre build_acceleration_0_100(const ScenarioContext& context) {
  const double target = context.option("speed-end") * km_per_h;
  require(target > 0.0 && target < 120.0, "speed-end", "be within (0, 432) km/h");
  const double pedal = context.option("pedal");
  require(pedal > 0.0 && pedal <= 1.0, "pedal", "be within (0, 1]");
  const double rise = context.option("rise");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  const double duration = context.option("duration");
  require(duration > 1.0 && duration <= 600.0, "duration", "be within (1, 600] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "acceleration 0-100 km/h";
  manoeuvre.initial_speed = 0.0;
  manoeuvre.road = context.road();
  Phase launch;
  launch.name = "launch";
  launch.duration = duration;
  launch.longitudinal = PedalStep{pedal, 0.0, rise};
  launch.steering = SteeringProfile{Profile::constant(0.0)};
  launch.end.speed_at_least = target;
  manoeuvre.phases.push_back(std::move(launch));
  manoeuvre.phases.push_back(cruise("hold", target, 3.0));
  manoeuvre.notes.push_back(
      "accelerator pedal stepped from standstill (seed 002 section 6.2: pedal immediately at "
      "100 %), then the speed held for 3 s");
  return manoeuvre;
}

void analyse_acceleration_0_100(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                                Summary& summary) {
  const SampleRange range = phase_range(recording, "launch");
  const double target = context.option("speed-end") * km_per_h;
  const double reached = time_to_speed(recording.time, recording.speed, target, range);
  summary.add("acceleration_time", reached, "s", "from the pedal step to --speed-end (default 0-100 km/h)");
  summary.add("time_0_60_km_h", time_to_speed(recording.time, recording.speed, 60.0 * km_per_h, range), "s", "");
  SampleRange until = range;
  if (std::isfinite(reached))
    until = time_range(recording, recording.time[range.first], recording.time[range.first] + reached);
  summary.add("acceleration_distance", distance_travelled(recording.time, recording.speed, until), "m", "");
  summary.add("longitudinal_acceleration_peak",
              maximum(recording.time, recording.longitudinal_acceleration, range).value, "m/s^2", "");
  summary.add("mean_acceleration", std::isfinite(reached) ? target / reached : std::numeric_limits<double>::quiet_NaN(),
              "m/s^2", "");
}

// ---------------------------------------------------------------------------------------------------
// 100-0 km/h full braking (seed 002 sections 5.5, 6.2)

Manoeuvre build_braking_100_0(const ScenarioContext& context) {
  const VehicleParameters& parameters = context.parameters();
  const double speed = context.option("speed") * km_per_h;
  require(speed > 0.0 && speed < 120.0, "speed", "be within (0, 432) km/h");
  const double pressure =
      context.is_set("pressure") ? context.option("pressure") * bar : parameters.brakes.max_pressure;
  require(pressure > 0.0 && pressure <= parameters.brakes.max_pressure, "pressure",
          "be within (0, " + number(parameters.brakes.max_pressure / bar) + "] bar (the preset's maximum)");
  const double rise = context.option("rise");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  Manoeuvre manoeuvre;
  manoeuvre.name = "braking 100-0 km/h";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  manoeuvre.phases.push_back(cruise("cruise", speed, lead_time));
  const bool abs = anti_lock(context, manoeuvre);
  manoeuvre.phases.push_back(brake_phase("braking", pressure, rise, 60.0, 1.0, abs));
  manoeuvre.notes.push_back("master-cylinder pressure " + number(pressure / bar) +
                            " bar (default: the preset's maximum)" + (abs ? "" : ", no ABS: wheels may lock"));
  return manoeuvre;
}

void analyse_braking_100_0(const ScenarioContext&, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const SampleRange range = phase_range(recording, "braking");
  add_stopping(summary, recording, range);
  summary.add("longitudinal_acceleration_peak",
              minimum(recording.time, recording.longitudinal_acceleration, range).value, "m/s^2", "");
  double locked = 0.0;  // s with a front wheel below -0.9 slip
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (recording.slip_ratio[wheel::front_left][i] < -0.9 || recording.slip_ratio[wheel::front_right][i] < -0.9) {
      locked += recording.step_size;
    }
  }
  summary.add("front_wheel_locked_time", locked, "s", "time with a front slip ratio below -0.9");
}

}  // namespace

ScenarioDefinition sudden_braking() {
  return {"sudden_braking",
          "brake-pressure step from 60 km/h to standstill (seed 000 Fig. 5)",
          "seed 000 section IV.B, Fig. 5",
          join({{{"speed", "km/h", 60.0, "initial speed"},
                 {"deceleration", "m/s^2", 4.0, "sets the brake pressure when --pressure is not given"},
                 {"pressure", "bar", unset, "master-cylinder pressure; default: from --deceleration"},
                 {"rise", "s", 0.2, "pressure ramp time"},
                 {"abs", "-", 0.0, "1: brake through the ideal ABS stand-in (anti_lock_brake.hpp)"},
                 {"duration", "s", 9.0, "longest time after the brake application"}},
                road_options()}),
          &build_sudden_braking,
          &analyse_sudden_braking};
}

ScenarioDefinition sudden_acceleration() {
  return {"sudden_acceleration",
          "accelerator-pedal step from 20 km/h (seed 000 Fig. 6)",
          "seed 000 section IV.B, Fig. 6",
          join({{{"speed", "km/h", 20.0, "initial speed"},
                 {"pedal", "-", 1.0, "accelerator pedal after the step (0..1)"},
                 {"rise", "s", 0.2, "pedal ramp time"},
                 {"duration", "s", 10.0, "time after the pedal step"}},
                road_options()}),
          &build_sudden_acceleration,
          &analyse_sudden_acceleration};
}

ScenarioDefinition acceleration_0_100() {
  return {"acceleration_0_100",
          "full-pedal acceleration from standstill to 100 km/h (seed 002 Fig. 6.8)",
          "seed 002 sections 5.5, 6.2",
          join({{{"speed-end", "km/h", 100.0, "speed to reach"},
                 {"pedal", "-", 1.0, "accelerator pedal (0..1)"},
                 {"rise", "s", 0.05, "pedal ramp time"},
                 {"duration", "s", 60.0, "longest time allowed"}},
                road_options()}),
          &build_acceleration_0_100,
          &analyse_acceleration_0_100};
}

ScenarioDefinition braking_100_0() {
  return {"braking_100_0",
          "full braking from 100 km/h to standstill (seed 002 Fig. 6.9)",
          "seed 002 sections 5.5, 6.2",
          join({{{"speed", "km/h", 100.0, "initial speed"},
                 {"pressure", "bar", unset, "master-cylinder pressure; default: the preset's maximum"},
                 {"rise", "s", 0.1, "pressure ramp time"},
                 {"abs", "-", 0.0, "1: brake through the ideal ABS stand-in (anti_lock_brake.hpp)"}},
                road_options()}),
          &build_braking_100_0,
          &analyse_braking_100_0};
}

}  // namespace hilemu::emulator::manoeuvres::definitions
