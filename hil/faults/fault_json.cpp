#include "hil/faults/fault_json.hpp"

#include <nlohmann/json.hpp>

namespace hilemu::hil::faults {

FaultSpec fault_from_json(std::string_view json, const FaultContext& context) {
  nlohmann::json object;
  try {
    object = nlohmann::json::parse(json);
  } catch (const nlohmann::json::exception& error) {
    throw FaultError({std::string("fault: error: not JSON: ") + error.what()});
  }
  if (!object.is_object()) throw FaultError({"fault: error: a fault is a JSON object of the keys of docs/faults.md"});
  FaultFields fields;
  fields.where = "fault";
  std::vector<std::string> errors;
  for (const auto& [key, value] : object.items()) {
    FaultField field{key, {{}, "fault." + key}};
    if (value.is_number_integer()) {
      if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
        field.value.value = value.get<double>();
      } else {
        field.value.value = value.get<std::int64_t>();
      }
    } else if (value.is_number_float()) {
      field.value.value = value.get<double>();
    } else if (value.is_string()) {
      field.value.value = value.get<std::string>();
    } else if (value.is_boolean()) {
      field.value.value = value.get<bool>();
    } else {
      errors.push_back("fault." + key + ": error: must be a number, a string or a boolean");
      continue;
    }
    fields.fields.push_back(std::move(field));
  }
  if (!errors.empty()) throw FaultError(errors);
  return build_fault(fields, context);
}

}  // namespace hilemu::hil::faults
