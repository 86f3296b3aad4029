#pragma once
// Steering feedback of the two-track model (docs/model.md section 10): the aligning torque of the front
// tires about the kingpins, the pneumatic trail falling with lateral utilisation |F_y|/F_max (<= 1: the
// carcass clips the force at F_max, mu Fz or the tire model's own force_limit), seed 001 eq. (2.4): sum of
// (t_p (1 - |F_y|/F_max) + t_m) F_y, with one division for both wheels. The column itself is SteeringSystem's.

#include <cmath>

#include "emulator/tires/tire_carcass.hpp"
#include "emulator/two_track/constants.hpp"

namespace hilemu::emulator::two_track {

// N·m, positive turns the wheels to the right.
// `limit`: each tire's friction circle, N (what the carcass clips at: mu Fz, or the tire model's own force_limit).
inline double kingpin_torque(const Constants& c, const PerWheel<ContactForce>& force, const PerWheel<double>& limit) {
  using namespace wheel;
  const double left = force[front_left].lateral, right = force[front_right].lateral;
  const double limit_left = limit[front_left];
  const double limit_right = limit[front_right];
  double utilised_left = 0.0, utilised_right = 0.0;  // F_y |F_y| / (mu Fz)
  if (limit_left > 0.0 && limit_right > 0.0) {
    const double inverse = 1.0 / (limit_left * limit_right);
    utilised_left = left * std::abs(left) * limit_right * inverse;
    utilised_right = right * std::abs(right) * limit_left * inverse;
  }
  const double trail = c.pneumatic_trail + c.mechanical_trail;
  double kingpin =
      (trail * left - c.pneumatic_trail * utilised_left) + (trail * right - c.pneumatic_trail * utilised_right);
  if (!(limit_left > 0.0 && limit_right > 0.0)) {  // a lifted front wheel: only the other one acts
    kingpin = 0.0;
    if (limit_left > 0.0) kingpin = trail * left - c.pneumatic_trail * left * std::abs(left) / limit_left;
    if (limit_right > 0.0) kingpin = trail * right - c.pneumatic_trail * right * std::abs(right) / limit_right;
  }
  return kingpin;
}

// The same from the tires' own aligning moments (tires.aligning_torque = "tir", MF 6.1): each front
// tire's Mz = -t (F_y - its part at no trail) + Mzr + s F_x on the forces its carcass transmits (the steady
// moment once settled), plus the caster trail t_m F_y; the kingpin torque turns the wheels right, -Mz.
inline double kingpin_torque_of_tire(const Constants& c, const PerWheel<ContactForce>& force,
                                     const PerWheel<TireAligning>& aligning) {
  double kingpin = 0.0;
  for (std::size_t i : {wheel::front_left, wheel::front_right}) {
    const TireAligning& a = aligning[i];
    const double moment = -a.pneumatic_trail * (force[i].lateral - a.lateral_off_trail) + a.residual_torque +
                          a.moment_arm * force[i].longitudinal;
    kingpin += c.mechanical_trail * force[i].lateral - moment;
  }
  return kingpin;
}

}  // namespace hilemu::emulator::two_track
