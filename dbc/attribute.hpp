#pragma once
// DBC attributes (BA_DEF_, BA_DEF_DEF_, BA_, and their _REL_ variants). Vector tools keep most
// scheduling facts in attributes (GenMsgCycleTime, GenSigStartValue, VFrameFormat, ...), so they are
// kept exactly as written: the definition with its type and default, and each explicit value.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dbc/diagnostic.hpp"

namespace hilemu::dbc {

enum class AttributeObjectType : std::uint8_t {
  network,                    // BA_DEF_ without object keyword
  node,                       // BU_
  message,                    // BO_
  signal,                     // SG_
  environment_variable,       // EV_
  node_message,               // BU_BO_REL_
  node_signal,                // BU_SG_REL_
  node_environment_variable,  // BU_EV_REL_
};

enum class AttributeValueType : std::uint8_t { integer, hex, floating_point, string, enumeration };

// One attribute value. Which fields are meaningful depends on `type`:
// integer/hex -> `integer` (and `number`); floating_point -> `number`; string -> `text`;
// enumeration -> `integer` is the index and `text` the label.
struct AttributeValue {
  AttributeValueType type = AttributeValueType::integer;
  std::int64_t integer = 0;
  double number = 0.0;
  std::string text;

  // The value as a number: integer/hex/float value, or the enumeration index. 0 for strings.
  double as_number() const;
  friend bool operator==(const AttributeValue&, const AttributeValue&) = default;
};

struct AttributeDefinition {
  std::string name;
  AttributeObjectType object_type = AttributeObjectType::network;
  AttributeValueType value_type = AttributeValueType::integer;
  double minimum = 0.0;  // INT, HEX, FLOAT
  double maximum = 0.0;
  std::vector<std::string> enum_labels;         // ENUM
  std::optional<AttributeValue> default_value;  // BA_DEF_DEF_ / BA_DEF_DEF_REL_
  SourceLocation location;
};

// An explicit value (BA_) attached to an object.
struct Attribute {
  std::string name;
  AttributeValue value;
  SourceLocation location;
};

// An explicit value on a relation (BA_REL_), e.g. a per-receiver signal timeout.
struct RelationAttribute {
  std::string name;
  AttributeObjectType object_type = AttributeObjectType::node_signal;
  std::string node;
  std::uint32_t message_dbc_id = 0;  // node_message, node_signal
  std::string signal;                // node_signal
  std::string environment_variable;  // node_environment_variable
  AttributeValue value;
  SourceLocation location;
};

std::string_view to_string(AttributeObjectType type);
std::string_view to_string(AttributeValueType type);

}  // namespace hilemu::dbc
