#pragma once
// A fault as its source gave it, before validation: named fields with their values and where each
// stands. The TOML reader (a [[fault]] table) and the JSON reader (a fault.inject object) both
// produce this, so the one builder (fault_builder.hpp) checks every key and value the same way and
// locates each error where the user wrote it.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace hilemu::hil::faults {

struct FieldValue {
  // An integer stays an integer (ids, counts); a float a double; strings; booleans.
  std::variant<std::int64_t, double, std::string, bool> value;
  std::string where;  // "file:line:column" or "fault.KEY"
};

struct FaultField {
  std::string key;
  FieldValue value;
};

struct FaultFields {
  std::string where;      // of the whole fault: "faults.toml:4:1", "fault.inject"
  std::size_t index = 0;  // 1-based position in its schedule (the default name fault-INDEX); 0: live
  std::vector<FaultField> fields;
};

}  // namespace hilemu::hil::faults
