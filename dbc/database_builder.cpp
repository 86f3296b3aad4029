// From parsed statements to a Database: references by id and name are resolved here (files may
// refer to objects defined further down), semantic problems are reported with the location of the
// statement that causes them, and the per-message decode plans and the id index are built.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dbc/database_builder.hpp"
#include "dbc/overlap_check.hpp"

namespace hilemu::dbc::detail {

namespace {

// Extended (29-bit) ids with all 8 hex digits, as candump and cansend write them, so that 0x00000100
// is not mistaken for the standard id 0x100.
std::string hex_id(std::uint32_t id, bool extended) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, extended ? "0x%08X" : "0x%X", static_cast<unsigned>(id));
  return buffer;
}

std::string line_of(SourceLocation location) { return "line " + std::to_string(location.line); }

std::string quote(std::string_view text) { return "'" + std::string(text) + "'"; }

bool contains_label(const std::vector<std::string>& labels, std::string_view label) {
  return std::find(labels.begin(), labels.end(), label) != labels.end();
}

}  // namespace

class BuildContext {
 public:
  BuildContext(DiagnosticSink& sink, Database& database) : sink_(sink), database_(database) {}

  void run(ParsedFile&& parsed);

 private:
  // --- lookups over the database being built ----------------------------------------------------
  Message* message_by_dbc_id(std::uint32_t dbc_id) {
    const auto it = std::lower_bound(dbc_ids_.begin(), dbc_ids_.end(), std::make_pair(dbc_id, std::uint32_t{0}));
    if (it == dbc_ids_.end() || it->first != dbc_id) return nullptr;
    return &database_.messages_[it->second];
  }
  Signal* signal_in(Message& message, std::string_view name) {
    const auto& names = signals_by_name_[static_cast<std::size_t>(&message - database_.messages_.data())];
    const auto it = names.find(name);
    return it == names.end() ? nullptr : &message.signals_[it->second];
  }
  Node* node_by_name(std::string_view name) {
    const auto it = nodes_by_name_.find(std::string(name));
    return it == nodes_by_name_.end() ? nullptr : &database_.nodes_[it->second];
  }
  EnvironmentVariable* variable_by_name(std::string_view name) {
    for (EnvironmentVariable& variable : database_.environment_variables_) {
      if (variable.name == name) return &variable;
    }
    return nullptr;
  }
  const EnvironmentVariable* variable_by_short_name(std::string_view name) const {
    for (const EnvironmentVariable& variable : database_.environment_variables_) {
      if (variable.short_name == name) return &variable;
    }
    return nullptr;
  }
  // A definition of `name` for objects of `type`, else one for another kind of object, else nullptr.
  const AttributeDefinition* find_definition(const std::string& name, AttributeObjectType type) const {
    const auto [first, last] = definitions_by_name_.equal_range(name);
    const AttributeDefinition* any = nullptr;
    for (auto it = first; it != last; ++it) {
      const AttributeDefinition& definition = database_.attribute_definitions_[it->second];
      if (definition.object_type == type) return &definition;
      if (any == nullptr) any = &definition;
    }
    return any;
  }

  void unknown_message(SourceLocation location, std::string_view statement, std::uint32_t dbc_id) {
    sink_.warning(
        DiagnosticCode::unknown_reference, location,
        std::string(statement) + " refers to message " + std::to_string(dbc_id) + ", which no BO_ defines; ignored");
  }
  void unknown_signal(SourceLocation location, std::string_view statement, const Message& message,
                      std::string_view signal) {
    sink_.warning(DiagnosticCode::unknown_reference, location,
                  std::string(statement) + " refers to signal " + quote(signal) + " of message " +
                      quote(message.name_) + ", which has no such signal; ignored");
  }

  // --- steps ------------------------------------------------------------------------------------
  void add_nodes(std::vector<Node>&& nodes);
  void add_value_tables(std::vector<ValueTable>&& tables);
  void add_messages(std::vector<RawMessage>&& messages);
  Signal make_signal(RawSignal&& raw);
  void add_definitions(std::vector<AttributeDefinition>&& definitions, std::vector<RawAttributeDefault>&& defaults);
  std::optional<AttributeValue> convert(const RawValue& raw, const AttributeDefinition* definition,
                                        std::string_view name, SourceLocation location);
  void apply_attributes(std::vector<RawAttributeValue>&& values);
  void apply_relation_attributes(std::vector<RawRelationValue>&& values);
  void apply_comments(std::vector<RawComment>&& comments);
  void apply_value_descriptions(std::vector<RawValueDescriptions>&& entries);
  void apply_value_types(std::vector<RawSignalValueType>&& entries);
  void apply_transmitters(std::vector<RawTransmitters>&& entries);
  void apply_signal_groups(std::vector<RawSignalGroup>&& entries);
  void apply_environment_data(std::vector<RawEnvironmentData>&& entries);
  void collect_multiplex_values(std::vector<RawMultiplexValues>&& entries);
  void finish_message(Message& message, const std::vector<RawSignal>& raw_signals);
  void resolve_multiplexing(Message& message, const std::vector<RawSignal>& raw_signals);
  void check_layout(Message& message);
  void build_codecs(Message& message);
  void derive_attributes(Message& message);
  void build_indexes();
  void apply_long_names();

  DiagnosticSink& sink_;
  Database& database_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> dbc_ids_;  // sorted (dbc id, first message index)
  std::map<std::string, std::uint32_t> nodes_by_name_;
  std::multimap<std::string, std::uint32_t> definitions_by_name_;
  std::vector<std::vector<RawSignal>> raw_signals_;  // per message, for multiplexing details
  // Per message: signal name -> index of the first signal of that name (statements refer by name).
  std::vector<std::map<std::string, std::uint32_t, std::less<>>> signals_by_name_;
  struct MultiplexEntry {
    std::string multiplexer;
    std::vector<MultiplexRange> ranges;
    SourceLocation location;
  };
  // (message index, signal index) -> SG_MUL_VAL_ data
  std::map<std::pair<std::uint32_t, std::uint32_t>, MultiplexEntry> multiplex_entries_;
};

void BuildContext::run(ParsedFile&& parsed) {
  database_.version_ = std::move(parsed.version);
  database_.symbols_ = std::move(parsed.symbols);
  add_nodes(std::move(parsed.nodes));
  add_value_tables(std::move(parsed.value_tables));
  database_.environment_variables_ = std::move(parsed.environment_variables);
  for (EnvironmentVariable& variable : database_.environment_variables_) variable.short_name = variable.name;
  add_messages(std::move(parsed.messages));
  add_definitions(std::move(parsed.attribute_definitions), std::move(parsed.attribute_defaults));
  apply_attributes(std::move(parsed.attribute_values));
  apply_relation_attributes(std::move(parsed.relation_values));
  apply_comments(std::move(parsed.comments));
  apply_value_descriptions(std::move(parsed.value_descriptions));
  apply_value_types(std::move(parsed.signal_value_types));
  apply_transmitters(std::move(parsed.transmitters));
  apply_signal_groups(std::move(parsed.signal_groups));
  apply_environment_data(std::move(parsed.environment_data));
  collect_multiplex_values(std::move(parsed.multiplex_values));
  // Every statement has found its objects by the names as written; from here on objects go by
  // their long names (multiplexing still resolves SG_MUL_VAL_ by the short ones).
  apply_long_names();

  for (std::size_t index = 0; index < database_.messages_.size(); ++index) {
    finish_message(database_.messages_[index], raw_signals_[index]);
  }
  if (const AttributeValue* bus_type = database_.attribute("BusType")) database_.bus_type_ = bus_type->text;
  build_indexes();
}

