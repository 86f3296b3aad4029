#pragma once
// Suspension of the two-track model (docs/model.md sections 5-6): the travel at each wheel from body roll
// (positive = right side down) and pitch (nose down), the bump/rebound stop forces beyond the travel
// limits (positive pushes the body up; their moments resist roll and pitch and transfer load like the
// springs do), and the vertical wheel loads.

#include <algorithm>
#include <cmath>

#include "emulator/two_track/constants.hpp"

namespace hilemu::emulator::two_track {

struct SuspensionTravel {
  PerWheel<double> travel{};                           // m, positive = bump, linear share of roll and pitch
  PerWheel<double> stop{0.0, 0.0, 0.0, 0.0};           // N, stop forces
  double stop_roll_front = 0.0, stop_roll_rear = 0.0;  // N·m, their roll moments per axle
  double stop_pitch = 0.0;                             // N·m, their pitch moment
};

inline SuspensionTravel suspension_travel(const Constants& c, double roll, double pitch) {
  using namespace wheel;
  const double roll_front = c.travel_per_roll_front * roll, roll_rear = c.travel_per_roll_rear * roll;
  const double pitch_front = c.travel_per_pitch_front * pitch, pitch_rear = c.travel_per_pitch_rear * pitch;
  SuspensionTravel s;
  s.travel = {pitch_front - roll_front, pitch_front + roll_front, -pitch_rear - roll_rear, -pitch_rear + roll_rear};
  // Skipped (with exactly the same zero result) while no wheel can be past a stop.
  if (std::abs(roll_front) + std::abs(pitch_front) > c.free_travel_front ||
      std::abs(roll_rear) + std::abs(pitch_rear) > c.free_travel_rear) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      s.stop[i] = c.stop_stiffness *
                  (std::max(0.0, s.travel[i] - c.bump_travel[i]) + std::min(0.0, s.travel[i] + c.rebound_travel[i]));
    }
    s.stop_roll_front = c.half_track_front * (s.stop[front_right] - s.stop[front_left]);
    s.stop_roll_rear = c.half_track_rear * (s.stop[rear_right] - s.stop[rear_left]);
    s.stop_pitch =
        c.front * (s.stop[front_left] + s.stop[front_right]) - c.rear * (s.stop[rear_left] + s.stop[rear_right]);
  }
  return s;
}

// Vertical loads: static + elastic transfer (roll/pitch states and the stops) + geometric transfer
// (previous sub-step's specific force) + aero drag `drag` (N, positive) at its height; clipped at zero
// (a lifted wheel). A transfer larger than an axle's (or a wheel's) load lifts it: the transfer is
// clipped there, so the lifted wheel carries exactly zero and the total stays m*g*cos(grade)*cos(bank).
inline PerWheel<double> wheel_loads(const Constants& c, const StageContext& context, const SuspensionTravel& s,
                                    double roll, double roll_rate, double pitch, double pitch_rate, double drag) {
  const double static_front = c.static_load_front * context.normal_gravity_factor;
  const double static_rear = c.static_load_rear * context.normal_gravity_factor;
  const double pitch_transfer =
      std::clamp(((c.pitch_stiffness * pitch + c.pitch_damping * pitch_rate + s.stop_pitch) -
                  (c.geometric_longitudinal * context.specific_force_x + c.drag_height * drag)) *
                     c.inverse_wheelbase,
                 -static_front, static_rear);
  const double axle_front = static_front + pitch_transfer;
  const double axle_rear = static_rear - pitch_transfer;
  const double half_front = 0.5 * axle_front, half_rear = 0.5 * axle_rear;
  const double lateral_front = std::clamp((c.roll_stiffness_front * roll + c.roll_damping_front * roll_rate +
                                           s.stop_roll_front + c.geometric_lateral_front * context.specific_force_y) *
                                              c.inverse_track_front,
                                          -half_front, half_front);
  const double lateral_rear = std::clamp((c.roll_stiffness_rear * roll + c.roll_damping_rear * roll_rate +
                                          s.stop_roll_rear + c.geometric_lateral_rear * context.specific_force_y) *
                                             c.inverse_track_rear,
                                         -half_rear, half_rear);
  return {half_front - lateral_front, half_front + lateral_front, half_rear - lateral_rear, half_rear + lateral_rear};
}

}  // namespace hilemu::emulator::two_track
