#include "emulator/tires/magic_formula_6_tire.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {
namespace {

constexpr double epsilon = 1e-6;  // eps_x, eps_y, eps_K of the equations: keep B finite at D = 0
// A_mu of eq. 4.E8 (MF 6.1): the friction scaling enters the shift terms degressively.
constexpr double friction_degression = 10.0;

double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
double cos_atan(double x) { return 1.0 / std::sqrt(1.0 + x * x); }  // cos(atan(x))
// The argument of the sine (cosine): C atan(B x - E (B x - atan(B x))). With E = +0 (no curvature, the
// combined-slip weights of most files) the inner atan is skipped: B x - (+0)(B x - atan(B x)) is B x
// exactly for a finite B x, the sign of a zero included, so the result is bit for bit the same.
// phase and cos_phase are always inlined: called from each instantiation of the formula (forces alone,
// with the aligning moment), GCC otherwise keeps them out of line, +3 % instructions on the MF 6.1 step.
[[gnu::always_inline]] inline double phase(double b, double c, double e, double x) {
  const double bx = b * x;
  if (e == 0.0 && !std::signbit(e)) return c * portable::atan(bx);
  return c * portable::atan(bx - e * (bx - portable::atan(bx)));
}
// cos(phase) of a combined-slip weight. With C = 1 and E = +0 (the weights of most files, this one's) it
// is cos(atan(B x)) = 1/sqrt(1 + (B x)^2): the same function, one sqrt instead of an atan and a cos
// (rounded differently in the last bits, not bit-identical to the cos of the atan).
[[gnu::always_inline]] inline double cos_phase(double b, double c, double e, double x) {
  if (c == 1.0 && e == 0.0 && !std::signbit(e)) return cos_atan(b * x);
  return portable::cos(phase(b, c, e, x));
}
// A combined-slip weight cos(phase(x + shift)) / cos(phase(shift)), eqs. 4.E53 / 4.E61. At a zero shift
// the denominator is cos(C atan(+-0)) = 1 exactly: skipped, bit for bit the same.
double weight(double b, double c, double e, double x, double shift) {
  const double numerator = cos_phase(b, c, e, x + shift);
  if (shift == 0.0) return numerator;
  return numerator / cos_phase(b, c, e, shift);
}
// sin(k atan(t)) of the cornering stiffness's load curve, eq. 4.E25; k = 2 (MF 5.2 always, PKY4 = 2 in
// most 6.1 files) is sin(2 atan t) = 2t / (1 + t^2): no atan and no sin (not bit-identical either).
double sin_multiple_atan(double k, double t) {
  if (k == 2.0) return 2.0 * t / (1.0 + t * t);
  return portable::sin(k * portable::atan(t));
}

}  // namespace

MagicFormula6::MagicFormula6(const MagicFormulaCoefficientSet& coefficients)
    : c_(coefficients),
      nominal_load_(coefficients.FNOMIN * coefficients.LFZO),
      // MF 5.2 has no pressure terms: a 5.2 file's PPX*/PPY* (6.1 coefficients, warned by the reader) do not act.
      pressure_(coefficients.version == MagicFormulaVersion::mf61 && coefficients.NOMPRES > 0.0 &&
                        coefficients.INFLPRES > 0.0
                    ? (coefficients.INFLPRES - coefficients.NOMPRES) / coefficients.NOMPRES
                    : 0.0) {
  // The load-independent factors, once (the same expressions as in evaluate: the same values).
  const MagicFormulaCoefficientSet& p = c_;
  const double dpi = pressure_;
  shape_x_ = p.PCX1 * p.LCX;
  shape_y_ = p.PCY1 * p.LCY;
  pressure_mu_x_ = 1.0 + p.PPX3 * dpi + p.PPX4 * dpi * dpi;
  pressure_mu_y_ = 1.0 + p.PPY3 * dpi + p.PPY4 * dpi * dpi;
  pressure_kx_ = 1.0 + p.PPX1 * dpi + p.PPX2 * dpi * dpi;
  pressure_kyg_ = 1.0 + p.PPY5 * dpi;
}

