#include "hil/replay/recording.hpp"

#include <algorithm>
#include <charconv>
#include <initializer_list>
#include <map>
#include <optional>
#include <cmath>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "can/interface_name.hpp"
#include "common/name_suggestion.hpp"
#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/vehicle.hpp"
#include "hil/replay/sha256.hpp"

namespace hilemu::hil {
namespace {

template <typename T>
std::string toml_value(const T& value) {
  std::ostringstream text;
  text << toml::value<T>(value);
  return text.str();
}

std::string toml_string(const std::string& value) { return toml_value<std::string>(value); }

// The shortest decimal that reads back to the same double (fmt's default).
std::string shortest(double value) { return fmt::format("{}", value); }

class ConfigReader {
 public:
  ConfigReader(const toml::table& root, std::string file) : root_(root), file_(std::move(file)) {}

  const toml::node& node(std::string_view table, std::string_view key) const {
    const toml::node* section = table.empty() ? &static_cast<const toml::node&>(root_) : root_.get(table);
    if (section == nullptr || !section->is_table()) fail_missing(table, key);
    const toml::node* value = section->as_table()->get(key);
    if (value == nullptr) fail_missing(table, key);
    return *value;
  }
  bool has(std::string_view table, std::string_view key) const {
    const toml::node* section = table.empty() ? &static_cast<const toml::node&>(root_) : root_.get(table);
    return section != nullptr && section->is_table() && section->as_table()->get(key) != nullptr;
  }
  // Strings name files and interfaces and end up in messages on a terminal: NUL (which would cut a
  // path short) and control characters (escape sequences) are refused.
  std::string string(std::string_view table, std::string_view key) const {
    const toml::node& value = node(table, key);
    if (!value.is_string()) fail_type(value, table, key, "a string");
    std::string text = *value.value<std::string>();
    if (has_control_character(text)) fail_type(value, table, key, "a string without NUL or control characters");
    return text;
  }
  std::string nonempty_string(std::string_view table, std::string_view key) const {
    std::string text = string(table, key);
    if (text.empty()) fail_type(node(table, key), table, key, "a non-empty string");
    return text;
  }
  // One of `allowed` ("" among them: may be empty).
  std::string choice(std::string_view table, std::string_view key,
                     std::initializer_list<std::string_view> allowed) const {
    std::string text = string(table, key);
    for (std::string_view option : allowed) {
      if (text == option) return text;
    }
    std::string names;
    for (std::string_view option : allowed) {
      if (option.empty()) continue;
      names += names.empty() ? "" : ", ";
      names += option;
    }
    fail_value(node(table, key), fmt::format("'{}' is '{}', not one of {}", dotted(table, key), text, names));
  }
  // A finite number in [minimum, maximum] (or (minimum, maximum] when `minimum_excluded`).
  double number_in(std::string_view table, std::string_view key, double minimum, double maximum,
                   bool minimum_excluded = false) const {
    const double value = number(table, key);
    const bool above = minimum_excluded ? value > minimum : value >= minimum;
    if (!(above && value <= maximum)) {
      fail_value(node(table, key), fmt::format("'{}' = {} is outside {}{}, {}]", dotted(table, key), value,
                                               minimum_excluded ? "(" : "[", minimum, maximum));
    }
    return value;
  }
  ConfigPosition position(std::string_view table, std::string_view key) const {
    const toml::source_position at = node(table, key).source().begin;
    return {at.line, at.column};
  }
  double number(std::string_view table, std::string_view key) const {
    const toml::node& value = node(table, key);
    if (!value.is_number()) fail_type(value, table, key, "a number");
    // An integer beyond 2^53 has no exact double: toml++ gives none (dereferenced, any bits).
    const std::optional<double> exact = value.value<double>();
    if (!exact) fail_type(value, table, key, "a number (not an integer beyond 2^53)");
    return *exact;
  }
  std::int64_t integer(std::string_view table, std::string_view key) const {
    const toml::node& value = node(table, key);
    if (!value.is_integer()) fail_type(value, table, key, "an integer");
    return *value.value<std::int64_t>();
  }
  std::uint64_t count(std::string_view table, std::string_view key) const {
    const toml::node& value = node(table, key);
    const std::int64_t number = integer(table, key);
    if (number < 0) fail_type(value, table, key, "a count (0 or more)");
    return static_cast<std::uint64_t>(number);
  }
  bool boolean(std::string_view table, std::string_view key) const {
    const toml::node& value = node(table, key);
    if (!value.is_boolean()) fail_type(value, table, key, "true or false");
    return *value.value<bool>();
  }
  // A file of the set-up: name and path non-empty, sha256 a SHA-256 in hex. Whether the name is a
  // preset name is decided where it is used (a vehicle given as a path records that path).
  RecordedFile file(std::string_view table) const {
    RecordedFile recorded{nonempty_string(table, "name"), nonempty_string(table, "path"), string(table, "sha256"),
                          position(table, "name"), position(table, "path")};
    const bool hex =
        recorded.sha256.size() == 64 && recorded.sha256.find_first_not_of("0123456789abcdef") == std::string::npos;
    if (!hex) fail_type(node(table, "sha256"), table, "sha256", "a SHA-256: 64 lower-case hexadecimal digits");
    return recorded;
  }
  // An interface name as the kernel would take it (can/interface_name.hpp). It is written into
  // every line of the output logs, so anything else is an edited file.
  void check_interface(const toml::node& value, std::string_view table, std::string_view key) const {
    const std::string& name = value.as_string()->get();
    if (const auto problem = can::interface_name_problem(name)) {
      fail_type(value, table, key, "a CAN interface name (this one " + *problem + ")");
    }
  }
  void check_interface(std::string_view table, std::string_view key) const {
    check_interface(node(table, key), table, key);
  }
  // [[buses]]: at least one, each with a name and an interface (strings), names and interfaces unique.
  std::vector<RecordedBus> buses() const {
    const toml::node* node = root_.get("buses");
    if (node == nullptr) fail_missing("", "buses");
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty()) fail_type(*node, "", "buses", "a non-empty array of tables [[buses]]");
    std::vector<RecordedBus> buses;
    for (const toml::node& element : *array) {
      const toml::table* table = element.as_table();
      if (table == nullptr) fail_type(element, "", "buses", "an array of tables [[buses]]");
      RecordedBus bus;
      for (const auto& [key, field] : {std::pair{"name", &bus.name}, std::pair{"interface", &bus.interface}}) {
        const toml::node* value = table->get(key);
        if (value == nullptr) fail_missing("buses", key);
        if (!value->is_string() || value->as_string()->get().empty() ||
            has_control_character(value->as_string()->get())) {
          fail_type(*value, "buses", key, "a non-empty string without NUL or control characters");
        }
        if (std::string_view(key) == "interface") check_interface(*value, "buses", key);
        *field = value->as_string()->get();
      }
      for (const RecordedBus& earlier : buses) {
        if (earlier.name == bus.name || earlier.interface == bus.interface) {
          fail_type(element, "", "buses", "buses with unique names and interfaces");
        }
      }
      buses.push_back(std::move(bus));
    }
    return buses;
  }

