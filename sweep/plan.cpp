#include "sweep/plan.hpp"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>

#include "emulator/parameter_loader.hpp"
#include "hil/data_directories.hpp"
#include "sweep/number_text.hpp"
#include "sweep/vehicle_override.hpp"

namespace hilemu::sweep {

namespace {

// splitmix64 (Steele, Lea, Flood 2014): the seeded stream of the Latin hypercube, the same on every
// platform (no std:: distribution, whose output the standard leaves to the library).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::uint64_t below(std::uint64_t bound) {                                  // [0, bound), unbiased
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % bound;
    for (;;) {
      const std::uint64_t value = next();
      if (value < limit) return value % bound;
    }
  }

 private:
  std::uint64_t state_;
};

std::string over_limit(std::size_t count) {
  return "the sweep expands to " + std::to_string(count) + " cases, over the limit of " + std::to_string(max_cases) +
         " cases per sweep (docs/sweeps.md, Limits)";
}

std::vector<std::string> expand_recordings(const SweepFile& file) {
  std::vector<std::string> recordings;
  std::set<std::string> seen;
  const std::filesystem::path folder = file.path.parent_path();
  for (const std::string& pattern : file.base.replay) {
    const std::filesystem::path full = file.resolve(pattern);
    glob_t matches{};
    const int status = glob(full.c_str(), GLOB_NOSORT | GLOB_ONLYDIR, nullptr, &matches);
    std::vector<std::string> found;
    if (status == 0) {
      for (std::size_t i = 0; i < matches.gl_pathc; ++i) found.emplace_back(matches.gl_pathv[i]);
    }
    globfree(&matches);
    std::sort(found.begin(), found.end());  // bytewise: the same order in every locale
    std::size_t added = 0;
    for (const std::string& match : found) {
      if (!std::filesystem::is_directory(match)) continue;
      std::string name = match;
      if (!std::filesystem::path{pattern}.is_absolute() && !folder.empty()) {
        name = std::filesystem::path{match}.lexically_relative(folder).string();
      }
      ++added;
      if (seen.insert(name).second) recordings.push_back(name);
    }
    if (added == 0) {
      throw SweepError(file.located(file.base.replay_location,
                                    "base.replay: '" + pattern + "' matches no recording directory (from " +
                                        (folder.empty() ? std::string{"."} : folder.string()) + ")"));
    }
    if (recordings.size() > max_cases)
      throw SweepError(file.located(file.base.replay_location, over_limit(recordings.size())));
  }
  return recordings;
}

// The levels of a parameter in the file's order: its values, or its percentages of the base value.
std::vector<double> levels(const ParameterSpec& spec, double base) {
  if (spec.percents.empty()) return spec.values;
  std::vector<double> values;
  for (double percent : spec.percents) values.push_back(base * (1.0 + percent / 100.0));
  return values;
}

}  // namespace

std::filesystem::path vehicle_preset_file(const SweepFile& file) {
  const std::string& vehicle = file.base.vehicle;
  const bool is_path = vehicle.find('/') != std::string::npos ||
                       (vehicle.size() > 5 && vehicle.compare(vehicle.size() - 5, 5, ".toml") == 0);
  try {
    return emulator::find_preset(is_path ? file.resolve(vehicle).string() : vehicle, hil::preset_directories());
  } catch (const emulator::ParameterError& error) {
    throw SweepError(file.located({}, std::string{"base.vehicle: "} + error.what()));
  }
}

