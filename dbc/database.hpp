#pragma once
// A loaded DBC database: nodes, messages with their signals, value tables, environment variables,
// attributes and comments, plus a flat id index for the per-frame lookup (a direct table for 11-bit
// ids, a sorted array for 29-bit ids: no hashing, no allocation). Load one with dbc/parser.hpp.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dbc/attribute.hpp"
#include "dbc/codec.hpp"
#include "can/frame.hpp"
#include "dbc/message.hpp"
#include "dbc/signal.hpp"
#include "dbc/value_table.hpp"

namespace hilemu::dbc {

namespace detail {
class BuildContext;
}

// BU_
struct Node {
  std::string name;        // the SystemNodeLongSymbol long name when there is one, else as in BU_
  std::string short_name;  // as written in BU_ (and in BO_, SG_ and BO_TX_BU_)
  std::string comment;
  std::vector<Attribute> attributes;
  SourceLocation location;
};

// EV_ (with ENVVAR_DATA_ and VAL_ for environment variables)
struct EnvironmentVariable {
  enum class Type : std::uint8_t { integer = 0, floating_point = 1, string = 2, data = 3 };
  std::string name;        // the SystemEnvVarLongSymbol long name when there is one, else as in EV_
  std::string short_name;  // as written in EV_
  Type type = Type::integer;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  double initial_value = 0.0;
  std::uint32_t id = 0;
  std::string access_type;  // DUMMY_NODE_VECTOR0..3 / 8000..8003 as written
  std::vector<std::string> access_nodes;
  std::optional<std::uint32_t> data_size;  // ENVVAR_DATA_
  std::string comment;
  ValueDescriptions value_descriptions;
  std::vector<Attribute> attributes;
  SourceLocation location;
};

class Database {
 public:
  Database() = default;

  const std::string& version() const noexcept { return version_; }
  // The network comments (CM_ "..."), in file order.
  const std::vector<std::string>& comments() const noexcept { return comments_; }
  std::span<const Node> nodes() const noexcept { return nodes_; }
  std::span<const Message> messages() const noexcept { return messages_; }
  std::span<const ValueTable> value_tables() const noexcept { return value_tables_; }
  std::span<const EnvironmentVariable> environment_variables() const noexcept { return environment_variables_; }
  std::span<const AttributeDefinition> attribute_definitions() const noexcept { return attribute_definitions_; }
  const std::vector<Attribute>& attributes() const noexcept { return attributes_; }  // network (BA_ "x" v;)
  std::span<const RelationAttribute> relation_attributes() const noexcept { return relation_attributes_; }
  // BusType network attribute ("CAN", "CAN FD"), empty when absent.
  const std::string& bus_type() const noexcept { return bus_type_; }
  // The largest signal count of any message: size decode storage once with it.
  std::uint32_t max_signal_count() const noexcept { return max_signal_count_; }

  // --- per-frame lookup (no allocation) ----------------------------------------------------------
  const Message* find_message(std::uint32_t id, bool extended) const noexcept {
    const auto index = message_index(id, extended);
    return index ? &messages_[*index] : nullptr;
  }
  const Message* find_message(const Frame& frame) const noexcept { return find_message(frame.id, frame.extended); }
  std::optional<std::uint32_t> message_index(std::uint32_t id, bool extended) const noexcept {
    if (!extended) {
      if (id >= standard_index_.size()) return std::nullopt;
      const std::uint32_t slot = standard_index_[id];
      if (slot == 0) return std::nullopt;
      return static_cast<std::uint32_t>(slot - 1U);
    }
    return find_extended(id);
  }
  // Lookup and Message::decode in one call; states/values sized with max_signal_count().
  DecodeResult decode(const Frame& frame, std::span<double> values, std::span<SignalState> states) const noexcept {
    const Message* message = find_message(frame);
    if (message == nullptr) return DecodeResult{DecodeStatus::unknown_message, nullptr, 0};
    return message->decode(frame, values, states);
  }

  // --- setup-time lookup --------------------------------------------------------------------------
  // By name(), else by the short name as written in the file (long names: docs/dbc.md); a caller
  // that wants to say so compares the found object's name() with what it asked for.
  const Message* find_message(std::string_view name) const noexcept;
  std::optional<std::uint32_t> message_index(std::string_view name) const noexcept;
  const Node* find_node(std::string_view name) const noexcept;
  const ValueTable* find_value_table(std::string_view name) const noexcept;
  const AttributeDefinition* find_attribute_definition(std::string_view name) const noexcept;

  // An attribute of an object: the explicit BA_ value, else the BA_DEF_DEF_ default of a definition
  // for that kind of object, else nullptr.
  const AttributeValue* attribute(std::string_view name) const noexcept;  // network
  const AttributeValue* attribute(const Node& node, std::string_view name) const noexcept;
  const AttributeValue* attribute(const Message& message, std::string_view name) const noexcept;
  const AttributeValue* attribute(const Signal& signal, std::string_view name) const noexcept;
  const AttributeValue* attribute(const EnvironmentVariable& variable, std::string_view name) const noexcept;

 private:
  friend class detail::BuildContext;

  std::optional<std::uint32_t> find_extended(std::uint32_t id) const noexcept;
  const AttributeValue* resolve(const std::vector<Attribute>& explicit_values, AttributeObjectType type,
                                std::string_view name) const noexcept;

  std::string version_;
  std::vector<std::string> comments_;
  std::vector<std::string> symbols_;  // NS_
  std::vector<Node> nodes_;
  std::vector<Message> messages_;
  std::vector<ValueTable> value_tables_;
  std::vector<EnvironmentVariable> environment_variables_;
  std::vector<AttributeDefinition> attribute_definitions_;
  std::vector<Attribute> attributes_;
  std::vector<RelationAttribute> relation_attributes_;
  std::string bus_type_;
  std::uint32_t max_signal_count_ = 0;

  std::array<std::uint32_t, 0x800> standard_index_{};                    // id -> message index + 1
  std::vector<std::pair<std::uint32_t, std::uint32_t>> extended_index_;  // sorted (id, message index)
  std::vector<std::uint32_t> names_index_;                               // message indices sorted by name
};

}  // namespace hilemu::dbc
