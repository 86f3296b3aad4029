#pragma once
// Magic Formula 5.2 / 6.1 from a .tir file (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, section
// 4.3.2 and appendix 3, eqs. 4.E1-4.E67): load sensitivity through dfz = (Fz - Fz0')/Fz0', camber,
// inflation pressure (dpi, 6.1), combined slip through the weighting functions Gxa and Gyk, and MF 6.1's
// aligning moment (eqs. 4.E31-4.E49, 4.E71-4.E78) for a preset whose steering takes it from the file.
// Turn slip is not modelled (all zeta factors 1): docs/model.md section 7.
// The formula works in the ISO signs of the file (positive slip angle, negative lateral force); the
// tire model turns the model's tan(alpha) (positive gives a leftward force) into alpha* = -tan(alpha).
// Road friction scales the friction factors: lambda*_mu = LMUX (LMUY) times the road's mu, so a road
// of mu = 1 is the surface the file was measured on.

#include <algorithm>
#include <cmath>
#include <memory>

#include "emulator/tires/tir_file.hpp"
#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

struct MagicFormulaSlipForces {
  double longitudinal_pure = 0.0;       // N, Fx0
  double lateral_pure = 0.0;            // N, Fy0 (ISO)
  double longitudinal = 0.0;            // N, Fx = Gxa Fx0
  double lateral = 0.0;                 // N, Fy = Gyk Fy0 + SVyk (ISO)
  double longitudinal_stiffness = 0.0;  // N per unit slip, Kxk
  double cornering_stiffness = 0.0;     // N/rad, Kya (ISO: negative)
  double longitudinal_friction = 0.0;   // mu_x
  double lateral_friction = 0.0;        // mu_y
};

// The aligning moment of MF 6.1 (eqs. 4.E31-4.E49, combined slip 4.E71-4.E78), ISO signs, as its parts:
// Mz = -t Fy' + Mzr + s Fx with Fy' = Gyk Fy0 at zero camber (eq. 4.E74: neither the camber thrust nor the
// slip-ratio-induced side force SVyk acts at the pneumatic trail). A vehicle model whose carcass lags the
// forces applies the trail and the moment arm to the forces it transmits.
struct MagicFormulaAligning {
  double pneumatic_trail = 0.0;  // m, t (at alpha_t,eq)
  double residual_torque = 0.0;  // N m, Mzr (at alpha_r,eq)
  double moment_arm = 0.0;       // m, s: the arm of Fx about the wheel's centre plane
  double trail_lateral = 0.0;    // N, Fy' (ISO)
  double aligning_moment = 0.0;  // N m, Mz (ISO: positive turns the wheel to the left)
};

// The formula alone, in the file's ISO signs.
class MagicFormula6 {
 public:
  explicit MagicFormula6(const MagicFormulaCoefficientSet& coefficients);

  // slip ratio kappa, alpha* = tan(alpha) (ISO), inclination gamma (rad, ISO), load Fz (N) > 0,
  // road friction mu (multiplies LMUX, LMUY).
  MagicFormulaSlipForces evaluate(double slip_ratio, double tan_slip_angle, double camber, double vertical_force,
                                  double friction) const;
  // The same at zero camber, bit for bit, without the camber terms (what the vehicle runs: it has no
  // camber yet, docs/model.md section 7).
  MagicFormulaSlipForces evaluate_without_camber(double slip_ratio, double tan_slip_angle, double vertical_force,
                                                 double friction) const;
  // The aligning moment at the same slip (and the forces, in `forces`), by the file's version: MF 6.1's
  // equations or MF 5.2's (which differ in their camber terms).
  MagicFormulaAligning aligning(double slip_ratio, double tan_slip_angle, double camber, double vertical_force,
                                double friction, MagicFormulaSlipForces& forces) const;
  // The larger of the pure-slip peaks D_x = mu_x Fz and D_y = mu_y Fz at zero camber, N (0 without
  // load or friction).
  double peak_force(double vertical_force, double friction) const {
    if (!(vertical_force > 0.0) || !(friction > 0.0)) return 0.0;
    const double dfz = (vertical_force - nominal_load_) / nominal_load_;
    const double mux = (c_.PDX1 + c_.PDX2 * dfz) * pressure_mu_x_ * (c_.LMUX * friction);
    const double muy = (c_.PDY1 + c_.PDY2 * dfz) * pressure_mu_y_ * (c_.LMUY * friction);
    return std::max(std::abs(mux), std::abs(muy)) * vertical_force;
  }
  const MagicFormulaCoefficientSet& coefficients() const { return c_; }
  double nominal_load() const { return nominal_load_; }  // Fz0' = FNOMIN * LFZO