void BuildContext::add_nodes(std::vector<Node>&& nodes) {
  for (Node& node : nodes) {
    node.short_name = node.name;
    const auto [it, inserted] = nodes_by_name_.emplace(node.name, static_cast<std::uint32_t>(database_.nodes_.size()));
    if (!inserted) {
      sink_.warning(DiagnosticCode::duplicate_name, node.location,
                    "node " + quote(node.name) + " is listed twice in BU_; the second is ignored");
      continue;
    }
    database_.nodes_.push_back(std::move(node));
  }
}

void BuildContext::add_value_tables(std::vector<ValueTable>&& tables) {
  std::map<std::string, std::uint32_t> names;
  for (ValueTable& table : tables) {
    if (!names.emplace(table.name, 0).second) {
      sink_.warning(DiagnosticCode::duplicate_name, table.location,
                    "value table " + quote(table.name) + " is defined twice; the second is ignored");
      continue;
    }
    database_.value_tables_.push_back(std::move(table));
  }
}

Signal BuildContext::make_signal(RawSignal&& raw) {
  Signal signal;
  signal.name_ = std::move(raw.name);
  signal.short_name_ = signal.name_;
  signal.start_bit_ = raw.start_bit;
  signal.length_ = raw.length;
  signal.byte_order_ = raw.byte_order;
  signal.is_signed_ = raw.is_signed;
  signal.is_multiplexer_ = raw.is_multiplexer;
  signal.factor_ = raw.factor;
  signal.offset_ = raw.offset;
  signal.minimum_ = raw.minimum;
  signal.maximum_ = raw.maximum;
  signal.unit_ = std::move(raw.unit);
  signal.receivers_ = std::move(raw.receivers);
  signal.location_ = raw.location;
  if (raw.length == 0 || raw.length > 64) {
    sink_.error(
        DiagnosticCode::invalid_value, raw.length_location,
        "signal " + quote(signal.name_) + " has length " + std::to_string(raw.length) + "; a signal has 1 to 64 bits");
  }
  signal.codec_.layout = BitLayout::make(raw.start_bit, raw.length, raw.byte_order);
  if (raw.factor == 0.0) {
    sink_.warning(DiagnosticCode::questionable_signal, raw.location,
                  "signal " + quote(signal.name_) +
                      " has factor 0: every raw value decodes to the offset, "
                      "and the signal cannot be encoded");
  }
  if (raw.minimum > raw.maximum) {
    sink_.warning(DiagnosticCode::questionable_signal, raw.location,
                  "signal " + quote(signal.name_) + " has minimum above maximum; the range is not checked");
  }
  return signal;
}