 private:
  static std::string dotted(std::string_view table, std::string_view key) {
    return table.empty() ? std::string(key) : fmt::format("{}.{}", table, key);
  }
  [[noreturn]] void fail_missing(std::string_view table, std::string_view key) const {
    throw RecordingError(fmt::format("{}: error: missing key '{}' (a recording of another version, or edited?)", file_,
                                     dotted(table, key)));
  }
  [[noreturn]] void fail_type(const toml::node& value, std::string_view table, std::string_view key,
                              std::string_view wanted) const {
    fail_value(value, fmt::format("'{}' must be {}", dotted(table, key), wanted));
  }
  [[noreturn]] void fail_value(const toml::node& value, std::string_view message) const {
    const toml::source_position at = value.source().begin;
    throw RecordingError(fmt::format("{}:{}:{}: error: {}", file_, at.line, at.column, message));
  }
  static bool has_control_character(std::string_view text) {
    return std::any_of(text.begin(), text.end(), [](char character) {
      const auto byte = static_cast<unsigned char>(character);
      return byte < 0x20 || byte == 0x7F;
    });
  }

  const toml::table& root_;
  std::string file_;
};

bool parse_unsigned(std::string_view text, std::uint64_t& value) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc{} && end == text.data() + text.size();
}

bool parse_double(std::string_view text, double& value) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc{} && end == text.data() + text.size();
}

