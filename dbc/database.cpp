#include "dbc/database.hpp"

#include <algorithm>

namespace hilemu::dbc {

std::optional<std::uint32_t> Database::find_extended(std::uint32_t id) const noexcept {
  const auto it = std::lower_bound(extended_index_.begin(), extended_index_.end(), id,
                                   [](const auto& entry, std::uint32_t key) { return entry.first < key; });
  if (it == extended_index_.end() || it->first != id) return std::nullopt;
  return it->second;
}

std::optional<std::uint32_t> Database::message_index(std::string_view name) const noexcept {
  const auto it =
      std::lower_bound(names_index_.begin(), names_index_.end(), name,
                       [&](std::uint32_t index, std::string_view key) { return messages_[index].name() < key; });
  if (it != names_index_.end() && messages_[*it].name() == name) return *it;
  for (std::uint32_t index = 0; index < messages_.size(); ++index) {
    if (messages_[index].short_name() == name) return index;
  }
  return std::nullopt;
}

const Message* Database::find_message(std::string_view name) const noexcept {
  const auto index = message_index(name);
  return index ? &messages_[*index] : nullptr;
}

const Node* Database::find_node(std::string_view name) const noexcept {
  auto it = std::find_if(nodes_.begin(), nodes_.end(), [&](const Node& node) { return node.name == name; });
  if (it == nodes_.end()) {
    it = std::find_if(nodes_.begin(), nodes_.end(), [&](const Node& node) { return node.short_name == name; });
  }
  return it == nodes_.end() ? nullptr : &*it;
}

const ValueTable* Database::find_value_table(std::string_view name) const noexcept {
  const auto it = std::find_if(value_tables_.begin(), value_tables_.end(),
                               [&](const ValueTable& table) { return table.name == name; });
  return it == value_tables_.end() ? nullptr : &*it;
}

const AttributeDefinition* Database::find_attribute_definition(std::string_view name) const noexcept {
  const auto it = std::find_if(attribute_definitions_.begin(), attribute_definitions_.end(),
                               [&](const AttributeDefinition& definition) { return definition.name == name; });
  return it == attribute_definitions_.end() ? nullptr : &*it;
}

const AttributeValue* Database::resolve(const std::vector<Attribute>& explicit_values, AttributeObjectType type,
                                        std::string_view name) const noexcept {
  for (const Attribute& attribute : explicit_values) {
    if (attribute.name == name) return &attribute.value;
  }
  for (const AttributeDefinition& definition : attribute_definitions_) {
    if (definition.name == name && definition.object_type == type && definition.default_value) {
      return &*definition.default_value;
    }
  }
  return nullptr;
}

const AttributeValue* Database::attribute(std::string_view name) const noexcept {
  return resolve(attributes_, AttributeObjectType::network, name);
}
const AttributeValue* Database::attribute(const Node& node, std::string_view name) const noexcept {
  return resolve(node.attributes, AttributeObjectType::node, name);
}
const AttributeValue* Database::attribute(const Message& message, std::string_view name) const noexcept {
  return resolve(message.attributes(), AttributeObjectType::message, name);
}
const AttributeValue* Database::attribute(const Signal& signal, std::string_view name) const noexcept {
  return resolve(signal.attributes(), AttributeObjectType::signal, name);
}
const AttributeValue* Database::attribute(const EnvironmentVariable& variable, std::string_view name) const noexcept {
  return resolve(variable.attributes, AttributeObjectType::environment_variable, name);
}

}  // namespace hilemu::dbc