void BuildContext::add_messages(std::vector<RawMessage>&& messages) {
  database_.messages_.reserve(messages.size());
  raw_signals_.reserve(messages.size());
  for (RawMessage& raw : messages) {
    Message message;
    message.name_ = std::move(raw.name);
    message.short_name_ = message.name_;
    message.dbc_id_ = raw.dbc_id;
    message.length_ = raw.length;
    message.location_ = raw.location;
    if (!raw.transmitter.empty() && raw.transmitter != "Vector__XXX") message.senders_.push_back(raw.transmitter);

    message.extended_ = (raw.dbc_id & 0x80000000U) != 0;
    message.id_ = raw.dbc_id & 0x7FFFFFFFU;
    if (message.id_ == 0x40000000U && message.name_ == "VECTOR__INDEPENDENT_SIG_MSG") {
      // Vector's container for signals not yet placed in a frame: never on a bus, not a problem.
      message.has_frame_id_ = false;
    } else if (message.id_ > 0x1FFFFFFFU) {
      message.has_frame_id_ = false;
      sink_.warning(DiagnosticCode::id_above_29_bits, raw.location,
                    "message " + quote(message.name_) + " has id " + hex_id(message.id_, message.extended_) + " (BO_ " +
                        std::to_string(raw.dbc_id) +
                        "), above the 29-bit range; it cannot be matched to frames or encoded into them");
    } else if (!message.extended_ && message.id_ > 0x7FFU) {
      message.extended_ = true;
      sink_.warning(DiagnosticCode::standard_id_above_11_bits, raw.location,
                    "message " + quote(message.name_) + " has standard id " + hex_id(message.id_, false) +
                        " above 0x7FF without the extended flag (bit 31); taken as 29-bit id " +
                        hex_id(message.id_, true));
    }
    if (message.length_ > Frame::max_fd_length) {
      sink_.warning(DiagnosticCode::questionable_message, raw.location,
                    "message " + quote(message.name_) + " declares " + std::to_string(message.length_) +
                        " bytes, more than the 64 of a CAN FD frame; frames carry at most 64");
    } else if (message.length_ > Frame::max_classic_length && !is_valid_fd_length(message.length_)) {
      sink_.warning(DiagnosticCode::questionable_message, raw.location,
                    "message " + quote(message.name_) + " declares " + std::to_string(message.length_) +
                        " bytes, which is not a CAN FD payload length (12, 16, 20, 24, 32, 48 or 64): as CAN FD, "
                        "its frames have the next one (encoded so, the last bytes filled)");
    }

    message.signals_.reserve(raw.signals.size());
    auto& names = signals_by_name_.emplace_back();
    for (std::size_t i = 0; i < raw.signals.size(); ++i) {
      RawSignal copy_for_multiplexing;
      copy_for_multiplexing.multiplexer_value = raw.signals[i].multiplexer_value;
      copy_for_multiplexing.is_multiplexer = raw.signals[i].is_multiplexer;
      copy_for_multiplexing.location = raw.signals[i].location;
      const auto [first, inserted] = names.try_emplace(raw.signals[i].name, static_cast<std::uint32_t>(i));
      if (!inserted) {
        sink_.warning(DiagnosticCode::duplicate_name, raw.signals[i].location,
                      "signal " + quote(raw.signals[i].name) + " appears twice in message " + quote(message.name_) +
                          " (first at " + line_of(raw.signals[first->second].location) +
                          "); lookups by name find the first");
      }
      message.signals_.push_back(make_signal(std::move(raw.signals[i])));
      raw.signals[i] = std::move(copy_for_multiplexing);
    }
    dbc_ids_.emplace_back(message.dbc_id_, static_cast<std::uint32_t>(database_.messages_.size()));
    raw_signals_.push_back(std::move(raw.signals));
    database_.messages_.push_back(std::move(message));
  }
  std::stable_sort(dbc_ids_.begin(), dbc_ids_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Keep the first message for each id (references by id go to it; the duplicate is reported with the index).
  dbc_ids_.erase(
      std::unique(dbc_ids_.begin(), dbc_ids_.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
      dbc_ids_.end());
}

void BuildContext::add_definitions(std::vector<AttributeDefinition>&& definitions,
                                   std::vector<RawAttributeDefault>&& defaults) {
  for (AttributeDefinition& definition : definitions) {
    const auto same =
        std::find_if(database_.attribute_definitions_.begin(), database_.attribute_definitions_.end(),
                     [&](const AttributeDefinition& other) {
                       return other.name == definition.name && other.object_type == definition.object_type;
                     });
    if (same != database_.attribute_definitions_.end()) {
      sink_.warning(DiagnosticCode::duplicate_name, definition.location,
                    "attribute " + quote(definition.name) + " is defined twice (first at " + line_of(same->location) +
                        "); the second definition is ignored");
      continue;
    }
    database_.attribute_definitions_.push_back(std::move(definition));
  }
  for (std::uint32_t i = 0; i < database_.attribute_definitions_.size(); ++i) {
    definitions_by_name_.emplace(database_.attribute_definitions_[i].name, i);
  }
  for (RawAttributeDefault& entry : defaults) {
    bool found = false;
    for (AttributeDefinition& definition : database_.attribute_definitions_) {
      const bool is_relation = definition.object_type == AttributeObjectType::node_message ||
                               definition.object_type == AttributeObjectType::node_signal ||
                               definition.object_type == AttributeObjectType::node_environment_variable;
      if (definition.name != entry.name || is_relation != entry.relation) continue;
      found = true;
      if (auto value = convert(entry.value, &definition, entry.name, entry.location)) {
        definition.default_value = std::move(*value);
      }
    }
    if (!found) {
      sink_.warning(DiagnosticCode::attribute_mismatch, entry.location,
                    "default for attribute " + quote(entry.name) + ", which has no BA_DEF_; ignored");
    }
  }
}

std::optional<AttributeValue> BuildContext::convert(const RawValue& raw, const AttributeDefinition* definition,
                                                    std::string_view name, SourceLocation location) {
  AttributeValue value;
  const auto mismatch = [&](std::string_view what) {
    sink_.warning(DiagnosticCode::attribute_mismatch, location, "attribute " + quote(name) + ": " + std::string(what));
  };
  if (definition == nullptr) {
    mismatch("no BA_DEF_ defines it; the value is kept as written");
    if (raw.is_string) {
      value.type = AttributeValueType::string;
      value.text = raw.text;
    } else if (raw.is_integer) {
      value.type = AttributeValueType::integer;
      value.integer = raw.integer;
      value.number = raw.number;
    } else {
      value.type = AttributeValueType::floating_point;
      value.number = raw.number;
    }
    return value;
  }
  value.type = definition->value_type;
  switch (definition->value_type) {
    case AttributeValueType::integer:
    case AttributeValueType::hex:
      if (raw.is_string) {
        mismatch("expected a number, found the string \"" + raw.text + "\"; kept as a string");
        value.type = AttributeValueType::string;
        value.text = raw.text;
        return value;
      }
      if (!raw.is_integer) {
        mismatch("expected an integer, found " + raw.text + "; kept as a floating-point value");
        value.type = AttributeValueType::floating_point;
        value.number = raw.number;
        return value;
      }
      value.integer = raw.integer;
      value.number = raw.number;
      return value;
    case AttributeValueType::floating_point:
      if (raw.is_string) {
        mismatch("expected a number, found the string \"" + raw.text + "\"; kept as a string");
        value.type = AttributeValueType::string;
        value.text = raw.text;
        return value;
      }
      value.number = raw.number;
      return value;
    case AttributeValueType::string:
      value.text = raw.text;  // a number written for a STRING attribute keeps its spelling
      return value;
    case AttributeValueType::enumeration: {
      const auto& labels = definition->enum_labels;
      if (raw.is_string) {
        const auto it = std::find(labels.begin(), labels.end(), raw.text);
        if (it == labels.end()) {
          mismatch("\"" + raw.text + "\" is not one of its ENUM labels; kept as written");
          value.integer = -1;
        } else {
          value.integer = it - labels.begin();
        }
        value.text = raw.text;
        value.number = static_cast<double>(value.integer);
        return value;
      }
      if (!raw.is_integer || raw.integer < 0 || static_cast<std::uint64_t>(raw.integer) >= labels.size()) {
        mismatch("index " + raw.text + " is outside its " + std::to_string(labels.size()) +
                 " ENUM labels; kept as a number");
        value.integer = raw.is_integer ? raw.integer : -1;
        value.number = raw.number;
        return value;
      }
      value.integer = raw.integer;
      value.number = raw.number;
      value.text = labels[static_cast<std::size_t>(raw.integer)];
      return value;
    }
  }
  return value;
}

void BuildContext::apply_attributes(std::vector<RawAttributeValue>&& values) {
  for (RawAttributeValue& entry : values) {
    const ObjectReference& target = entry.target;
    std::vector<Attribute>* destination = nullptr;
    switch (target.type) {
      case AttributeObjectType::network:
        destination = &database_.attributes_;
        break;
      case AttributeObjectType::node:
        if (Node* node = node_by_name(target.name)) {
          destination = &node->attributes;
        } else {
          sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                        "BA_ " + quote(entry.name) + " refers to node " + quote(target.name) +
                            ", which BU_ does not list; ignored");
        }
        break;
      case AttributeObjectType::message:
        if (Message* message = message_by_dbc_id(target.message_id)) {
          destination = &message->attributes_;
        } else {
          unknown_message(entry.location, "BA_ \"" + entry.name + "\"", target.message_id);
        }
        break;
      case AttributeObjectType::signal:
        if (Message* message = message_by_dbc_id(target.message_id)) {
          if (Signal* signal = signal_in(*message, target.name)) {
            destination = &signal->attributes_;
          } else {
            unknown_signal(entry.location, "BA_ \"" + entry.name + "\"", *message, target.name);
          }
        } else {
          unknown_message(entry.location, "BA_ \"" + entry.name + "\"", target.message_id);
        }
        break;
      case AttributeObjectType::environment_variable:
        if (EnvironmentVariable* variable = variable_by_name(target.name)) {
          destination = &variable->attributes;
        } else {
          sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                        "BA_ " + quote(entry.name) + " refers to environment variable " + quote(target.name) +
                            ", which no EV_ defines; ignored");
        }
        break;
      default:
        break;
    }
    if (destination == nullptr) continue;
    const AttributeDefinition* definition = find_definition(entry.name, target.type);
    if (definition != nullptr && definition->object_type != target.type) {
      sink_.warning(DiagnosticCode::attribute_mismatch, entry.location,
                    "attribute " + quote(entry.name) + " is defined for " +
                        std::string(to_string(definition->object_type)) + " objects but set on a " +
                        std::string(to_string(target.type)) + "; kept");
    }
    auto value = convert(entry.value, definition, entry.name, entry.value.location);
    if (!value) continue;
    const auto existing = std::find_if(destination->begin(), destination->end(),
                                       [&](const Attribute& attribute) { return attribute.name == entry.name; });
    if (existing != destination->end()) {
      // Later statements override earlier ones, as in Vector's tools.
      existing->value = std::move(*value);
      existing->location = entry.location;
    } else {
      destination->push_back({std::move(entry.name), std::move(*value), entry.location});
    }
  }
}