template <bool with_camber, bool with_aligning>
MagicFormulaSlipForces MagicFormula6::compute(double kappa, double alpha, double gamma, double fz, double friction,
                                              MagicFormulaAligning* aligning) const {
  const MagicFormulaCoefficientSet& p = c_;
  const bool mf61 = p.version == MagicFormulaVersion::mf61;
  const double dfz = (fz - nominal_load_) / nominal_load_;  // eq. 4.E2a
  const double dpi = pressure_;                             // eq. 4.E2b
  // Road friction on the file's scaling factors (eqs. 4.E7-4.E8; the speed term LMUV is not used).
  const double lmux = p.LMUX * friction, lmuy = p.LMUY * friction;
  const double lmux_shift = mf61 ? friction_degression * lmux / (1.0 + (friction_degression - 1.0) * lmux) : lmux;
  const double lmuy_shift = mf61 ? friction_degression * lmuy / (1.0 + (friction_degression - 1.0) * lmuy) : lmuy;
  // Camber: 6.1 uses gamma* = sin(gamma) (eq. 4.E4), 5.2 the scaled gamma_x = gamma LGAX, gamma_y = gamma LGAY.
  // Without camber gamma is +0, as sin(+0) gives: the factors 1 - k gamma^2 and 1 - k |gamma| are then
  // exactly 1 and left out; the terms that add a signed zero stay, so the result is bit-identical to
  // evaluate(..., 0.0, ...).
  if constexpr (!with_camber) gamma = 0.0;
  const double inclination = mf61 ? (with_camber ? portable::sin(gamma) : 0.0) : gamma;
  const double gamma_x = mf61 ? inclination : inclination * p.LGAX;
  const double gamma_y = mf61 ? inclination : inclination * p.LGAY;

  MagicFormulaSlipForces out;
  // Pure longitudinal slip, eqs. 4.E9-4.E18.
  const double shx = (p.PHX1 + p.PHX2 * dfz) * p.LHX;
  const double kappa_x = kappa + shx;
  const double cx = shape_x_;
  double mux = (p.PDX1 + p.PDX2 * dfz) * pressure_mu_x_;
  // 6.1: the camber itself, not gamma* (eq. 4.E13); 5.2: gamma_x.
  if constexpr (with_camber) mux *= 1.0 - p.PDX3 * (mf61 ? gamma * gamma : gamma_x * gamma_x);
  mux *= lmux;
  const double dx = mux * fz;
  const double ex =
      std::min(1.0, (p.PEX1 + p.PEX2 * dfz + p.PEX3 * dfz * dfz) * (1.0 - p.PEX4 * sign(kappa_x)) * p.LEX);
  const double kx = fz * (p.PKX1 + p.PKX2 * dfz) * portable::exp(p.PKX3 * dfz) * pressure_kx_ * p.LKX;
  const double bx = kx / (cx * dx + epsilon);
  const double svx = fz * (p.PVX1 + p.PVX2 * dfz) * p.LVX * lmux_shift;
  out.longitudinal_pure = dx * portable::sin(phase(bx, cx, ex, kappa_x)) + svx;

  // Pure lateral slip, eqs. 4.E19-4.E30 (6.1) and their 5.2 forms.
  const double cy = shape_y_;
  double muy = (p.PDY1 + p.PDY2 * dfz) * pressure_mu_y_;
  if constexpr (with_camber) muy *= 1.0 - p.PDY3 * gamma_y * gamma_y;
  muy *= lmuy;
  const double dy = muy * fz;
  double kya = 0.0, shy = 0.0, svy = 0.0;
  if (mf61) {
    kya = p.PKY1 * nominal_load_ * (1.0 + p.PPY1 * dpi);
    if constexpr (with_camber) kya *= 1.0 - p.PKY3 * std::abs(gamma_y);
    const double load_scale = (p.PKY2 + p.PKY5 * gamma_y * gamma_y) * (1.0 + p.PPY2 * dpi) * nominal_load_;
    kya = kya * sin_multiple_atan(p.PKY4, fz / load_scale) * p.LKY;
    const double kyg0 = fz * (p.PKY6 + p.PKY7 * dfz) * pressure_kyg_ * p.LKYC;
    const double svyg = fz * (p.PVY3 + p.PVY4 * dfz) * gamma_y * p.LKYC * lmuy_shift;
    svy = fz * (p.PVY1 + p.PVY2 * dfz) * p.LVY * lmuy_shift + svyg;
    shy = (p.PHY1 + p.PHY2 * dfz) * p.LHY + (kyg0 * gamma_y - svyg) / (kya + std::copysign(epsilon, kya));
  } else {
    kya = p.PKY1 * nominal_load_ * sin_multiple_atan(2.0, fz / (p.PKY2 * nominal_load_));
    if constexpr (with_camber) kya *= 1.0 - p.PKY3 * std::abs(gamma_y);
    kya *= p.LKY;
    svy = fz * ((p.PVY1 + p.PVY2 * dfz) * p.LVY + (p.PVY3 + p.PVY4 * dfz) * gamma_y) * lmuy;
    shy = (p.PHY1 + p.PHY2 * dfz) * p.LHY + p.PHY3 * gamma_y;
  }
  const double alpha_y = alpha + shy;
  double shape_curvature = p.PEY1 + p.PEY2 * dfz;
  if (with_camber && mf61) {
    shape_curvature *= (1.0 + p.PEY5 * gamma_y * gamma_y) - (p.PEY3 + p.PEY4 * gamma_y) * sign(alpha_y);
  } else {  // 1 + PEY5 gamma^2 is exactly 1
    shape_curvature *= 1.0 - (p.PEY3 + p.PEY4 * gamma_y) * sign(alpha_y);
  }
  const double ey = std::min(1.0, shape_curvature * p.LEY);
  const double by = kya / (cy * dy + epsilon);
  out.lateral_pure = dy * portable::sin(phase(by, cy, ey, alpha_y)) + svy;

  // Combined slip, eqs. 4.E50-4.E57 (longitudinal) and 4.E58-4.E67 (lateral). Without the R
  // coefficients the weights are 1 (cos 0 / cos 0): pure slip.
  // RBX3 and RBY4 are 6.1's (eqs. 4.E54, 4.E62); MF 5.2's weights have no camber term.
  const double rbx3 = mf61 ? p.RBX3 : 0.0, rby4 = mf61 ? p.RBY4 : 0.0;
  const double bxa = (p.RBX1 + rbx3 * gamma_x * gamma_x) * cos_atan(p.RBX2 * kappa) * p.LXAL;
  const double exa = std::min(1.0, p.REX1 + p.REX2 * dfz);
  out.longitudinal = weight(bxa, p.RCX1, exa, alpha, p.RHX1) * out.longitudinal_pure;

  const double byk = (p.RBY1 + rby4 * gamma_y * gamma_y) * cos_atan(p.RBY2 * (alpha - p.RBY3)) * p.LYKA;
  const double eyk = std::min(1.0, p.REY1 + p.REY2 * dfz);
  const double gyk = weight(byk, p.RCY1, eyk, kappa, p.RHY1 + p.RHY2 * dfz);
  // SVyk = DVyk sin(RVY5 atan(RVY6 kappa)) LVYKA. With RVY5 = 0 the sine is the signed zero RVY5 (RVY6
  // kappa), and DVyk's positive factor cos(atan(RVY4 alpha)) does not change a zero's sign: the same
  // signed zero without the atan, sin and sqrt.
  const double dvyk_load = muy * fz * (p.RVY1 + p.RVY2 * dfz + p.RVY3 * gamma_y);
  const double svyk = p.RVY5 == 0.0 ? dvyk_load * (p.RVY5 * (p.RVY6 * kappa)) * p.LVYKA
                                    : dvyk_load * cos_atan(p.RVY4 * alpha) *
                                          portable::sin(p.RVY5 * portable::atan(p.RVY6 * kappa)) * p.LVYKA;
  out.lateral = gyk * out.lateral_pure + svyk;

  out.longitudinal_stiffness = kx;
  out.cornering_stiffness = kya;
  out.longitudinal_friction = mux;
  out.lateral_friction = muy;
  if constexpr (!with_aligning) {
    return out;
  } else {
    // Aligning moment, MF 6.1 eqs. 4.E31-4.E49 with turn slip off (every zeta 1, so zeta8 - 1 = 0) and
    // the combined-slip eqs. 4.E71-4.E78; cos'(alpha) = Vcx / |Vc| = cos(atan(alpha*)) going forwards.
    // MF 5.2 (MF-Tyre 5.2, ADAMS PAC2002; the book's first edition) has the same structure with its own
    // camber terms: gamma_z = gamma LGAZ, QBZ4 gamma_z + QBZ5 |gamma_z| in the trail's stiffness, a signed
    // QDZ3 gamma_z in its peak, a residual torque without pressure and QDZ10/QDZ11 (docs/model.md section 7).
    const double r0 = p.UNLOADED_RADIUS;
    const double gamma_z = mf61 ? inclination : inclination * p.LGAZ;  // gamma* (6.1), gamma LGAZ (5.2)
    const double kya_prime = kya + std::copysign(epsilon, kya);
    const double cos_alpha = cos_atan(alpha);
    const double alpha_t = alpha + p.QHZ1 + p.QHZ2 * dfz + (p.QHZ3 + p.QHZ4 * dfz) * gamma_z;  // eqs. 4.E34-35
    const double alpha_r = alpha + shy + svy / kya_prime;                                      // eqs. 4.E37-38
    const double trail_camber = mf61 ? 1.0 + p.QBZ5 * std::abs(gamma_z) + p.QBZ6 * gamma_z * gamma_z
                                     : 1.0 + p.QBZ4 * gamma_z + p.QBZ5 * std::abs(gamma_z);
    const double bt = (p.QBZ1 + p.QBZ2 * dfz + p.QBZ3 * dfz * dfz) * trail_camber * p.LKY / lmuy;  // eq. 4.E40
    const double ct = p.QCZ1;                                                                      // eq. 4.E41
    const double peak_camber = 1.0 + p.QDZ3 * (mf61 ? std::abs(gamma_z) : gamma_z) + p.QDZ4 * gamma_z * gamma_z;
    const double dt = fz * (r0 / nominal_load_) * (p.QDZ1 + p.QDZ2 * dfz) * (1.0 - p.PPZ1 * dpi) * p.LTR *
                      peak_camber;  // eqs. 4.E42-43 (dpi = 0 in 5.2)
    const double et = std::min(1.0, (p.QEZ1 + p.QEZ2 * dfz + p.QEZ3 * dfz * dfz) *
                                        (1.0 + (p.QEZ4 + p.QEZ5 * gamma_z) * (2.0 / std::numbers::pi) *
                                                   portable::atan(bt * ct * alpha_t)));  // eq. 4.E44
    const double br = p.QBZ9 * p.LKY / lmuy + p.QBZ10 * by * cy;                         // eq. 4.E45
    const double residual_camber =
        mf61 ? ((p.QDZ8 + p.QDZ9 * dfz) * (1.0 + p.PPZ2 * dpi) + (p.QDZ10 + p.QDZ11 * dfz) * std::abs(gamma_z)) *
                   gamma_z * p.LKZC
             : (p.QDZ8 + p.QDZ9 * dfz) * gamma_z;
    const double dr = fz * r0 * ((p.QDZ6 + p.QDZ7 * dfz) * p.LRES + residual_camber) * lmuy * cos_alpha;  // 4.E47
    // Combined slip: the slip ratio adds to the angles as an equivalent slip angle (eqs. 4.E77-78).
    const double slip_as_angle = kx / kya_prime * kappa;
    const double alpha_t_eq = std::sqrt(alpha_t * alpha_t + slip_as_angle * slip_as_angle) * sign(alpha_t);
    const double alpha_r_eq = std::sqrt(alpha_r * alpha_r + slip_as_angle * slip_as_angle) * sign(alpha_r);
    aligning->pneumatic_trail = dt * portable::cos(phase(bt, ct, et, alpha_t_eq)) * cos_alpha;  // eq. 4.E33
    aligning->residual_torque = dr * cos_atan(br * alpha_r_eq);                                 // eq. 4.E36, Cr = 1
    aligning->moment_arm =
        r0 * (p.SSZ1 + p.SSZ2 * (out.lateral / nominal_load_) + (p.SSZ3 + p.SSZ4 * dfz) * gamma_z) * p.LS;  // 4.E76
    // Fy' = Gyk Fy0 (eq. 4.E74): 6.1's at zero camber (aligning() takes it so), 5.2's Fy - SVyk at this one.
    aligning->trail_lateral = gyk * out.lateral_pure;
    return out;
  }
}

