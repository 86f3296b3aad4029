// Seed 001's 180 s handling campaign (section 3) on one continuous run: straight acceleration and
// braking, a crosswind pulse, constant-steer cornering with rising speed, a tight turn, braking and
// accelerating in the curve, and a quasi-static steering sweep.
//
// The seed's phase list is not drivable as written (its steering angles and speeds together exceed any
// car's grip); docs/validation.md explains each choice made here so the phases keep their purpose:
//  - 30-90 s: 100 deg steering-wheel angle held while the speed rises 10 -> 25 m/s (yaw rate against
//    speed, seed Fig. 10); the wheel returns to centre and the car slows to 7 m/s for the tight turn.
//  - 90-110 s: steering ramp 0 -> 300 deg in 2 s at 7 m/s (a tight turn).
//  - 110-120 s: braking in that curve at 0.5 g, which stops the car from 7 m/s; the wheel then unwinds.
//  - 120-130 s: acceleration in a curve toward 40 m/s with a small constant angle (30 deg): at 40 m/s
//    only some 100 deg of steering-wheel angle are within grip.
//  - 130-180 s: sweep +30 -> -120 deg (the seed's "+300 to -1200" scaled by 1/10) at a 40 m/s target.
//  - 20-30 s: the crosswind pulse at 25 s blows across the straight (earth-frame wind along Y, from the
//    right), with the steering wheel held straight: the driver does not correct, so the lateral
//    deviation and yaw rate are the car's own crosswind sensitivity (as in ISO 12021 open loop).

#include <algorithm>
#include <cmath>

#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres::definitions {

using namespace support;