void BuildContext::apply_relation_attributes(std::vector<RawRelationValue>&& values) {
  for (RawRelationValue& entry : values) {
    RelationAttribute& attribute = entry.attribute;
    if (node_by_name(attribute.node) == nullptr) {
      sink_.warning(DiagnosticCode::unknown_reference, attribute.location,
                    "BA_REL_ " + quote(attribute.name) + " refers to node " + quote(attribute.node) +
                        ", which BU_ does not list; kept");
    }
    if (attribute.object_type == AttributeObjectType::node_message ||
        attribute.object_type == AttributeObjectType::node_signal) {
      Message* message = message_by_dbc_id(attribute.message_dbc_id);
      if (message == nullptr) {
        unknown_message(attribute.location, "BA_REL_ \"" + attribute.name + "\"", attribute.message_dbc_id);
        continue;
      }
      if (attribute.object_type == AttributeObjectType::node_signal &&
          signal_in(*message, attribute.signal) == nullptr) {
        unknown_signal(attribute.location, "BA_REL_ \"" + attribute.name + "\"", *message, attribute.signal);
        continue;
      }
    }
    auto value =
        convert(entry.raw, find_definition(attribute.name, attribute.object_type), attribute.name, entry.raw.location);
    if (!value) continue;
    attribute.value = std::move(*value);
    database_.relation_attributes_.push_back(std::move(attribute));
  }
}

void BuildContext::apply_comments(std::vector<RawComment>&& comments) {
  const auto append = [](std::string& destination, std::string&& text) {
    if (destination.empty()) {
      destination = std::move(text);
    } else {
      destination += '\n';
      destination += text;
    }
  };
  for (RawComment& entry : comments) {
    const ObjectReference& target = entry.target;
    switch (target.type) {
      case AttributeObjectType::network:
        database_.comments_.push_back(std::move(entry.text));
        break;
      case AttributeObjectType::node:
        if (Node* node = node_by_name(target.name)) {
          append(node->comment, std::move(entry.text));
        } else {
          sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                        "CM_ refers to node " + quote(target.name) + ", which BU_ does not list; ignored");
        }
        break;
      case AttributeObjectType::message:
        if (Message* message = message_by_dbc_id(target.message_id)) {
          if (entry.missing_signal_name) {
            sink_.warning(DiagnosticCode::comment_without_signal_name, entry.location,
                          "CM_ SG_ " + std::to_string(target.message_id) +
                              " has no signal name; taken as the comment of message " + quote(message->name_));
          }
          append(message->comment_, std::move(entry.text));
        } else {
          if (entry.missing_signal_name) {
            sink_.warning(DiagnosticCode::comment_without_signal_name, entry.location,
                          "CM_ SG_ " + std::to_string(target.message_id) + " has no signal name");
          }
          unknown_message(entry.location, "CM_", target.message_id);
        }
        break;
      case AttributeObjectType::signal:
        if (Message* message = message_by_dbc_id(target.message_id)) {
          if (Signal* signal = signal_in(*message, target.name)) {
            append(signal->comment_, std::move(entry.text));
          } else {
            unknown_signal(entry.location, "CM_", *message, target.name);
          }
        } else {
          unknown_message(entry.location, "CM_", target.message_id);
        }
        break;
      case AttributeObjectType::environment_variable:
        if (EnvironmentVariable* variable = variable_by_name(target.name)) {
          append(variable->comment, std::move(entry.text));
        } else {
          sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                        "CM_ refers to environment variable " + quote(target.name) + ", which no EV_ defines; ignored");
        }
        break;
      default:
        break;
    }
  }
}

void BuildContext::apply_value_descriptions(std::vector<RawValueDescriptions>&& entries) {
  for (RawValueDescriptions& entry : entries) {
    ValueDescriptions* destination = nullptr;
    std::vector<ValueDescription> existing;
    if (entry.environment_variable) {
      if (EnvironmentVariable* variable = variable_by_name(entry.name)) {
        destination = &variable->value_descriptions;
      } else {
        sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                      "VAL_ refers to " + quote(entry.name) + ", which is neither a message id nor an EV_; ignored");
        continue;
      }
    } else {
      Message* message = message_by_dbc_id(entry.message_id);
      if (message == nullptr) {
        unknown_message(entry.location, "VAL_", entry.message_id);
        continue;
      }
      Signal* signal = signal_in(*message, entry.name);
      if (signal == nullptr) {
        unknown_signal(entry.location, "VAL_", *message, entry.name);
        continue;
      }
      destination = &signal->value_descriptions_;
    }
    existing.assign(destination->entries().begin(), destination->entries().end());
    for (auto& [value, description] : entry.entries) {
      if (!value.is_integer) {
        sink_.warning(DiagnosticCode::invalid_value, value.location,
                      "VAL_ value " + value.text + " for " + quote(entry.name) + " is not an integer; entry ignored");
        continue;
      }
      existing.push_back({value.integer, std::move(description)});
    }
    std::stable_sort(existing.begin(), existing.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
    for (std::size_t i = 1; i < existing.size(); ++i) {
      if (existing[i].value == existing[i - 1].value) {
        sink_.warning(DiagnosticCode::duplicate_name, entry.location,
                      "VAL_ for " + quote(entry.name) + " names value " + std::to_string(existing[i].value) +
                          " twice; \"" + existing[i].description + "\" is ignored");
      }
    }
    existing.erase(
        std::unique(existing.begin(), existing.end(), [](const auto& a, const auto& b) { return a.value == b.value; }),
        existing.end());
    *destination = ValueDescriptions(std::move(existing));
  }
}

void BuildContext::apply_value_types(std::vector<RawSignalValueType>&& entries) {
  for (const RawSignalValueType& entry : entries) {
    Message* message = message_by_dbc_id(entry.message_id);
    if (message == nullptr) {
      unknown_message(entry.location, "SIG_VALTYPE_", entry.message_id);
      continue;
    }
    Signal* signal = signal_in(*message, entry.signal);
    if (signal == nullptr) {
      unknown_signal(entry.location, "SIG_VALTYPE_", *message, entry.signal);
      continue;
    }
    if (entry.type == 0) {
      signal->value_type_ = ValueType::integer;
    } else if (entry.type == 1 && signal->length_ == 32) {
      signal->value_type_ = ValueType::ieee_float;
    } else if (entry.type == 2 && signal->length_ == 64) {
      signal->value_type_ = ValueType::ieee_double;
    } else {
      sink_.warning(DiagnosticCode::questionable_signal, entry.location,
                    "SIG_VALTYPE_ " + std::to_string(entry.type) + " for signal " + quote(signal->name_) + " of " +
                        std::to_string(signal->length_) +
                        " bits (1 = float needs 32, 2 = double needs 64); the signal stays an integer");
    }
  }
}

void BuildContext::apply_transmitters(std::vector<RawTransmitters>&& entries) {
  for (RawTransmitters& entry : entries) {
    Message* message = message_by_dbc_id(entry.message_id);
    if (message == nullptr) {
      unknown_message(entry.location, "BO_TX_BU_", entry.message_id);
      continue;
    }
    for (std::string& node : entry.nodes) {
      if (node == "Vector__XXX" || contains_label(message->senders_, node)) continue;
      message->senders_.push_back(std::move(node));
    }
  }
}