bool parse_timestamp(std::string_view text, can::CandumpTimestamp& stamp) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos || text.size() - dot - 1 != 6) return false;
  std::uint64_t seconds = 0;
  std::uint64_t micro = 0;
  if (!parse_unsigned(text.substr(0, dot), seconds) || !parse_unsigned(text.substr(dot + 1), micro)) return false;
  stamp.seconds = static_cast<std::int64_t>(seconds);
  stamp.microseconds = static_cast<std::uint32_t>(micro);
  return true;
}

}  // namespace

const RecordingLogs* find_recording_logs(std::string_view format) {
  for (const RecordingLogs* logs : {&candump_recording_logs, &blf_recording_logs}) {
    if (logs->format == format) return logs;
  }
  return nullptr;
}

std::string recording_log_format_names() {
  return fmt::format("{}, {}", candump_recording_logs.format, blf_recording_logs.format);
}

std::string_view recording_log_format_of(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  return name == blf_recording_logs.input || name == blf_recording_logs.output ? blf_recording_logs.format
                                                                               : candump_recording_logs.format;
}

const RecordingLogs& recording_logs(const RecordingConfig& config) {
  const RecordingLogs* logs = find_recording_logs(config.log_format);
  if (logs == nullptr) {
    throw RecordingError(fmt::format("log format '{}' is not one a recording is written in ({})", config.log_format,
                                     recording_log_format_names()));
  }
  return *logs;
}

std::string located(const std::filesystem::path& file, ConfigPosition at) {
  if (at.line == 0) return file.string();
  return fmt::format("{}:{}:{}", file.string(), at.line, at.column);
}

RecordingConfig make_recording_config(const Setup& setup, const std::vector<std::string>& interfaces) {
  RecordingConfig config;
  config.hilemu_version = HILEMU_VERSION;
  config.git_describe = HILEMU_GIT_DESCRIBE;
  const std::vector<BusMapping>& buses = setup.mapping->buses;
  for (std::size_t channel = 0; channel < buses.size(); ++channel) {
    config.buses.push_back(
        {buses[channel].name, channel < interfaces.size() ? interfaces[channel] : buses[channel].interface});
  }
  // The digests of the bytes the set-up loaded, not of the files read again.
  const auto recorded = [](const std::string& name, const std::filesystem::path& path, const std::string& bytes) {
    return RecordedFile{name, path.string(), sha256_hex(bytes), {}, {}};
  };
  config.vehicle = recorded(setup.options.vehicle, setup.vehicle_path, setup.vehicle_bytes);
  config.model = std::string(to_string(setup.model_kind()));
  config.model_option = setup.options.model;
  config.dbc = recorded(setup.options.dbc.empty() ? setup.dbc_path.filename().string() : setup.options.dbc,
                        setup.dbc_path, setup.dbc_bytes);
  config.mapping =
      recorded(setup.options.mapping.empty() ? setup.mapping_path.filename().string() : setup.options.mapping,
               setup.mapping_path, setup.mapping_bytes);
  if (!setup.road_path.empty()) {
    config.road = recorded(setup.options.road, setup.road_path, setup.road_bytes);
  }
  if (const emulator::TireParameters& tires = setup.parameters.tires; tires.tir_text) {
    const std::filesystem::path tir_path = tires.tir_file;
    config.tire_file = recorded(tir_path.filename().string(), tir_path, *tires.tir_text);
  }
  if (!setup.faults_path.empty()) {
    config.faults =
        RecordedFile{setup.options.faults, std::string(recording_faults_file), sha256_hex(setup.faults_bytes), {}, {}};
  }
  config.step_s = setup.options.step;
  config.step_ns = static_cast<std::int64_t>(std::llround(setup.options.step * 1e9));
  config.speed_kmh = setup.options.speed_kmh;
  config.friction = setup.options.friction;
  config.steering_mode = setup.options.steering_mode;
  config.scenario = setup.options.scenario;
  config.scenario_options = setup.options.scenario_options;
  if (!config.scenario.empty()) config.scenario_driver = setup.options.scenario_driver;
  config.driver_override = setup.options.driver_override;
  config.between_runs_s = setup.options.between_runs;  // a scenario may also start by a control command
  return config;
}

