#include "hil/faults/fault_schedule.hpp"

#include <map>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/name_suggestion.hpp"
#include "common/toml_parse.hpp"

namespace hilemu::hil::faults {
namespace {

std::string location(const std::string& source, const toml::source_region& where) {
  if (where.begin.line == 0) return source;
  return fmt::format("{}:{}:{}", source, where.begin.line, where.begin.column);
}

// A value of a [[fault]] table, or an error when it is a table or an array (no key takes one).
bool to_field(const toml::node& node, FieldValue& value) {
  if (const auto* integer = node.as_integer()) {
    value.value = integer->get();
  } else if (const auto* real = node.as_floating_point()) {
    value.value = real->get();
  } else if (const auto* text = node.as_string()) {
    value.value = text->get();
  } else if (const auto* boolean = node.as_boolean()) {
    value.value = boolean->get();
  } else {
    return false;
  }
  return true;
}

}  // namespace

FaultSchedule parse_fault_schedule(std::string_view text, const std::string& source_name, const FaultContext& context) {
  toml::table root;
  try {
    root = common::parse_toml(text, source_name);
  } catch (const toml::parse_error& error) {
    throw FaultError({fmt::format("{}:{}:{}: error: {}", source_name, error.source().begin.line,
                                  error.source().begin.column, error.description())});
  }
  std::vector<std::string> errors;
  FaultSchedule schedule;
  for (const auto& [key, node] : root) {
    if (key.str() == "seed" || key.str() == "fault") continue;
    std::string message =
        fmt::format("{}: error: unknown key '{}' (keys: seed, fault)", location(source_name, node.source()), key.str());
    const std::vector<std::string> best = common::closest_names(key.str(), {"seed", "fault"});
    if (!best.empty()) message += " (did you mean '" + best.front() + "'?)";
    errors.push_back(message);
  }
  if (const toml::node* seed = root.get("seed")) {
    const auto* integer = seed->as_integer();
    if (integer == nullptr || integer->get() < 0) {
      errors.push_back(fmt::format("{}: error: 'seed' must be an integer >= 0", location(source_name, seed->source())));
    } else {
      schedule.seed = static_cast<std::uint64_t>(integer->get());
    }
  }
  const toml::node* list = root.get("fault");
  const toml::array* faults = list != nullptr ? list->as_array() : nullptr;
  if (list != nullptr && (faults == nullptr || !faults->is_array_of_tables())) {
    errors.push_back(fmt::format("{}: error: 'fault' must be [[fault]] tables", location(source_name, list->source())));
    faults = nullptr;
  }
  std::map<std::string, std::string> names;  // name -> where
  if (faults != nullptr) {
    if (faults->size() > max_faults) {
      // At the first fault beyond the limit (an array of tables has no place of its own).
      errors.push_back(fmt::format("{}: error: {} faults; a run holds at most {}",
                                   location(source_name, (*faults)[max_faults].source()), faults->size(), max_faults));
    }
    std::size_t index = 0;
    for (const toml::node& entry : *faults) {
      ++index;
      const toml::table& table = *entry.as_table();
      FaultFields fields;
      fields.where = location(source_name, table.source());
      fields.index = index;
      bool usable = true;
      for (const auto& [key, node] : table) {
        FaultField field{std::string(key.str()), {{}, location(source_name, node.source())}};
        if (!to_field(node, field.value)) {
          errors.push_back(fmt::format("{}: error: [[fault]] {}: '{}' must be a number, a string or a boolean",
                                       field.value.where, index, key.str()));
          usable = false;
          continue;
        }
        fields.fields.push_back(std::move(field));
      }
      if (!usable) continue;
      try {
        FaultSpec spec = build_fault(fields, context);
        if (const auto [at, inserted] = names.emplace(spec.name, spec.where); !inserted) {
          errors.push_back(fmt::format("{}: error: fault '{}': the name is already used by the fault at {}", spec.where,
                                       spec.name, at->second));
        }
        schedule.faults.push_back(std::move(spec));
      } catch (const FaultError& error) {
        errors.insert(errors.end(), error.errors().begin(), error.errors().end());
      }
    }
  }
  if (!errors.empty()) throw FaultError(errors);
  return schedule;
}

}  // namespace hilemu::hil::faults