void BuildContext::apply_signal_groups(std::vector<RawSignalGroup>&& entries) {
  for (RawSignalGroup& entry : entries) {
    Message* message = message_by_dbc_id(entry.message_id);
    if (message == nullptr) {
      unknown_message(entry.group.location, "SIG_GROUP_", entry.message_id);
      continue;
    }
    for (const std::string& name : entry.group.signal_names) {
      if (signal_in(*message, name) == nullptr) {
        sink_.warning(DiagnosticCode::unknown_reference, entry.group.location,
                      "SIG_GROUP_ " + quote(entry.group.name) + " lists signal " + quote(name) + ", which message " +
                          quote(message->name_) + " does not have; kept");
      }
    }
    message->signal_groups_.push_back(std::move(entry.group));
  }
}

void BuildContext::apply_environment_data(std::vector<RawEnvironmentData>&& entries) {
  for (const RawEnvironmentData& entry : entries) {
    EnvironmentVariable* variable = variable_by_name(entry.name);
    if (variable == nullptr) {
      sink_.warning(DiagnosticCode::unknown_reference, entry.location,
                    "ENVVAR_DATA_ refers to " + quote(entry.name) + ", which no EV_ defines; ignored");
      continue;
    }
    variable->data_size = entry.size;
  }
}

void BuildContext::collect_multiplex_values(std::vector<RawMultiplexValues>&& entries) {
  for (RawMultiplexValues& entry : entries) {
    Message* message = message_by_dbc_id(entry.message_id);
    if (message == nullptr) {
      unknown_message(entry.location, "SG_MUL_VAL_", entry.message_id);
      continue;
    }
    Signal* signal = signal_in(*message, entry.signal);
    if (signal == nullptr) {
      unknown_signal(entry.location, "SG_MUL_VAL_", *message, entry.signal);
      continue;
    }
    const auto message_index = static_cast<std::uint32_t>(message - database_.messages_.data());
    const auto signal_index = static_cast<std::uint32_t>(signal - message->signals_.data());
    MultiplexEntry& destination = multiplex_entries_[{message_index, signal_index}];
    if (!destination.multiplexer.empty() && destination.multiplexer != entry.multiplexer) {
      sink_.warning(DiagnosticCode::undefined_multiplexer, entry.location,
                    "SG_MUL_VAL_ gives signal " + quote(entry.signal) + " a second multiplexer " +
                        quote(entry.multiplexer) + " (first: " + quote(destination.multiplexer) + "); ignored");
      continue;
    }
    destination.multiplexer = std::move(entry.multiplexer);
    destination.location = entry.location;
    destination.ranges.insert(destination.ranges.end(), entry.ranges.begin(), entry.ranges.end());
  }
}

void BuildContext::finish_message(Message& message, const std::vector<RawSignal>& raw_signals) {
  derive_attributes(message);
  resolve_multiplexing(message, raw_signals);
  check_layout(message);
  build_codecs(message);
  database_.max_signal_count_ =
      std::max(database_.max_signal_count_, static_cast<std::uint32_t>(message.signals_.size()));
}

void BuildContext::derive_attributes(Message& message) {
  if (const AttributeValue* cycle = database_.attribute(message, "GenMsgCycleTime")) {
    const double milliseconds = cycle->as_number();
    if (std::isfinite(milliseconds) && milliseconds >= 1.0 && milliseconds <= 4.0e9) {
      message.cycle_time_ms_ = static_cast<std::uint32_t>(milliseconds);
    }
  }
  if (const AttributeValue* send_type = database_.attribute(message, "GenMsgSendType")) {
    message.send_type_ =
        send_type->type == AttributeValueType::enumeration || send_type->type == AttributeValueType::string
            ? send_type->text
            : std::to_string(send_type->integer);
  }
  if (const AttributeValue* format = database_.attribute(message, "VFrameFormat")) {
    // ENUM "StandardCAN","ExtendedCAN",...,"StandardCAN_FD","ExtendedCAN_FD": indices 14 and 15.
    const bool fd_label = format->text.find("_FD") != std::string::npos;
    message.fd_ = fd_label || (format->text.empty() && (format->integer == 14 || format->integer == 15));
  }
  // Longer than a classic frame: CAN FD, unless the message itself says it is not (a J1939 parameter
  // group of more bytes, carried by the transport protocol in several frames, is VFrameFormat J1939PG).
  const auto own_format = std::find_if(message.attributes_.begin(), message.attributes_.end(),
                                       [](const Attribute& attribute) { return attribute.name == "VFrameFormat"; });
  if (message.length_ > Frame::max_classic_length && !message.fd_ && own_format != message.attributes_.end()) {
    sink_.warning(
        DiagnosticCode::questionable_message, own_format->location,
        "message " + quote(message.name_) + " has " + std::to_string(message.length_) + " bytes but VFrameFormat " +
            quote(own_format->value.text.empty() ? std::to_string(own_format->value.integer) : own_format->value.text) +
            ", not CAN FD: no single frame carries it (decoded as far as a frame reaches; not encoded)");
  } else if (message.length_ > Frame::max_classic_length) {
    message.fd_ = true;
  }
  if (const AttributeValue* brs = database_.attribute(message, "CANFD_BRS")) {
    message.bitrate_switch_ = message.fd_ && (brs->text == "1" || (brs->text.empty() && brs->integer == 1));
  }

  for (Signal& signal : message.signals_) {
    const AttributeValue* start = database_.attribute(signal, "GenSigStartValue");
    if (start == nullptr || start->type == AttributeValueType::string || !signal.codec_.layout.usable()) continue;
    const bool integral = start->type != AttributeValueType::floating_point;
    const double value = integral ? static_cast<double>(start->integer) : start->number;
    const std::uint32_t bits = signal.length_;
    const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1U;
    std::uint64_t raw = 0;
    bool representable = true;
    if (signal.value_type_ == ValueType::ieee_float) {
      raw = std::bit_cast<std::uint32_t>(static_cast<float>(value));
    } else if (signal.value_type_ == ValueType::ieee_double) {
      raw = std::bit_cast<std::uint64_t>(value);
    } else if (integral) {
      // GenSigStartValue is a raw value; signed ones may also be written as their bit pattern.
      const std::int64_t written = start->integer;
      const auto pattern = static_cast<std::uint64_t>(written);
      if (signal.is_signed_ && bits < 64) {
        const std::int64_t lowest = -(std::int64_t{1} << (bits - 1));
        const std::int64_t highest = (std::int64_t{1} << (bits - 1)) - 1;
        representable = (written >= lowest && written <= highest) || (written >= 0 && (pattern & ~mask) == 0);
      } else if (!signal.is_signed_ && bits < 64) {
        representable = written >= 0 && (pattern & ~mask) == 0;
      }
      raw = pattern & mask;
    } else {
      const double rounded = std::round(value);
      const double limit = std::ldexp(1.0, static_cast<int>(bits));
      const double lowest = signal.is_signed_ ? -limit / 2 : 0.0;
      const double highest = signal.is_signed_ ? limit / 2 : limit;  // exclusive
      representable = std::isfinite(rounded) && rounded >= lowest && rounded < highest;
      if (representable) {
        raw = rounded < 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(rounded)) & mask
                          : static_cast<std::uint64_t>(rounded) & mask;
      }
    }
    if (!representable) {
      SourceLocation where = signal.location_;
      for (const Attribute& attribute : signal.attributes_) {
        if (attribute.name == "GenSigStartValue") where = attribute.location;
      }
      sink_.warning(DiagnosticCode::invalid_value, where,
                    "GenSigStartValue " + (integral ? std::to_string(start->integer) : std::to_string(value)) +
                        " of signal " + quote(signal.name_) + " does not fit its " + std::to_string(bits) +
                        " bits; the start value is 0");
      continue;
    }
    signal.limits_.start_raw = raw;
    signal.has_start_value_ = true;
  }
}

