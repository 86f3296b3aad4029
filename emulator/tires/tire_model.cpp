#include "emulator/tires/tire_model.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/portable_math.hpp"
#include "emulator/tires/magic_formula_tire.hpp"

namespace hilemu::emulator {

namespace {
// The slip where D sin(C atan(Bx - E(Bx - atan Bx))) peaks: C atan(...) = pi/2, found by bisection
// (the argument grows monotonically with x for E <= 1). A shape factor C <= 1 never falls: infinity.
double magic_formula_peak_slip(const MagicFormulaCoefficients& c) {
  constexpr double half_pi = 1.5707963267948966;
  auto phase = [&](double slip) {
    const double bx = c.stiffness_factor * slip;
    return c.shape_factor * portable::atan(bx - c.curvature_factor * (bx - portable::atan(bx)));
  };
  double low = 0.0, high = 50.0;
  if (!(phase(high) > half_pi)) return std::numeric_limits<double>::infinity();
  for (int i = 0; i < 100; ++i) {
    const double middle = 0.5 * (low + high);
    (phase(middle) < half_pi ? low : high) = middle;
  }
  return 0.5 * (low + high);
}
}  // namespace

MagicFormulaTire::MagicFormulaTire(const TireParameters& parameters) : table_(parameters.magic_formula) {
  std::sort(table_.begin(), table_.end(), [](const MagicFormulaCoefficients& a, const MagicFormulaCoefficients& b) {
    return a.peak_factor > b.peak_factor;
  });
  peak_slip_ = magic_formula_peak_slip(table_.front());
}

MagicFormulaCoefficients MagicFormulaTire::coefficients(double friction) const {
  const double mu = std::max(friction, 0.0);
  if (mu >= table_.front().peak_factor) {
    MagicFormulaCoefficients c = table_.front();
    c.peak_factor = mu;
    return c;
  }
  for (std::size_t i = 1; i < table_.size(); ++i) {
    const MagicFormulaCoefficients& upper = table_[i - 1];
    const MagicFormulaCoefficients& lower = table_[i];
    if (mu >= lower.peak_factor) {
      const double span = upper.peak_factor - lower.peak_factor;
      const double w = span > 0.0 ? (mu - lower.peak_factor) / span : 1.0;
      return {lower.stiffness_factor + w * (upper.stiffness_factor - lower.stiffness_factor),
              lower.shape_factor + w * (upper.shape_factor - lower.shape_factor), mu,
              lower.curvature_factor + w * (upper.curvature_factor - lower.curvature_factor)};
    }
  }
  MagicFormulaCoefficients c = table_.back();
  c.peak_factor = mu;
  return c;
}

namespace {
// seed 002 eqs. (2.24)/(2.25): D*sin(C*atan(B*x - E*(B*x - atan(B*x)))), without the Fz factor
double magic_formula(const MagicFormulaCoefficients& c, double slip) {
  const double bx = c.stiffness_factor * slip;
  return c.peak_factor *
         portable::sin(c.shape_factor * portable::atan(bx - c.curvature_factor * (bx - portable::atan(bx))));
}
}  // namespace

TireForces MagicFormulaTire::evaluate(const TireInput& input, Axle) const {
  if (!(input.vertical_force > 0.0) || !(input.friction > 0.0)) {
    return {0.0, 0.0, no_force_relaxation_speed, no_force_relaxation_speed};
  }
  const MagicFormulaCoefficients c = coefficients(input.friction);
  const double inverse_speed = 1.0 / input.reference_speed;
  const double slip_ratio = input.slip_velocity_longitudinal * inverse_speed;
  const double lateral_slip = input.slip_velocity_lateral * inverse_speed;
  const double longitudinal = input.vertical_force * magic_formula(c, slip_ratio);
  const double lateral_free = input.vertical_force * magic_formula(c, lateral_slip);
  // seed 002 eq. (2.28): the lateral force may use only what the friction circle (2.27) leaves
  const double limit = c.peak_factor * input.vertical_force;
  const double remaining = std::sqrt(std::max(0.0, limit * limit - longitudinal * longitudinal));
  const double lateral = std::clamp(lateral_free, -remaining, remaining);
  // Secant ratios against the slope B*C*D*Fz at the origin (1 at zero slip, by the force floor).
  constexpr double force_floor = 1e-6;  // N
  const double slope = c.stiffness_factor * c.shape_factor * limit;
  const double linear_x = std::abs(slope * slip_ratio) + force_floor;
  const double linear_y = std::abs(slope * lateral_slip) + force_floor;
  const double actual_x = std::abs(longitudinal) + force_floor;
  const double actual_y = std::abs(lateral) + force_floor;
  const double scale = input.reference_speed / (actual_x * actual_y);
  return {longitudinal, lateral, linear_x * actual_y * scale, linear_y * actual_x * scale};
}

double MagicFormulaTire::cornering_stiffness(Axle, double vertical_force) const {
  const MagicFormulaCoefficients c = coefficients(1.0);
  return c.stiffness_factor * c.shape_factor * c.peak_factor * vertical_force;  // B*C*D*Fz
}

double MagicFormulaTire::longitudinal_stiffness(Axle axle, double vertical_force) const {
  return cornering_stiffness(axle, vertical_force);
}

}  // namespace hilemu::emulator
