#pragma once
// The tire's own state: the carcass deflection of each wheel's contact point, a massless point on a
// spring-damper (k, c = k*tau) that the road drags with the steady-state force law of the tire model
// (docs/model.md section 4). A tire is this carcass plus a steady-state model behind TireModel: the
// model says which force the slip asks for, the carcass how fast the deflection gets there and what it
// transmits now. Its constants come from the tire model and the preset once; `respond` is inline, called
// per wheel and RK stage.

#include <algorithm>
#include <cmath>

#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

// Deflection of one wheel's carcass, m (the two states per wheel a vehicle model integrates), or its
// rate, m/s. No default member values: the per-stage arrays of these are filled completely, and an
// initialiser would cost a zero-fill per RK stage.
struct CarcassDeflection {
  double longitudinal;
  double lateral;
};

// The force the contact patch transmits, wheel frame, N.
struct ContactForce {
  double longitudinal;
  double lateral;
};

// What the carcass transmits and how its deflection moves.
struct CarcassResponse {
  ContactForce force;
  CarcassDeflection rate;
};

class TireCarcass {
 public:
  // `static_load`: N per wheel on level ground (the load the relaxation lengths are quoted at);
  // `substep`: the integration step, whose half is the deflection's shortest time constant.
  TireCarcass(const TireParameters& parameters, const TireModel& model, const PerWheel<double>& static_load,
              double substep)
      : inverse_relaxation_x_(1.0 / parameters.relaxation_length_longitudinal),
        inverse_relaxation_y_(1.0 / parameters.relaxation_length_lateral),
        damping_time_(parameters.low_speed_damping_time),
        inverse_damping_speed_(1.0 / parameters.low_speed_damping_speed),
        max_relaxation_rate_(2.0 / substep) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      // The carcass is a structural spring: its stiffness is the tire's slip stiffness at the static
      // load on a dry road divided by the relaxation length (the relaxation length is quoted there).
      const Axle axle = axle_of(i);
      stiffness_x_[i] = model.longitudinal_stiffness(axle, static_load[i]) * inverse_relaxation_x_;
      stiffness_y_[i] = model.cornering_stiffness(axle, static_load[i]) * inverse_relaxation_y_;
      inverse_stiffness_x_[i] = 1.0 / stiffness_x_[i];
      inverse_stiffness_y_[i] = 1.0 / stiffness_y_[i];
    }
  }

  // The deflection u relaxes towards F_ss/k at the rate |V_s| k/|F_ss| (= |v|/sigma in the linear range:
  // the classical relaxation length; faster by the secant ratio once the patch slides, so it never holds
  // more deflection than friction can load it with); the force is k*u + c*du/dt, at most `limit` (the tire
  // model's force_limit: mu*Fz, or its own peak, never below the steady force; a lifted wheel: exactly
  // nothing). `rolling_speed`: |wheel-centre speed along the wheel|, m/s.
  CarcassResponse respond(std::size_t wheel_index, const TireForces& steady, const CarcassDeflection& deflection,
                          double rolling_speed, double limit) const {
    const std::size_t i = wheel_index;
    double relax_x = steady.longitudinal_relaxation_speed * inverse_relaxation_x_;
    double relax_y = steady.lateral_relaxation_speed * inverse_relaxation_y_;
    // Below v_d the carcass damper tau(v) = tau0 (1 - v/v_d)^2 (C1 at v_d) acts; in series with it
    // the deflection relaxes at most at 1/tau.
    const double speed_fraction = rolling_speed * inverse_damping_speed_;
    const double fade = speed_fraction < 1.0 ? 1.0 - speed_fraction : 0.0;
    const double damping = damping_time_ * fade * fade;
    if (damping > 0.0) {
      relax_x = relax_x / (1.0 + damping * relax_x);
      relax_y = relax_y / (1.0 + damping * relax_y);
    }
    relax_x = std::min(relax_x, max_relaxation_rate_);
    relax_y = std::min(relax_y, max_relaxation_rate_);
    const double rate_x = relax_x * (steady.longitudinal * inverse_stiffness_x_[i] - deflection.longitudinal);
    const double rate_y = relax_y * (steady.lateral * inverse_stiffness_y_[i] - deflection.lateral);
    double fx = stiffness_x_[i] * deflection.longitudinal;
    double fy = stiffness_y_[i] * deflection.lateral;
    if (damping > 0.0) {
      fx = stiffness_x_[i] * (deflection.longitudinal + damping * rate_x);
      fy = stiffness_y_[i] * (deflection.lateral + damping * rate_y);
    }
    const double squared = fx * fx + fy * fy;
    if (!(limit > 0.0)) {
      fx = fy = 0.0;
    } else if (squared > limit * limit) {
      const double scale = limit / std::sqrt(squared);
      fx *= scale;
      fy *= scale;
    }
    return {{fx, fy}, {rate_x, rate_y}};
  }

 private:
  PerWheel<double> stiffness_x_{}, stiffness_y_{};  // k = C/sigma, N/m
  PerWheel<double> inverse_stiffness_x_{}, inverse_stiffness_y_{};
  double inverse_relaxation_x_, inverse_relaxation_y_;  // 1/m
  double damping_time_;                                 // s, tau0
  double inverse_damping_speed_;                        // s/m, 1/v_d
  double max_relaxation_rate_;                          // 1/s, numerical floor of the time constant
};

}  // namespace hilemu::emulator