void BuildContext::resolve_multiplexing(Message& message, const std::vector<RawSignal>& raw_signals) {
  auto& signals = message.signals_;
  const auto message_index = static_cast<std::uint32_t>(&message - database_.messages_.data());
  const auto count = static_cast<std::uint32_t>(signals.size());
  std::vector<std::uint32_t> plain_switches;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (raw_signals[i].is_multiplexer && !raw_signals[i].multiplexer_value) plain_switches.push_back(i);
  }
  // SG_MUL_VAL_ names its multiplexer: the first signal of that name other than the signal itself,
  // looked up by name rather than by a scan per signal (which made long chains quadratic).
  // Built only for a message with SG_MUL_VAL_ entries (most have none: no allocation for them).
  std::map<std::string_view, std::array<std::int32_t, 2>> first_named;
  const auto first_entry = multiplex_entries_.lower_bound({message_index, 0});
  const bool has_entries = first_entry != multiplex_entries_.end() && first_entry->first.first == message_index;
  for (std::uint32_t j = 0; has_entries && j < count; ++j) {
    auto [entry, inserted] = first_named.try_emplace(signals[j].short_name_, std::array<std::int32_t, 2>{-1, -1});
    auto& firsts = entry->second;
    if (firsts[0] < 0) {
      firsts[0] = static_cast<std::int32_t>(j);
    } else if (firsts[1] < 0) {
      firsts[1] = static_cast<std::int32_t>(j);
    }
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    Signal& signal = signals[i];
    const RawSignal& raw = raw_signals[i];
    const auto entry = multiplex_entries_.find({message_index, i});
    if (entry != multiplex_entries_.end()) {
      const MultiplexEntry& values = entry->second;
      std::int32_t multiplexer = -1;
      if (const auto named = first_named.find(values.multiplexer); named != first_named.end()) {
        multiplexer = named->second[0] == static_cast<std::int32_t>(i) ? named->second[1] : named->second[0];
      }
      if (multiplexer < 0) {
        sink_.warning(DiagnosticCode::undefined_multiplexer, values.location,
                      "SG_MUL_VAL_ names multiplexer " + quote(values.multiplexer) + " for signal " +
                          quote(signal.name_) + ", but message " + quote(message.name_) +
                          " has no such signal; the entry is ignored");
      } else {
        if (!signals[static_cast<std::size_t>(multiplexer)].is_multiplexer_) {
          sink_.warning(DiagnosticCode::undefined_multiplexer, values.location,
                        "SG_MUL_VAL_ uses " + quote(values.multiplexer) +
                            " as a multiplexer, but its SG_ is not marked M or mNM; used as one");
          signals[static_cast<std::size_t>(multiplexer)].is_multiplexer_ = true;
        }
        signal.multiplexer_index_ = multiplexer;
        signal.multiplexer_values_ = values.ranges;
        continue;
      }
    }
    if (!raw.multiplexer_value) continue;
    const std::uint64_t value = *raw.multiplexer_value;
    // A signal with a multiplexer value is never itself a plain switch: every plain switch is a candidate.
    const std::int32_t multiplexer = plain_switches.empty() ? -1 : static_cast<std::int32_t>(plain_switches.front());
    const std::size_t candidates = plain_switches.size();
    if (candidates == 0) {
      sink_.warning(DiagnosticCode::undefined_multiplexer, raw.location,
                    "signal " + quote(signal.name_) + " is multiplexed (m" + std::to_string(value) + ") but message " +
                        quote(message.name_) + " has no multiplexer signal (M); it is decoded as a plain signal");
      continue;
    }
    if (candidates > 1) {
      sink_.warning(DiagnosticCode::undefined_multiplexer, raw.location,
                    "message " + quote(message.name_) + " has several multiplexers and no SG_MUL_VAL_ for signal " +
                        quote(signal.name_) + "; using " + quote(signals[static_cast<std::size_t>(multiplexer)].name_));
    }
    signal.multiplexer_index_ = multiplexer;
    signal.multiplexer_values_ = {{value, value}};
  }

  // Values the multiplexer's bits cannot hold can never select a signal; cycles cannot be decoded.
  // Each signal has one multiplexer, so the cycles are disjoint; taking the signals in file order,
  // the first signal of each cycle is found on it and cut out, which breaks that cycle for the rest.
  // The cycles are found in one pass (each signal visited once), not by a walk per signal.
  std::vector<char> cut(count, 0);
  {
    std::vector<std::uint32_t> visit(count, 0);  // 0 unseen, else 1 + the start of the walk that saw it
    for (std::uint32_t start = 0; start < count; ++start) {
      std::uint32_t current = start;
      while (visit[current] == 0) {
        visit[current] = start + 1;
        if (signals[current].multiplexer_index_ < 0) break;
        current = static_cast<std::uint32_t>(signals[current].multiplexer_index_);
      }
      if (visit[current] != start + 1 || signals[current].multiplexer_index_ < 0) continue;
      std::uint32_t first = current;
      for (auto member = static_cast<std::uint32_t>(signals[current].multiplexer_index_); member != current;
           member = static_cast<std::uint32_t>(signals[member].multiplexer_index_)) {
        first = std::min(first, member);
      }
      cut[first] = 1;
    }
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    Signal& signal = signals[i];
    if (signal.multiplexer_index_ < 0) continue;
    if (cut[i] != 0) {
      sink_.warning(DiagnosticCode::undefined_multiplexer, raw_signals[i].location,
                    "multiplexing of signal " + quote(signal.name_) +
                        " is circular (it selects its own multiplexer); it is decoded as a plain signal");
      signal.multiplexer_index_ = -1;
      signal.multiplexer_values_.clear();
      continue;
    }
    const Signal& multiplexer = signals[static_cast<std::size_t>(signal.multiplexer_index_)];
    const std::uint64_t largest =
        multiplexer.length_ >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << multiplexer.length_) - 1U;
    const bool reachable = std::any_of(signal.multiplexer_values_.begin(), signal.multiplexer_values_.end(),
                                       [&](const MultiplexRange& range) { return range.first <= largest; });
    if (!reachable) {
      sink_.warning(
          DiagnosticCode::undefined_multiplexer, raw_signals[i].location,
          "signal " + quote(signal.name_) + " is selected by multiplexer value " +
              std::to_string(signal.multiplexer_values_.empty() ? 0 : signal.multiplexer_values_.front().first) +
              ", which the " + std::to_string(multiplexer.length_) + "-bit multiplexer " + quote(multiplexer.name_) +
              " cannot hold; it is never decoded");
    }
  }
  message.multiplexed_ =
      std::any_of(signals.begin(), signals.end(), [](const Signal& s) { return s.is_multiplexed(); });
}