std::string format_config(const RecordingConfig& config) {
  std::string text;
  const auto line = [&text](std::string_view key, const std::string& value) {
    text += fmt::format("{} = {}\n", key, value);
  };
  text += "# A recording of `hilemu run --record` (formats: docs/replay.md). Replay: hilemu replay DIR --check\n";
  // The layout below is the current format's, whatever format the config was read from.
  line("format", std::to_string(recording_format_version));
  line("hilemu_version", toml_string(config.hilemu_version));
  line("git_describe", toml_string(config.git_describe));
  if (config.log_format != candump_recording_logs.format) {
    text += fmt::format("# the logs are {} and {}\n", recording_logs(config).input, recording_logs(config).output);
    line("log_format", toml_string(config.log_format));
  }
  text += "\n# the run's buses in channel order: name in the mapping, interface in input.log and output.log\n";
  for (const RecordedBus& bus : config.buses) {
    text += "[[buses]]\n";
    line("name", toml_string(bus.name));
    line("interface", toml_string(bus.interface));
  }
  const auto file = [&](std::string_view table, const RecordedFile& recorded, std::string_view what) {
    text += fmt::format("\n[{}]  # {}\n", table, what);
    line("name", toml_string(recorded.name));
    line("path", toml_string(recorded.path));
    line("sha256", toml_string(recorded.sha256));
  };
  file("vehicle", config.vehicle, "the preset as given to --vehicle, the file it resolved to");
  line("model", toml_string(config.model));
  file("dbc", config.dbc, "the database");
  file("mapping", config.mapping, "the signal mapping");
  if (config.road) file("road", *config.road, "the road as given to --road, the file it resolved to");
  if (config.tire_file) file("tire_file", *config.tire_file, "the .tir file the preset's tires.tir_file resolved to");
  if (config.faults) file("faults", *config.faults, "the fault schedule as given to --faults, its copy here");
  text += "\n[options]  # as given to hilemu run (km/h, s); absent keys: the default\n";
  line("step_s", toml_value<double>(config.step_s));
  line("step_ns", std::to_string(config.step_ns));
  line("speed_kmh", toml_value<double>(config.speed_kmh));
  if (config.friction) line("friction", toml_value<double>(*config.friction));
  if (!config.steering_mode.empty()) line("steering_mode", toml_string(config.steering_mode));
  if (!config.model_option.empty()) line("model", toml_string(config.model_option));
  line("buffer_entries", std::to_string(config.buffer_entries));
  line("between_runs_s", toml_value<double>(config.between_runs_s));
  if (!config.scenario.empty()) {
    text += "\n[scenario]  # hilemu run --scenario: the manoeuvre's driver ran inside the session\n";
    line("name", toml_string(config.scenario));
    line("driver", toml_string(config.scenario_driver));
    line("driver_override", config.driver_override ? "true" : "false");
    text += "[scenario.options]  # as given (--scenario-option NAME=VALUE); the others: the scenario's defaults\n";
    for (const auto& [option, value] : config.scenario_options) line(toml_string(option), toml_value<double>(value));
  }
  if (config.outcome) {
    const RecordingOutcome& outcome = *config.outcome;
    text += "\n[result]  # written when the recording ended\n";
    line("complete", outcome.complete ? "true" : "false");
    line("start_time", toml_string(outcome.start_time));
    line("stop_reason", toml_string(outcome.stop_reason));
    line("ticks_run", std::to_string(outcome.ticks_run));
    line("last_tick", std::to_string(outcome.last_tick));
    line("frames_received", std::to_string(outcome.frames_received));
    line("frames_sent", std::to_string(outcome.frames_sent));
    line("dropped_ticks", std::to_string(outcome.dropped_ticks));
    line("dropped_frames", std::to_string(outcome.dropped_frames));
    line("write_errors", std::to_string(outcome.write_errors));
  }
  return text;
}