MagicFormulaSlipForces MagicFormula6::evaluate(double kappa, double alpha, double gamma, double fz,
                                               double friction) const {
  return compute<true>(kappa, alpha, gamma, fz, friction);
}

MagicFormulaAligning MagicFormula6::aligning(double kappa, double alpha, double gamma, double fz, double friction,
                                             MagicFormulaSlipForces& forces) const {
  MagicFormulaAligning out;
  forces = gamma == 0.0 ? compute<false, true>(kappa, alpha, 0.0, fz, friction, &out)
                        : compute<true, true>(kappa, alpha, gamma, fz, friction, &out);
  // Mz' = -t Fy' with Fy' = Gyk Fy0 at zero camber in 6.1 (eq. 4.E74), at this camber in 5.2.
  if (gamma != 0.0 && c_.version == MagicFormulaVersion::mf61) {
    MagicFormulaAligning upright;
    compute<false, true>(kappa, alpha, 0.0, fz, friction, &upright);
    out.trail_lateral = upright.trail_lateral;
  }
  out.aligning_moment =
      -out.pneumatic_trail * out.trail_lateral + out.residual_torque + out.moment_arm * forces.longitudinal;
  return out;
}

MagicFormulaSlipForces MagicFormula6::evaluate_without_camber(double kappa, double alpha, double fz,
                                                              double friction) const {
  return compute<false>(kappa, alpha, 0.0, fz, friction);
}