Plan Plan::expand(const SweepFile& file) {
  Plan plan;
  plan.name_ = file.name;
  plan.design_ = file.design;
  if (!file.base.replay.empty()) {
    plan.regression_ = true;
    const std::vector<std::string> recordings = expand_recordings(file);
    for (std::size_t i = 0; i < recordings.size(); ++i) {
      Case sweep_case;
      sweep_case.index = i;
      sweep_case.recording = recordings[i];
      plan.cases_.push_back(std::move(sweep_case));
    }
    return plan;
  }

  // Base values: the preset's, the scenario's (its default, or the base case's option).
  const emulator::manoeuvres::ScenarioDefinition* definition = emulator::manoeuvres::find_scenario(file.base.scenario);
  const emulator::manoeuvres::OptionValues options =
      emulator::manoeuvres::scenario_options(*definition, file.base.options);
  bool needs_preset = false;
  for (const ParameterSpec& spec : file.parameters) needs_preset = needs_preset || spec.kind == ParameterKind::vehicle;
  std::optional<VehiclePreset> preset;
  if (needs_preset) {
    try {
      preset.emplace(vehicle_preset_file(file));
    } catch (const emulator::ParameterError& error) {
      throw SweepError(error.what());
    }
  }
  for (const ParameterSpec& spec : file.parameters) {
    double base = std::numeric_limits<double>::quiet_NaN();
    if (spec.kind == ParameterKind::option) {
      base = options.at(spec.name.substr(std::string{"options."}.size()));
    } else if (const std::optional<double> value = preset->value(spec.name)) {
      base = *value;
    }
    const bool needs_base = !spec.percents.empty() || file.design == Design::one_at_a_time;
    if (needs_base && std::isnan(base)) {
      throw SweepError(file.located(
          spec.location, "parameter " + spec.name + ": the base case has no value for it (" +
                             (spec.kind == ParameterKind::option
                                  ? "the scenario's option is unset"
                                  : "the preset " + preset->file().filename().string() + " does not set it") +
                             "), so percentages of it and a one_at_a_time base case cannot be formed"));
    }
    plan.base_.push_back({spec.name, base});
  }

  const std::size_t dimensions = file.parameters.size();
  switch (file.design) {
    case Design::factorial: {
      std::vector<std::vector<double>> all;
      std::size_t count = 1;
      for (std::size_t d = 0; d < dimensions; ++d) {
        all.push_back(levels(file.parameters[d], plan.base_[d].value));
        if (count > max_cases / all.back().size()) {
          const double total = static_cast<double>(count) * static_cast<double>(all.back().size());
          throw SweepError(file.located(file.parameters[d].location,
                                        "with parameter " + file.parameters[d].name + ", " +
                                            over_limit(static_cast<std::size_t>(std::min(total, 1e18)))));
        }
        count *= all.back().size();
      }
      for (std::size_t i = 0; i < count; ++i) {
        Case sweep_case;
        sweep_case.index = i;
        std::size_t rest = i;
        sweep_case.parameters.resize(dimensions);
        for (std::size_t d = dimensions; d-- > 0;) {  // the last parameter varies fastest
          sweep_case.parameters[d] = {file.parameters[d].name, all[d][rest % all[d].size()]};
          rest /= all[d].size();
        }
        plan.cases_.push_back(std::move(sweep_case));
      }
      break;
    }
    case Design::one_at_a_time: {
      Case base_case;
      base_case.parameters = plan.base_;
      plan.cases_.push_back(base_case);
      for (std::size_t d = 0; d < dimensions; ++d) {
        const ParameterSpec& spec = file.parameters[d];
        const std::vector<double> values = levels(spec, plan.base_[d].value);
        if (plan.cases_.size() + values.size() > max_cases) {
          throw SweepError(file.located(spec.location, over_limit(plan.cases_.size() + values.size())));
        }
        for (std::size_t level = 0; level < values.size(); ++level) {
          Case sweep_case = base_case;
          sweep_case.index = plan.cases_.size();
          sweep_case.parameters[d].value = values[level];
          sweep_case.varied = spec.name;
          if (!spec.percents.empty()) sweep_case.percent = spec.percents[level];
          plan.cases_.push_back(std::move(sweep_case));
        }
      }
      break;
    }
    case Design::latin_hypercube: {
      const std::size_t count = file.samples;
      SplitMix64 random{file.seed};
      std::vector<std::vector<double>> columns(dimensions, std::vector<double>(count));
      for (std::size_t d = 0; d < dimensions; ++d) {
        std::vector<std::size_t> strata(count);
        for (std::size_t i = 0; i < count; ++i) strata[i] = i;
        for (std::size_t i = count; i-- > 1;) std::swap(strata[i], strata[random.below(i + 1)]);  // Fisher-Yates
        const ParameterSpec& spec = file.parameters[d];
        for (std::size_t i = 0; i < count; ++i) {
          const double position = (static_cast<double>(strata[i]) + random.uniform()) / static_cast<double>(count);
          columns[d][i] = spec.minimum + (spec.maximum - spec.minimum) * position;
        }
      }
      for (std::size_t i = 0; i < count; ++i) {
        Case sweep_case;
        sweep_case.index = i;
        for (std::size_t d = 0; d < dimensions; ++d)
          sweep_case.parameters.push_back({file.parameters[d].name, columns[d][i]});
        plan.cases_.push_back(std::move(sweep_case));
      }
      break;
    }
  }
  return plan;
}

