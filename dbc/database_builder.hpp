#pragma once
// Internal to the dbc library. The parser records statements as written (ParsedFile); the builder
// then resolves references by id and name (DBC files may refer to objects defined further down),
// checks the semantics and produces the Database with its decode plans and id index.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dbc/database.hpp"
#include "dbc/diagnostic.hpp"
#include "dbc/parser.hpp"

namespace hilemu::dbc::detail {

// Collects diagnostics and counts errors against the limit.
class DiagnosticSink {
 public:
  DiagnosticSink(std::string_view file, const LoadOptions& options) : file_(file), options_(options) {}

  void warning(DiagnosticCode code, SourceLocation location, std::string message);
  void error(DiagnosticCode code, SourceLocation location, std::string message);
  std::size_t error_count() const noexcept { return errors_; }
  bool error_limit_reached() const noexcept { return errors_ >= options_.max_errors; }
  // Diagnostics sorted by position (stable), warnings promoted when warnings_as_errors.
  std::vector<Diagnostic> finish();

 private:
  std::string file_;
  const LoadOptions& options_;
  std::vector<Diagnostic> diagnostics_;
  std::size_t errors_ = 0;
};

// A number or string as written where the grammar allows either (attribute values).
struct RawValue {
  bool is_string = false;
  std::string text;  // the string, or the number's spelling
  double number = 0.0;
  bool is_integer = false;  // written without fraction or exponent and fits in int64
  std::int64_t integer = 0;
  SourceLocation location;
};

// The object a CM_, BA_ or VAL_ statement is about.
struct ObjectReference {
  AttributeObjectType type = AttributeObjectType::network;
  std::uint32_t message_id = 0;  // message, signal
  std::string name;              // node, signal, environment variable
  SourceLocation location;
};

struct RawSignal {
  std::string name;
  bool is_multiplexer = false;
  std::optional<std::uint64_t> multiplexer_value;  // mN
  std::uint32_t start_bit = 0;
  std::uint32_t length = 0;
  ByteOrder byte_order = ByteOrder::little_endian;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  SourceLocation location;
  SourceLocation length_location;
};

struct RawMessage {
  std::uint32_t dbc_id = 0;
  std::string name;
  std::uint32_t length = 0;
  std::string transmitter;
  std::vector<RawSignal> signals;
  SourceLocation location;
};

struct RawComment {
  ObjectReference target;
  bool missing_signal_name = false;  // CM_ SG_ 304 "..." (signal name left out)
  std::string text;
  SourceLocation location;
};

struct RawAttributeDefault {
  std::string name;
  bool relation = false;  // BA_DEF_DEF_REL_
  RawValue value;
  SourceLocation location;
};

struct RawAttributeValue {
  std::string name;
  ObjectReference target;
  RawValue value;
  SourceLocation location;
};

struct RawRelationValue {
  RelationAttribute attribute;  // value left default; `raw` holds it
  RawValue raw;
};

struct RawValueDescriptions {
  bool environment_variable = false;
  std::uint32_t message_id = 0;
  std::string name;  // signal or environment variable
  std::vector<std::pair<RawValue, std::string>> entries;
  SourceLocation location;
};

struct RawSignalValueType {
  std::uint32_t message_id = 0;
  std::string signal;
  std::uint32_t type = 0;
  SourceLocation location;
};

struct RawTransmitters {
  std::uint32_t message_id = 0;
  std::vector<std::string> nodes;
  SourceLocation location;
};

struct RawSignalGroup {
  std::uint32_t message_id = 0;
  SignalGroup group;
};

struct RawMultiplexValues {
  std::uint32_t message_id = 0;
  std::string signal;
  std::string multiplexer;
  std::vector<MultiplexRange> ranges;
  SourceLocation location;
};

struct RawEnvironmentData {
  std::string name;
  std::uint32_t size = 0;
  SourceLocation location;
};

struct ParsedFile {
  std::string version;
  std::vector<std::string> symbols;
  std::vector<Node> nodes;
  std::vector<ValueTable> value_tables;
  std::vector<RawMessage> messages;
  std::vector<RawComment> comments;
  std::vector<AttributeDefinition> attribute_definitions;
  std::vector<RawAttributeDefault> attribute_defaults;
  std::vector<RawAttributeValue> attribute_values;
  std::vector<RawRelationValue> relation_values;
  std::vector<RawValueDescriptions> value_descriptions;
  std::vector<RawSignalValueType> signal_value_types;
  std::vector<RawTransmitters> transmitters;
  std::vector<RawSignalGroup> signal_groups;
  std::vector<RawMultiplexValues> multiplex_values;
  std::vector<EnvironmentVariable> environment_variables;
  std::vector<RawEnvironmentData> environment_data;
};

// Parses `text` into statements; syntax problems go to `sink`.
ParsedFile parse_statements(std::string_view text, DiagnosticSink& sink);

class BuildContext;

class DatabaseBuilder {
 public:
  explicit DatabaseBuilder(DiagnosticSink& sink) : sink_(sink) {}
  Database build(ParsedFile&& parsed);

 private:
  DiagnosticSink& sink_;
};

}  // namespace hilemu::dbc::detail