void BuildContext::check_layout(Message& message) {
  // Vector's pseudo message for signals not placed in any frame stacks them all at bit 0.
  if (!message.has_frame_id_ && message.name_ == "VECTOR__INDEPENDENT_SIG_MSG") return;
  const auto& signals = message.signals_;
  const std::size_t count = signals.size();
  std::vector<OverlapCandidate> candidates(count);
  for (std::size_t i = 0; i < count; ++i) {
    const Signal& signal = signals[i];
    candidates[i].multiplexer = signal.multiplexer_index_;
    candidates[i].selection = signal.multiplexer_values_;
    if (signal.length_ == 0 || signal.length_ > 64) continue;  // already an error
    signal.codec_.layout.mark(candidates[i].bits);
    if (!signal.codec_.layout.usable()) {
      sink_.warning(DiagnosticCode::signal_outside_payload, signal.location_,
                    "signal " + quote(signal.name_) + " (" + std::to_string(signal.start_bit_) + "|" +
                        std::to_string(signal.length_) + (signal.byte_order_ == ByteOrder::big_endian ? "@0" : "@1") +
                        ") reaches beyond a 64-byte payload; it can never be decoded or encoded");
    } else if (signal.codec_.layout.required_length() > message.length_) {
      sink_.warning(DiagnosticCode::signal_outside_payload, signal.location_,
                    "signal " + quote(signal.name_) + " (" + std::to_string(signal.start_bit_) + "|" +
                        std::to_string(signal.length_) + (signal.byte_order_ == ByteOrder::big_endian ? "@0" : "@1") +
                        ") needs " + std::to_string(signal.codec_.layout.required_length()) + " bytes but message " +
                        quote(message.name_) + " has " + std::to_string(message.length_) +
                        "; it is decoded only from frames that long");
    }
  }
  // Two signals conflict when their bits overlap and some frame can carry both (dbc/overlap_check.hpp).
  const OverlapReport report = find_overlaps(candidates);
  // One warning per signal, in file order, naming the earlier signals it overlaps.
  for (std::size_t j = 1; j < count; ++j) {
    const SignalOverlaps& overlaps = report.signals[j];
    if (overlaps.count == 0) continue;
    std::string names;
    for (std::uint32_t k = 0; k < std::min(overlaps.count, overlap_listed); ++k) {
      if (k != 0) names += ", ";
      const Signal& earlier = signals[overlaps.earliest[k]];
      names += quote(earlier.name_) + " (" + line_of(earlier.location_) + ")";
    }
    if (overlaps.count > overlap_listed) names += " and " + std::to_string(overlaps.count - overlap_listed) + " more";
    sink_.warning(DiagnosticCode::overlapping_signals, signals[j].location_,
                  "signal " + quote(signals[j].name_) + " overlaps " + names + " in message " + quote(message.name_));
  }
}

void BuildContext::build_codecs(Message& message) {
  auto& signals = message.signals_;
  message.codecs_.clear();
  message.multiplex_ranges_.clear();
  message.codecs_.reserve(signals.size());
  message.limits_.clear();
  message.limits_.reserve(signals.size());
  for (Signal& signal : signals) {
    detail::FieldCodec& codec = signal.codec_;
    codec.value_type = signal.value_type_;
    codec.is_signed = signal.is_signed_;
    codec.factor = signal.factor_;
    codec.offset = signal.offset_;
    codec.identity = signal.factor_ == 1.0 && signal.offset_ == 0.0;
    codec.multiplexer = signal.multiplexer_index_;
    codec.range_begin = static_cast<std::uint32_t>(message.multiplex_ranges_.size());
    codec.range_count = static_cast<std::uint32_t>(signal.multiplexer_values_.size());
    message.multiplex_ranges_.insert(message.multiplex_ranges_.end(), signal.multiplexer_values_.begin(),
                                     signal.multiplexer_values_.end());
    detail::FieldLimits& limits = signal.limits_;
    if (signal.has_range() && signal.minimum_ <= signal.maximum_) {
      // A little slack for values that went through decimal text or a decode/encode round trip.
      const double slack =
          1e-9 * std::max({std::fabs(signal.minimum_), std::fabs(signal.maximum_), std::fabs(signal.factor_)});
      limits.checked = true;
      limits.minimum = signal.minimum_ - slack;
      limits.maximum = signal.maximum_ + slack;
    }
    const double span = std::ldexp(1.0, static_cast<int>(std::min<std::uint32_t>(signal.length_, 64)));
    limits.raw_lowest = signal.is_signed_ ? -span / 2 : 0.0;
    limits.raw_limit = signal.is_signed_ ? span / 2 : span;
    message.codecs_.push_back(codec);
    message.limits_.push_back(limits);
  }
  // Encoding writes multiplexers before the signals they select (their bits decide which are active).
  message.encode_order_.resize(signals.size());
  std::iota(message.encode_order_.begin(), message.encode_order_.end(), 0U);
  if (message.multiplexed_) {
    // Depth in the multiplexer forest (cycles are broken by now), each signal resolved once after
    // its multiplexer: a walk per signal was quadratic for long chains.
    constexpr std::uint32_t unknown = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> depth(signals.size(), unknown);
    std::vector<std::uint32_t> path;
    for (std::size_t i = 0; i < signals.size(); ++i) {
      auto current = static_cast<std::uint32_t>(i);
      while (depth[current] == unknown && signals[current].multiplexer_index_ >= 0) {
        path.push_back(current);
        current = static_cast<std::uint32_t>(signals[current].multiplexer_index_);
      }
      if (depth[current] == unknown) depth[current] = 0;
      for (; !path.empty(); path.pop_back()) {
        depth[path.back()] = depth[static_cast<std::uint32_t>(signals[path.back()].multiplexer_index_)] + 1;
      }
    }
    std::stable_sort(message.encode_order_.begin(), message.encode_order_.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return depth[a] < depth[b]; });
  }
}

void BuildContext::build_indexes() {
  auto& messages = database_.messages_;
  database_.standard_index_.fill(0);
  database_.extended_index_.clear();
  for (std::uint32_t index = 0; index < messages.size(); ++index) {
    const Message& message = messages[index];
    if (!message.has_frame_id_) continue;
    const Message* first = nullptr;
    if (!message.extended_) {
      std::uint32_t& slot = database_.standard_index_[message.id_];
      if (slot == 0) {
        slot = index + 1;
      } else {
        first = &messages[slot - 1];
      }
    } else {
      database_.extended_index_.emplace_back(message.id_, index);
    }
    if (first != nullptr) {
      sink_.warning(DiagnosticCode::duplicate_message_id, message.location_,
                    "message " + quote(message.name_) + " has the same id " + hex_id(message.id_, message.extended_) +
                        " as " + quote(first->name_) + " (" + line_of(first->location_) +
                        "); frames with this id decode as " + quote(first->name_));
    }
  }
  auto& extended = database_.extended_index_;
  std::stable_sort(extended.begin(), extended.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 1; i < extended.size(); ++i) {
    if (extended[i].first != extended[i - 1].first) continue;
    std::size_t first = i - 1;
    while (first > 0 && extended[first - 1].first == extended[i].first) --first;
    const Message& original = messages[extended[first].second];
    const Message& duplicate = messages[extended[i].second];
    sink_.warning(DiagnosticCode::duplicate_message_id, duplicate.location_,
                  "message " + quote(duplicate.name_) + " has the same id " +
                      hex_id(duplicate.id_, duplicate.extended_) + " as " + quote(original.name_) + " (" +
                      line_of(original.location_) + "); frames with this id decode as " + quote(original.name_));
  }
  extended.erase(
      std::unique(extended.begin(), extended.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
      extended.end());

  auto& names = database_.names_index_;
  names.resize(messages.size());
  std::iota(names.begin(), names.end(), 0U);
  std::stable_sort(names.begin(), names.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return messages[a].name_ < messages[b].name_; });
  for (std::size_t i = 1; i < names.size(); ++i) {
    const Message& previous = messages[names[i - 1]];
    const Message& current = messages[names[i]];
    if (previous.name_ == current.name_) {
      sink_.warning(DiagnosticCode::duplicate_name, current.location_,
                    "message name " + quote(current.name_) + " is used twice (first at " + line_of(previous.location_) +
                        "); lookups by name find the first");
    }
  }
}