namespace {
// The slip (>= 0) where |force(slip)| peaks over [0, 1], or infinity when it still rises at 1: a grid
// then a golden-section refinement of the best cell.
template <typename Force>
double peak_of(Force force) {
  constexpr int cells = 1000;
  constexpr double span = 1.0;
  int best = 0;
  double best_value = 0.0;
  for (int i = 1; i <= cells; ++i) {
    const double value = std::abs(force(span * i / cells));
    if (value > best_value) {
      best_value = value;
      best = i;
    }
  }
  if (best == cells) return std::numeric_limits<double>::infinity();
  double low = span * (best - 1) / cells, high = span * (best + 1) / cells;
  constexpr double golden = 0.6180339887498949;
  for (int i = 0; i < 60; ++i) {
    const double a = high - golden * (high - low), b = low + golden * (high - low);
    if (std::abs(force(a)) < std::abs(force(b))) {
      low = a;
    } else {
      high = b;
    }
  }
  return 0.5 * (low + high);
}

const MagicFormulaCoefficientSet& coefficients_of(const TireParameters& parameters) {
  if (parameters.tir == nullptr) throw std::logic_error("magic_formula_6 tire without .tir coefficients");
  return *parameters.tir;
}
}  // namespace

MagicFormula6Tire::MagicFormula6Tire(const TireParameters& parameters) : formula_(coefficients_of(parameters)) {
  const double load = formula_.nominal_load();
  const double longitudinal =
      peak_of([&](double slip) { return formula_.evaluate(slip, 0.0, 0.0, load, 1.0).longitudinal_pure; });
  const double lateral =
      peak_of([&](double slip) { return formula_.evaluate(0.0, slip, 0.0, load, 1.0).lateral_pure; });
  peak_slip_ = std::min(longitudinal, lateral);
  const bool right = formula_.coefficients().side == TireSide::right;
  for (std::size_t i = 0; i < wheel::count; ++i) mirrored_[i] = wheel::is_left(i) == right;
}

