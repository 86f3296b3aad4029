// Braking scenarios on roads that change under the car (docs/manoeuvres.md "Roads"): split-mu
// straight braking (the yaw moment and the steering correction an ESC/ABS must handle), mu-jump
// braking (high to low friction at a distance) and braking in a turn (ISO 7975, steering held).

#include <algorithm>
#include <cmath>
#include <memory>

#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres::definitions {

using namespace support;

namespace {

constexpr double lead_time = 1.0;           // s of cruising before the brake application
constexpr double standstill = 0.05;         // m/s, "stopped" for the metrics
constexpr double straight_length = 3000.0;  // m of lane for the path-following driver

std::vector<OptionSpec> join(std::initializer_list<std::vector<OptionSpec>> parts) {
  std::vector<OptionSpec> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

std::vector<OptionSpec> brake_options(double speed) {
  return {{"speed", "km/h", speed, "speed at the brake application"},
          {"pressure", "bar", unset, "master-cylinder pressure; default: the preset's maximum (full braking)"},
          {"rise", "s", 0.1, "pressure ramp time"},
          {"abs", "-", 0.0, "0: no ABS; 1: the ideal ABS stand-in (anti_lock_brake.hpp); 2: the same, rear select-low"},
          {"abs-utilisation", "-", 0.8,
           "share of mu Fz R the ABS stand-in lets each brake apply (0.8 keeps 0.6 mu Fz for cornering)"}};
}

double speed_option(const ScenarioContext& context) {
  const double speed = context.option("speed") * km_per_h;
  require(speed > 0.0 && speed < 120.0, "speed", "be within (0, 432) km/h");
  return speed;
}

double friction_option(const ScenarioContext& context, std::string_view name) {
  const double friction = context.option(name);
  require(friction >= 0.0 && friction <= 2.0, name, "be within [0, 2]");
  return friction;
}

double full_pressure(const ScenarioContext& context) {
  const VehicleParameters& parameters = context.parameters();
  const double pressure =
      context.is_set("pressure") ? context.option("pressure") * bar : parameters.brakes.max_pressure;
  require(pressure > 0.0 && pressure <= parameters.brakes.max_pressure, "pressure",
          "be within (0, " + number(parameters.brakes.max_pressure / bar) + "] bar (the preset's maximum)");
  return pressure;
}

double rise_option(const ScenarioContext& context) {
  const double rise = context.option("rise");
  require(rise >= 0.0 && rise <= 2.0, "rise", "be within [0, 2] s");
  return rise;
}

// --abs 0 (none), 1 (the ideal stand-in, every wheel on its own cap), 2 (the same with the rear axle
// select-low, as production ABS).
struct AntiLock {
  bool active = false;
  AntiLockSettings settings;
};

AntiLock anti_lock(const ScenarioContext& context, Manoeuvre& manoeuvre) {
  const double value = context.option("abs");
  require(value == 0.0 || value == 1.0 || value == 2.0, "abs",
          "be 0 (no ABS), 1 (the ideal ABS stand-in, individual control) or 2 (the same, rear axle select-low)");
  const double utilisation = context.option("abs-utilisation");
  require(utilisation > 0.0 && utilisation <= 1.0, "abs-utilisation", "be within (0, 1]");
  AntiLock abs;
  abs.active = value != 0.0;
  abs.settings.utilisation = utilisation;
  abs.settings.rear_select_low = value == 2.0;
  if (!abs.active) {
    manoeuvre.notes.push_back("no ABS: wheels may lock");
  } else {
    manoeuvre.notes.push_back(
        "ideal ABS stand-in active: each wheel's brake torque capped at " + number(utilisation) +
        " mu Fz R with the mu of that wheel's own road path (a best-case bound, not an ABS algorithm; the tire "
        "keeps at most sqrt(1 - " +
        number(utilisation) + "^2) mu Fz for cornering)" +
        (value == 2.0 ? "; rear axle select-low (both rear wheels on the lower cap)" : "; individual control"));
  }
  return abs;
}

Phase brake_phase(double pressure, double rise, const AntiLock& abs, SteeringControl steering) {
  Phase phase;
  phase.name = "braking";
  phase.duration = 120.0;
  phase.longitudinal = PedalStep{0.0, pressure, rise, abs.active, abs.settings};
  phase.steering = std::move(steering);
  phase.end.ground_speed_at_most = 0.01;
  phase.end.hold = 1.0;
  return phase;
}

// Speed over ground sqrt(v_x^2 + v_y^2): a car that yaws on split mu slides sideways, and its v_x
// alone would read "stopped" once it has turned 90 degrees.
std::vector<double> ground_speed(const Recording& recording) {
  std::vector<double> speed(recording.size());
  for (std::size_t i = 0; i < recording.size(); ++i)
    speed[i] = portable::hypot(recording.speed[i], recording.lateral_velocity[i]);
  return speed;
}

// The first sample of `range` at or below `standstill` over ground, else the last one.
std::size_t stop_index(const Recording& recording, SampleRange range) {
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (portable::hypot(recording.speed[i], recording.lateral_velocity[i]) <= standstill) return i;
  }
  return range.last > range.first ? range.last - 1 : range.first;
}

void add_stopping(Summary& summary, const Recording& recording, SampleRange range) {
  const std::vector<double> speed = ground_speed(recording);
  const StoppingPerformance stop = stopping_performance(recording.time, speed, range, standstill);
  summary.add("braking_initial_speed", stop.initial_speed / km_per_h, "km/h", "");
  summary.add("stopping_time", stop.stopped ? stop.time : unset, "s",
              "from the brake application to 0.05 m/s over ground");
  summary.add("stopping_distance", stop.stopped ? stop.distance : unset, "m", "path length of the CG");
  summary.add("mean_deceleration", stop.stopped ? stop.mean_deceleration : unset, "m/s^2", "v0^2 / (2 distance)");
}

// Yaw moment of the brake and drive forces about the CG: t_f/2 (F_x,fr - F_x,fl) + t_r/2 (F_x,rr -
// F_x,rl), in the wheel frames (the road-wheel angles of straight braking are small). Positive turns
// left (ISO 8855): more braking on the left.
std::vector<double> longitudinal_force_yaw_moment(const Recording& recording, const VehicleParameters& parameters) {
  using namespace wheel;
  const double front = 0.5 * parameters.chassis.track_front, rear = 0.5 * parameters.chassis.track_rear;
  std::vector<double> moment(recording.size());
  for (std::size_t i = 0; i < recording.size(); ++i) {
    moment[i] = front * (recording.longitudinal_force[front_right][i] - recording.longitudinal_force[front_left][i]) +
                rear * (recording.longitudinal_force[rear_right][i] - recording.longitudinal_force[rear_left][i]);
  }
  return moment;
}

double locked_time(const Recording& recording, SampleRange range) {
  double locked = 0.0;  // s with any wheel below -0.9 slip
  for (std::size_t i = range.first; i < range.last; ++i) {
    for (std::size_t w = 0; w < wheel::count; ++w) {
      if (recording.slip_ratio[w][i] < -0.9) {
        locked += recording.step_size;
        break;
      }
    }
  }
  return locked;
}

// ---------------------------------------------------------------------------------------------------
// Split-mu straight braking

Manoeuvre build_split_mu_braking(const ScenarioContext& context) {
  const double speed = speed_option(context);
  const double left = friction_option(context, "mu-left");
  const double right = friction_option(context, "mu-right");
  const double steering = context.option("steering");
  require(steering == 0.0 || steering == 1.0, "steering",
          "be 0 (steering wheel held straight) or 1 (a path-following driver holds the lane)");
  Manoeuvre manoeuvre;
  manoeuvre.name = "split-mu braking";
  manoeuvre.initial_speed = speed;
  if (context.settings().model.value_or(context.parameters().model) == ModelKind::bicycle) {
    manoeuvre.notes.push_back(
        "the bicycle model has one tire per axle: a split mu bounds each axle by the mean of its wheels' "
        "friction and gives no yaw moment (use the two-track model)");
  }
  manoeuvre.road_layout = std::make_shared<const PiecewiseRoad>(PiecewiseRoad::split(left, right));
  SteeringControl control = SteeringProfile{Profile::constant(0.0)};
  if (steering == 1.0) {
    PathFollowerSettings driver;
    control = FollowPath{PolylinePath::from_lateral_profile([](double) { return 0.0; }, straight_length, 1.0), driver};
    manoeuvre.notes.push_back(
        "a path-following driver holds the lane (the line y = 0 of the start); its peak "
        "steering-wheel angle is the correction the yaw moment needs");
  } else {
    manoeuvre.notes.push_back("steering wheel held straight (open loop): the heading change is the pull");
  }
  Phase cruise_phase = cruise("cruise", speed, lead_time);
  cruise_phase.steering = control;
  manoeuvre.phases.push_back(std::move(cruise_phase));
  const AntiLock abs = anti_lock(context, manoeuvre);
  manoeuvre.phases.push_back(brake_phase(full_pressure(context), rise_option(context), abs, control));
  manoeuvre.notes.push_back("road: friction " + number(left) + " on the left wheel path, " + number(right) +
                            " on the right, from the start");
  return manoeuvre;
}

void analyse_split_mu_braking(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                              Summary& summary) {
  const SampleRange range = phase_range(recording, "braking");
  if (range.last <= range.first) return;
  add_stopping(summary, recording, range);
  const std::size_t start = range.first, stop = stop_index(recording, range);
  const SampleRange until_stop{start, stop + 1};
  const std::vector<double> moment = longitudinal_force_yaw_moment(recording, context.parameters());
  // The disturbance while the car still points along the road: until the stop or a 20 deg heading
  // change, whichever is first (a car that spins turns its brake forces away from the road).
  std::size_t straight = start;
  while (straight < stop && std::abs(recording.heading[straight] - recording.heading[start]) < 20.0 * degree) {
    ++straight;
  }
  summary.add("yaw_moment_peak", peak(recording.time, moment, SampleRange{start, straight + 1}).value, "N*m",
              "largest |t/2 (F_x,right - F_x,left)| summed over both axles, signed (positive = to the left), "
              "until the stop or a 20 deg heading change");
  summary.add("yaw_rate_peak", to_degrees(peak(recording.time, recording.yaw_rate, until_stop).value), "deg/s",
              "largest |yaw rate| until the stop, signed");
  summary.add("heading_change_at_stop", to_degrees(recording.heading[stop] - recording.heading[start]), "deg",
              "from the brake application to the stop; negative = turned right (ISO 8855)");
  summary.add("lateral_deviation_at_stop", recording.position_y[stop] - recording.position_y[start], "m",
              "of the CG, across the lane; positive = to the left");
  summary.add("steering_wheel_angle_peak",
              to_degrees(peak(recording.time, recording.steering_wheel_angle, until_stop).value), "deg",
              "largest |steering-wheel angle| until the stop, signed: the correction (0 when held straight)");
  summary.add("sideslip_angle_peak", to_degrees(peak(recording.time, recording.sideslip_angle, until_stop).value),
              "deg", "");
  summary.add("wheel_locked_time", locked_time(recording, until_stop), "s", "time with any slip ratio below -0.9");
}

// ---------------------------------------------------------------------------------------------------
// Mu-jump braking

Manoeuvre build_mu_jump_braking(const ScenarioContext& context) {
  const double speed = speed_option(context);
  const double before = friction_option(context, "mu-before");
  const double after = friction_option(context, "mu-after");
  const double jump_after = context.option("jump-after");
  require(jump_after >= 0.0 && jump_after <= 1000.0, "jump-after", "be within [0, 1000] m");
  Manoeuvre manoeuvre;
  manoeuvre.name = "mu-jump braking";
  manoeuvre.initial_speed = speed;
  // The car cruises lead_time at `speed` (the speed controller holds it within millimetres of travel):
  // the front axle is at speed*lead_time + l_f when the brakes go on.
  const double jump = speed * lead_time + context.parameters().chassis.cg_to_front_axle + jump_after;
  manoeuvre.road_layout = std::make_shared<const PiecewiseRoad>(StepFunction{{0.0, jump}, {before, after}},
                                                                StepFunction{{0.0, jump}, {before, after}},
                                                                StepFunction{0.0}, StepFunction{0.0});
  manoeuvre.phases.push_back(cruise("cruise", speed, lead_time));
  const AntiLock abs = anti_lock(context, manoeuvre);
  manoeuvre.phases.push_back(
      brake_phase(full_pressure(context), rise_option(context), abs, SteeringProfile{Profile::constant(0.0)}));
  manoeuvre.notes.push_back("road: friction " + number(before) + " up to " + number(jump) + " m, " + number(after) +
                            " beyond (the front wheels reach it about " + number(jump_after) +
                            " m after the brake application)");
  return manoeuvre;
}

void analyse_mu_jump_braking(const ScenarioContext& context, const Manoeuvre&, const Recording& recording,
                             Summary& summary) {
  const SampleRange range = phase_range(recording, "braking");
  if (range.last <= range.first) return;
  add_stopping(summary, recording, range);
  const std::size_t start = range.first, stop = stop_index(recording, range);
  // The jump as the front axle meets it.
  const double jump =
      recording.road_distance[start] + context.parameters().chassis.cg_to_front_axle + context.option("jump-after");
  std::size_t at_jump = stop;
  for (std::size_t i = start; i < stop; ++i) {
    if (recording.road_distance[i] + context.parameters().chassis.cg_to_front_axle >= jump) {
      at_jump = i;
      break;
    }
  }
  const double t0 = recording.time[start];
  const bool reached = at_jump < stop;
  summary.add("jump_time", reached ? recording.time[at_jump] - t0 : unset, "s",
              "from the brake application until the front axle reaches the friction change");
  summary.add("speed_at_jump", reached ? recording.speed[at_jump] / km_per_h : unset, "km/h", "");
  const SampleRange before = time_range(recording, t0 + 0.3, recording.time[at_jump]);
  const SampleRange after = reached ? time_range(recording, recording.time[at_jump] + 0.5, recording.time[stop] - 0.3)
                                    : SampleRange{stop, stop};
  summary.add("deceleration_before_jump",
              before.last > before.first ? -mean(recording.longitudinal_acceleration, before) : unset, "m/s^2",
              "mean from 0.3 s after the application to the jump");
  summary.add("deceleration_after_jump",
              after.last > after.first ? -mean(recording.longitudinal_acceleration, after) : unset, "m/s^2",
              "mean from 0.5 s after the jump to 0.3 s before the stop");
  summary.add("wheel_locked_time", locked_time(recording, SampleRange{start, stop + 1}), "s",
              "time with any slip ratio below -0.9");
}

// ---------------------------------------------------------------------------------------------------
// Braking in a turn (ISO 7975, steering wheel held)

Manoeuvre build_braking_in_turn(const ScenarioContext& context) {
  const double radius = context.option("radius");
  require(radius >= 10.0 && radius <= 1000.0, "radius", "be within [10, 1000] m");
  const double lateral = context.option("lateral-acceleration");
  require(lateral > 0.0 && lateral <= 10.0, "lateral-acceleration", "be within (0, 10] m/s^2");
  const double settle = context.option("settle");
  require(settle >= 1.0 && settle <= 60.0, "settle", "be within [1, 60] s");
  const double speed = std::sqrt(lateral * radius);
  require(speed < 120.0, "radius", "with --lateral-acceleration give a speed below 432 km/h");
  Manoeuvre manoeuvre;
  manoeuvre.name = "braking in a turn";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = context.road();
  const double steer = calibrated_steering(context, speed, lateral, manoeuvre);
  Phase turn = cruise("cornering", speed, settle);
  turn.steering = SteeringProfile{Profile::constant(steer)};
  manoeuvre.phases.push_back(std::move(turn));
  // Pressure: --pressure, else the static estimate for --deceleration (no load transfer, level road).
  double pressure = 0.0;
  const VehicleParameters& parameters = context.parameters();
  if (context.is_set("pressure")) {
    pressure = full_pressure(context);
  } else {
    const double deceleration = context.option("deceleration");
    require(deceleration > 0.0 && deceleration <= 15.0, "deceleration", "be within (0, 15] m/s^2");
    const double gain =
        2.0 * (parameters.brakes.torque_per_pressure_front + parameters.brakes.torque_per_pressure_rear);
    pressure = std::min(parameters.brakes.max_pressure,
                        parameters.total_mass() * deceleration * parameters.wheels.radius / gain);
    manoeuvre.notes.push_back("master-cylinder pressure " + number(pressure / bar) + " bar: brake torque of " +
                              number(deceleration) + " m/s^2 for the whole mass (static estimate)");
  }
  const AntiLock abs = anti_lock(context, manoeuvre);
  manoeuvre.phases.push_back(
      brake_phase(pressure, rise_option(context), abs, SteeringProfile{Profile::constant(steer)}));
  manoeuvre.notes.push_back(
      "steering wheel held at the cornering angle through the braking (ISO 7975 open loop); "
      "speed " +
      number(speed / km_per_h) + " km/h for " + number(lateral) + " m/s^2 on " + number(radius) + " m");
  return manoeuvre;
}

void analyse_braking_in_turn(const ScenarioContext&, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const SampleRange range = phase_range(recording, "braking");
  if (range.last <= range.first) return;
  add_stopping(summary, recording, range);
  const std::size_t start = range.first, stop = stop_index(recording, range);
  const double t0 = recording.time[start];
  const double r0 = recording.yaw_rate[start], v0 = recording.speed[start];
  // The circle being driven at the application: radius v/r, centre to the inside of the heading.
  const double radius = std::abs(r0) > 1e-6 ? v0 / r0 : unset;  // signed, positive = left turn
  const double psi0 = recording.heading[start];
  const double centre_x = recording.position_x[start] - radius * portable::sin(psi0);
  const double centre_y = recording.position_y[start] + radius * portable::cos(psi0);
  auto radial_deviation = [&](std::size_t i) {  // positive = outside the initial circle
    return portable::hypot(recording.position_x[i] - centre_x, recording.position_y[i] - centre_y) - std::abs(radius);
  };
  std::size_t t1 = start;  // 1 s after the application (or the stop, if sooner)
  while (t1 < stop && recording.time[t1] < t0 + 1.0 - 1e-9) ++t1;
  const double travelled = distance_travelled(recording.time, recording.speed, SampleRange{start, t1 + 1});
  summary.add("initial_radius", std::abs(radius), "m", "v/r at the brake application");
  summary.add("yaw_rate_at_application", to_degrees(r0), "deg/s", "");
  summary.add("yaw_rate_ratio_1s", recording.yaw_rate[t1] / r0, "-",
              "ISO 7975: yaw rate 1 s after the application over its value at the application");
  summary.add("yaw_rate_ratio_to_path_1s", recording.yaw_rate[t1] / (recording.speed[t1] / radius), "-",
              "yaw rate 1 s after the application over v/R0 (1 = still on the initial circle; > 1 turns in)");
  summary.add("lateral_acceleration_1s", recording.lateral_acceleration[t1], "m/s^2", "");
  summary.add("sideslip_angle_1s", to_degrees(recording.sideslip_angle[t1]), "deg", "");
  summary.add("heading_deviation_1s", to_degrees(recording.heading[t1] - psi0 - travelled / radius), "deg",
              "heading change beyond that of the initial circle (positive = turned further left)");
  summary.add("radial_deviation_1s", radial_deviation(t1), "m", "positive = outside the initial circle");
  summary.add("radial_deviation_at_stop", radial_deviation(stop), "m", "positive = outside the initial circle");
  summary.add("wheel_locked_time", locked_time(recording, SampleRange{start, stop + 1}), "s",
              "time with any slip ratio below -0.9");
}

}  // namespace

