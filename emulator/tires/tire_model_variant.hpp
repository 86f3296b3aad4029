#pragma once
// The tire models as one value type, for a caller that evaluates its tires in every RK stage: one
// std::visit per step picks the concrete model, and its evaluations inline into the stage (instead of
// a virtual call per stage). make_tire_model() gives the same models behind the virtual interface.

#include <variant>

#include "emulator/tires/dugoff_tire.hpp"
#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/tires/magic_formula_tire.hpp"
#include "emulator/tires/saturating_tire.hpp"

namespace hilemu::emulator {

using TireModelVariant = std::variant<DugoffTire, MagicFormulaTire, SaturatingTire, MagicFormula6Tire>;

TireModelVariant make_tire(const TireParameters& parameters);

}  // namespace hilemu::emulator