namespace {
// The formula's slips from the tire input: kappa and ISO alpha* = -tan(alpha).
struct FormulaSlip {
  double slip_ratio;
  double tan_slip_angle;
};
FormulaSlip formula_slip(const TireInput& input) {
  const double inverse_speed = 1.0 / input.reference_speed;
  return {input.slip_velocity_longitudinal * inverse_speed, -input.slip_velocity_lateral * inverse_speed};
}
}  // namespace

TireForces MagicFormula6Tire::evaluate(const TireInput& input, Axle) const {
  if (!(input.vertical_force > 0.0) || !(input.friction > 0.0)) {
    return {0.0, 0.0, no_force_relaxation_speed, no_force_relaxation_speed};
  }
  const auto [slip_ratio, tan_slip_angle] = formula_slip(input);
  // At exactly zero camber (a car without camber settings) the formula without its camber terms, the
  // same bits for less work.
  const MagicFormulaSlipForces f =
      input.camber == 0.0
          ? formula_.evaluate_without_camber(slip_ratio, tan_slip_angle, input.vertical_force, input.friction)
          : formula_.evaluate(slip_ratio, tan_slip_angle, input.camber, input.vertical_force, input.friction);
  return forces_of(input, f);
}

TireForces MagicFormula6Tire::evaluate_with_aligning(const TireInput& input, std::size_t wheel_index,
                                                     TireAligning& aligning) const {
  aligning = TireAligning{};
  if (!(input.vertical_force > 0.0) || !(input.friction > 0.0)) {
    return {0.0, 0.0, no_force_relaxation_speed, no_force_relaxation_speed};
  }
  // On the other side the mirror image (evaluate_on_wheel): Fy and Mz change sign with alpha and gamma,
  // so the trail stays and the residual torque, the moment arm and the camber thrust change sign.
  const bool mirrored = mirrored_[wheel_index];
  const auto [slip_ratio, tan_slip_angle] = formula_slip(input);
  const double side = mirrored ? -1.0 : 1.0;
  MagicFormulaSlipForces f;
  const MagicFormulaAligning a = formula_.aligning(slip_ratio, side * tan_slip_angle, side * input.camber,
                                                   input.vertical_force, input.friction, f);
  TireInput as_evaluated = input;
  as_evaluated.slip_velocity_lateral = side * input.slip_velocity_lateral;
  TireForces forces = forces_of(as_evaluated, f);
  forces.lateral *= side;
  aligning.pneumatic_trail = a.pneumatic_trail;
  aligning.residual_torque = side * a.residual_torque;
  aligning.moment_arm = side * a.moment_arm;
  aligning.lateral_off_trail = side * (f.lateral - a.trail_lateral);
  aligning.aligning_moment = side * a.aligning_moment;
  return forces;
}

