#include "hil/mapping_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "dbc/name_suggestion.hpp"
#include "dbc/text_encoding.hpp"

namespace hilemu::hil {
namespace {

using std::chrono::nanoseconds;

std::string quoted_list(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) text += fmt::format("{}'{}'", i ? ", " : "", names[i]);
  return text;
}

std::string did_you_mean(std::string_view wanted, const std::vector<std::string>& candidates) {
  dbc::NameSuggester suggester(wanted);
  for (const std::string& candidate : candidates) suggester.consider(candidate);
  const std::vector<std::string> best = suggester.best();
  if (best.empty()) return {};
  return " (did you mean " + quoted_list(best) + "?)";
}

std::string suggested(const std::vector<std::string>& best) {
  if (best.empty()) return {};
  return " (did you mean " + quoted_list(best) + "?)";
}

std::string message_label(const dbc::Message& message) {
  return fmt::format("{} (0x{:X})", message.name(), message.id());
}

std::optional<double> number_of(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return static_cast<double>(integer->get());
  if (const auto* floating = node.as_floating_point()) return floating->get();
  return std::nullopt;
}

std::string normalised(std::string_view name) {
  std::string text;
  for (char c : name) {
    if (c == '_' || c == ' ' || c == '-') continue;
    text += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return text;
}

// The physical values a signal's bits can carry.
std::pair<double, double> representable_range(const dbc::Signal& signal) {
  if (signal.value_type() != dbc::ValueType::integer) {
    return {-std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  }
  const std::uint32_t bits = signal.length();
  double low = 0.0;
  double high = 0.0;
  if (signal.is_signed()) {
    low = -std::ldexp(1.0, static_cast<int>(bits) - 1);
    high = std::ldexp(1.0, static_cast<int>(bits) - 1) - 1.0;
  } else {
    high = std::ldexp(1.0, static_cast<int>(bits)) - 1.0;
  }
  double a = low * signal.factor() + signal.offset();
  double b = high * signal.factor() + signal.offset();
  if (a > b) std::swap(a, b);
  return {a, b};
}

class Resolver {
 public:
  Resolver(std::string source, const dbc::Database& database) : source_(std::move(source)), database_(database) {}

  MappingLoadResult run(const toml::table& root) {
    mapping_.source_name = source_;
    BusMapping implicit_bus;
    implicit_bus.name = default_bus_name;
    mapping_.buses.push_back(std::move(implicit_bus));
    mapping_.input_of_message.assign(database_.messages().size(), -1);
    mapping_.is_output_message.assign(database_.messages().size(), 0);
    check_keys(root, {"model", "inputs", "outputs"}, "the mapping");
    if (const toml::node* model = root.get("model")) resolve_model(*model);
    if (const toml::node* inputs = root.get("inputs")) {
      if (const toml::table* table = expect_table(*inputs, "[inputs]")) {
        for (auto&& [key, node] : *table) resolve_input(std::string(key.str()), key.source(), node);
      }
    }
    std::stable_sort(mapping_.inputs.begin(), mapping_.inputs.end(),
                     [](const InputMapping& a, const InputMapping& b) { return a.message_index < b.message_index; });
    for (std::size_t index = 0; index < mapping_.inputs.size(); ++index) {
      mapping_.input_of_message[mapping_.inputs[index].message_index] = static_cast<std::int32_t>(index);
      input_names_.push_back(mapping_.inputs[index].name);
    }
    if (const toml::node* outputs = root.get("outputs")) {
      if (const toml::table* table = expect_table(*outputs, "[outputs]")) {
        for (auto&& [key, node] : *table) resolve_output(std::string(key.str()), key.source(), node);
      }
    }
    std::stable_sort(mapping_.outputs.begin(), mapping_.outputs.end(),
                     [](const OutputMapping& a, const OutputMapping& b) { return a.message_index < b.message_index; });
    if (mapping_.inputs.empty() && mapping_.outputs.empty() && errors_.empty()) {
      error(root.source(), "the mapping", "maps no message: give [inputs.MESSAGE] and [outputs.MESSAGE] tables");
    }
    MappingLoadResult result;
    std::stable_sort(errors_.begin(), errors_.end(), [](const Located& a, const Located& b) {
      return a.line != b.line ? a.line < b.line : a.column < b.column;
    });
    for (Located& located : errors_) result.errors.push_back(std::move(located.text));
    result.warnings = std::move(warnings_);
    if (result.errors.empty()) result.mapping = std::move(mapping_);
    return result;
  }

 private:
  // --- messages ----------------------------------------------------------------------------------
  std::string location(const toml::source_region& where) const {
    if (where.begin.line == 0) return source_;
    return fmt::format("{}:{}:{}", source_, where.begin.line, where.begin.column);
  }

  void error(const toml::source_region& where, const std::string& context, const std::string& text) {
    errors_.push_back(
        {where.begin.line, where.begin.column, fmt::format("{}: error: {}: {}", location(where), context, text)});
  }

  void warning(const toml::source_region& where, const std::string& context, const std::string& text) {
    warnings_.push_back(fmt::format("{}: warning: {}: {}", location(where), context, text));
  }

  const toml::table* expect_table(const toml::node& node, const std::string& context) {
    const toml::table* table = node.as_table();
    if (table == nullptr) error(node.source(), context, "expected a table");
    return table;
  }

  void check_keys(const toml::table& table, std::initializer_list<std::string_view> allowed,
                  const std::string& context) {
    for (auto&& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      std::vector<std::string> names(allowed.begin(), allowed.end());
      error(key.source(), context,
            fmt::format("unknown key '{}'{}; expected one of {}", key.str(), did_you_mean(key.str(), names),
                        quoted_list(names)));
    }
  }

  std::optional<double> read_number(const toml::table& table, std::string_view key, const std::string& context) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    const auto value = number_of(*node);
    if (!value || !std::isfinite(*value)) {
      error(node->source(), context, fmt::format("'{}' must be a number", key));
      return std::nullopt;
    }
    return value;
  }

  std::optional<bool> read_bool(const toml::table& table, std::string_view key, const std::string& context) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    if (const auto* value = node->as_boolean()) return value->get();
    error(node->source(), context, fmt::format("'{}' must be true or false", key));
    return std::nullopt;
  }

  std::optional<std::string> read_string(const toml::table& table, std::string_view key, const std::string& context) {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    if (const auto* value = node->as_string()) return value->get();
    error(node->source(), context, fmt::format("'{}' must be a string", key));
    return std::nullopt;
  }

  const dbc::Message* find_message(const std::string& name, const toml::source_region& where,
                                   const std::string& context) {
    const dbc::Message* message = database_.find_message(name);
    if (message == nullptr) {
      error(where, context,
            fmt::format("no message '{}' in the database{}", name,
                        suggested(dbc::suggest_message_names(database_, name))));
      return nullptr;
    }
    if (!message->has_frame_id()) {
      error(where, context, fmt::format("message '{}' has no CAN id a frame can carry", name));
      return nullptr;
    }
    return message;
  }

  // The common start of an [inputs.NAME] or [outputs.NAME] entry: a table with only `allowed`
  // keys, naming a message the database has. Both null when it is unusable (already reported).
  struct MessageEntry {
    const toml::table* table = nullptr;
    const dbc::Message* message = nullptr;
  };
  MessageEntry open_message_entry(const std::string& name, const toml::source_region& where, const toml::node& node,
                                  std::initializer_list<std::string_view> allowed, const std::string& context) {
    const toml::table* table = expect_table(node, context);
    if (table == nullptr) return {};
    check_keys(*table, allowed, context);
    const dbc::Message* message = find_message(name, where, context);
    if (message == nullptr) return {};
    return {table, message};
  }

  // The entry's `signals` table; null when it is missing (reported, with `hint` saying what to
  // write), not a table (reported) or empty.
  const toml::table* signals_of(const toml::table& table, const toml::source_region& where, const std::string& context,
                                std::string_view hint) {
    const toml::node* signals_node = table.get("signals");
    if (signals_node == nullptr) {
      error(where, context, fmt::format("no signals: give {}", hint));
      return nullptr;
    }
    const toml::table* signals = expect_table(*signals_node, context + " signals");
    return signals != nullptr && !signals->empty() ? signals : nullptr;
  }

  std::optional<std::uint32_t> find_signal(const dbc::Message& message, const std::string& name,
                                           const toml::source_region& where, const std::string& context) {
    const auto index = message.signal_index(name);
    if (!index) {
      error(where, context,
            fmt::format("no signal '{}' in {}{}", name, message_label(message),
                        suggested(dbc::suggest_signal_names(message, name))));
    }
    return index;
  }

  // --- [model] -----------------------------------------------------------------------------------
  void resolve_model(const toml::node& node) {
    const toml::table* table = expect_table(node, "[model]");
    if (table == nullptr) return;
    check_keys(*table, {"steering_mode", "standstill_speed_kmh"}, "[model]");
    if (auto mode = read_string(*table, "steering_mode", "[model]")) {
      if (*mode == "wheel_angle") {
        mapping_.steering_mode = emulator::SteeringInputMode::wheel_angle;
      } else if (*mode == "driver_torque") {
        mapping_.steering_mode = emulator::SteeringInputMode::driver_torque;
      } else {
        error(table->get("steering_mode")->source(), "[model]",
              fmt::format("steering_mode '{}' is not 'wheel_angle' nor 'driver_torque'{}", *mode,
                          did_you_mean(*mode, std::vector<std::string>{"wheel_angle", "driver_torque"})));
      }
    }
    if (auto speed = read_number(*table, "standstill_speed_kmh", "[model]")) {
      if (*speed < 0.0)
        error(table->get("standstill_speed_kmh")->source(), "[model]", "standstill_speed_kmh must be >= 0");
      mapping_.standstill_speed = *speed / 3.6;
    }
  }

  // --- counter and CRC ---------------------------------------------------------------------------
  void resolve_e2e(const toml::table& table, const dbc::Message& message, const std::string& context, E2eRules& rules,
                   std::vector<std::uint32_t>& reserved) {
    if (const toml::node* node = table.get("counter")) {
      std::string name;
      std::optional<double> max_delta;
      const toml::table* counter_table = node->as_table();
      if (const auto* text = node->as_string()) {
        name = text->get();
      } else if (counter_table != nullptr) {
        check_keys(*counter_table, {"signal", "max_delta"}, context + " counter");
        name = read_string(*counter_table, "signal", context + " counter").value_or("");
        if (name.empty()) error(node->source(), context, "counter needs 'signal'");
        max_delta = read_number(*counter_table, "max_delta", context + " counter");
      } else {
        error(node->source(), context, "counter must be a signal name or a table { signal = ..., max_delta = ... }");
      }
      if (!name.empty()) {
        if (const auto index = find_signal(message, name, node->source(), context + " counter")) {
          const dbc::Signal& signal = message.signals()[*index];
          if (signal.value_type() != dbc::ValueType::integer || signal.is_signed() || signal.length() > 16 ||
              signal.is_multiplexed()) {
            error(node->source(), context,
                  fmt::format(
                      "counter signal '{}' must be an unsigned integer of at most 16 bits outside any multiplexing",
                      name));
          } else {
            CounterRule rule;
            rule.signal_index = *index;
            rule.modulus = 1U << signal.length();
            if (max_delta) {
              if (*max_delta < 1.0 || *max_delta >= rule.modulus || *max_delta != std::floor(*max_delta)) {
                error(node->source(), context,
                      fmt::format("counter max_delta must be an integer from 1 to {}", rule.modulus - 1));
              } else {
                rule.max_delta = static_cast<std::uint32_t>(*max_delta);
              }
            }
            rules.counter = rule;
            reserved.push_back(*index);
          }
        }
      }
    }
    if (const toml::node* node = table.get("crc")) {
      const toml::table* crc_table = node->as_table();
      if (crc_table == nullptr) {
        error(node->source(), context,
              "crc must be a table { signal = ..., algorithm = \"crc8_h2f\" | \"crc8_sae_j1850\", data_id = ... }");
        return;
      }
      const std::string crc_context = context + " crc";
      check_keys(*crc_table, {"signal", "algorithm", "data_id", "data_id_mode"}, crc_context);
      const auto name = read_string(*crc_table, "signal", crc_context);
      const auto algorithm_name = read_string(*crc_table, "algorithm", crc_context);
      if (!name) error(node->source(), context, "crc needs 'signal'");
      if (!algorithm_name) error(node->source(), context, "crc needs 'algorithm' (\"crc8_h2f\" or \"crc8_sae_j1850\")");
      if (!name || !algorithm_name) return;
      CrcRule rule;
      const auto algorithm = parse_crc_algorithm(*algorithm_name);
      if (!algorithm) {
        error(crc_table->get("algorithm")->source(), crc_context,
              fmt::format("unknown algorithm '{}'{}; expected 'crc8_h2f' or 'crc8_sae_j1850'", *algorithm_name,
                          did_you_mean(*algorithm_name, std::vector<std::string>{"crc8_h2f", "crc8_sae_j1850"})));
        return;
      }
      rule.algorithm = *algorithm;
      const auto data_id = read_number(*crc_table, "data_id", crc_context);
      if (data_id) {
        if (*data_id < 0 || *data_id > 0xFFFF || *data_id != std::floor(*data_id)) {
          error(crc_table->get("data_id")->source(), crc_context, "data_id must be an integer from 0 to 0xFFFF");
        }
        rule.data_id = static_cast<std::uint16_t>(*data_id);
        rule.data_id_mode = DataIdMode::both;
      }
      if (const auto mode_name = read_string(*crc_table, "data_id_mode", crc_context)) {
        const auto mode = parse_data_id_mode(*mode_name);
        if (!mode) {
          error(crc_table->get("data_id_mode")->source(), crc_context,
                fmt::format("unknown data_id_mode '{}'{}; expected 'both', 'low' or 'none'", *mode_name,
                            did_you_mean(*mode_name, std::vector<std::string>{"both", "low", "none"})));
        } else {
          rule.data_id_mode = *mode;
          if (*mode != DataIdMode::none && !data_id) error(node->source(), crc_context, "data_id_mode needs a data_id");
        }
      }
      const auto index = find_signal(message, *name, crc_table->get("signal")->source(), crc_context);
      if (!index) return;
      const dbc::Signal& signal = message.signals()[*index];
      const bool aligned = signal.byte_order() == dbc::ByteOrder::little_endian ? signal.start_bit() % 8 == 0
                                                                                : signal.start_bit() % 8 == 7;
      if (signal.length() != 8 || !aligned || signal.is_multiplexed() ||
          signal.value_type() != dbc::ValueType::integer) {
        error(crc_table->get("signal")->source(), crc_context,
              fmt::format("CRC signal '{}' must be 8 bits filling one payload byte, outside any multiplexing "
                          "(it is {} bits from bit {})",
                          *name, signal.length(), signal.start_bit()));
        return;
      }
      rule.crc_byte = signal.start_bit() / 8;
      rules.crc = rule;
      rules.crc_signal_index = *index;
      reserved.push_back(*index);
    }
  }

  // --- choices -----------------------------------------------------------------------------------
  // Raw value of a DBC value name or integer written in the mapping.
  std::optional<std::int64_t> raw_of_label(const dbc::Signal& signal, const std::string& label) {
    if (const auto value = signal.value_descriptions().find_value(label)) return value;
    if (!label.empty()) {
      char* end = nullptr;
      const long long value = std::strtoll(label.c_str(), &end, 0);
      if (end != nullptr && *end == '\0') return value;
    }
    return std::nullopt;
  }

  std::vector<std::string> labels_of(const dbc::Signal& signal) {
    std::vector<std::string> labels;
    for (const auto& entry : signal.value_descriptions().entries()) labels.push_back(dbc::to_utf8(entry.description));
    return labels;
  }

  // choice name -> raw value, from `values` (label or raw = choice name) or by matching the choice
  // names against the signal's value names.
  std::optional<std::vector<std::pair<std::int64_t, std::size_t>>> resolve_choices(
      const toml::node* values, const dbc::Signal& signal, std::span<const std::string_view> choices,
      const toml::source_region& where, const std::string& context) {
    std::vector<std::pair<std::int64_t, std::size_t>> result;  // raw, choice index
    std::vector<std::string> choice_names(choices.begin(), choices.end());
    if (values == nullptr) {
      for (std::size_t choice = 0; choice < choices.size(); ++choice) {
        for (const auto& entry : signal.value_descriptions().entries()) {
          if (normalised(entry.description) == normalised(choices[choice])) result.emplace_back(entry.value, choice);
        }
      }
      if (result.size() < choices.size()) {
        error(where, context,
              fmt::format(
                  "signal '{}' has no value name for every one of {}; give values = {{ DBC_NAME = \"choice\", ... }} "
                  "(its value names: {})",
                  signal.name(), quoted_list(choice_names), quoted_list(labels_of(signal))));
        return std::nullopt;
      }
      return result;
    }
    const toml::table* table = values->as_table();
    if (table == nullptr) {
      error(values->source(), context, "values must be a table { DBC_NAME_OR_RAW = \"choice\", ... }");
      return std::nullopt;
    }
    bool ok = true;
    for (auto&& [key, node] : *table) {
      const std::string label(key.str());
      const auto raw = raw_of_label(signal, label);
      if (!raw) {
        error(key.source(), context,
              fmt::format("'{}' is not a value name of signal '{}' nor an integer{}", label, signal.name(),
                          did_you_mean(label, labels_of(signal))));
        ok = false;
        continue;
      }
      const auto* name = node.as_string();
      const auto found =
          name ? std::find(choices.begin(), choices.end(), std::string_view(name->get())) : choices.end();
      if (found == choices.end()) {
        error(node.source(), context,
              fmt::format("values.{} must be one of {}{}", label, quoted_list(choice_names),
                          name ? did_you_mean(name->get(), choice_names) : std::string{}));
        ok = false;
        continue;
      }
      result.emplace_back(*raw, static_cast<std::size_t>(found - choices.begin()));
    }
    if (!ok) return std::nullopt;
    return result;
  }

  // --- inputs ------------------------------------------------------------------------------------
  void resolve_input(const std::string& name, const toml::source_region& where, const toml::node& node) {
    const std::string context = "[inputs." + name + "]";
    const auto [table, message] =
        open_message_entry(name, where, node, {"timeout_ms", "required", "counter", "crc", "signals"}, context);
    if (message == nullptr) return;
    InputMapping input;
    input.name = name;
    input.message = message;
    input.message_index = *database_.message_index(name);
    if (const auto timeout = read_number(*table, "timeout_ms", context)) {
      if (*timeout <= 0.0) error(table->get("timeout_ms")->source(), context, "timeout_ms must be positive");
      input.timeout = nanoseconds(static_cast<std::int64_t>(std::llround(*timeout * 1e6)));
    } else if (const auto cycle = message->cycle_time()) {
      input.timeout = std::chrono::duration_cast<nanoseconds>(*cycle) * 10;
    } else {
      error(where, context, fmt::format("{} has no GenMsgCycleTime: give timeout_ms", message_label(*message)));
    }
    input.required = read_bool(*table, "required", context).value_or(false);
    std::vector<std::uint32_t> reserved;
    resolve_e2e(*table, *message, context, input.e2e, reserved);

    const toml::table* signals =
        signals_of(*table, where, context, "signals.SIGNAL = { input = \"...\", fail_safe = ... }");
    if (signals == nullptr) return;
    for (auto&& [key, entry] : *signals) {
      const std::string signal_name(key.str());
      const std::string signal_context = fmt::format("{} signal '{}'", context, signal_name);
      const auto index = find_signal(*message, signal_name, key.source(), context);
      if (!index) continue;
      if (std::find(reserved.begin(), reserved.end(), *index) != reserved.end()) {
        error(key.source(), signal_context, "it is the message's counter or CRC; it cannot also feed an input");
        continue;
      }
      if (auto resolved = resolve_input_signal(*message, *index, key.source(), entry, signal_context)) {
        input.signals.push_back(std::move(*resolved));
      }
    }
    if (mapping_.input_of_message[input.message_index] != -1) return;  // cannot happen: TOML keys are unique
    mapping_.inputs.push_back(std::move(input));
  }

  std::optional<InputSignalMapping> resolve_input_signal(const dbc::Message& message, std::uint32_t index,
                                                         const toml::source_region& where, const toml::node& entry,
                                                         const std::string& context) {
    const dbc::Signal& signal = message.signals()[index];
    const toml::table* table = entry.as_table();
    if (table == nullptr) {
      error(entry.source(), context, "expected a table { input = \"...\", fail_safe = ... }");
      return std::nullopt;
    }
    check_keys(*table, {"input", "fail_safe", "initial", "scale", "offset", "values"}, context);
    const auto input_name = read_string(*table, "input", context);
    if (!input_name) {
      error(where, context, "needs 'input' (the model input it feeds)");
      return std::nullopt;
    }
    const ModelInput* input = find_model_input(*input_name);
    if (input == nullptr) {
      std::vector<std::string> names;
      for (const ModelInput& candidate : model_inputs()) names.emplace_back(candidate.name);
      error(table->get("input")->source(), context,
            fmt::format("no model input '{}'{}", *input_name, did_you_mean(*input_name, names)));
      return std::nullopt;
    }
    if (const auto previous = fed_inputs_.find(input->name); previous != fed_inputs_.end()) {
      error(table->get("input")->source(), context,
            fmt::format("model input '{}' is already fed by {}", input->name, previous->second));
      return std::nullopt;
    }
    fed_inputs_.emplace(input->name, fmt::format("{} ({})", context, location(where)));

    InputSignalMapping mapped;
    mapped.signal_index = index;
    mapped.signal = &signal;
    mapped.input = input;
    mapped.location = location(where);
    mapped.has_range = signal.has_range();
    mapped.minimum = signal.minimum();
    mapped.maximum = signal.maximum();
    const auto scale = read_number(*table, "scale", context);
    const auto offset = read_number(*table, "offset", context);
    const toml::node* values = table->get("values");
    if (input->kind != InputKind::choice && values != nullptr) {
      error(values->source(), context,
            fmt::format("'values' is only for choice inputs; '{}' is a {}", input->name,
                        input->kind == InputKind::flag ? "flag" : "number"));
    }
    if (input->kind == InputKind::number) {
      if (scale || offset) {
        mapped.conversion = LinearConversion{scale.value_or(1.0), offset.value_or(0.0)};
      } else if (const auto conversion = unit_conversion(signal.unit(), input->unit)) {
        mapped.conversion = *conversion;
      } else {
        error(where, context, unit_problem(signal, input->name, input->unit));
        return std::nullopt;
      }
    } else if (scale || offset) {
      error(where, context,
            fmt::format("scale/offset do not apply to the {} input '{}'",
                        input->kind == InputKind::flag ? "flag" : "choice", input->name));
    }
    if (input->kind == InputKind::choice) {
      const auto choices = resolve_choices(values, signal, input->choices, where, context);
      if (!choices) return std::nullopt;
      for (const auto& [raw, choice] : *choices) mapped.choices.emplace_back(raw, static_cast<double>(choice));
      std::sort(mapped.choices.begin(), mapped.choices.end());
    }

    // fail_safe: a number in the signal's unit, a value name, or "hold"; initial: the same but hold.
    const toml::node* fail_safe = table->get("fail_safe");
    if (fail_safe == nullptr) {
      error(where, context, "needs 'fail_safe': a value in the signal's unit, one of its value names, or \"hold\"");
      return std::nullopt;
    }
    if (const auto* text = fail_safe->as_string(); text != nullptr && text->get() == "hold") {
      mapped.fail_safe = FailSafe::hold;
    } else if (const auto value = model_value(mapped, *fail_safe, context + " fail_safe")) {
      mapped.fail_safe_value = *value;
    } else {
      return std::nullopt;
    }
    if (const toml::node* initial = table->get("initial")) {
      const auto value = model_value(mapped, *initial, context + " initial");
      if (!value) return std::nullopt;
      mapped.initial_value = *value;
    } else if (mapped.fail_safe == FailSafe::value) {
      mapped.initial_value = mapped.fail_safe_value;
    } else {
      const auto value = model_value_of_raw(mapped, static_cast<std::int64_t>(signal.start_raw()));
      if (!value) {
        error(where, context, "fail_safe is \"hold\" and the start value has no choice: give 'initial'");
        return std::nullopt;
      }
      mapped.initial_value = *value;
    }
    return mapped;
  }

  std::string unit_problem(const dbc::Signal& signal, std::string_view model_name, std::string_view model_unit) {
    const std::string unit = dbc::to_utf8(signal.unit());
    if (!is_known_unit(signal.unit())) {
      return fmt::format("unknown unit '{}' of signal '{}'{}; give scale (and offset) to convert it to {} ({})", unit,
                         signal.name(), did_you_mean(unit, known_units()), model_unit, model_name);
    }
    return fmt::format("unit '{}' of signal '{}' cannot be converted to {} (the unit of '{}'); give scale (and offset)",
                       unit, signal.name(), model_unit, model_name);
  }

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

  std::optional<double> model_value(const InputSignalMapping& mapped, const toml::node& node,
                                    const std::string& context) {
    const dbc::Signal& signal = *mapped.signal;
    if (const auto* text = node.as_string()) {
      const auto raw = signal.value_descriptions().find_value(text->get());
      if (!raw) {
        error(node.source(), context,
              fmt::format("'{}' is not a value name of signal '{}'{}", text->get(), signal.name(),
                          did_you_mean(text->get(), labels_of(signal))));
        return std::nullopt;
      }
      const auto value = model_value_of_raw(mapped, *raw);
      if (!value)
        error(node.source(), context, fmt::format("'{}' is not one of the signal's mapped values", text->get()));
      return value;
    }
    const auto number = number_of(node);
    if (!number) {
      error(node.source(), context, "expected a number in the signal's unit or a value name");
      return std::nullopt;
    }
    if (mapped.input->kind == InputKind::choice) {
      const auto value = model_value_of_raw(mapped, static_cast<std::int64_t>(*number));
      if (!value) error(node.source(), context, fmt::format("raw value {} is not one of the mapped values", *number));
      return value;
    }
    if (mapped.has_range && (*number < mapped.minimum || *number > mapped.maximum)) {
      error(node.source(), context,
            fmt::format("{} is outside the signal's range [{}, {}]", *number, mapped.minimum, mapped.maximum));
      return std::nullopt;
    }
    if (mapped.input->kind == InputKind::flag) return *number != 0.0 ? 1.0 : 0.0;
    return mapped.conversion.apply(*number);
  }

  // --- outputs -----------------------------------------------------------------------------------
  void resolve_output(const std::string& name, const toml::source_region& where, const toml::node& node) {
    const std::string context = "[outputs." + name + "]";
    const auto [table, message] =
        open_message_entry(name, where, node, {"cycle_ms", "phase_ms", "counter", "crc", "signals"}, context);
    if (message == nullptr) return;
    OutputMapping output;
    output.name = name;
    output.message = message;
    output.message_index = *database_.message_index(name);
    if (mapping_.input_of_message[output.message_index] != -1) {
      error(where, context, fmt::format("{} is already mapped as an input", message_label(*message)));
      return;
    }
    if (message->is_fd() && message->length() > 64) {
      error(where, context, "payload longer than 64 bytes");
      return;
    }
    if (const auto cycle = read_number(*table, "cycle_ms", context)) {
      if (*cycle <= 0.0) error(table->get("cycle_ms")->source(), context, "cycle_ms must be positive");
      output.cycle = nanoseconds(static_cast<std::int64_t>(std::llround(*cycle * 1e6)));
    } else if (const auto dbc_cycle = message->cycle_time()) {
      output.cycle = std::chrono::duration_cast<nanoseconds>(*dbc_cycle);
    } else {
      error(where, context, fmt::format("{} has no GenMsgCycleTime: give cycle_ms", message_label(*message)));
      return;
    }
    if (const auto phase = read_number(*table, "phase_ms", context)) {
      output.phase = nanoseconds(static_cast<std::int64_t>(std::llround(*phase * 1e6)));
      if (output.phase.count() < 0 || output.phase >= output.cycle) {
        error(table->get("phase_ms")->source(), context, "phase_ms must be at least 0 and less than the cycle");
      }
    }
    std::vector<std::uint32_t> reserved;
    resolve_e2e(*table, *message, context, output.e2e, reserved);

    const toml::table* signals = signals_of(*table, where, context, "signals.SIGNAL = \"model output\"");
    if (signals == nullptr) return;
    std::vector<OutputSignalMapping> mapped_signals;
    for (auto&& [key, entry] : *signals) {
      const std::string signal_name(key.str());
      const std::string signal_context = fmt::format("{} signal '{}'", context, signal_name);
      const auto index = find_signal(*message, signal_name, key.source(), context);
      if (!index) continue;
      if (std::find(reserved.begin(), reserved.end(), *index) != reserved.end()) {
        error(key.source(), signal_context, "it is the message's counter or CRC, which the emulator fills itself");
        continue;
      }
      if (message->signals()[*index].is_multiplexer()) {
        error(key.source(), signal_context, "it is the multiplexer; the emulator sends the pages in turn by itself");
        continue;
      }
      if (auto resolved = resolve_output_signal(*message, *index, key.source(), entry, signal_context)) {
        mapped_signals.push_back(std::move(*resolved));
      }
    }
    if (!build_pages(*message, std::move(mapped_signals), output, where, context)) return;
    mapping_.is_output_message[output.message_index] = 1;
    mapping_.outputs.push_back(std::move(output));
  }

  std::optional<OutputSignalMapping> resolve_output_signal(const dbc::Message& message, std::uint32_t index,
                                                           const toml::source_region& where, const toml::node& entry,
                                                           const std::string& context) {
    const dbc::Signal& signal = message.signals()[index];
    OutputSignalMapping mapped;
    mapped.signal_index = index;
    mapped.signal = &signal;
    mapped.location = location(where);
    std::optional<double> scale;
    std::optional<double> offset;
    const toml::node* values = nullptr;
    const toml::table* table = entry.as_table();
    if (const auto* text = entry.as_string()) {
      mapped.source_name = text->get();
    } else if (table != nullptr) {
      check_keys(*table, {"output", "scale", "offset", "magnitude", "wrap", "values"}, context);
      const auto name = read_string(*table, "output", context);
      if (!name) {
        error(where, context, "needs 'output' (a model output, a derived quantity or a status quantity)");
        return std::nullopt;
      }
      mapped.source_name = *name;
      scale = read_number(*table, "scale", context);
      offset = read_number(*table, "offset", context);
      mapped.magnitude = read_bool(*table, "magnitude", context).value_or(false);
      if (const auto wrap = read_number(*table, "wrap", context)) {
        if (*wrap <= 0.0) error(table->get("wrap")->source(), context, "wrap must be positive");
        mapped.wrap = *wrap;
      }
      values = table->get("values");
    } else {
      error(entry.source(), context, "expected a model output name or a table { output = \"...\", ... }");
      return std::nullopt;
    }
    const toml::source_region& name_where = table ? table->get("output")->source() : entry.source();
    const auto source = find_output_source(mapped.source_name, input_names_);
    if (!source) {
      error(name_where, context,
            fmt::format("no output '{}'{}", mapped.source_name,
                        did_you_mean(mapped.source_name, output_source_names(input_names_))));
      return std::nullopt;
    }
    mapped.source = *source;
    mapped.count_saturation = source->kind != SourceKind::status;
    const auto choices = choices_of(*source);
    if (!choices.empty()) {
      if (scale || offset) error(where, context, "scale/offset do not apply to a choice output");
      const auto resolved = resolve_choices(values, signal, choices, where, context);
      if (!resolved) return std::nullopt;
      mapped.choice_raw.assign(choices.size(), signal.start_raw());
      for (const auto& [raw, choice] : *resolved) mapped.choice_raw[choice] = static_cast<std::uint64_t>(raw);
    } else {
      if (values != nullptr) error(values->source(), context, "'values' is only for choice outputs");
      if (scale || offset) {
        mapped.conversion = LinearConversion{scale.value_or(1.0), offset.value_or(0.0)};
      } else if (const auto conversion = unit_conversion(unit_of(*source), signal.unit())) {
        mapped.conversion = *conversion;
      } else {
        error(where, context, unit_problem(signal, mapped.source_name, unit_of(*source)));
        return std::nullopt;
      }
    }
    auto [low, high] = representable_range(signal);
    if (signal.has_range()) {
      low = std::max(low, signal.minimum());
      high = std::min(high, signal.maximum());
    }
    mapped.lower = low;
    mapped.upper = high;
    return mapped;
  }

  bool build_pages(const dbc::Message& message, std::vector<OutputSignalMapping> signals, OutputMapping& output,
                   const toml::source_region& where, const std::string& context) {
    std::optional<std::uint32_t> multiplexer;
    for (std::uint32_t index = 0; index < message.signals().size(); ++index) {
      const dbc::Signal& signal = message.signals()[index];
      if (!signal.is_multiplexer()) continue;
      if (multiplexer || signal.is_multiplexed()) {
        error(where, context, "extended (nested) multiplexing is not supported for sent messages");
        return false;
      }
      multiplexer = index;
    }
    std::vector<std::optional<std::uint64_t>> pages;
    if (!multiplexer) {
      pages.emplace_back();
    } else {
      for (const OutputSignalMapping& mapped : signals) {
        if (!mapped.signal->is_multiplexed()) continue;
        const std::uint64_t value = mapped.signal->multiplexer_values().front().first;
        if (std::find(pages.begin(), pages.end(), std::optional<std::uint64_t>(value)) == pages.end())
          pages.emplace_back(value);
      }
      std::sort(pages.begin(), pages.end());
      if (pages.empty()) pages.emplace_back(message.signals()[*multiplexer].start_raw());
    }
    for (const auto& page_value : pages) {
      OutputPage page;
      page.multiplexer_raw = page_value;
      std::vector<std::optional<double>> values(message.signals().size());
      if (page_value) values[*multiplexer] = message.signals()[*multiplexer].raw_to_physical(*page_value);
      page.template_frame = message.empty_frame();
      dbc::EncodeOptions options;
      options.check_range = false;
      const auto encoded = message.encode(values, page.template_frame, options);
      if (!encoded) {
        error(where, context,
              fmt::format("cannot build the frame template: signal '{}': {}",
                          message.signals()[encoded.signal_index].name(), dbc::to_string(encoded.status)));
        return false;
      }
      for (const OutputSignalMapping& mapped : signals) {
        if (!mapped.signal->is_multiplexed() || (page_value && mapped.signal->selected_by(*page_value))) {
          page.signals.push_back(mapped);
        }
      }
      output.pages.push_back(std::move(page));
    }
    return true;
  }

  std::string source_;
  const dbc::Database& database_;
  SignalMapping mapping_;
  std::vector<std::string> input_names_;
  std::map<std::string_view, std::string> fed_inputs_;
  struct Located {
    std::uint32_t line;
    std::uint32_t column;
    std::string text;
  };
  std::vector<Located> errors_;  // reported in file order
  std::vector<std::string> warnings_;
};

}  // namespace

