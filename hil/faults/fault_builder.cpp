#include "hil/faults/fault_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "common/name_suggestion.hpp"

namespace hilemu::hil::faults {
namespace {

std::string joined(const std::vector<std::string>& errors) {
  std::string text;
  for (const std::string& error : errors) {
    if (!text.empty()) text += '\n';
    text += error;
  }
  return text;
}

std::string suggestion(std::string_view typed, const std::vector<std::string>& candidates) {
  const std::vector<std::string> best = common::closest_names(typed, candidates);
  if (best.empty()) return "";
  std::string text = " (did you mean ";
  for (std::size_t index = 0; index < best.size(); ++index) {
    if (index > 0) text += index + 1 == best.size() ? " or " : ", ";
    text += "'" + best[index] + "'";
  }
  return text + "?)";
}

std::string listed(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

struct KindName {
  std::string_view name;
  FaultKind kind;
};
// "delay" is resolved by its target (signal or message).
constexpr KindName kind_names[] = {
    {"stuck", FaultKind::stuck},
    {"stuck_last", FaultKind::stuck_last},
    {"offset", FaultKind::offset},
    {"gain", FaultKind::gain},
    {"drift", FaultKind::drift},
    {"noise", FaultKind::noise},
    {"quantise", FaultKind::quantise},
    {"delay", FaultKind::signal_delay},
    {"drop", FaultKind::drop},
    {"repeat", FaultKind::repeat},
    {"freeze_counter", FaultKind::freeze_counter},
    {"corrupt_crc", FaultKind::corrupt_crc},
    {"wrong_length", FaultKind::wrong_length},
    {"stop", FaultKind::stop},
    {"error_frames", FaultKind::error_frames},
    {"flood", FaultKind::flood},
    {"ignore_input", FaultKind::ignore_input},
};

// The parameter keys of a kind (besides name, kind, its target key, start, end, duration).
std::vector<std::string> parameter_keys(FaultKind kind) {
  switch (kind) {
    case FaultKind::stuck:
    case FaultKind::offset:
      return {"value"};
    case FaultKind::gain:
      return {"factor"};
    case FaultKind::drift:
      return {"rate"};
    case FaultKind::noise:
      return {"standard_deviation"};
    case FaultKind::quantise:
      return {"step"};
    case FaultKind::signal_delay:
    case FaultKind::message_delay:
      return {"ticks"};
    case FaultKind::drop:
      return {"every", "burst", "probability"};
    case FaultKind::wrong_length:
      return {"length"};
    case FaultKind::error_frames:
      return {"rate", "error_class"};
    case FaultKind::flood:
      return {"rate", "id"};
    default:
      return {};
  }
}

std::string_view target_key(FaultTarget target) {
  switch (target) {
    case FaultTarget::signal:
      return "signal";
    case FaultTarget::bus:
      return "bus";
    default:
      return "message";
  }
}

class Builder {
 public:
  Builder(const FaultFields& fields, const FaultContext& context) : fields_(fields), context_(context) {
    for (const FaultField& field : fields.fields) values_.emplace(field.key, &field.value);
  }

  FaultSpec build() {
    FaultSpec spec;
    spec.where = fields_.where;
    if (const FieldValue* name = string_field("name")) {
      spec.name = std::get<std::string>(name->value);
      if (spec.name.empty() || spec.name.size() > 64 || !std::all_of(spec.name.begin(), spec.name.end(), [](char c) {
            return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
                   c == '.';
          })) {
        error(*name, "name '" + printable(spec.name) + "' must be 1 to 64 letters, digits, '_', '-' or '.'");
      }
    } else if (fields_.index > 0) {
      spec.name = fmt::format("fault-{}", fields_.index);
    }
    context_text_ = spec.name.empty() ? std::string() : "fault '" + spec.name + "': ";
    const std::optional<FaultKind> kind = read_kind();
    if (!kind) return finish(spec);
    spec.kind = *kind;
    check_keys(spec.kind);
    resolve_target(spec);
    read_parameters(spec);
    read_timing(spec);
    return finish(spec);
  }

 private:
  FaultSpec finish(FaultSpec& spec) {
    if (!errors_.empty()) throw FaultError(errors_);
    return spec;
  }

  static std::string printable(std::string_view text) {
    std::string out;
    for (const char c : text.substr(0, 80)) out += (c >= 0x20 && c < 0x7F) ? c : '?';
    return out;
  }

  void error(const FieldValue& at, const std::string& text) { error_at(at.where, text); }
  void error_at(const std::string& where, const std::string& text) {
    errors_.push_back(fmt::format("{}: error: {}{}", where, context_text_, text));
  }

  const FieldValue* find(std::string_view key) const {
    const auto found = values_.find(std::string(key));
    return found == values_.end() ? nullptr : found->second;
  }

  static std::string_view type_name(const FieldValue& value) {
    switch (value.value.index()) {
      case 0:
        return "an integer";
      case 1:
        return "a number";
      case 2:
        return "a string";
      default:
        return "a boolean";
    }
  }

  const FieldValue* string_field(std::string_view key) {
    const FieldValue* value = find(key);
    if (value == nullptr) return nullptr;
    if (!std::holds_alternative<std::string>(value->value)) {
      error(*value, fmt::format("'{}' must be a string, not {}", key, type_name(*value)));
      return nullptr;
    }
    return value;
  }

  // A finite number (integer or float); nullopt when absent or wrong (reported).
  std::optional<double> number(std::string_view key) {
    const FieldValue* value = find(key);
    if (value == nullptr) return std::nullopt;
    double number = 0.0;
    if (const auto* integer = std::get_if<std::int64_t>(&value->value)) {
      number = static_cast<double>(*integer);
    } else if (const auto* real = std::get_if<double>(&value->value)) {
      number = *real;
    } else {
      error(*value, fmt::format("'{}' must be a number, not {}", key, type_name(*value)));
      return std::nullopt;
    }
    if (!std::isfinite(number)) {
      error(*value, fmt::format("'{}' must be finite", key));
      return std::nullopt;
    }
    return number;
  }

  std::optional<double> required_number(std::string_view key, std::string_view what) {
    if (find(key) == nullptr) {
      error_at(fields_.where, fmt::format("kind {} needs '{}' ({})", kind_name_, key, what));
      return std::nullopt;
    }
    return number(key);
  }

  // A whole number in [minimum, maximum].
  std::optional<std::uint64_t> whole(std::string_view key, std::uint64_t minimum, std::uint64_t maximum,
                                     std::string_view what) {
    const FieldValue* value = find(key);
    if (value == nullptr) return std::nullopt;
    const auto* integer = std::get_if<std::int64_t>(&value->value);
    if (integer == nullptr) {
      error(*value, fmt::format("'{}' must be an integer ({}), not {}", key, what, type_name(*value)));
      return std::nullopt;
    }
    if (*integer < 0 || static_cast<std::uint64_t>(*integer) < minimum ||
        static_cast<std::uint64_t>(*integer) > maximum) {
      error(*value, fmt::format("'{}' = {} is outside [{}, {}] ({})", key, *integer, minimum, maximum, what));
      return std::nullopt;
    }
    return static_cast<std::uint64_t>(*integer);
  }

  std::optional<FaultKind> read_kind() {
    const FieldValue* value = find("kind");
    std::vector<std::string> names;
    for (const KindName& entry : kind_names) names.emplace_back(entry.name);
    if (value == nullptr) {
      error_at(fields_.where, "no 'kind' (one of " + listed(names) + ")");
      return std::nullopt;
    }
    if (string_field("kind") == nullptr) return std::nullopt;
    const std::string& name = std::get<std::string>(value->value);
    for (const KindName& entry : kind_names) {
      if (entry.name != name) continue;
      kind_name_ = name;
      if (entry.kind == FaultKind::signal_delay) {
        if (find("message") != nullptr && find("signal") == nullptr) return FaultKind::message_delay;
      }
      return entry.kind;
    }
    error(*value,
          "unknown kind '" + printable(name) + "'" + suggestion(name, names) + " (kinds: " + listed(names) + ")");
    return std::nullopt;
  }

  void check_keys(FaultKind kind) {
    std::vector<std::string> known = {"name", "kind", "start", "end", "duration"};
    const FaultTarget target = target_of(kind);
    known.emplace_back(target_key(target));
    for (std::string& key : parameter_keys(kind)) known.push_back(std::move(key));
    for (const FaultField& field : fields_.fields) {
      if (std::find(known.begin(), known.end(), field.key) != known.end()) continue;
      std::string text = "unknown key '" + printable(field.key) + "' for kind " + kind_name_;
      const std::vector<std::string> best = common::closest_names(field.key, known);
      if (!best.empty()) {
        text += suggestion(field.key, known);
      } else if (kind == FaultKind::signal_delay && field.key == "message") {
        text += " (a delay takes 'signal' or 'message', not both)";
      }
      error(field.value, text + " (keys: " + listed(known) + ")");
    }
  }

  std::vector<std::string> output_names() const {
    std::vector<std::string> names;
    for (const OutputMapping& output : context_.mapping.outputs) names.push_back(output.name);
    return names;
  }
  std::vector<std::string> input_names() const {
    std::vector<std::string> names;
    for (const InputMapping& input : context_.mapping.inputs) names.push_back(input.name);
    return names;
  }

  // The output named `name`, or null (reported).
  const OutputMapping* find_output(const FieldValue& at, const std::string& name, std::string_view for_what) {
    if (const OutputMapping* output = context_.mapping.find_output(name)) return output;
    if (context_.mapping.find_input(name) != nullptr) {
      error(at, fmt::format("{} is a message hilemu receives, not one it sends ({} act on output messages{})", name,
                            for_what, for_what == "message faults" ? "; ignore_input acts on inputs" : ""));
    } else if (context_.database.find_message(name) != nullptr) {
      error(at, fmt::format("{} is in the DBC but the mapping does not send it (outputs: {})", name,
                            listed(output_names())));
    } else {
      error(at, "no output message '" + printable(name) + "'" + suggestion(name, output_names()));
    }
    return nullptr;
  }

  void resolve_target(FaultSpec& spec) {
    const FaultTarget target = target_of(spec.kind);
    const std::string key(target_key(target));
    const FieldValue* value = find(key);
    if (value == nullptr) {
      if (target == FaultTarget::bus) {
        if (context_.mapping.buses.size() <= 1) {
          spec.target = context_.mapping.buses.empty() ? std::string(default_bus_name) : context_.mapping.buses[0].name;
          spec.bus = 0;
          return;
        }
        std::vector<std::string> buses;
        for (const BusMapping& bus : context_.mapping.buses) buses.push_back(bus.name);
        error_at(fields_.where,
                 "kind " + kind_name_ + " needs 'bus' when the mapping has several (" + listed(buses) + ")");
        return;
      }
      error_at(fields_.where, fmt::format("kind {} needs '{}' ({})", kind_name_, key,
                                          target == FaultTarget::signal  ? "MESSAGE.SIGNAL of an output message"
                                          : target == FaultTarget::input ? "an input message"
                                                                         : "an output message"));
      return;
    }
    if (string_field(key) == nullptr) return;
    const std::string& name = std::get<std::string>(value->value);
    spec.target = name;
    switch (target) {
      case FaultTarget::signal:
        resolve_signal(spec, *value, name);
        break;
      case FaultTarget::message: {
        const OutputMapping* output = find_output(*value, name, "message faults");
        if (output == nullptr) return;
        spec.output = static_cast<std::uint32_t>(output - context_.mapping.outputs.data());
        spec.bus = output->bus;
        if (spec.kind == FaultKind::freeze_counter && !output->e2e.counter) {
          error(*value, name + " has no alive counter in the mapping (freeze_counter needs one)");
        }
        if (spec.kind == FaultKind::corrupt_crc && !output->e2e.crc) {
          error(*value, name + " has no CRC in the mapping (corrupt_crc needs one)");
        }
        break;
      }
      case FaultTarget::input: {
        const InputMapping* input = context_.mapping.find_input(name);
        if (input == nullptr) {
          if (context_.mapping.find_output(name) != nullptr) {
            error(*value, name +
                              " is a message hilemu sends, not one it receives (ignore_input acts on inputs; "
                              "to silence an output: kind = \"stop\")");
          } else {
            error(*value, "no input message '" + printable(name) + "'" + suggestion(name, input_names()));
          }
          return;
        }
        spec.input = static_cast<std::uint32_t>(input - context_.mapping.inputs.data());
        spec.bus = input->bus;
        break;
      }
      case FaultTarget::bus: {
        const std::optional<can::Channel> bus = context_.mapping.find_bus(name);
        if (!bus) {
          std::vector<std::string> buses;
          for (const BusMapping& entry : context_.mapping.buses) buses.push_back(entry.name);
          error(*value,
                "no bus '" + printable(name) + "'" + suggestion(name, buses) + " (buses: " + listed(buses) + ")");
          return;
        }
        spec.bus = *bus;
        break;
      }
    }
  }

  void resolve_signal(FaultSpec& spec, const FieldValue& at, const std::string& name) {
    const std::size_t dot = name.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == name.size()) {
      error(at, "signal '" + printable(name) + "' must be MESSAGE.SIGNAL (e.g. YAW_ACCEL.YawRate)");
      return;
    }
    const std::string message = name.substr(0, dot);
    const std::string signal = name.substr(dot + 1);
    const OutputMapping* output = find_output(at, message, "signal faults");
    if (output == nullptr) return;
    spec.output = static_cast<std::uint32_t>(output - context_.mapping.outputs.data());
    spec.bus = output->bus;
    std::vector<std::string> mapped;
    for (const OutputPage& page : output->pages) {
      for (const OutputSignalMapping& entry : page.signals) {
        if (entry.signal->name() != signal) {
          mapped.push_back(entry.signal->name());
          continue;
        }
        if (!entry.choice_raw.empty()) {
          error(at, fmt::format("{} carries value names ({}): a signal fault needs a number", name, entry.source_name));
          return;
        }
        spec.signal_index = entry.signal_index;
        return;
      }
    }
    if (output->message->find_signal(signal) != nullptr) {
      error(at, fmt::format("{}.{} is not filled by the mapping (it always carries its start value); mapped: {}",
                            message, signal, listed(mapped)));
    } else {
      error(at, fmt::format("no signal '{}' in {}{}", printable(signal), message, suggestion(signal, mapped)));
    }
  }

  void read_parameters(FaultSpec& spec) {
    switch (spec.kind) {
      case FaultKind::stuck:
      case FaultKind::offset:
        spec.value = required_number("value", "in the signal's DBC unit").value_or(0.0);
        break;
      case FaultKind::gain:
        spec.value = required_number("factor", "the value is multiplied by it").value_or(1.0);
        break;
      case FaultKind::drift:
        spec.value = required_number("rate", "DBC unit per second").value_or(0.0);
        break;
      case FaultKind::noise:
      case FaultKind::quantise: {
        const std::string_view key = spec.kind == FaultKind::noise ? "standard_deviation" : "step";
        if (const std::optional<double> value = required_number(key, "in the signal's DBC unit, > 0")) {
          if (*value <= 0.0) error(*find(key), fmt::format("'{}' must be > 0", key));
          spec.value = *value;
        }
        break;
      }
      case FaultKind::signal_delay:
      case FaultKind::message_delay:
        if (find("ticks") == nullptr) {
          error_at(fields_.where, "kind delay needs 'ticks' (how many ticks late, >= 1)");
        } else {
          spec.ticks = whole("ticks", 1, max_fault_delay_ticks, "ticks late").value_or(1);
        }
        break;
      case FaultKind::drop:
        read_drop(spec);
        break;
      case FaultKind::wrong_length:
        read_length(spec);
        break;
      case FaultKind::error_frames:
      case FaultKind::flood:
        read_rate(spec);
        break;
      default:
        break;
    }
  }

  void read_drop(FaultSpec& spec) {
    int modes = 0;
    if (find("every") != nullptr) {
      ++modes;
      spec.drop = DropMode::every;
      spec.count = whole("every", 1, std::uint64_t{1} << 32, "drop every Nth frame").value_or(1);
    }
    if (find("burst") != nullptr) {
      ++modes;
      spec.drop = DropMode::burst;
      spec.count = whole("burst", 1, std::uint64_t{1} << 32, "frames dropped from the start").value_or(1);
    }
    if (find("probability") != nullptr) {
      ++modes;
      spec.drop = DropMode::probability;
      if (const std::optional<double> p = number("probability")) {
        if (*p < 0.0 || *p > 1.0) error(*find("probability"), fmt::format("'probability' = {} is outside [0, 1]", *p));
        spec.probability = *p;
      }
    }
    if (modes > 1) error_at(fields_.where, "give at most one of 'every', 'burst' and 'probability'");
  }

  void read_length(FaultSpec& spec) {
    const OutputMapping& output = context_.mapping.outputs[spec.output];
    const bool fd = output.message != nullptr && output.message->is_fd();
    if (find("length") == nullptr) {
      error_at(fields_.where, "kind wrong_length needs 'length' (bytes)");
      return;
    }
    const std::optional<std::uint64_t> length = whole("length", 0, fd ? 64 : 8, "bytes");
    if (!length) return;
    if (fd && !is_valid_fd_length(*length)) {
      error(*find("length"),
            fmt::format("'length' = {} is not a CAN FD length (0-8, 12, 16, 20, 24, 32, 48, 64)", *length));
    }
    if (output.message != nullptr && *length == output.message->length()) {
      error(*find("length"), fmt::format("'length' = {} is {}'s own length", *length, output.name));
    }
    spec.length = static_cast<std::uint8_t>(*length);
  }

  void read_rate(FaultSpec& spec) {
    if (const std::optional<double> rate = required_number("rate", "frames per second")) {
      if (*rate <= 0.0 || *rate > max_fault_rate) {
        error(*find("rate"), fmt::format("'rate' = {} is outside (0, {}] frames per second", *rate, max_fault_rate));
      } else {
        spec.rate = *rate;
        spec.interval_ns = std::max<std::int64_t>(1, std::llround(1e9 / *rate));
      }
    }
    if (spec.kind == FaultKind::error_frames) {
      spec.id = 0x004;  // CAN_ERR_CRTL: controller problems
      if (find("error_class") != nullptr) {
        spec.id = static_cast<std::uint32_t>(
            whole("error_class", 1, 0x1FFFFFFF, "CAN error class bits of linux/can/error.h").value_or(spec.id));
      }
      return;
    }
    const FieldValue* id = find("id");
    if (id == nullptr) {
      std::uint32_t candidate = 0x7FF;
      while (candidate > 0 && context_.database.find_message(candidate, false) != nullptr) --candidate;
      spec.id = candidate;
      return;
    }
    std::optional<std::uint64_t> value;
    if (const auto* text = std::get_if<std::string>(&id->value)) {
      std::string digits = *text;
      if (digits.starts_with("0x") || digits.starts_with("0X")) digits = digits.substr(2);
      if (!digits.empty() && digits.size() <= 8 && std::all_of(digits.begin(), digits.end(), [](char c) {
            return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
          })) {
        value = std::stoull(digits, nullptr, 16);
      }
      if (!value || *value > 0x1FFFFFFF) {
        error(*id, "'id' = '" + printable(*text) + "' is not a CAN id (hex, up to 1FFFFFFF)");
        return;
      }
    } else {
      value = whole("id", 0, 0x1FFFFFFF, "a CAN id; above 0x7FF: 29-bit");
      if (!value) return;
    }
    spec.id = static_cast<std::uint32_t>(*value);
    spec.extended = *value > 0x7FF;
    if (const dbc::Message* message = context_.database.find_message(spec.id, spec.extended)) {
      error(*id,
            fmt::format("'id' = 0x{:X} is {} in the DBC: a flood uses an id no node knows", spec.id, message->name()));
    }
  }

  std::optional<std::uint64_t> ticks_of(std::string_view key, bool positive) {
    const std::optional<double> seconds = number(key);
    if (!seconds) return std::nullopt;
    if (*seconds < 0.0 || (positive && *seconds <= 0.0) || *seconds > max_fault_time_s) {
      error(*find(key),
            fmt::format("'{}' = {} s is outside {}0, {}] s", key, *seconds, positive ? "(" : "[", max_fault_time_s));
      return std::nullopt;
    }
    const double step_s = static_cast<double>(context_.step.count()) / 1e9;
    return static_cast<std::uint64_t>(std::llround(*seconds / step_s));
  }

  void read_timing(FaultSpec& spec) {
    if (find("start") != nullptr) {
      spec.start_tick = ticks_of("start", false);
    } else if (fields_.index > 0) {
      spec.start_tick = 0;
    }
    if (find("end") != nullptr && find("duration") != nullptr) {
      error(*find("duration"), "give 'end' or 'duration', not both");
      return;
    }
    if (find("end") != nullptr) {
      spec.end_tick = ticks_of("end", false);
      if (spec.end_tick && spec.start_tick && *spec.end_tick <= *spec.start_tick) {
        error(*find("end"),
              fmt::format("'end' ({} s, tick {}) is not after 'start' (tick {}): the fault would never act",
                          *number("end"), *spec.end_tick, *spec.start_tick));
      }
    }
    if (find("duration") != nullptr) {
      spec.duration_ticks = ticks_of("duration", true);
      if (spec.duration_ticks && *spec.duration_ticks == 0) {
        error(*find("duration"), "'duration' is shorter than half a step: the fault would never act");
      }
    }
  }

  const FaultFields& fields_;
  const FaultContext& context_;
  std::map<std::string, const FieldValue*> values_;
  std::vector<std::string> errors_;
  std::string context_text_;
  std::string kind_name_;
};

}  // namespace

FaultError::FaultError(const std::vector<std::string>& errors) : Error(joined(errors)), errors_(errors) {}

FaultSpec build_fault(const FaultFields& fields, const FaultContext& context) {
  return Builder(fields, context).build();
}

}  // namespace hilemu::hil::faults
