#pragma once
// The body of the two-track model (docs/model.md sections 3 and 6): the tire forces turned into the
// vehicle frame and summed with the aerodynamic forces, the planar equations of motion (seed 000 eqs.
// 1-4 corrected, gravity in the road plane) and the roll and pitch of the sprung mass (seed 000 eqs.
// 14-15 with ISO signs, a_x in the pitch equation).

#include "emulator/aerodynamics.hpp"
#include "emulator/tires/tire_carcass.hpp"
#include "emulator/two_track/constants.hpp"
#include "emulator/two_track/suspension.hpp"

namespace hilemu::emulator::two_track {

struct BodyForces {
  double specific_x, specific_y;  // m/s^2, what an accelerometer reads (forces over mass)
  double yaw_moment;              // N·m
};

// `force`: the transmitted tire forces in the wheel frames; `drag` = -aero.longitudinal.
inline BodyForces body_forces(const Constants& c, const PerWheel<ContactForce>& force,
                              const PerWheel<double>& sin_steer, const PerWheel<double>& cos_steer,
                              const AeroForces& aero, double drag) {
  using namespace wheel;
  PerWheel<double> fx_body, fy_body;
  for (std::size_t i = 0; i < 2; ++i) {
    fx_body[i] = force[i].longitudinal * cos_steer[i] - force[i].lateral * sin_steer[i];
    fy_body[i] = force[i].longitudinal * sin_steer[i] + force[i].lateral * cos_steer[i];
  }
  for (std::size_t i = 2; i < wheel::count; ++i) {
    fx_body[i] = force[i].longitudinal;
    fy_body[i] = force[i].lateral;
  }
  // Left/right pairs are summed first so that mirrored inputs give exactly mirrored results.
  const double sum_fx = (fx_body[front_left] + fx_body[front_right]) + (fx_body[rear_left] + fx_body[rear_right]);
  const double sum_fy = (fy_body[front_left] + fy_body[front_right]) + (fy_body[rear_left] + fy_body[rear_right]);
  const double yaw_moment =
      ((c.front * (fy_body[front_left] + fy_body[front_right]) - c.rear * (fy_body[rear_left] + fy_body[rear_right])) +
       (c.half_track_front * (fx_body[front_right] - fx_body[front_left]) +
        c.half_track_rear * (fx_body[rear_right] - fx_body[rear_left]))) +
      aero.yaw_moment;
  return {(sum_fx - drag) * c.inverse_mass, (sum_fy + aero.lateral) * c.inverse_mass, yaw_moment};
}

// The body's velocity states (vehicle frame), pose (earth frame) and roll/pitch, with their rates.
struct BodyState {
  double vx, vy, r;
  double sin_heading, cos_heading;
  double roll, roll_rate, pitch, pitch_rate;
};
struct BodyRates {
  double vx, vy, r;
  double position_x, position_y, heading;
  double roll, roll_rate, pitch, pitch_rate;
};

inline BodyRates body_rates(const Constants& c, const StageContext& context, const BodyState& x, const BodyForces& f,
                            const SuspensionTravel& s) {
  BodyRates rate;
  // seed 000 eqs. (1)-(4) corrected (docs/model.md section 3), with gravity in the road plane: the grade
  // as seed 002 eq. (2.3), the bank decomposed the same way one axis on.
  rate.vx = f.specific_x - c.gravity * context.sin_grade + x.r * x.vy;
  rate.vy = f.specific_y - context.lateral_gravity - x.r * x.vx;
  rate.r = f.yaw_moment * c.inverse_yaw_inertia;
  rate.position_x = x.vx * x.cos_heading - x.vy * x.sin_heading;
  rate.position_y = x.vx * x.sin_heading + x.vy * x.cos_heading;
  rate.heading = x.r;
  const double gravity_roll = c.sprung_mass * c.roll_arm;
  const double gravity_pitch = c.sprung_mass * c.pitch_arm;
  rate.roll = x.roll_rate;
  rate.roll_rate = (gravity_roll * (f.specific_y + c.gravity * x.roll) - c.roll_stiffness * x.roll -
                    c.roll_damping * x.roll_rate - (s.stop_roll_front + s.stop_roll_rear)) *
                   c.inverse_roll_inertia;
  rate.pitch = x.pitch_rate;
  rate.pitch_rate = (gravity_pitch * (c.gravity * x.pitch - f.specific_x) - c.pitch_stiffness * x.pitch -
                     c.pitch_damping * x.pitch_rate - s.stop_pitch) *
                    c.inverse_pitch_inertia;
  return rate;
}

}  // namespace hilemu::emulator::two_track
