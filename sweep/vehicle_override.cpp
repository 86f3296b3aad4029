#include "sweep/vehicle_override.hpp"

#include <array>
#include <sstream>

#include <toml++/toml.h>

#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "emulator/parameter_loader.hpp"
#include "sweep/sweep_file.hpp"

namespace hilemu::sweep {

namespace {

constexpr const char* roll_stiffness = "suspension.roll_stiffness_n_m_per_rad";

// The keys the derived roll stiffness scales.
constexpr std::array<const char*, 4> roll_keys{
    "suspension.spring_rate_front_n_per_m", "suspension.spring_rate_rear_n_per_m",
    "suspension.anti_roll_bar_front_n_m_per_rad", "suspension.anti_roll_bar_rear_n_m_per_rad"};

}  // namespace

struct VehiclePreset::Table {
  toml::table root;
};

std::vector<std::string> derived_parameters() { return {roll_stiffness}; }

std::vector<std::string> vehicle_parameter_names() {
  std::vector<std::string> names;
  for (const emulator::ParameterRange& range : emulator::parameter_ranges()) {
    if (range.key.find(' ') == std::string::npos) names.push_back(range.key);
  }
  for (const std::string& name : derived_parameters()) names.push_back(name);
  return names;
}

VehiclePreset::VehiclePreset(const std::filesystem::path& file) : file_(file), table_(std::make_unique<Table>()) {
  try {
    const std::string text = read_regular_file(file, emulator::max_preset_file_bytes);
    table_->root = common::parse_toml(text, file.string());
  } catch (const FileReadError& error) {
    throw emulator::ParameterError(file.string() + ": error: " + error.reason());
  } catch (const toml::parse_error& error) {
    std::ostringstream message;
    message << file.string() << ':' << error.source().begin.line << ':' << error.source().begin.column
            << ": error: " << error.description();
    throw emulator::ParameterError(message.str());
  }
}

VehiclePreset::~VehiclePreset() = default;

VehiclePreset::VehiclePreset(const VehiclePreset& other)
    : file_(other.file_), table_(std::make_unique<Table>(*other.table_)) {}

std::optional<double> VehiclePreset::value(const std::string& name) const {
  if (name == roll_stiffness) {
    const auto number = [this](const char* key) { return table_->root.at_path(key).value<double>(); };
    const auto front = number("suspension.spring_rate_front_n_per_m");
    const auto rear = number("suspension.spring_rate_rear_n_per_m");
    const auto bar_front = number("suspension.anti_roll_bar_front_n_m_per_rad");
    const auto bar_rear = number("suspension.anti_roll_bar_rear_n_m_per_rad");
    const auto track_front = number("chassis.track_front_m");
    const auto track_rear = number("chassis.track_rear_m");
    if (!front || !rear || !bar_front || !bar_rear || !track_front || !track_rear) return std::nullopt;
    return *front * *track_front * *track_front / 2.0 + *bar_front + *rear * *track_rear * *track_rear / 2.0 +
           *bar_rear;
  }
  return table_->root.at_path(name).value<double>();
}

void VehiclePreset::set(const std::string& name, double value) {
  if (name == roll_stiffness) {
    const std::optional<double> base = this->value(name);
    if (!base || !(*base > 0.0)) {
      throw SweepError(file_.string() + ": error: " + name +
                       " needs the spring rates, anti-roll bars and tracks of both axles");
    }
    const double factor = value / *base;
    for (const char* key : roll_keys) set(key, *this->value(key) * factor);
    return;
  }
  const std::size_t dot = name.rfind('.');
  const std::string table_path = name.substr(0, dot);
  const std::string key = name.substr(dot + 1);
  toml::table* table = table_->root.at_path(table_path).as_table();
  if (table == nullptr) {
    // A table the preset lacks (e.g. [powertrain.electric] of a combustion car): the loader says why
    // the key does not apply once it is there.
    table = &table_->root;
    std::string remaining = table_path;
    while (!remaining.empty()) {
      const std::size_t next = remaining.find('.');
      const std::string part = remaining.substr(0, next);
      remaining = next == std::string::npos ? std::string{} : remaining.substr(next + 1);
      auto [entry, inserted] = table->insert(part, toml::table{});
      table = entry->second.as_table();
      if (table == nullptr) throw SweepError(file_.string() + ": error: " + table_path + " is not a table");
    }
  }
  table->insert_or_assign(key, value);
}

emulator::VehicleParameters VehiclePreset::parameters(const std::string& source_name) const {
  std::ostringstream text;
  text << table_->root;
  // The edited copy's relative tires.tir_file is the file's own: next to the preset file.
  return emulator::parse_vehicle_parameters(text.str(), source_name, file_.parent_path());
}

}  // namespace hilemu::sweep
