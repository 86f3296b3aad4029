#include "hil/mapping/input_signals.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hil/mapping/signal_values.hpp"
#include "hil/mapping/table_fields.hpp"
#include "hil/model_inputs.hpp"
#include "hil/unit_conversion.hpp"

namespace hilemu::hil::mapping {
namespace {

std::optional<double> model_value_of_raw(const InputSignalMapping& mapped, std::int64_t raw) {
  if (mapped.input->kind == InputKind::choice) {
    for (const auto& [choice_raw, choice] : mapped.choices) {
      if (choice_raw == raw) return choice;
    }
    return std::nullopt;
  }
  const double physical = mapped.signal->raw_to_physical(static_cast<std::uint64_t>(raw));
  if (mapped.input->kind == InputKind::flag) return physical != 0.0 ? 1.0 : 0.0;
  return mapped.conversion.apply(physical);
}

std::optional<double> model_value(Diagnostics& diagnostics, const InputSignalMapping& mapped, const toml::node& node,
                                  std::string_view key, const std::string& context) {
  const dbc::Signal& signal = *mapped.signal;
  if (const auto* text = node.as_string()) {
    const auto raw = signal.value_descriptions().find_value(text->get());
    if (!raw) {
      diagnostics.error(node.source(), context,
                        fmt::format("'{}' is not a value name of signal '{}'{}", text->get(), signal.name(),
                                    did_you_mean(text->get(), labels_of(signal))));
      return std::nullopt;
    }
    const auto value = model_value_of_raw(mapped, *raw);
    if (!value)
      diagnostics.error(node.source(), context,
                        fmt::format("'{}' is not one of the signal's mapped values", text->get()));
    return value;
  }
  const auto number = number_of(node);
  if (!number) {
    diagnostics.error(node.source(), context, "expected a number in the signal's unit or a value name");
    return std::nullopt;
  }
  if (!std::isfinite(*number)) {
    diagnostics.error(node.source(), context, fmt::format("'{}' must be finite, not {}", key, *number));
    return std::nullopt;
  }
  if (mapped.input->kind == InputKind::choice) {
    const auto value = model_value_of_raw(mapped, static_cast<std::int64_t>(*number));
    if (!value)
      diagnostics.error(node.source(), context, fmt::format("raw value {} is not one of the mapped values", *number));
    return value;
  }
  if (mapped.has_range && (*number < mapped.minimum || *number > mapped.maximum)) {
    diagnostics.error(
        node.source(), context,
        fmt::format("{} is outside the signal's range [{}, {}]", *number, mapped.minimum, mapped.maximum));
    return std::nullopt;
  }
  if (mapped.input->kind == InputKind::flag) return *number != 0.0 ? 1.0 : 0.0;
  const double value = mapped.conversion.apply(*number);
  if (!std::isfinite(value)) {
    diagnostics.error(node.source(), context,
                      fmt::format("'{}' = {:g} is not finite once converted to the model's unit", key, *number));
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::optional<InputSignalMapping> resolve_input_signal(Diagnostics& diagnostics, FedInputs& fed_inputs,
                                                       const dbc::Message& message, std::uint32_t index,
                                                       const toml::source_region& where, const toml::node& entry,
                                                       const std::string& context) {
  const dbc::Signal& signal = message.signals()[index];
  const toml::table* table = entry.as_table();
  if (table == nullptr) {
    diagnostics.error(entry.source(), context, "expected a table { input = \"...\", fail_safe = ... }");
    return std::nullopt;
  }
  check_keys(diagnostics, *table, {"input", "fail_safe", "initial", "scale", "offset", "values"}, context);
  const auto input_name = read_string(diagnostics, *table, "input", context);
  if (!input_name) {
    diagnostics.error(where, context, "needs 'input' (the model input it feeds)");
    return std::nullopt;
  }
  const ModelInput* input = find_model_input(*input_name);
  if (input == nullptr) {
    std::vector<std::string> names;
    for (const ModelInput& candidate : model_inputs()) names.emplace_back(candidate.name);
    diagnostics.error(table->get("input")->source(), context,
                      fmt::format("no model input '{}'{}", *input_name, did_you_mean(*input_name, names)));
    return std::nullopt;
  }
  if (const auto previous = fed_inputs.find(input->name); previous != fed_inputs.end()) {
    diagnostics.error(table->get("input")->source(), context,
                      fmt::format("model input '{}' is already fed by {}", input->name, previous->second));
    return std::nullopt;
  }
  fed_inputs.emplace(input->name, fmt::format("{} ({})", context, diagnostics.location(where)));

  InputSignalMapping mapped;
  mapped.signal_index = index;
  mapped.signal = &signal;
  mapped.input = input;
  mapped.location = diagnostics.location(where);
  mapped.has_range = signal.has_range();
  mapped.minimum = signal.minimum();
  mapped.maximum = signal.maximum();
  const auto scale = read_number(diagnostics, *table, "scale", context);
  const auto offset = read_number(diagnostics, *table, "offset", context);
  const toml::node* values = table->get("values");
  if (input->kind != InputKind::choice && values != nullptr) {
    diagnostics.error(values->source(), context,
                      fmt::format("'values' is only for choice inputs; '{}' is a {}", input->name,
                                  input->kind == InputKind::flag ? "flag" : "number"));
  }
  if (input->kind == InputKind::number) {
    if (scale || offset) {
      mapped.conversion = LinearConversion{scale.value_or(1.0), offset.value_or(0.0)};
    } else if (const auto conversion = unit_conversion(signal.unit(), input->unit)) {
      mapped.conversion = *conversion;
    } else {
      diagnostics.error(where, context, unit_problem(signal, input->name, input->unit));
      return std::nullopt;
    }
  } else if (scale || offset) {
    diagnostics.error(where, context,
                      fmt::format("scale/offset do not apply to the {} input '{}'",
                                  input->kind == InputKind::flag ? "flag" : "choice", input->name));
  }
  if (input->kind == InputKind::choice) {
    const auto choices = resolve_choices(diagnostics, values, signal, input->choices, where, context);
    if (!choices) return std::nullopt;
    for (const auto& [raw, choice] : *choices) mapped.choices.emplace_back(raw, static_cast<double>(choice));
    std::sort(mapped.choices.begin(), mapped.choices.end());
  }

  // fail_safe: a number in the signal's unit, a value name, or "hold"; initial: the same but hold.
  const toml::node* fail_safe = table->get("fail_safe");
  if (fail_safe == nullptr) {
    diagnostics.error(where, context,
                      "needs 'fail_safe': a value in the signal's unit, one of its value names, or \"hold\"");
    return std::nullopt;
  }
  if (const auto* text = fail_safe->as_string(); text != nullptr && text->get() == "hold") {
    mapped.fail_safe = FailSafe::hold;
  } else if (const auto value = model_value(diagnostics, mapped, *fail_safe, "fail_safe", context + " fail_safe")) {
    mapped.fail_safe_value = *value;
  } else {
    return std::nullopt;
  }
  if (const toml::node* initial = table->get("initial")) {
    const auto value = model_value(diagnostics, mapped, *initial, "initial", context + " initial");
    if (!value) return std::nullopt;
    mapped.initial_value = *value;
  } else if (mapped.fail_safe == FailSafe::value) {
    mapped.initial_value = mapped.fail_safe_value;
  } else {
    const auto value = model_value_of_raw(mapped, static_cast<std::int64_t>(signal.start_raw()));
    if (!value) {
      diagnostics.error(where, context, "fail_safe is \"hold\" and the start value has no choice: give 'initial'");
      return std::nullopt;
    }
    mapped.initial_value = *value;
  }
  return mapped;
}

}  // namespace hilemu::hil::mapping