const InputMapping* SignalMapping::find_input(std::string_view name) const {
  for (const InputMapping& input : inputs) {
    if (input.name == name) return &input;
  }
  return nullptr;
}

const OutputMapping* SignalMapping::find_output(std::string_view name) const {
  for (const OutputMapping& output : outputs) {
    if (output.name == name) return &output;
  }
  return nullptr;
}

std::optional<can::Channel> SignalMapping::find_bus(std::string_view name) const {
  for (std::size_t index = 0; index < buses.size(); ++index) {
    if (buses[index].name == name) return static_cast<can::Channel>(index);
  }
  return std::nullopt;
}

MappingLoadResult parse_mapping(std::string_view text, const std::string& source_name, const dbc::Database& database) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& parse_error) {
    MappingLoadResult result;
    result.errors.push_back(fmt::format("{}:{}:{}: error: {}", source_name, parse_error.source().begin.line,
                                        parse_error.source().begin.column, parse_error.description()));
    return result;
  }
  return Resolver(source_name, database).run(root);
}

MappingLoadResult load_mapping(const std::filesystem::path& file, const dbc::Database& database) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) {
    MappingLoadResult result;
    result.errors.push_back(fmt::format("{}: error: cannot read the mapping file", file.string()));
    return result;
  }
  std::ostringstream text;
  text << stream.rdbuf();
  return parse_mapping(text.str(), file.string(), database);
}

