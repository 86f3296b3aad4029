#pragma once
// Pacejka's Magic Formula with the road-condition coefficients of seed 002 (eqs. 2.24-2.25, Table 2.2)
// and its friction-circle limit (eqs. 2.26-2.28): the longitudinal force is computed first and the
// lateral force is limited to what the circle mu*Fz leaves.
// The wheel's friction coefficient picks the coefficient set: D = mu, and B, C, E are interpolated
// linearly in D between the table's conditions (ice 0.1, snow 0.3, wet 0.82, dry 1.0), held beyond them.
// Lateral input is tan(alpha), as in MF 5.2 (alpha* = tan(alpha)).

#include "emulator/tires/tire_model.hpp"

namespace hilemu::emulator {

class MagicFormulaTire final : public TireModelBase<MagicFormulaTire> {
 public:
  explicit MagicFormulaTire(const TireParameters& parameters);

  TireForces evaluate(const TireInput& input, Axle axle) const;

  // Coefficients for a road of peak friction `friction` (D = friction).
  MagicFormulaCoefficients coefficients(double friction) const;

  double cornering_stiffness(Axle axle, double vertical_force) const override;
  double longitudinal_stiffness(Axle axle, double vertical_force) const override;
  double peak_slip() const override { return peak_slip_; }
  static constexpr std::string_view model_name = "magic_formula";
  static constexpr TireModelKind kind = TireModelKind::magic_formula;
  std::string_view name() const override { return model_name; }

 private:
  std::array<MagicFormulaCoefficients, 4> table_;  // sorted by peak factor, descending
  double peak_slip_;                               // of the highest-friction row
};

}  // namespace hilemu::emulator