std::string Plan::describe(const Case& sweep_case) const {
  if (regression_) return "recording=" + sweep_case.recording;
  std::string text;
  for (const Assignment& assignment : sweep_case.parameters) {
    text += (text.empty() ? "" : " ") + assignment.name + "=" + number_text(assignment.value);
  }
  return text.empty() ? std::string{"(base case)"} : text;
}

std::string Plan::json() const {
  std::string text = "{\n  \"name\": " + json_string(name_) +
                     ",\n  \"design\": " + json_string(regression_ ? "regression" : design_name(design_)) +
                     ",\n  \"cases\": " + std::to_string(cases_.size()) + ",\n  \"parameters\": [";
  for (std::size_t i = 0; i < base_.size(); ++i) {
    text += std::string{i ? ", " : ""} + "{\"name\": " + json_string(base_[i].name) +
            ", \"base\": " + json_number(base_[i].value) + "}";
  }
  text += "],\n  \"plan\": [\n";
  for (std::size_t i = 0; i < cases_.size(); ++i) {
    const Case& c = cases_[i];
    text += "    {\"index\": " + std::to_string(c.index);
    if (regression_) {
      text += ", \"recording\": " + json_string(c.recording);
    } else {
      text += ", \"parameters\": {";
      for (std::size_t p = 0; p < c.parameters.size(); ++p) {
        text +=
            std::string{p ? ", " : ""} + json_string(c.parameters[p].name) + ": " + json_number(c.parameters[p].value);
      }
      text += "}";
      if (design_ == Design::one_at_a_time) {
        text += ", \"varied\": " + (c.varied.empty() ? std::string{"null"} : json_string(c.varied)) +
                ", \"percent\": " + json_number(c.percent);
      }
    }
    text += std::string{"}"} + (i + 1 < cases_.size() ? "," : "") + "\n";
  }
  return text + "  ]\n}\n";
}

std::vector<std::size_t> parse_index_list(const std::string& text, std::size_t count) {
  std::set<std::size_t> indices;
  std::size_t position = 0;
  const auto number = [&](std::size_t& at) {
    std::size_t end = at;
    while (end < text.size() && text[end] >= '0' && text[end] <= '9') ++end;
    if (end == at || end - at > 9) {
      throw UsageError("--indices '" + text + "': expected a list like 3,7,10-12 (at character " +
                       std::to_string(at + 1) + ")");
    }
    const std::size_t value = std::stoul(text.substr(at, end - at));
    at = end;
    return value;
  };
  while (position < text.size()) {
    const std::size_t first = number(position);
    std::size_t last = first;
    if (position < text.size() && text[position] == '-') {
      ++position;
      last = number(position);
      if (last < first)
        throw UsageError("--indices '" + text + "': empty range " + std::to_string(first) + "-" + std::to_string(last));
    }
    if (last >= count) {
      throw UsageError("--indices '" + text + "': index " + std::to_string(last) + " is beyond the sweep's " +
                       std::to_string(count) + " cases (0-" + std::to_string(count ? count - 1 : 0) + ")");
    }
    for (std::size_t i = first; i <= last; ++i) indices.insert(i);
    if (position < text.size()) {
      if (text[position] != ',')
        throw UsageError("--indices '" + text + "': expected ',' at character " + std::to_string(position + 1));
      ++position;
    }
  }
  if (indices.empty()) throw UsageError("--indices: empty list");
  return {indices.begin(), indices.end()};
}

}  // namespace hilemu::sweep
