#pragma once
// The saturating tire of seed 001 eq. (2.5), F = C*s / (1 + C*|s|/(mu*Fz)), applied to the lateral
// and (same form, longitudinal stiffness) the longitudinal slip separately, then limited to the friction
// circle as in seed 002 eq. (2.27): small traction forces do not change the cornering stiffness.
// Written with the slip velocities (slip = V/v): F = C V mu Fz / (v mu Fz + |C V|), no division by v.

#include <cmath>

#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

class SaturatingTire final : public ConstantStiffnessTire<SaturatingTire> {
 public:
  explicit SaturatingTire(const TireParameters& parameters) : ConstantStiffnessTire(parameters) {}

  TireForces evaluate(const TireInput& input, Axle axle) const {
    const double limit = input.friction * input.vertical_force;
    if (!(limit > 0.0)) return {0.0, 0.0, no_force_relaxation_speed, no_force_relaxation_speed};
    const std::size_t a = index(axle);
    const double linear_x = longitudinal_[a] * input.slip_velocity_longitudinal;  // v * C*kappa
    const double linear_y = cornering_[a] * input.slip_velocity_lateral;          // v * C*tan(alpha)
    // seed 001 eq. (2.5) with |C*alpha| in the denominator (the seed omits the absolute value, which
    // would make the force singular at C*alpha = -mu*Fz): F_lin * muFz / (muFz + |F_lin|), i.e.
    // F_lin / ratio with the secant ratio 1 + |F_lin|/(mu Fz); times v: the relaxation speeds
    // s = v + |v F_lin|/(mu Fz), forces (v F_lin)/s, one division for both directions.
    const double inverse_limit = 1.0 / limit;
    const double speed_x = input.reference_speed + std::abs(linear_x) * inverse_limit;
    const double speed_y = input.reference_speed + std::abs(linear_y) * inverse_limit;
    const double inverse_product = 1.0 / (speed_x * speed_y);
    const double x = linear_x * speed_y * inverse_product;
    const double y = linear_y * speed_x * inverse_product;
    const double squared = x * x + y * y;
    if (squared <= limit * limit) return {x, y, speed_x, speed_y};
    const double magnitude = std::sqrt(squared);  // friction circle, seed 002 eq. (2.27)
    const double scale = limit / magnitude;
    const double growth = magnitude * inverse_limit;
    return {x * scale, y * scale, speed_x * growth, speed_y * growth};
  }

  static constexpr std::string_view model_name = "saturating";
  static constexpr TireModelKind kind = TireModelKind::saturating;
  std::string_view name() const override { return model_name; }
};

}  // namespace hilemu::emulator