ScenarioDefinition split_mu_braking() {
  return {
      "split_mu_braking",
      "full braking on split mu (different friction left and right) from 100 km/h, steering held or lane kept",
      "ESC/ABS split-mu test practice (ISO 14512 straight braking on split mu)",
      join({brake_options(100.0),
            {{"mu-left", "-", 0.2, "friction of the left wheel path"},
             {"mu-right", "-", 0.9, "friction of the right wheel path"},
             {"steering", "-", 0.0, "0: steering wheel held straight; 1: a path-following driver holds the lane"}}}),
      &build_split_mu_braking,
      &analyse_split_mu_braking};
}

ScenarioDefinition mu_jump_braking() {
  return {"mu_jump_braking",
          "full braking from 100 km/h onto a friction change (high to low mu) a distance after the application",
          "ESC/ABS mu-jump test practice",
          join({brake_options(100.0),
                {{"mu-before", "-", 0.9, "friction before the jump"},
                 {"mu-after", "-", 0.2, "friction after the jump"},
                 {"jump-after", "m", 15.0, "distance the front axle travels after the application to the jump"}}}),
          &build_mu_jump_braking,
          &analyse_mu_jump_braking};
}

ScenarioDefinition braking_in_turn() {
  return {"braking_in_turn",
          "braking from steady-state cornering with the steering wheel held (ISO 7975)",
          "ISO 7975 (open-loop braking in a turn)",
          join({{{"radius", "m", 100.0, "initial circle radius"},
                 {"lateral-acceleration", "m/s^2", 4.0, "initial lateral acceleration (sets the speed)"},
                 {"settle", "s", 5.0, "steady cornering before the brake application"},
                 {"deceleration", "m/s^2", 5.0, "sets the brake pressure when --pressure is not given"},
                 {"pressure", "bar", unset, "master-cylinder pressure; default: from --deceleration"},
                 {"rise", "s", 0.1, "pressure ramp time"},
                 {"abs", "-", 0.0,
                  "0: no ABS; 1: the ideal ABS stand-in (anti_lock_brake.hpp); 2: the same, rear select-low"},
                 {"abs-utilisation", "-", 0.8,
                  "share of mu Fz R the ABS stand-in lets each brake apply (0.8 keeps 0.6 mu Fz for cornering)"}},
                road_options()}),
          &build_braking_in_turn,
          &analyse_braking_in_turn};
}

}  // namespace hilemu::emulator::manoeuvres::definitions
