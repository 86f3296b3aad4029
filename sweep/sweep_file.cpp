#include "sweep/sweep_file.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include <toml++/toml.h>

#include "common/name_suggestion.hpp"
#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "sweep/number_text.hpp"
#include "sweep/vehicle_override.hpp"

namespace hilemu::sweep {

namespace manoeuvres = emulator::manoeuvres;

const char* design_name(Design design) {
  switch (design) {
    case Design::one_at_a_time:
      return "one_at_a_time";
    case Design::latin_hypercube:
      return "latin_hypercube";
    case Design::factorial:
      break;
  }
  return "factorial";
}

std::filesystem::path SweepFile::resolve(const std::string& given) const {
  const std::filesystem::path relative{given};
  if (relative.is_absolute()) return relative;
  return path.parent_path() / relative;
}

std::string SweepFile::located(Location where, const std::string& message) const {
  std::string where_text = path.string();
  if (where.line > 0) {
    where_text.append(1, ':').append(std::to_string(where.line)).append(1, ':').append(std::to_string(where.column));
  }
  return where_text.append(": error: ").append(message);
}

namespace {

Location location_of(const toml::node& node) {
  return {static_cast<long>(node.source().begin.line), static_cast<long>(node.source().begin.column)};
}

// "; did you mean 'PREFIXNAME'?" or nothing.
std::string suggestion(const std::string& typed, const std::vector<std::string>& candidates,
                       const std::string& prefix = {}) {
  const std::vector<std::string> best = common::closest_names(typed, candidates, 1);
  return best.empty() ? std::string{} : "; did you mean '" + prefix + best.front() + "'?";
}

class Reader {
 public:
  explicit Reader(SweepFile& file) : file_(file) {}

  [[noreturn]] void fail(const toml::node& where, const std::string& message) const {
    throw SweepError(file_.located(location_of(where), message));
  }
  [[noreturn]] void fail(Location where, const std::string& message) const {
    throw SweepError(file_.located(where, message));
  }

  void only_keys(const toml::table& table, const std::string& path, const std::vector<std::string>& keys) const {
    for (const auto& [key, value] : table) {
      const std::string name{key.str()};
      if (std::find(keys.begin(), keys.end(), name) != keys.end()) continue;
      const Location where{static_cast<long>(key.source().begin.line), static_cast<long>(key.source().begin.column)};
      fail(where.line > 0 ? where : location_of(value),
           "unknown key '" + (path.empty() ? name : path + "." + name) + "'" +
               suggestion(name, keys, path.empty() ? std::string{} : path + "."));
    }
  }

  std::string string(const toml::table& table, const std::string& path, const char* key,
                     const std::string& fallback = {}) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    if (!node->is_string()) fail(*node, path + "." + key + ": expected a string");
    return *node->value<std::string>();
  }

  double number(const toml::node& node, const std::string& what) const {
    if (!node.is_number()) fail(node, what + ": expected a number");
    // An integer beyond 2^53 has no exact double: toml++ gives none (dereferenced, any bits).
    const std::optional<double> exact = node.value<double>();
    if (!exact) fail(node, what + ": an integer beyond 2^53, which no number here can hold exactly");
    const double value = *exact;
    if (!std::isfinite(value)) fail(node, what + ": must be finite");
    return value;
  }

  std::vector<double> numbers(const toml::node& node, const std::string& what) const {
    const toml::array* array = node.as_array();
    if (array == nullptr) fail(node, what + ": expected an array of numbers");
    std::vector<double> values;
    for (const toml::node& element : *array) values.push_back(number(element, what));
    return values;
  }

  std::vector<std::string> strings(const toml::node& node, const std::string& what) const {
    std::vector<std::string> values;
    if (node.is_string()) return {*node.value<std::string>()};
    const toml::array* array = node.as_array();
    if (array == nullptr) fail(node, what + ": expected a string or an array of strings");
    for (const toml::node& element : *array) {
      if (!element.is_string()) fail(element, what + ": expected a string");
      values.push_back(*element.value<std::string>());
    }
    return values;
  }

