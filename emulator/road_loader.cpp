#include "emulator/road_loader.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

#include "common/name_suggestion.hpp"
#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "emulator/data_file_lookup.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator {
namespace {

constexpr std::string_view segment_key = "segment";
constexpr std::string_view patch_key = "patch";
const std::vector<std::string> top_level_keys{"description", "segment", "patch"};
const std::vector<std::string> segment_keys{"from_m",         "friction",      "left_friction",
                                            "right_friction", "grade_percent", "bank_percent"};
const std::vector<std::string> patch_keys{"from_m", "to_m", "side", "friction"};

double slope_angle(double percent) { return portable::atan(percent / 100.0); }

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  std::string location(const toml::source_region& where) const {
    std::ostringstream text;
    text << source_;
    if (where.begin.line > 0) text << ':' << where.begin.line << ':' << where.begin.column;
    return text.str();
  }

  [[noreturn]] void fail(const toml::source_region& where, const std::string& message) const {
    throw RoadError(location(where) + ": error: " + message);
  }
  [[noreturn]] void fail(const toml::node& where, const std::string& message) const { fail(where.source(), message); }

  void check_keys(const toml::table& table, const std::vector<std::string>& known, const std::string& path) const {
    for (const auto& [key, value] : table) {
      const std::string name{key.str()};
      if (std::find(known.begin(), known.end(), name) != known.end()) continue;
      const std::vector<std::string> best = common::closest_names(name, known, 1);
      std::string message = "unknown key '" + path + name + "'";
      if (!best.empty()) message += "; did you mean '" + path + best.front() + "'?";
      message += " (allowed here:";
      for (const std::string& allowed : known) message += " " + allowed;
      fail(key.source().begin.line > 0 ? key.source() : value.source(), message + ")");
    }
  }

  std::optional<double> number(const toml::table& table, std::string_view key, const std::string& path) const {
    const toml::node* value = table.get(key);
    if (value == nullptr) return std::nullopt;
    if (!value->is_number()) fail(*value, path + ": expected a number, not " + type_name(*value));
    const double result = value->value<double>().value_or(std::nan(""));
    if (!std::isfinite(result)) fail(*value, path + ": must be a finite number");
    return result;
  }

  double within(const toml::table& table, std::string_view key, const std::string& path, double minimum, double maximum,
                std::string_view unit, double fallback, bool required) const {
    const std::optional<double> value = number(table, key, path);
    if (!value) {
      if (required) fail(table.source(), "missing key '" + path + "'");
      return fallback;
    }
    if (!(*value >= minimum && *value <= maximum)) {
      std::ostringstream text;
      text << path << ": " << *value << " is outside [" << minimum << ", " << maximum << "]" << unit;
      fail(*table.get(key), text.str());
    }
    return *value;
  }

  static std::string type_name(const toml::node& node) {
    switch (node.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::table:
        return "a table";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::date:
      case toml::node_type::time:
      case toml::node_type::date_time:
        return "a date/time";
      default:
        return "a number";
    }
  }

  // The entries of `[[key]]`, or none; refuses `key = ...` and `[key]`.
  const toml::array* tables(const toml::table& root, std::string_view key, std::size_t limit) const {
    const toml::node* node = root.get(key);
    if (node == nullptr) return nullptr;
    const toml::array* array = node->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      fail(*node, std::string{key} + ": expected an array of tables, written [[" + std::string{key} + "]]");
    }
    if (array->size() > limit) {
      fail(*array->get(limit),
           std::string{key} + ": more than " + std::to_string(limit) + " entries (the limit, docs/road.md)");
    }
    return array;
  }

  std::string source_;
};