namespace {

// The keys format_config writes (and format 1's `interface`): a key not among them was written by no
// hilemu, so it is an edit, and `frction = 0.3` under [options] would otherwise replay as if absent.
void check_known_keys(const toml::table& root, const std::string& name) {
  const std::vector<std::string> file_keys{"name", "path", "sha256"};
  const std::map<std::string, std::vector<std::string>> tables{
      {"",
       {"format", "hilemu_version", "git_describe", "log_format", "interface", "buses", "vehicle", "dbc", "mapping",
        "road", "tire_file", "faults", "options", "scenario", "result"}},
      {"buses", {"name", "interface"}},
      {"vehicle", {"name", "path", "sha256", "model"}},
      {"dbc", file_keys},
      {"mapping", file_keys},
      {"road", file_keys},
      {"tire_file", file_keys},
      {"faults", file_keys},
      {"options",
       {"step_s", "step_ns", "speed_kmh", "friction", "steering_mode", "model", "buffer_entries", "between_runs_s"}},
      {"scenario", {"name", "driver", "driver_override", "options"}},  // scenario.options: any option's name
      {"result",
       {"complete", "start_time", "stop_reason", "ticks_run", "last_tick", "frames_received", "frames_sent",
        "dropped_ticks", "dropped_frames", "write_errors"}}};
  const auto check = [&](const toml::table& table, const std::string& path) {
    const std::vector<std::string>& known = tables.at(path);
    for (const auto& [key, value] : table) {
      const std::string text(key.str());
      if (std::find(known.begin(), known.end(), text) != known.end()) continue;
      const std::vector<std::string> closest = common::closest_names(text, known, 1);
      const toml::source_position at = key.source().begin;
      throw RecordingError(fmt::format(
          "{}:{}:{}: error: unknown key '{}{}'{}; no hilemu writes it (the file was edited)", name, at.line, at.column,
          path.empty() ? "" : path + ".", text, closest.empty() ? "" : " (did you mean '" + closest.front() + "'?)"));
    }
  };
  check(root, "");
  for (const auto& [path, known] : tables) {
    if (path.empty()) continue;
    if (const toml::table* table = root[path].as_table()) check(*table, path);
    if (const toml::array* array = root[path].as_array()) {
      for (const toml::node& element : *array) {
        if (const toml::table* table = element.as_table()) check(*table, path);
      }
    }
  }
}

}  // namespace