 private:
  SweepFile& file_;
};

void read_sweep_table(const Reader& reader, const toml::table& root, SweepFile& file) {
  const toml::node* node = root.get("sweep");
  if (node == nullptr) return;
  const toml::table* table = node->as_table();
  if (table == nullptr) reader.fail(*node, "sweep: expected a table");
  reader.only_keys(*table, "sweep", {"name", "description", "design", "samples", "seed"});
  file.name = reader.string(*table, "sweep", "name");
  file.description = reader.string(*table, "sweep", "description");
  if (const toml::node* design = table->get("design")) {
    file.design_location = location_of(*design);
    const std::string name = reader.string(*table, "sweep", "design");
    const std::vector<std::string> designs{"factorial", "one_at_a_time", "latin_hypercube"};
    if (name == "factorial") {
      file.design = Design::factorial;
    } else if (name == "one_at_a_time") {
      file.design = Design::one_at_a_time;
    } else if (name == "latin_hypercube") {
      file.design = Design::latin_hypercube;
    } else {
      reader.fail(*design, "sweep.design: '" + name + "' is not one of factorial, one_at_a_time, latin_hypercube" +
                               suggestion(name, designs));
    }
  } else {
    file.design_location = location_of(*table);
  }
  if (const toml::node* samples = table->get("samples")) {
    const std::optional<std::int64_t> count = samples->value<std::int64_t>();
    if (!samples->is_integer() || !count || *count < 1)
      reader.fail(*samples, "sweep.samples: expected an integer >= 1");
    if (static_cast<std::uint64_t>(*count) > max_cases) {
      reader.fail(*samples, "sweep.samples: " + std::to_string(*count) + " cases is over the limit of " +
                                std::to_string(max_cases) + " cases per sweep (docs/sweeps.md, Limits)");
    }
    file.samples = static_cast<std::size_t>(*count);
  }
  if (const toml::node* seed = table->get("seed")) {
    const std::optional<std::int64_t> value = seed->value<std::int64_t>();
    if (!seed->is_integer() || !value || *value < 0) reader.fail(*seed, "sweep.seed: expected an integer >= 0");
    file.seed = static_cast<std::uint64_t>(*value);
  }
  if (file.design == Design::latin_hypercube && file.samples == 0) {
    reader.fail(file.design_location, "sweep.design = \"latin_hypercube\" needs sweep.samples (the number of cases)");
  }
  if (file.design != Design::latin_hypercube && table->get("samples") != nullptr) {
    reader.fail(*table->get("samples"), "sweep.samples: only a latin_hypercube design takes a number of samples");
  }
}

const manoeuvres::ScenarioDefinition* read_base(const Reader& reader, const toml::table& root, SweepFile& file) {
  const toml::node* node = root.get("base");
  if (node == nullptr) {
    throw SweepError(file.located({}, "missing table [base] (the base case: a scenario, or recordings to replay)"));
  }
  const toml::table* table = node->as_table();
  if (table == nullptr) reader.fail(*node, "base: expected a table");
  BaseCase& base = file.base;
  if (const toml::node* replay = table->get("replay")) {
    reader.only_keys(*table, "base", {"replay"});
    base.replay = reader.strings(*replay, "base.replay");
    base.replay_location = location_of(*replay);
    if (base.replay.empty()) reader.fail(*replay, "base.replay: empty list: no recording to replay");
    return nullptr;
  }
  reader.only_keys(*table, "base",
                   {"scenario", "vehicle", "road", "driver", "tire", "model", "step", "options", "metrics", "replay"});
  const toml::node* scenario = table->get("scenario");
  if (scenario == nullptr) {
    reader.fail(*table, "base: needs scenario = \"NAME\" (hilemu scenario --list) or replay = [\"RECORDING\", ...]");
  }
  base.scenario = reader.string(*table, "base", "scenario");
  const manoeuvres::ScenarioDefinition* definition = manoeuvres::find_scenario(base.scenario);
  if (definition == nullptr) {
    std::vector<std::string> names;
    for (const auto& entry : manoeuvres::scenario_catalogue()) names.push_back(entry.name);
    reader.fail(*scenario, "base.scenario: unknown scenario '" + base.scenario + "'" +
                               suggestion(base.scenario, names) + " (hilemu scenario --list shows them)");
  }
  if (table->get("vehicle") == nullptr)
    reader.fail(*table, "base: needs vehicle = \"PRESET\" (a name or a .toml file)");
  base.vehicle = reader.string(*table, "base", "vehicle");
  base.road = reader.string(*table, "base", "road");
  base.driver = reader.string(*table, "base", "driver", "seed001");
  if (base.driver != "seed001" && base.driver != "seed002") {
    reader.fail(*table->get("driver"), "base.driver: '" + base.driver + "' is not one of seed001, seed002");
  }
  base.tire = reader.string(*table, "base", "tire");
  if (!base.tire.empty() && base.tire != "dugoff" && base.tire != "magic_formula" && base.tire != "saturating") {
    reader.fail(*table->get("tire"), "base.tire: '" + base.tire + "' is not one of dugoff, magic_formula, saturating");
  }
  base.model = reader.string(*table, "base", "model");
  if (!base.model.empty() && base.model != "two_track" && base.model != "bicycle") {
    reader.fail(*table->get("model"), "base.model: '" + base.model + "' is not one of two_track, bicycle");
  }
  if (const toml::node* step = table->get("step")) {
    base.step = reader.number(*step, "base.step");
    if (!(base.step >= emulator::min_step_size && base.step <= emulator::max_step_size)) {
      reader.fail(*step, "base.step: " + number_text(base.step) + " s is outside [" +
                             number_text(emulator::min_step_size) + ", " + number_text(emulator::max_step_size) +
                             "] s");
    }
  }
  std::vector<std::string> option_names;
  for (const auto& spec : definition->options) option_names.push_back(spec.name);
  if (const toml::node* options = table->get("options")) {
    const toml::table* values = options->as_table();
    if (values == nullptr) reader.fail(*options, "base.options: expected a table of the scenario's options");
    for (const auto& [key, value] : *values) {
      const std::string name{key.str()};
      if (std::find(option_names.begin(), option_names.end(), name) == option_names.end()) {
        reader.fail(value, "base.options: scenario " + definition->name + " has no option '" + name + "'" +
                               suggestion(name, option_names) + " (hilemu scenario " + definition->name + " --list)");
      }
      base.options[name] = reader.number(value, "base.options." + name);
    }
  }
  if (const toml::node* metrics = table->get("metrics")) {
    base.metrics = reader.strings(*metrics, "base.metrics");
    if (base.metrics.empty()) reader.fail(*metrics, "base.metrics: empty list (leave it out to report every metric)");
  }
  return definition;
}

// The name as written -> the full name: a full name as is; a bare one (cg_height_m, cg_height, speed)
// when exactly one key's last part is it or starts with it followed by '_' (a unit suffix).
std::string resolve_name(const Reader& reader, const toml::node& where, const std::string& written,
                         const std::vector<std::string>& known) {
  if (std::find(known.begin(), known.end(), written) != known.end()) return written;
  std::vector<std::string> matches;
  if (written.find('.') == std::string::npos && !written.empty()) {
    for (const std::string& name : known) {
      const std::string last = name.substr(name.rfind('.') + 1);
      if (last == written) {  // an exact last part wins over unit-suffix matches
        matches = {name};
        break;
      }
      if (last.rfind(written + "_", 0) == 0) matches.push_back(name);
    }
  }
  if (matches.size() == 1) return matches.front();
  if (matches.size() > 1) {
    std::string list;
    for (const std::string& name : matches) list += (list.empty() ? "" : ", ") + name;
    reader.fail(where, "parameter '" + written + "' is ambiguous: " + list);
  }
  std::string message = "unknown parameter '" + written + "'";
  std::vector<std::string> bare;
  for (const std::string& name : known) bare.push_back(name.substr(name.rfind('.') + 1));
  std::vector<std::string> best = common::closest_names(written, known, 1);
  if (best.empty()) {
    const std::vector<std::string> close = common::closest_names(written, bare, 1);
    for (const std::string& name : known) {
      if (!close.empty() && name.substr(name.rfind('.') + 1) == close.front()) {
        best = {name};
        break;
      }
    }
  }
  if (!best.empty()) message += "; did you mean '" + best.front() + "'?";
  message += " (vehicle parameters are preset keys, docs/model.md; scenario options are options.NAME)";
  reader.fail(where, message);
}

void read_parameters(const Reader& reader, const toml::table& root, SweepFile& file,
                     const manoeuvres::ScenarioDefinition* definition) {
  const toml::node* node = root.get("parameter");
  if (node == nullptr) {
    if (file.design == Design::latin_hypercube) {
      reader.fail(file.design_location, "a latin_hypercube design needs at least one [[parameter]] with min and max");
    }
    return;
  }
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_array_of_tables()) reader.fail(*node, "parameter: expected [[parameter]] tables");
  if (definition == nullptr) {
    reader.fail(*node,
                "[[parameter]]: a regression set (base.replay) takes no parameters: each recording replays "
                "with what it recorded");
  }
  std::vector<std::string> known = vehicle_parameter_names();
  for (const auto& spec : definition->options) known.push_back("options." + spec.name);
  std::set<std::string> seen;
  for (const toml::node& element : *array) {
    const toml::table& table = *element.as_table();
    reader.only_keys(table, "parameter", {"name", "values", "start", "stop", "step", "count", "percent", "min", "max"});
    const toml::node* name = table.get("name");
    if (name == nullptr || !name->is_string()) reader.fail(table, "[[parameter]]: needs name = \"KEY\" (a string)");
    ParameterSpec spec;
    spec.location = location_of(*name);
    spec.name = resolve_name(reader, *name, *name->value<std::string>(), known);
    spec.kind = spec.name.rfind("options.", 0) == 0 ? ParameterKind::option : ParameterKind::vehicle;
    if (!seen.insert(spec.name).second) reader.fail(*name, "parameter " + spec.name + " is given twice");
    const std::string what = "parameter " + spec.name;

    const toml::node* values = table.get("values");
    const toml::node* start = table.get("start");
    const toml::node* percent = table.get("percent");
    const toml::node* minimum = table.get("min");
    const toml::node* maximum = table.get("max");
    const int ways = (values != nullptr) + (start != nullptr) + (percent != nullptr) + (minimum || maximum);
    if (ways != 1) {
      reader.fail(*name, what +
                             ": give exactly one of values = [...], start/stop with step or count, "
                             "percent = [...], or min/max (latin_hypercube)");
    }
    if (file.design == Design::latin_hypercube && !(minimum && maximum)) {
      reader.fail(*name, what + ": a latin_hypercube design samples an interval: give min and max");
    }
    if (file.design != Design::latin_hypercube && (minimum || maximum)) {
      reader.fail(*name, what +
                             ": min/max are the interval of a latin_hypercube design; give values, a range or "
                             "percent");
    }
    if (minimum || maximum) {
      if (!(minimum && maximum)) reader.fail(*name, what + ": needs both min and max");
      spec.minimum = reader.number(*minimum, what + " min");
      spec.maximum = reader.number(*maximum, what + " max");
      if (!(spec.maximum > spec.minimum)) {
        reader.fail(*maximum, what + ": empty interval: max " + number_text(spec.maximum) + " is not above min " +
                                  number_text(spec.minimum));
      }
    } else if (values != nullptr) {
      spec.values = reader.numbers(*values, what + " values");
      if (spec.values.empty()) reader.fail(*values, what + ": empty list of values");
    } else if (percent != nullptr) {
      spec.percents = reader.numbers(*percent, what + " percent");
      if (spec.percents.empty()) reader.fail(*percent, what + ": empty list of percentages");
      for (double p : spec.percents) {
        if (!(p > -100.0)) reader.fail(*percent, what + ": " + number_text(p) + " % would leave nothing of the value");
      }
    } else {
      const toml::node* stop = table.get("stop");
      const toml::node* step = table.get("step");
      const toml::node* count = table.get("count");
      if (stop == nullptr) reader.fail(*start, what + ": a range needs start and stop");
      if ((step != nullptr) == (count != nullptr)) reader.fail(*start, what + ": a range needs step or count (one)");
      const double first = reader.number(*start, what + " start");
      const double last = reader.number(*stop, what + " stop");
      if (count != nullptr) {
        const std::optional<std::int64_t> n = count->value<std::int64_t>();
        if (!count->is_integer() || !n) reader.fail(*count, what + " count: expected an integer");
        if (*n < 1) reader.fail(*count, what + ": empty range: count = " + std::to_string(*n));
        if (static_cast<std::uint64_t>(*n) > max_cases) {
          reader.fail(*count, what + ": count " + std::to_string(*n) + " is over the limit of " +
                                  std::to_string(max_cases) + " cases per sweep");
        }
        if (*n == 1 && first != last) reader.fail(*count, what + ": count = 1 needs start = stop");
        for (std::int64_t i = 0; i < *n; ++i) {
          spec.values.push_back(
              *n == 1 ? first : first + (last - first) * static_cast<double>(i) / static_cast<double>(*n - 1));
        }
      } else {
        const double increment = reader.number(*step, what + " step");
        if (increment == 0.0) reader.fail(*step, what + ": empty range: step = 0");
        const double span = (last - first) / increment;
        if (span < -1e-9) {
          reader.fail(*step, what + ": empty range: from " + number_text(first) + " to " + number_text(last) +
                                 " in steps of " + number_text(increment));
        }
        const double levels = std::floor(span + 1e-9) + 1.0;
        if (levels > static_cast<double>(max_cases)) {
          reader.fail(*step, what + ": " + number_text(levels) + " levels are over the limit of " +
                                 std::to_string(max_cases) + " cases per sweep");
        }
        for (long long i = 0; i < static_cast<long long>(levels); ++i) {
          spec.values.push_back(first + increment * static_cast<double>(i));
        }
      }
    }
    file.parameters.push_back(std::move(spec));
  }
}

}  // namespace

SweepFile parse_sweep_file(const std::string& text, const std::filesystem::path& path) {
  SweepFile file;
  file.path = path;
  file.text = text;
  Reader reader{file};
  toml::table root;
  try {
    root = common::parse_toml(text, path.string());
  } catch (const toml::parse_error& error) {
    throw SweepError(
        file.located({static_cast<long>(error.source().begin.line), static_cast<long>(error.source().begin.column)},
                     std::string{error.description()}));
  }
  reader.only_keys(root, "", {"sweep", "base", "parameter"});
  read_sweep_table(reader, root, file);
  const manoeuvres::ScenarioDefinition* definition = read_base(reader, root, file);
  if (definition == nullptr && file.design != Design::factorial) {
    reader.fail(file.design_location, "a regression set (base.replay) has one case per recording: no design");
  }
  read_parameters(reader, root, file, definition);
  if (file.name.empty()) file.name = path.stem().string();
  return file;
}

SweepFile load_sweep_file(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_regular_file(path, max_sweep_file_bytes);
  } catch (const FileReadError& error) {
    throw SweepError(path.string() + ": error: " + error.reason() + " (a sweep file: docs/sweeps.md)");
  }
  return parse_sweep_file(text, path);
}

}  // namespace hilemu::sweep