 private:
  // with_aligning: also the aligning moment's parts into *aligning (a separate instantiation, so that
  // the forces alone compile as they did without it).
  template <bool with_camber, bool with_aligning = false>
  MagicFormulaSlipForces compute(double slip_ratio, double tan_slip_angle, double camber, double vertical_force,
                                 double friction, MagicFormulaAligning* aligning = nullptr) const;

  MagicFormulaCoefficientSet c_;
  double nominal_load_;
  double pressure_;  // dpi = (INFLPRES - NOMPRES) / NOMPRES, 0 without both
  // Load-independent factors: C_x, C_y and the pressure terms of mu_x, mu_y, K_x, K_yg0.
  double shape_x_ = 0.0, shape_y_ = 0.0;
  double pressure_mu_x_ = 1.0, pressure_mu_y_ = 1.0, pressure_kx_ = 1.0, pressure_kyg_ = 1.0;
};

class MagicFormula6Tire final : public TireModelBase<MagicFormula6Tire> {
 public:
  // parameters.tir holds the coefficients (the preset's tires.tir_file).
  explicit MagicFormula6Tire(const TireParameters& parameters);

  // The tire as the file describes it (TYRESIDE's side of the car).
  TireForces evaluate(const TireInput& input, Axle axle) const;
  // On a wheel of the other side the mirror image: -Fy(-alpha, -gamma) (MF-Tyre's mounting rule), so that the
  // shifts of a measured file (conicity, ply steer) cancel across an axle.
  TireForces evaluate_on_wheel(const TireInput& input, std::size_t wheel_index) const {
    if (!mirrored_[wheel_index]) return evaluate(input, axle_of(wheel_index));
    TireInput mirror = input;
    mirror.slip_velocity_lateral = -input.slip_velocity_lateral;
    mirror.camber = -input.camber;
    TireForces forces = evaluate(mirror, axle_of(wheel_index));
    forces.lateral = -forces.lateral;
    return forces;
  }
  // evaluate_on_wheel with the aligning moment's parts (MF 6.1 files only, MagicFormula6::aligning).
  TireForces evaluate_with_aligning(const TireInput& input, std::size_t wheel_index, TireAligning& aligning) const;
  // The tire's own pure-slip peak max(D_x, D_y), not mu Fz (with PDX2, PDY2 < 0 a lightly loaded tire
  // grips more than the road's nominal mu), or |steady| where the formula asks for more: its combined-slip
  // weights (the shipped file's: 1.10 Fz at FNOMIN near kappa = 0.09, tan alpha = 0.075, against a peak of
  // Fz) and its vertical shifts (ply steer, camber thrust) are the file's, not to be clipped away
  // (docs/model.md section 7).
  double force_limit(const TireInput& input, const TireForces& steady) const {
    const double peak = formula_.peak_force(input.vertical_force, input.friction);
    const double squared = steady.longitudinal * steady.longitudinal + steady.lateral * steady.lateral;
    return squared > peak * peak ? std::sqrt(squared) : peak;
  }

  double cornering_stiffness(Axle axle, double vertical_force) const override;
  double longitudinal_stiffness(Axle axle, double vertical_force) const override;
  double peak_slip() const override { return peak_slip_; }
  static constexpr std::string_view model_name = "magic_formula_6";
  static constexpr TireModelKind kind = TireModelKind::magic_formula_6;
  std::string_view name() const override { return model_name; }
  const MagicFormula6& formula() const { return formula_; }

 private:
  // TireForces of the formula's result at `input`: its forces and the carcass's relaxation speeds.
  static TireForces forces_of(const TireInput& input, const MagicFormulaSlipForces& formula);

  MagicFormula6 formula_;
  double peak_slip_;              // the smaller of the pure-slip peaks at Fz0' on a mu = 1 road
  PerWheel<bool> mirrored_ = {};  // the wheels on the side the file does not describe
};

}  // namespace hilemu::emulator
