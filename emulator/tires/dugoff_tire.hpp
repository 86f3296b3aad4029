#pragma once
// Dugoff's combined-slip tire (seed 000 eqs. 18-22): linear in slip until the resultant reaches half
// the friction limit, then a parabolic saturation to mu*Fz. Written without tan/atan: the lateral slip
// is already tan(alpha), so one square root per wheel is the only non-rational operation.

#include <algorithm>
#include <cmath>

#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

class DugoffTire final : public TireModelBase<DugoffTire> {
 public:
  explicit DugoffTire(const TireParameters& parameters)
      : cornering_{parameters.cornering_stiffness_front, parameters.cornering_stiffness_rear},
        longitudinal_{parameters.longitudinal_stiffness_front, parameters.longitudinal_stiffness_rear} {}

  TireForces evaluate(const TireInput& input, Axle axle) const {
    const double limit = input.friction * input.vertical_force;  // mu*Fz
    const std::size_t a = axle == Axle::front ? 0 : 1;
    const double linear_x = longitudinal_[a] * input.slip_ratio;  // C_sigma*sigma
    const double linear_y = cornering_[a] * input.lateral_slip;   // C_alpha*tan(alpha)
    const double resultant = std::sqrt(linear_x * linear_x + linear_y * linear_y);
    if (!(limit > 0.0)) return {0.0, 0.0, no_force_ratio, no_force_ratio};
    if (resultant == 0.0) return {0.0, 0.0, 1.0, 1.0};
    const double one_plus_slip = 1.0 + input.slip_ratio;
    if (2.0 * resultant <= limit * one_plus_slip) {
      // lambda >= 1, f(lambda) = 1: seed 000 eqs. (18), (19), (22)
      const double inverse = 1.0 / one_plus_slip;
      return {linear_x * inverse, linear_y * inverse, one_plus_slip, one_plus_slip};
    }
    // lambda < 1: f(lambda)/(1+sigma) = (2 - lambda)*mu*Fz/(2*resultant), seed 000 eqs. (20), (21).
    // lambda is clamped at 0 for a wheel spinning against the motion (1 + sigma <= 0).
    const double inverse = 0.5 / resultant;
    const double lambda = std::max(0.0, limit * one_plus_slip * inverse);
    const double gain = (2.0 - lambda) * limit * inverse;
    const double ratio = 1.0 / gain;
    return {linear_x * gain, linear_y * gain, ratio, ratio};
  }

  double cornering_stiffness(Axle axle, double) const override { return cornering_[axle == Axle::front ? 0 : 1]; }
  double longitudinal_stiffness(Axle axle, double) const override { return longitudinal_[axle == Axle::front ? 0 : 1]; }
  std::string_view name() const override { return "dugoff"; }

 private:
  double cornering_[2];
  double longitudinal_[2];
};

}  // namespace hilemu::emulator