TireForces MagicFormula6Tire::forces_of(const TireInput& input, const MagicFormulaSlipForces& f) {
  const auto [slip_ratio, tan_slip_angle] = formula_slip(input);
  // Secant ratios against the slopes at zero slip at this load (at least 1: the carcass never
  // relaxes slower than in the linear range, also where a shift term makes a force at zero slip).
  constexpr double force_floor = 1e-6;  // N
  const double ratio_x =
      (std::abs(f.longitudinal_stiffness * slip_ratio) + force_floor) / (std::abs(f.longitudinal) + force_floor);
  const double ratio_y =
      (std::abs(f.cornering_stiffness * tan_slip_angle) + force_floor) / (std::abs(f.lateral) + force_floor);
  return {f.longitudinal, f.lateral, input.reference_speed * std::max(1.0, ratio_x),
          input.reference_speed * std::max(1.0, ratio_y)};
}

double MagicFormula6Tire::cornering_stiffness(Axle, double vertical_force) const {
  return -formula_.evaluate(0.0, 0.0, 0.0, vertical_force, 1.0).cornering_stiffness;  // ISO -> this model's sign
}

double MagicFormula6Tire::longitudinal_stiffness(Axle, double vertical_force) const {
  return formula_.evaluate(0.0, 0.0, 0.0, vertical_force, 1.0).longitudinal_stiffness;
}

}  // namespace hilemu::emulator
