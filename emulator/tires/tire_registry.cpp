#include "emulator/tires/tire_registry.hpp"

namespace hilemu::emulator {

namespace {
template <std::size_t index = 0>
TireModelVariant make_registered(const TireParameters& parameters) {
  if constexpr (index < std::variant_size_v<TireModelVariant>) {
    using Model = std::variant_alternative_t<index, TireModelVariant>;
    if (Model::kind == parameters.model) return Model{parameters};
    return make_registered<index + 1>(parameters);
  } else {
    return std::variant_alternative_t<0, TireModelVariant>{parameters};
  }
}
}  // namespace

std::span<const std::string_view> tire_model_names() { return TireModels::names; }

std::string tire_model_choices() {
  std::string text;
  for (std::size_t i = 0; i < TireModels::names.size(); ++i) {
    if (i > 0) text += i + 1 == TireModels::names.size() ? " or " : ", ";
    text += TireModels::names[i];
  }
  return text;
}

std::optional<TireModelKind> find_tire_model(std::string_view name) {
  for (std::size_t i = 0; i < TireModels::names.size(); ++i) {
    if (TireModels::names[i] == name) return TireModels::kinds[i];
  }
  return std::nullopt;
}

std::string_view tire_model_name(TireModelKind kind) {
  for (std::size_t i = 0; i < TireModels::kinds.size(); ++i) {
    if (TireModels::kinds[i] == kind) return TireModels::names[i];
  }
  return "unknown";
}

TireModelVariant make_tire(const TireParameters& parameters) { return make_registered(parameters); }

std::unique_ptr<TireModel> make_tire_model(const TireParameters& parameters) {
  return std::visit(
      [](auto&& model) -> std::unique_ptr<TireModel> {
        return std::make_unique<std::decay_t<decltype(model)>>(std::move(model));
      },
      make_tire(parameters));
}

}  // namespace hilemu::emulator