RecordingConfig read_config(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::string text;
  try {
    text = read_regular_file(file, max_config_bytes);
  } catch (const FileReadError& error) {
    if (error.reason() == "no such file") {
      throw RecordingError(name + ": error: no such file (is the directory a recording of `hilemu run --record`?)");
    }
    throw RecordingError(name + ": error: " + error.reason());
  }
  toml::table root;
  try {
    root = common::parse_toml(text, name);
  } catch (const toml::parse_error& error) {
    const toml::source_position at = error.source().begin;
    throw RecordingError(fmt::format("{}:{}:{}: error: {}", name, at.line, at.column, error.description()));
  }
  check_known_keys(root, name);
  const ConfigReader reader(root, name);
  RecordingConfig config;
  const std::int64_t format = reader.integer("", "format");  // compared before narrowing: 2^32 + 2 is not 2
  if (format != recording_format_version && format != 1) {
    const toml::source_position at = reader.node("", "format").source().begin;
    throw RecordingError(fmt::format("{}:{}:{}: error: recording format {} is not a format this hilemu reads (1, {})",
                                     name, at.line, at.column, format, recording_format_version));
  }
  config.format = static_cast<int>(format);
  config.hilemu_version = reader.string("", "hilemu_version");
  config.git_describe = reader.string("", "git_describe");
  if (reader.has("", "log_format")) {
    config.log_format = reader.choice("", "log_format", {candump_recording_logs.format, blf_recording_logs.format});
  }
  if (config.format == 1) {
    reader.check_interface("", "interface");
    config.buses.push_back({std::string(default_bus_name), reader.string("", "interface")});
  } else {
    config.buses = reader.buses();
  }
  config.vehicle = reader.file("vehicle");
  config.model = reader.choice("vehicle", "model", {"two_track", "bicycle"});
  config.dbc = reader.file("dbc");
  config.mapping = reader.file("mapping");
  if (root.get("road") != nullptr) config.road = reader.file("road");
  if (root.get("tire_file") != nullptr) config.tire_file = reader.file("tire_file");
  if (root.get("faults") != nullptr) config.faults = reader.file("faults");
  config.step_s = reader.number_in("options", "step_s", emulator::min_step_size, emulator::max_step_size);
  config.step_ns = reader.integer("options", "step_ns");
  const auto min_step_ns = static_cast<std::int64_t>(std::llround(emulator::min_step_size * 1e9));
  const auto max_step_ns = static_cast<std::int64_t>(std::llround(emulator::max_step_size * 1e9));
  if (config.step_ns < min_step_ns || config.step_ns > max_step_ns) {
    const toml::source_position at = reader.node("options", "step_ns").source().begin;
    throw RecordingError(
        fmt::format("{}:{}:{}: error: options.step_ns = {} is outside [{}, {}] ns (the steps a run takes)", name,
                    at.line, at.column, config.step_ns, min_step_ns, max_step_ns));
  }
  config.speed_kmh = reader.number_in("options", "speed_kmh", 0.0, max_initial_speed_kmh);
  if (reader.has("options", "friction")) {
    config.friction = reader.number_in("options", "friction", 0.0, emulator::max_friction_coefficient, true);
  }
  if (reader.has("options", "steering_mode")) {
    config.steering_mode = reader.choice("options", "steering_mode", {"", "wheel_angle", "driver_torque"});
  }
  if (reader.has("options", "model"))
    config.model_option = reader.choice("options", "model", {"", "two_track", "bicycle"});
  config.buffer_entries = reader.count("options", "buffer_entries");
  // Absent (a recording made before the pause existed): none, as it was made.
  if (reader.has("options", "between_runs_s")) {
    config.between_runs_s = reader.number_in("options", "between_runs_s", 0.0, max_between_runs);
  }
  if (root.get("scenario") != nullptr) {
    config.scenario = reader.nonempty_string("scenario", "name");
    config.scenario_driver = reader.choice("scenario", "driver", {"seed001", "seed002"});
    config.driver_override = reader.boolean("scenario", "driver_override");
    if (const toml::node* options = root["scenario"]["options"].node()) {
      if (!options->is_table()) {
        const toml::source_position at = options->source().begin;
        throw RecordingError(
            fmt::format("{}:{}:{}: error: 'scenario.options' must be a table", name, at.line, at.column));
      }
      for (const auto& [key, value] : *options->as_table()) {
        const std::optional<double> number = value.value<double>();
        if (!value.is_number() || !number || !std::isfinite(*number)) {
          const toml::source_position at = value.source().begin;
          throw RecordingError(fmt::format("{}:{}:{}: error: 'scenario.options.{}' must be a finite number", name,
                                           at.line, at.column, key.str()));
        }
        config.scenario_options[std::string(key.str())] = *number;
      }
    }
  }
  if (root.get("result") != nullptr) {
    RecordingOutcome outcome;
    outcome.complete = reader.boolean("result", "complete");
    outcome.start_time = reader.string("result", "start_time");
    can::CandumpTimestamp start;
    if (!parse_timestamp(outcome.start_time, start)) {
      const toml::source_position at = reader.node("result", "start_time").source().begin;
      throw RecordingError(fmt::format("{}:{}:{}: error: 'result.start_time' must be seconds.microseconds (6 digits)",
                                       name, at.line, at.column));
    }
    outcome.stop_reason = reader.string("result", "stop_reason");
    outcome.ticks_run = reader.count("result", "ticks_run");
    outcome.last_tick = reader.count("result", "last_tick");
    outcome.frames_received = reader.count("result", "frames_received");
    outcome.frames_sent = reader.count("result", "frames_sent");
    outcome.dropped_ticks = reader.count("result", "dropped_ticks");
    outcome.dropped_frames = reader.count("result", "dropped_frames");
    outcome.write_errors = reader.count("result", "write_errors");
    config.outcome = outcome;
  }
  return config;
}

