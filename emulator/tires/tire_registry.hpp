#pragma once
// The one registry of tire models, keyed by name (a preset's `tires.model`, `hilemu scenario --tire`),
// in the Chrono::Vehicle shape: interface (TireModel, tire_model.hpp) -> concrete model (one class per
// file, tires/*_tire.hpp) -> data-driven preset (the TireParameters a preset file fills). Everything that
// lists or builds tire models derives from the one list `TireModels` below: the names a preset accepts,
// the kind<->name mapping, the value type the two-track model inlines per RK stage, and the virtual
// factory for everyone else.
//
// Adding a model: its class (TireModelBase<Derived> with `evaluate`, plus `static constexpr
// std::string_view model_name` and `static constexpr TireModelKind kind`), its TireModelKind value
// (vehicle_parameters.hpp; the preset code switches on it), and one entry in TireModels.

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "emulator/tires/dugoff_tire.hpp"
#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/tires/magic_formula_tire.hpp"
#include "emulator/tires/saturating_tire.hpp"

namespace hilemu::emulator {

template <typename... Models>
struct TireModelList {
  using Variant = std::variant<Models...>;
  static constexpr std::array<std::string_view, sizeof...(Models)> names{Models::model_name...};
  static constexpr std::array<TireModelKind, sizeof...(Models)> kinds{Models::kind...};
};

// The registered tire models (the first one is what an unregistered kind falls back to).
using TireModels = TireModelList<DugoffTire, MagicFormulaTire, SaturatingTire, MagicFormula6Tire>;

// The tire models as one value type, for a caller that evaluates its tires in every RK stage: one
// std::visit per step picks the concrete model, and its evaluations inline into the stage (instead of
// a virtual call per stage).
using TireModelVariant = TireModels::Variant;

// Registered names, in registration order.
std::span<const std::string_view> tire_model_names();
// "dugoff, magic_formula or saturating": for messages that list the choices.
std::string tire_model_choices();
std::optional<TireModelKind> find_tire_model(std::string_view name);
std::string_view tire_model_name(TireModelKind kind);

TireModelVariant make_tire(const TireParameters& parameters);
std::unique_ptr<TireModel> make_tire_model(const TireParameters& parameters);

}  // namespace hilemu::emulator
