#pragma once
// The lateral driver: curvature feed-forward plus look-ahead feedback.
//  - feed-forward: the steady-state road-wheel angle for the path curvature a little ahead (averaged
//    over a short stretch, as a driver reads the road), delta_ff = (L + K v²) kappa, with the
//    understeer gradient K of the linear single-track model of the preset (its cornering
//    stiffnesses), so the driver does not need an error to turn;
//  - feedback on the lateral offset of a point l_p ahead on the vehicle's axis,
//    e_p = e + l_p sin(heading error), delta_fb = -g (2 L / l_p²) e_p. This is pure pursuit linearised
//    (pure pursuit with look-ahead l_p is exactly this law for small errors, g = 1); the look-ahead grows
//    with speed, l_p = max(minimum, T_p v), which keeps the loop damped at speed.
// An optional integral of the offset removes what is left on a constant-radius circle (ISO 4138), and a
// rate limit keeps the hands human.

#include <memory>

#include "emulator/manoeuvres/path.hpp"
#include "emulator/vehicle_outputs.hpp"
#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator::manoeuvres {

struct PathFollowerSettings {
  double preview_time = 0.6;            // s, T_p of the feedback look-ahead
  double minimum_preview = 4.0;         // m
  double feedback_gain = 1.0;           // g (1 = linearised pure pursuit)
  double feedforward_time = 0.15;       // s, curvature read from this far ahead of the front axle ...
  double feedforward_window = 0.3;      // s, ... averaged over this much further road (at least 2 m)
  bool understeer_compensation = true;  // K v² term of the feed-forward
  double offset_integral_gain = 0.0;    // rad of road-wheel angle per (m·s) of lateral offset
  double max_steering_rate = 15.0;      // rad/s at the steering wheel (860 deg/s, an emergency rate)
  double max_steering_angle = 12.0;     // rad at the steering wheel (about two turns)
};

class PathFollower {
 public:
  PathFollower(std::shared_ptr<const Path> path, const VehicleParameters& parameters,
               const PathFollowerSettings& settings);

  // Starts from the current steering-wheel angle (rad) and position.
  void reset(const VehicleOutputs& outputs);
  // Steering-wheel angle (rad) for the next `dt` seconds.
  double update(const VehicleOutputs& outputs, double dt);

  double lateral_offset() const { return lateral_offset_; }            // m, vehicle CG left of the path
  double station() const { return station_; }                          // m, of the CG along the path
  double understeer_gradient() const { return understeer_gradient_; }  // rad/(m/s²), feed-forward's K
  const Path& path() const { return *path_; }

 private:
  std::shared_ptr<const Path> path_;
  PathFollowerSettings settings_;
  double wheelbase_ = 0.0;
  double front_ = 0.0;  // m, CG to front axle
  double ratio_ = 0.0;  // steering ratio
  double understeer_gradient_ = 0.0;
  ProjectionMemory projection_;  // of the path's projection of the CG, step to step
  double station_ = 0.0;
  double lateral_offset_ = 0.0;
  double integral_ = 0.0;
  double steering_ = 0.0;
};

}  // namespace hilemu::emulator::manoeuvres