std::string describe(const SignalMapping& mapping) {
  std::string text = fmt::format("mapping {}\n", mapping.source_name);
  text +=
      fmt::format("  steering mode {}, standstill below {:g} km/h\n",
                  mapping.steering_mode == emulator::SteeringInputMode::wheel_angle ? "wheel_angle" : "driver_torque",
                  mapping.standstill_speed * 3.6);
  const auto e2e_text = [](const E2eRules& rules) {
    std::string part;
    if (rules.counter) part += fmt::format(", counter mod {}", rules.counter->modulus);
    if (rules.crc) {
      part += fmt::format(", {} in byte {}", to_string(rules.crc->algorithm), rules.crc->crc_byte);
      if (rules.crc->data_id_mode != DataIdMode::none) {
        part += fmt::format(" data id 0x{:04X} ({})", rules.crc->data_id, to_string(rules.crc->data_id_mode));
      }
    }
    return part;
  };
  text += "inputs:\n";
  for (const InputMapping& input : mapping.inputs) {
    text += fmt::format("  {} (0x{:X}): timeout {:g} ms{}{}\n", input.name, input.message->id(),
                        static_cast<double>(input.timeout.count()) / 1e6, input.required ? ", required" : "",
                        e2e_text(input.e2e));
    for (const InputSignalMapping& signal : input.signals) {
      std::string fail_safe =
          signal.fail_safe == FailSafe::hold ? std::string("hold") : fmt::format("{:g}", signal.fail_safe_value);
      text += fmt::format("    {:<28} -> {:<34} x {:<12.6g} + {:<6g} fail-safe {} {}\n", signal.signal->name(),
                          signal.input->name, signal.conversion.scale, signal.conversion.offset, fail_safe,
                          signal.input->unit);
    }
  }
  text += "outputs:\n";
  for (const OutputMapping& output : mapping.outputs) {
    text += fmt::format("  {} (0x{:X}): every {:g} ms from {:g} ms{}{}\n", output.name, output.message->id(),
                        static_cast<double>(output.cycle.count()) / 1e6,
                        static_cast<double>(output.phase.count()) / 1e6, e2e_text(output.e2e),
                        output.pages.size() > 1 ? fmt::format(", {} pages", output.pages.size()) : "");
    for (const OutputPage& page : output.pages) {
      for (const OutputSignalMapping& signal : page.signals) {
        text += fmt::format("    {:<28} <- {:<40} x {:<12.6g}{}{}\n", signal.signal->name(), signal.source_name,
                            signal.conversion.scale, signal.magnitude ? " magnitude" : "",
                            signal.wrap > 0.0 ? fmt::format(" wrap {:g}", signal.wrap) : "");
      }
    }
  }
  return text;
}

}  // namespace hilemu::hil
