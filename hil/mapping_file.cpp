// The mapping file's reader: reads the file, parses the TOML and hands each section to its
// resolver (hil/mapping/), in the order their dependencies need: model, buses, inputs, outputs.

#include "hil/mapping_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "hil/mapping/bus_section.hpp"
#include "hil/mapping/input_messages.hpp"
#include "hil/mapping/model_section.hpp"
#include "hil/mapping/output_messages.hpp"
#include "hil/mapping/resolution.hpp"
#include "hil/mapping/table_fields.hpp"

namespace hilemu::hil {
namespace {

MappingLoadResult resolve(const toml::table& root, const std::string& source_name, const dbc::Database& database) {
  mapping::Resolution resolution(source_name, database);
  SignalMapping& result_mapping = resolution.mapping;
  result_mapping.source_name = source_name;
  result_mapping.input_of_message.assign(database.messages().size(), -1);
  result_mapping.is_output_message.assign(database.messages().size(), 0);
  mapping::Diagnostics& diagnostics = resolution.diagnostics;
  mapping::check_keys(diagnostics, root, {"model", "buses", "inputs", "outputs"}, "the mapping");
  if (const toml::node* model = root.get("model")) mapping::resolve_model(resolution, *model);
  mapping::resolve_buses(resolution, root.get("buses"));
  if (const toml::node* inputs = root.get("inputs")) mapping::resolve_inputs(resolution, *inputs);
  if (const toml::node* outputs = root.get("outputs")) mapping::resolve_outputs(resolution, *outputs);
  mapping::check_bus_use(resolution);
  if (result_mapping.inputs.empty() && result_mapping.outputs.empty() && !diagnostics.has_errors()) {
    diagnostics.error(root.source(), "the mapping",
                      "maps no message: give [inputs.MESSAGE] and [outputs.MESSAGE] tables");
  }
  MappingLoadResult result;
  result.errors = diagnostics.take_errors();
  result.error_count = result.errors.size() + diagnostics.errors_not_listed();
  result.warnings = diagnostics.take_warnings();
  if (result.errors.empty()) result.mapping = std::move(result_mapping);
  return result;
}

}  // namespace

const InputMapping* SignalMapping::find_input(std::string_view name) const {
  for (const InputMapping& input : inputs) {
    if (input.name == name) return &input;
  }
  return nullptr;
}

const OutputMapping* SignalMapping::find_output(std::string_view name) const {
  for (const OutputMapping& output : outputs) {
    if (output.name == name) return &output;
  }
  return nullptr;
}

std::optional<can::Channel> SignalMapping::find_bus(std::string_view name) const {
  for (std::size_t index = 0; index < buses.size(); ++index) {
    if (buses[index].name == name) return static_cast<can::Channel>(index);
  }
  return std::nullopt;
}

MappingLoadResult parse_mapping(std::string_view text, const std::string& source_name, const dbc::Database& database) {
  toml::table root;
  try {
    root = common::parse_toml(text, source_name);
  } catch (const toml::parse_error& parse_error) {
    MappingLoadResult result;
    result.errors.push_back(fmt::format("{}:{}:{}: error: {}", source_name, parse_error.source().begin.line,
                                        parse_error.source().begin.column, parse_error.description()));
    result.error_count = 1;
    return result;
  }
  return resolve(root, source_name, database);
}

MappingLoadResult load_mapping(const std::filesystem::path& file, const dbc::Database& database) {
  std::string text;
  try {
    text = read_regular_file(file, max_mapping_file_bytes);
  } catch (const FileReadError& error) {
    MappingLoadResult result;
    result.errors.push_back(fmt::format("{}: error: {} (a mapping file)", file.string(), error.reason()));
    return result;
  }
  return parse_mapping(text, file.string(), database);
}

}  // namespace hilemu::hil