namespace {

// An object that may carry a long name: where its names are and its attributes.
struct NamedObject {
  std::string* name;
  const std::string* short_name;
  const std::vector<Attribute>* attributes;
  SourceLocation location;
};

// CANdb++ keeps names over 32 characters in full only in an attribute (BO_, SG_, BU_ and EV_ hold
// them truncated, and every other statement refers to the truncated name). The long name becomes
// the name; a long name that another object of the scope already answers to (by its name or its
// short name) would make lookups ambiguous: an error at the BA_ statement.
void adopt_long_names(DiagnosticSink& sink, std::vector<NamedObject>& objects, std::string_view attribute_name,
                      std::string_view kind, std::string_view scope) {
  bool any = false;
  for (const NamedObject& object : objects) {
    any = any || std::any_of(object.attributes->begin(), object.attributes->end(),
                             [&](const Attribute& attribute) { return attribute.name == attribute_name; });
  }
  if (!any) return;  // the common case: no long names, nothing to index
  std::map<std::string_view, std::size_t> short_names;
  for (std::size_t i = 0; i < objects.size(); ++i) short_names.emplace(*objects[i].short_name, i);
  std::map<std::string, std::pair<std::size_t, SourceLocation>> long_names;
  std::vector<std::pair<std::size_t, std::string>> renames;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const NamedObject& object = objects[i];
    const auto attribute = std::find_if(object.attributes->begin(), object.attributes->end(),
                                        [&](const Attribute& entry) { return entry.name == attribute_name; });
    if (attribute == object.attributes->end()) continue;
    const AttributeValue& value = attribute->value;
    if (value.type != AttributeValueType::string) {
      sink.warning(DiagnosticCode::long_name, attribute->location,
                   std::string(attribute_name) + " of " + std::string(kind) + " " + quote(*object.short_name) +
                       " is not a string; the name stays " + quote(*object.short_name));
      continue;
    }
    const std::string& long_name = value.text;
    if (long_name.empty() || long_name == *object.short_name) continue;
    const std::string what = "long name " + quote(long_name) + " of " + std::string(kind) + " " +
                             quote(*object.short_name) + " (" + std::string(attribute_name) + ")";
    if (const auto other = short_names.find(long_name); other != short_names.end() && other->second != i) {
      const NamedObject& owner = objects[other->second];
      sink.error(DiagnosticCode::long_name, attribute->location,
                 what + " is the name of another " + std::string(kind) + " " + std::string(scope) + " (" +
                     line_of(owner.location) + "); names must be unique");
      continue;
    }
    const auto [previous, inserted] = long_names.try_emplace(long_name, i, attribute->location);
    if (!inserted) {
      sink.error(DiagnosticCode::long_name, attribute->location,
                 what + " is also the long name of " + std::string(kind) + " " +
                     quote(*objects[previous->second.first].short_name) + " (" + line_of(previous->second.second) +
                     "); names must be unique");
      continue;
    }
    renames.emplace_back(i, long_name);
  }
  for (auto& [index, long_name] : renames) *objects[index].name = std::move(long_name);
}

}  // namespace

void BuildContext::apply_long_names() {
  std::vector<NamedObject> objects;
  for (Node& node : database_.nodes_)
    objects.push_back({&node.name, &node.short_name, &node.attributes, node.location});
  adopt_long_names(sink_, objects, "SystemNodeLongSymbol", "node", "in BU_");
  objects.clear();
  for (EnvironmentVariable& variable : database_.environment_variables_) {
    objects.push_back({&variable.name, &variable.short_name, &variable.attributes, variable.location});
  }
  adopt_long_names(sink_, objects, "SystemEnvVarLongSymbol", "environment variable", "of the database");
  objects.clear();
  for (Message& message : database_.messages_) {
    objects.push_back({&message.name_, &message.short_name_, &message.attributes_, message.location_});
  }
  adopt_long_names(sink_, objects, "SystemMessageLongSymbol", "message", "of the database");
  for (Message& message : database_.messages_) {
    objects.clear();
    for (Signal& signal : message.signals_) {
      objects.push_back({&signal.name_, &signal.short_name_, &signal.attributes_, signal.location_});
    }
    adopt_long_names(sink_, objects, "SystemSignalLongSymbol", "signal", "of message " + quote(message.name_));
  }

  // References by name now say the long names.
  std::map<std::string_view, std::string_view> nodes;
  for (const Node& node : database_.nodes_) {
    if (node.name != node.short_name) nodes.emplace(node.short_name, node.name);
  }
  const auto rename_node = [&](std::string& name) {
    if (const auto it = nodes.find(name); it != nodes.end()) name = std::string(it->second);
  };
  for (Message& message : database_.messages_) {
    for (std::string& sender : message.senders_) rename_node(sender);
    for (Signal& signal : message.signals_) {
      for (std::string& receiver : signal.receivers_) rename_node(receiver);
    }
    for (SignalGroup& group : message.signal_groups_) {
      for (std::string& name : group.signal_names) {
        if (const Signal* signal = signal_in(message, name)) name = signal->name_;
      }
    }
  }
  for (EnvironmentVariable& variable : database_.environment_variables_) {
    for (std::string& node : variable.access_nodes) rename_node(node);
  }
  for (RelationAttribute& attribute : database_.relation_attributes_) {
    rename_node(attribute.node);
    if (Message* message = message_by_dbc_id(attribute.message_dbc_id);
        message != nullptr && attribute.object_type == AttributeObjectType::node_signal) {
      if (const Signal* signal = signal_in(*message, attribute.signal)) attribute.signal = signal->name_;
    }
    if (attribute.object_type == AttributeObjectType::node_environment_variable) {
      if (const EnvironmentVariable* variable = variable_by_short_name(attribute.environment_variable)) {
        attribute.environment_variable = variable->name;
      }
    }
  }
}

Database DatabaseBuilder::build(ParsedFile&& parsed) {
  Database database;
  BuildContext(sink_, database).run(std::move(parsed));
  return database;
}

}  // namespace hilemu::dbc::detail
