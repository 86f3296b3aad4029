#pragma once
// Dugoff's combined-slip tire (seed 000 eqs. 18-22): linear in slip until the resultant reaches half
// the friction limit, then a parabolic saturation to mu*Fz. Written without tan/atan: the lateral slip
// is already tan(alpha), so one square root per wheel is the only non-rational operation. The
// equations are multiplied through by the reference speed v (sigma = V_x/v, tan(alpha) = V_y/v), which
// cancels from every force: no division by v is needed.

#include <algorithm>
#include <cmath>

#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

class DugoffTire final : public ConstantStiffnessTire<DugoffTire> {
 public:
  explicit DugoffTire(const TireParameters& parameters) : ConstantStiffnessTire(parameters) {}

  TireForces evaluate(const TireInput& input, Axle axle) const {
    const double limit = input.friction * input.vertical_force;  // mu*Fz
    const std::size_t a = index(axle);
    const double v = input.reference_speed;
    const double linear_x = longitudinal_[a] * input.slip_velocity_longitudinal;    // v * C_sigma*sigma
    const double linear_y = cornering_[a] * input.slip_velocity_lateral;            // v * C_alpha*tan(alpha)
    const double resultant = std::sqrt(linear_x * linear_x + linear_y * linear_y);  // v * S
    if (!(limit > 0.0)) return {0.0, 0.0, no_force_relaxation_speed, no_force_relaxation_speed};
    if (resultant == 0.0) return {0.0, 0.0, v, v};
    const double one_plus_slip = v + input.slip_velocity_longitudinal;  // v * (1 + sigma)
    if (2.0 * resultant <= limit * one_plus_slip) {
      // lambda >= 1, f(lambda) = 1: seed 000 eqs. (18), (19), (22); secant ratio 1 + sigma
      const double inverse = 1.0 / one_plus_slip;
      return {linear_x * inverse, linear_y * inverse, one_plus_slip, one_plus_slip};
    }
    // lambda < 1: f(lambda)/(1+sigma) = (2 - lambda)*mu*Fz/(2*S), seed 000 eqs. (20), (21); the forces are
    // C*slip times that gain, the secant ratio its inverse. lambda is clamped at 0 for a wheel spinning
    // against the motion (1 + sigma <= 0).
    const double inverse = 0.5 / resultant;
    const double lambda = std::max(0.0, limit * one_plus_slip * inverse);
    const double gain = (2.0 - lambda) * limit * inverse;  // f(lambda)/(1+sigma) / v
    const double relaxation_speed = 1.0 / gain;            // v / (f(lambda)/(1+sigma))
    return {linear_x * gain, linear_y * gain, relaxation_speed, relaxation_speed};
  }

  static constexpr std::string_view model_name = "dugoff";
  static constexpr TireModelKind kind = TireModelKind::dugoff;
  std::string_view name() const override { return model_name; }
};

}  // namespace hilemu::emulator