namespace {

constexpr double half_g = 0.5 * standard_gravity;  // seed 001: braking in curve at 0.5 g
constexpr double end_time = 180.0;

Manoeuvre build_campaign(const ScenarioContext& context) {
  const double corner = context.option("corner-steer") * degree;
  const double tight = context.option("tight-steer") * degree;
  const double sweep_start = context.option("sweep-start") * degree;
  const double sweep_end = context.option("sweep-end") * degree;
  const double wind = context.option("wind");
  for (const char* name : {"corner-steer", "tight-steer", "sweep-start", "sweep-end"}) {
    require(std::abs(context.option(name)) <= 720.0, name, "be within +-720 deg");
  }
  require(wind >= -60.0 && wind <= 60.0, "wind", "be within +-60 m/s");

  Manoeuvre manoeuvre;
  manoeuvre.name = "seed 001 campaign";
  manoeuvre.initial_speed = 5.0;  // seed 001 Fig. 6: V0 = 5 m/s
  manoeuvre.road = context.road();
  const double stop_in_curve = 110.0 + 7.0 / half_g;
  Phase phase;
  phase.name = "campaign";
  phase.duration = end_time;
  phase.longitudinal = SpeedTracking{Profile::piecewise_linear({{0.0, 5.0},
                                                                {15.0, 40.0},  // straight acceleration
                                                                {20.0, 10.0},  // straight braking
                                                                {31.0, 10.0},  // crosswind
                                                                {86.0, 25.0},  // constant-steer cornering
                                                                {87.0, 25.0},
                                                                {90.0, 7.0},           // slow down for the tight turn
                                                                {110.0, 7.0},          // tight turn
                                                                {stop_in_curve, 0.0},  // braking in curve
                                                                {120.0, 0.0},
                                                                {130.0, 40.0},        // acceleration in curve
                                                                {end_time, 40.0}})};  // sweep
  phase.steering = SteeringProfile{Profile::piecewise_linear({{0.0, 0.0},
                                                              {30.0, 0.0},
                                                              {31.0, corner},
                                                              {86.0, corner},
                                                              {87.0, 0.0},
                                                              {90.0, 0.0},
                                                              {92.0, tight},
                                                              {118.0, tight},
                                                              {120.0, sweep_start},
                                                              {130.0, sweep_start},
                                                              {end_time, sweep_end}})};
  phase.crosswind = Profile::piecewise_linear({{24.75, 0.0}, {25.0, wind}, {26.0, wind}, {26.25, 0.0}});
  manoeuvre.phases.push_back(std::move(phase));
  manoeuvre.notes.push_back("crosswind pulse of " + number(wind) +
                            " m/s from the right at 25 s (24.75-26.25 s), steering wheel held straight");
  manoeuvre.notes.push_back("phases adapted to stay drivable (see docs/validation.md): cornering 10 -> 25 m/s at " +
                            number(to_degrees(corner)) + " deg, tight turn at 7 m/s, sweep " +
                            number(to_degrees(sweep_start)) + " -> " + number(to_degrees(sweep_end)) + " deg");
  return manoeuvre;
}

void analyse_campaign(const ScenarioContext& context, const Manoeuvre&, const Recording& recording, Summary& summary) {
  const std::size_t n = recording.size();
  std::vector<double> error(n);
  for (std::size_t i = 0; i < n; ++i) error[i] = recording.target_speed[i] - recording.speed[i];
  auto at = [&](double time) {
    const SampleRange r = time_range(recording, time, time + recording.step_size);
    return std::min(r.first, n - 1);
  };

  const SampleRange acceleration = time_range(recording, 0.0, 15.0);
  summary.add("acceleration_speed_at_15_s", recording.speed[at(15.0)], "m/s", "target 40 m/s");
  summary.add("acceleration_tracking_rms", root_mean_square(error, acceleration), "m/s", "target - speed, 0-15 s");
  const SampleRange braking = time_range(recording, 15.0, 20.0);
  summary.add("braking_speed_at_20_s", recording.speed[at(20.0)], "m/s", "target 10 m/s");
  summary.add("braking_deceleration_peak", minimum(recording.time, recording.longitudinal_acceleration, braking).value,
              "m/s^2", "");
  // Crosswind: deviation from the straight line the car drove when the gust began (its pose at
  // 24.75 s), positive to the left (downwind for a wind from the right).
  const std::size_t gust = at(24.75);
  const double x0 = recording.position_x[gust], y0 = recording.position_y[gust], heading0 = recording.heading[gust];
  std::vector<double> deviation(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    deviation[i] = (recording.position_y[i] - y0) * portable::cos(heading0) -
                   (recording.position_x[i] - x0) * portable::sin(heading0);
  }
  const SampleRange crosswind = time_range(recording, 24.75, 30.0);
  summary.add("crosswind_lateral_deviation_peak", peak(recording.time, deviation, crosswind).value, "m",
              "largest offset from the line driven when the gust began (24.75-30 s), steering held straight");
  summary.add("crosswind_lateral_deviation_at_30_s", deviation[at(30.0)], "m", "");
  summary.add("crosswind_heading_change", to_degrees(recording.heading[at(30.0)] - heading0), "deg",
              "heading(30 s) - heading(24.75 s)");
  summary.add("crosswind_yaw_rate_peak", to_degrees(peak(recording.time, recording.yaw_rate, crosswind).value), "deg/s",
              "");
  summary.add("crosswind_lateral_acceleration_peak",
              peak(recording.time, recording.lateral_acceleration, crosswind).value, "m/s^2", "");

  const SampleRange cornering = time_range(recording, 31.0, 86.0);
  const Extremum yaw = peak(recording.time, recording.yaw_rate, cornering);
  summary.add("cornering_yaw_rate_peak", to_degrees(yaw.value), "deg/s", "constant steer, speed 10 -> 25 m/s");
  summary.add("cornering_speed_at_yaw_rate_peak", recording.speed[yaw.index], "m/s",
              "seed 001's reading of the characteristic velocity (Fig. 10)");
  summary.add("cornering_lateral_acceleration_peak",
              peak(recording.time, recording.lateral_acceleration, cornering).value, "m/s^2", "");

  const SampleRange tight = time_range(recording, 100.0, 110.0);
  const double tight_speed = mean(recording.speed, tight);
  const double tight_yaw = mean(recording.yaw_rate, tight);
  summary.add("tight_turn_speed", tight_speed, "m/s", "mean, 100-110 s");
  summary.add("tight_turn_radius", tight_speed / tight_yaw, "m", "v / r, 100-110 s");
  summary.add("tight_turn_lateral_acceleration", mean(recording.lateral_acceleration, tight), "m/s^2", "");
  summary.add("tight_turn_roll_angle", to_degrees(mean(recording.roll_angle, tight)), "deg", "");

  const SampleRange curve_braking = time_range(recording, 110.0, 118.0);
  summary.add("curve_braking_deceleration_peak",
              minimum(recording.time, recording.longitudinal_acceleration, curve_braking).value, "m/s^2",
              "target 0.5 g");
  const SampleRange curve_acceleration = time_range(recording, 120.0, 130.0);
  summary.add("curve_acceleration_speed_at_130_s", recording.speed[at(130.0)], "m/s", "target 40 m/s");
  summary.add("curve_acceleration_peak",
              maximum(recording.time, recording.longitudinal_acceleration, curve_acceleration).value, "m/s^2", "");

  const SampleRange sweep = time_range(recording, 130.0, end_time + recording.step_size);
  add_steady_state_gradients(context, recording, sweep, summary);
  double torque = 0.0;
  std::size_t count = 0;
  for (std::size_t i = sweep.first; i < sweep.last; ++i) {
    if (std::abs(std::abs(recording.lateral_acceleration[i]) - 5.0) <= 0.25) {
      torque += std::abs(recording.column_torque[i]);
      ++count;
    }
  }
  summary.add("steering_torque_at_5_m_s2",
              count > 0 ? torque / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN(), "N*m",
              "mean |torsion-bar torque| at |ay| = 5 +- 0.25 m/s^2 in the sweep (seed 001 Fig. 14: 2.5 N*m)");
  summary.add("sweep_lateral_acceleration_peak", peak(recording.time, recording.lateral_acceleration, sweep).value,
              "m/s^2", "");
  summary.add("speed_tracking_rms", root_mean_square(error, {0, n}), "m/s", "whole run");
}

}  // namespace

ScenarioDefinition campaign_180s() {
  return {"campaign_180s",
          "seed 001's 180 s campaign: acceleration, braking, crosswind, cornering, sweep",
          "seed 001 section 3, sections 4.1-4.6",
          {{"corner-steer", "deg", 100.0, "steering-wheel angle of the 30-90 s cornering"},
           {"tight-steer", "deg", 300.0, "steering-wheel angle of the 90-110 s tight turn"},
           {"sweep-start", "deg", 30.0, "steering-wheel angle at 120-130 s and at the start of the sweep"},
           {"sweep-end", "deg", -120.0, "steering-wheel angle at the end of the sweep (180 s)"},
           {"wind", "m/s", 15.0, "crosswind pulse at 25 s: wind speed from the right (negative: from the left)"},
           {"ay-min", "m/s^2", 0.5, "lower |lateral acceleration| of the sweep's gradient fits"},
           {"ay-max", "m/s^2", 4.0, "upper |lateral acceleration| of the sweep's gradient fits"},
           {"mu", "-", 0.9, "peak tire-road friction coefficient (seed 001 section 2.5: 0.9)"},
           {"mu-right", "-", unset, "friction of the right-hand wheels (split mu); default: same as --mu"}},
          &build_campaign,
          &analyse_campaign};
}

}  // namespace hilemu::emulator::manoeuvres::definitions