std::string format_tick_record(const TickRecord& record) {
  switch (record.kind) {
    case TickRecordKind::start:
      return fmt::format("START {} {}", can::format_timestamp(record.start), record.step_ns);
    case TickRecordKind::dropped:
      return fmt::format("D {} {} {}", record.tick, record.count, record.frames);
    case TickRecordKind::skipped:
      return fmt::format("S {} {}", record.tick, record.count);
    case TickRecordKind::timing:
      return fmt::format("T {} {} {} {} {}", record.tick, shortest(record.timing.wakeup_latency_p99),
                         shortest(record.timing.wakeup_latency_max), record.timing.overruns,
                         record.timing.skipped_ticks);
    case TickRecordKind::received:
      return fmt::format("R {} {}", record.tick, record.count);
    case TickRecordKind::end:
      return fmt::format("END {} {}", record.tick, record.count);
  }
  return {};
}

TickRecordParse parse_tick_record(std::string_view line) {
  struct Field {
    std::string_view text;
    std::size_t column;
  };
  std::vector<Field> fields;
  for (std::size_t index = 0; index < line.size();) {
    while (index < line.size() && line[index] == ' ') ++index;
    if (index >= line.size()) break;
    const std::size_t start = index;
    while (index < line.size() && line[index] != ' ') ++index;
    fields.push_back({line.substr(start, index - start), start + 1});
  }
  TickRecordParse result;
  const auto fail = [&result](std::string message, std::size_t column) {
    result.error = std::move(message);
    result.column = column;
    return result;
  };
  if (fields.empty()) return fail("empty line", 1);
  const std::string_view kind = fields[0].text;
  TickRecord record;
  std::size_t expected = 0;
  if (kind == "START") {
    record.kind = TickRecordKind::start;
    expected = 3;
  } else if (kind == "D") {
    record.kind = TickRecordKind::dropped;
    expected = 4;
  } else if (kind == "S") {
    record.kind = TickRecordKind::skipped;
    expected = 3;
  } else if (kind == "T") {
    record.kind = TickRecordKind::timing;
    expected = 6;
  } else if (kind == "R") {
    record.kind = TickRecordKind::received;
    expected = 3;
  } else if (kind == "END") {
    record.kind = TickRecordKind::end;
    expected = 3;
  } else {
    return fail("unknown record '" + std::string(kind) + "' (START, D, S, T, R, END)", 1);
  }
  if (fields.size() != expected) {
    const std::size_t column = fields.size() > expected ? fields[expected].column : line.size() + 1;
    return fail(fmt::format("a {} record has {} fields, this line {}", kind, expected, fields.size()), column);
  }
  const auto number = [&](std::size_t index, std::uint64_t& value) {
    return parse_unsigned(fields[index].text, value);
  };
  if (record.kind == TickRecordKind::start) {
    std::uint64_t step = 0;
    if (!parse_timestamp(fields[1].text, record.start))
      return fail("expected the start time as sec.usec", fields[1].column);
    if (!checked_nanoseconds(record.start)) {
      return fail(fmt::format("the start time is past {}.999999 s (2262-04-11, the end of 64-bit nanoseconds)",
                              max_timestamp_seconds),
                  fields[1].column);
    }
    if (!number(2, step) || step == 0 || step > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return fail("expected the step in ns (a positive integer)", fields[2].column);
    record.step_ns = static_cast<std::int64_t>(step);
    result.record = record;
    return result;
  }
  if (!number(1, record.tick)) return fail("expected a tick number", fields[1].column);
  if (record.kind == TickRecordKind::timing) {
    if (!parse_double(fields[2].text, record.timing.wakeup_latency_p99))
      return fail("expected a number of seconds", fields[2].column);
    if (!parse_double(fields[3].text, record.timing.wakeup_latency_max))
      return fail("expected a number of seconds", fields[3].column);
    if (!number(4, record.timing.overruns)) return fail("expected an overrun count", fields[4].column);
    if (!number(5, record.timing.skipped_ticks)) return fail("expected a skipped-tick count", fields[5].column);
  } else {
    if (!number(2, record.count)) return fail("expected a count", fields[2].column);
    if (record.kind == TickRecordKind::dropped && !number(3, record.frames))
      return fail("expected a frame count", fields[3].column);
  }
  result.record = record;
  return result;
}

std::optional<std::int64_t> checked_nanoseconds(const can::CandumpTimestamp& stamp) {
  if (stamp.seconds < 0 || stamp.seconds > max_timestamp_seconds || stamp.microseconds > 999'999) return std::nullopt;
  return stamp.seconds * 1'000'000'000 + static_cast<std::int64_t>(stamp.microseconds) * 1000;
}

std::optional<std::int64_t> simulated_time_ns(const can::CandumpTimestamp& start, std::int64_t step_ns,
                                              std::uint64_t tick) {
  const std::optional<std::int64_t> origin = checked_nanoseconds(start);
  if (!origin || step_ns <= 0 || tick > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    return std::nullopt;
  }
  std::int64_t span = 0;
  std::int64_t time = 0;
  if (__builtin_mul_overflow(static_cast<std::int64_t>(tick), step_ns, &span) ||
      __builtin_add_overflow(*origin, span, &time) || time / 1'000'000'000 > max_timestamp_seconds) {
    return std::nullopt;
  }
  return time;
}

namespace {

RecordingError out_of_range(const can::CandumpTimestamp& stamp) {
  return RecordingError(fmt::format("time stamp {} is out of range (0 .. {}.999999 s, 2262-04-11)",
                                    can::format_timestamp(stamp), max_timestamp_seconds));
}

}  // namespace

std::int64_t to_nanoseconds(const can::CandumpTimestamp& stamp) {
  const std::optional<std::int64_t> nanoseconds = checked_nanoseconds(stamp);
  if (!nanoseconds) throw out_of_range(stamp);
  return *nanoseconds;
}

can::CandumpTimestamp from_nanoseconds(std::int64_t nanoseconds) {
  can::CandumpTimestamp stamp;
  stamp.seconds = nanoseconds / 1'000'000'000;
  std::int64_t rest = nanoseconds % 1'000'000'000;
  if (rest < 0) {
    rest += 1'000'000'000;
    --stamp.seconds;
  }
  stamp.microseconds = static_cast<std::uint32_t>(rest / 1000);
  return stamp;
}

can::CandumpTimestamp tick_timestamp(const can::CandumpTimestamp& start, std::int64_t step_ns, std::uint64_t tick) {
  const std::optional<std::int64_t> time = simulated_time_ns(start, step_ns, tick);
  if (!time) {
    throw RecordingError(fmt::format("tick {} at a step of {} ns from {} is past 2262-04-11 (64-bit nanoseconds)", tick,
                                     step_ns, can::format_timestamp(start)));
  }
  return from_nanoseconds(*time);
}

std::optional<std::uint64_t> tick_of_timestamp(const can::CandumpTimestamp& start, std::int64_t step_ns,
                                               const can::CandumpTimestamp& stamp) {
  if (step_ns <= 0) throw RecordingError(fmt::format("the step must be positive, not {} ns", step_ns));
  const std::int64_t since = to_nanoseconds(stamp) - to_nanoseconds(start);  // both in 0 .. 2^63: no overflow
  if (since < 0) return std::nullopt;
  // The nearest tick, (since + step / 2) / step without the sum (which could overflow).
  const std::int64_t rest = since % step_ns;
  return static_cast<std::uint64_t>(since / step_ns + (rest >= step_ns - step_ns / 2 ? 1 : 0));
}

}  // namespace hilemu::hil
