#include "hil/output_source.hpp"

#include <array>
#include <cmath>

namespace hilemu::hil {
namespace {

constexpr std::array<std::string_view, 3> direction_names{"standstill", "forward", "reverse"};
constexpr std::string_view status_prefix = "status.";

}  // namespace

std::optional<OutputSource> find_output_source(std::string_view name, const SourceNames& names) {
  const auto signals = emulator::output_signals();
  for (std::size_t index = 0; index < signals.size(); ++index) {
    if (signals[index].name == name)
      return OutputSource{SourceKind::model_output, static_cast<std::uint32_t>(index), 0};
  }
  if (name == "driving_direction") {
    return OutputSource{SourceKind::derived, static_cast<std::uint32_t>(DerivedQuantity::driving_direction), 0};
  }
  if (name.substr(0, status_prefix.size()) != status_prefix) return std::nullopt;
  const std::string_view rest = name.substr(status_prefix.size());
  for (const StatusQuantityInfo& info : status_quantities()) {
    const auto index = static_cast<std::uint32_t>(info.quantity);
    if (!info.per_input && !info.per_bus) {
      if (rest == info.name) return OutputSource{SourceKind::status, index, 0};
      continue;
    }
    if (rest.size() <= info.name.size() + 1 || rest.substr(0, info.name.size()) != info.name ||
        rest[info.name.size()] != '.') {
      continue;
    }
    const std::string_view qualifier = rest.substr(info.name.size() + 1);
    const std::vector<std::string>& qualifiers = info.per_bus ? names.buses : names.inputs;
    for (std::size_t qualifier_index = 0; qualifier_index < qualifiers.size(); ++qualifier_index) {
      if (qualifiers[qualifier_index] == qualifier) {
        return OutputSource{SourceKind::status, index, static_cast<std::uint32_t>(qualifier_index)};
      }
    }
  }
  return std::nullopt;
}

std::vector<std::string> output_source_names(const SourceNames& source_names) {
  std::vector<std::string> names;
  for (const auto& signal : emulator::output_signals()) names.emplace_back(signal.name);
  names.emplace_back("driving_direction");
  for (const StatusQuantityInfo& info : status_quantities()) {
    if (!info.per_input && !info.per_bus) {
      names.push_back(std::string(status_prefix) + std::string(info.name));
      continue;
    }
    for (const std::string& qualifier : info.per_bus ? source_names.buses : source_names.inputs) {
      names.push_back(std::string(status_prefix) + std::string(info.name) + "." + qualifier);
    }
  }
  return names;
}

std::string_view unit_of(const OutputSource& source) {
  switch (source.kind) {
    case SourceKind::model_output:
      return emulator::output_signals()[source.index].unit;
    case SourceKind::derived:
      return "-";
    case SourceKind::status:
      return status_quantities()[source.index].unit;
  }
  return "-";
}

std::span<const std::string_view> choices_of(const OutputSource& source) {
  if (source.kind == SourceKind::derived) return direction_names;
  if (source.kind == SourceKind::status && source.index == static_cast<std::uint32_t>(StatusQuantity::emulator_state)) {
    return emulator_state_names();
  }
  return {};
}

double read_source(const OutputSource& source, const SourceContext& context) noexcept {
  switch (source.kind) {
    case SourceKind::model_output:
      return emulator::output_signals()[source.index].value(context.outputs);
    case SourceKind::derived: {
      const double speed = context.outputs.vehicle_speed;
      if (std::fabs(speed) < context.standstill_speed) return 0.0;
      return speed > 0.0 ? 1.0 : 2.0;
    }
    case SourceKind::status:
      return context.status.value(static_cast<StatusQuantity>(source.index), source.input);
  }
  return 0.0;
}

}  // namespace hilemu::hil
