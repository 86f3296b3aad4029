#pragma once
// What the two-track model's subsystems (suspension, tire contact, body, wheels, steering; one header
// each in this folder) share: the constants derived once from the parameters, the context held over one
// sub-step, and the detail the step's last RK stage records for the outputs. Plain structs, so that every
// subsystem function inlines into the RK stage (no virtual call, no copy).

#include "emulator/wheel.hpp"

namespace hilemu::emulator::two_track {

// Derived from the parameters in TwoTrackModel's constructor (the formulas are there).
struct Constants {
  double mass, inverse_mass, gravity;
  double front, rear, wheelbase, inverse_wheelbase, half_track_front, half_track_rear;
  double inverse_track_front, inverse_track_rear;
  PerWheel<double> x, y;                       // wheel positions relative to the CG
  double static_load_front, static_load_rear;  // N per axle on level ground
  double sprung_mass, roll_arm, pitch_arm;
  double roll_stiffness_front, roll_stiffness_rear, roll_damping_front, roll_damping_rear;
  double roll_stiffness, roll_damping, pitch_stiffness, pitch_damping;
  double geometric_lateral_front, geometric_lateral_rear, geometric_longitudinal;
  // Suspension travel (m, positive = compression) per rad of body roll / pitch: the suspension's share
  // of the angle (the tire is in series) times the lever arm; the stops (in series with the tire).
  double travel_per_roll_front, travel_per_roll_rear, travel_per_pitch_front, travel_per_pitch_rear;
  PerWheel<double> bump_travel, rebound_travel;
  double free_travel_front, free_travel_rear;  // m, the smaller of bump and rebound travel
  double stop_stiffness, stop_compliance;      // series(stop, tire) N/m; 1/stop m/N (the stop's own)
  double inverse_roll_inertia, inverse_pitch_inertia, inverse_yaw_inertia;
  double drag_height;
  double radius, rolling_resistance;
  PerWheel<double> inverse_wheel_inertia;
  double inverse_peak_slip, static_friction_speed;  // falling force-slip curves at low speed
  double pneumatic_trail, mechanical_trail;
  bool tire_aligning;  // the kingpin torque from the tire's own aligning moment (tires.aligning_torque = "tir")
  double hold_stiffness, hold_damping, park_torque;
  // Camber in the tire's ISO signs: gamma = inclination_static + inclination_per_roll * roll (the static
  // camber turned into ISO per side, the roll camber the same on both sides: the wheels lean with the body).
  bool camber;  // any of them non-zero (else every wheel's camber stays an exact 0)
  PerWheel<double> inclination_static, inclination_per_roll;
};

// Held over one sub-step.
struct StageContext {
  double heading0, sin_heading0, cos_heading0;
  double steer0;  // mean road-wheel angle at the sub-step start
  PerWheel<double> steer_angle0, sin_steer0, cos_steer0, steer_gain;
  PerWheel<double> capacity;  // N·m, brake + park lock
  PerWheel<double> friction;
  double sin_grade;
  double normal_gravity_factor;               // cos(grade) cos(bank): the share of the weight on the road normal
  double lateral_gravity;                     // m/s^2, g cos(grade) sin(bank): gravity towards -y
  double specific_force_x, specific_force_y;  // previous sub-step, for geometric load transfer
  double wind_x, wind_y;                      // m/s, earth frame
};

// Everything the outputs need besides the state.
struct Detail {
  PerWheel<double> longitudinal_force, lateral_force, vertical_force, brake_torque, drive_torque, road_wheel_angle;
  PerWheel<double> slip_ratio, tan_slip_angle, suspension_travel, camber;
  double longitudinal_acceleration, lateral_acceleration, specific_force_x, specific_force_y;
  double torsion_bar, assist, kingpin_torque;
  double aero_longitudinal, aero_lateral;
};

// sin and cos of (angle0 + delta) from those of angle0, for the small |delta| of one sub-step.
inline void rotate(double sin0, double cos0, double delta, double& sine, double& cosine) {
  const double d2 = delta * delta;
  const double cos_delta = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
  const double sin_delta = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
  sine = sin0 * cos_delta + cos0 * sin_delta;
  cosine = cos0 * cos_delta - sin0 * sin_delta;
}

}  // namespace hilemu::emulator::two_track
