#include "dbc/attribute.hpp"

namespace hilemu::dbc {

double AttributeValue::as_number() const {
  switch (type) {
    case AttributeValueType::integer:
    case AttributeValueType::hex:
    case AttributeValueType::enumeration:
      return static_cast<double>(integer);
    case AttributeValueType::floating_point:
      return number;
    case AttributeValueType::string:
      break;
  }
  return 0.0;
}

std::string_view to_string(AttributeObjectType type) {
  switch (type) {
    case AttributeObjectType::network:
      return "network";
    case AttributeObjectType::node:
      return "node (BU_)";
    case AttributeObjectType::message:
      return "message (BO_)";
    case AttributeObjectType::signal:
      return "signal (SG_)";
    case AttributeObjectType::environment_variable:
      return "environment variable (EV_)";
    case AttributeObjectType::node_message:
      return "node-message relation (BU_BO_REL_)";
    case AttributeObjectType::node_signal:
      return "node-signal relation (BU_SG_REL_)";
    case AttributeObjectType::node_environment_variable:
      return "node-variable relation (BU_EV_REL_)";
  }
  return "unknown";
}

std::string_view to_string(AttributeValueType type) {
  switch (type) {
    case AttributeValueType::integer:
      return "INT";
    case AttributeValueType::hex:
      return "HEX";
    case AttributeValueType::floating_point:
      return "FLOAT";
    case AttributeValueType::string:
      return "STRING";
    case AttributeValueType::enumeration:
      return "ENUM";
  }
  return "unknown";
}

}  // namespace hilemu::dbc