RoadFile read(const toml::table& root, const std::string& source) {
  Reader reader{source};
  reader.check_keys(root, top_level_keys, "");
  RoadFile file;
  if (const toml::node* description = root.get("description")) {
    if (!description->is_string()) {
      reader.fail(*description, "description: expected a string, not " + Reader::type_name(*description));
    }
    file.description = description->as_string()->get();
  }

  const toml::array* segments = reader.tables(root, segment_key, max_road_segments);
  if (segments == nullptr || segments->empty()) {
    reader.fail(root.source(), "no [[segment]]: a road needs at least one, starting at from_m = 0");
  }
  std::vector<double> starts, left, right, grade, bank;
  double left_value = 0.0, right_value = 0.0, grade_percent = 0.0, bank_percent = 0.0;
  std::optional<double> previous_from;
  int previous_line = 0;
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const toml::table& segment = *segments->get(i)->as_table();
    const std::string path = "segment[" + std::to_string(i + 1) + "].";
    reader.check_keys(segment, segment_keys, path);
    const double from = reader.within(segment, "from_m", path + "from_m", 0.0, max_road_distance, " m", 0.0, true);
    if (!previous_from && from != 0.0) {
      reader.fail(*segment.get("from_m"), path +
                                              "from_m: the first segment must start at 0 (it also covers the "
                                              "road behind the start, where the rear wheels begin)");
    }
    if (previous_from && !(from > *previous_from)) {
      std::ostringstream text;
      text << path << "from_m: " << from << " m is not greater than the previous segment's " << *previous_from
           << " m (line " << previous_line << "): distances must be strictly increasing";
      reader.fail(*segment.get("from_m"), text.str());
    }
    const toml::node* both = segment.get("friction");
    const toml::node* left_node = segment.get("left_friction");
    const toml::node* right_node = segment.get("right_friction");
    if (both != nullptr && (left_node != nullptr || right_node != nullptr)) {
      reader.fail(left_node != nullptr ? *left_node : *right_node,
                  path + "friction and left_friction/right_friction exclude each other");
    }
    if (!previous_from && both == nullptr && (left_node == nullptr || right_node == nullptr)) {
      reader.fail(segment.source(), path +
                                        "the first segment must give friction (or left_friction and "
                                        "right_friction)");
    }
    const double friction_both =
        reader.within(segment, "friction", path + "friction", 0.0, max_road_friction, "", left_value, false);
    if (both != nullptr) left_value = right_value = friction_both;
    left_value =
        reader.within(segment, "left_friction", path + "left_friction", 0.0, max_road_friction, "", left_value, false);
    right_value = reader.within(segment, "right_friction", path + "right_friction", 0.0, max_road_friction, "",
                                right_value, false);
    grade_percent = reader.within(segment, "grade_percent", path + "grade_percent", -max_road_slope_percent,
                                  max_road_slope_percent, " %", grade_percent, false);
    bank_percent = reader.within(segment, "bank_percent", path + "bank_percent", -max_road_slope_percent,
                                 max_road_slope_percent, " %", bank_percent, false);
    starts.push_back(from);
    left.push_back(left_value);
    right.push_back(right_value);
    grade.push_back(slope_angle(grade_percent));
    bank.push_back(slope_angle(bank_percent));
    previous_from = from;
    previous_line = static_cast<int>(segment.get("from_m")->source().begin.line);
  }
  file.segments = segments->size();

  StepFunction left_profile{starts, left}, right_profile{starts, right};
  if (const toml::array* patches = reader.tables(root, patch_key, max_road_patches)) {
    for (std::size_t i = 0; i < patches->size(); ++i) {
      const toml::table& patch = *patches->get(i)->as_table();
      const std::string path = "patch[" + std::to_string(i + 1) + "].";
      reader.check_keys(patch, patch_keys, path);
      const double from = reader.within(patch, "from_m", path + "from_m", 0.0, max_road_distance, " m", 0.0, true);
      const double to = reader.within(patch, "to_m", path + "to_m", 0.0, max_road_distance, " m", 0.0, true);
      if (!(to > from)) {
        std::ostringstream text;
        text << path << "to_m: " << to << " m must be greater than from_m (" << from << " m)";
        reader.fail(*patch.get("to_m"), text.str());
      }
      const double friction =
          reader.within(patch, "friction", path + "friction", 0.0, max_road_friction, "", 0.0, true);
      std::string side = "both";
      if (const toml::node* node = patch.get("side")) {
        if (!node->is_string()) reader.fail(*node, path + "side: expected a string, not " + Reader::type_name(*node));
        side = node->as_string()->get();
        if (side != "left" && side != "right" && side != "both") {
          const std::vector<std::string> best = common::closest_names(side, {"left", "right", "both"}, 1);
          reader.fail(*node, path + "side: '" + side + "' is not one of left, right, both" +
                                 (best.empty() ? "" : "; did you mean '" + best.front() + "'?"));
        }
      }
      if (side != "right") left_profile.paint(from, to, friction);
      if (side != "left") right_profile.paint(from, to, friction);
    }
    file.patches = patches->size();
  }
  file.road = std::make_shared<const PiecewiseRoad>(std::move(left_profile), std::move(right_profile),
                                                    StepFunction{starts, grade}, StepFunction{starts, bank});
  return file;
}

}  // namespace

RoadFile parse_road(std::string_view text, const std::string& source_name) {
  if (text.size() > max_road_file_bytes) {
    throw RoadError(source_name + ": error: " + std::to_string(text.size()) + " bytes, more than the " +
                    std::to_string(max_road_file_bytes) + " a road file may have (docs/road.md)");
  }
  try {
    const toml::table root = common::parse_toml(text, source_name);
    return read(root, source_name);
  } catch (const toml::parse_error& error) {
    std::ostringstream message;
    message << source_name << ':' << error.source().begin.line << ':' << error.source().begin.column
            << ": error: " << error.description();
    throw RoadError(message.str());
  }
}

RoadFile load_road(const std::filesystem::path& file) {
  // The project's one bounded reader: a FIFO or /dev/zero is refused at once, not read forever.
  std::string text;
  try {
    text = read_regular_file(file, max_road_file_bytes);
  } catch (const FileReadError& error) {
    throw RoadError(file.string() + ": error: " + error.reason() + " (a road file: docs/road.md)");
  }
  return parse_road(text, file.string());
}

std::vector<std::filesystem::path> source_road_directories() { return {HILEMU_SOURCE_ROADS_DIR}; }

std::vector<std::string> available_roads(const std::vector<std::filesystem::path>& directories) {
  return toml_names(directories);
}

std::filesystem::path find_road(const std::string& name_or_path,
                                const std::vector<std::filesystem::path>& directories) {
  const std::filesystem::path given{name_or_path};
  if (looks_like_path(name_or_path)) {
    try {
      require_regular_file(given);
    } catch (const FileReadError& error) {
      std::error_code ignored;
      throw RoadError(name_or_path + ": error: " +
                      (std::filesystem::exists(given, ignored) ? error.reason() : std::string{"no such road file"}));
    }
    return given;
  }
  if (auto found = find_named_toml(name_or_path, directories)) return *found;
  std::string message = "error: no road named '" + name_or_path + "'";
  const std::vector<std::string> names = available_roads(directories);
  const std::vector<std::string> best = common::closest_names(name_or_path, names, 1);
  if (!best.empty()) message += "; did you mean '" + best.front() + "'?";
  message += "; available:";
  for (const std::string& name : names) message.append(" ").append(name);
  throw RoadError(message);
}

}  // namespace hilemu::emulator
