#include "sweep/case_runner.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/name_suggestion.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/manoeuvres/speed_controller.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/road_loader.hpp"
#include "hil/data_directories.hpp"
#include "hil/replay/replay_run.hpp"
#include "sweep/number_text.hpp"
#include "sweep/vehicle_override.hpp"

namespace hilemu::sweep {

namespace manoeuvres = emulator::manoeuvres;

const char* status_name(CaseStatus status) {
  switch (status) {
    case CaseStatus::ok:
      return "ok";
    case CaseStatus::failed:
      return "failed";
    case CaseStatus::error:
      break;
  }
  return "error";
}

int exit_status_of(CaseStatus status) { return status == CaseStatus::ok ? 0 : status == CaseStatus::failed ? 1 : 2; }

std::filesystem::path case_directory(const std::filesystem::path& out, std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu", index);
  return out / "cases" / name;
}

std::filesystem::path result_file(const std::filesystem::path& out, std::size_t index) {
  return case_directory(out, index) / "result.json";
}

namespace {

struct MetricValue {
  std::string name;
  double value = 0.0;
  std::string unit;
};

struct Draft {
  CaseStatus status = CaseStatus::ok;
  std::vector<MetricValue> metrics;
  std::string verdict;
  std::string message;
  std::string difference;
  std::string log;
};

bool is_path(const std::string& name) {
  return name.find('/') != std::string::npos || (name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0);
}

void run_scenario_case(const SweepFile& file, const Case& sweep_case, Draft& draft) {
  const BaseCase& base = file.base;
  const manoeuvres::ScenarioDefinition* definition = manoeuvres::find_scenario(base.scenario);
  VehiclePreset preset{vehicle_preset_file(file)};
  manoeuvres::OptionValues given = base.options;
  for (const Assignment& assignment : sweep_case.parameters) {
    if (assignment.name.rfind("options.", 0) == 0) {
      given[assignment.name.substr(8)] = assignment.value;
    } else {
      preset.set(assignment.name, assignment.value);
    }
  }
  emulator::VehicleParameters parameters =
      preset.parameters(preset.file().filename().string() + " with sweep case " + std::to_string(sweep_case.index));
  if (base.tire == "dugoff") parameters.tires.model = emulator::TireModelKind::dugoff;
  if (base.tire == "magic_formula") parameters.tires.model = emulator::TireModelKind::magic_formula;
  if (base.tire == "saturating") parameters.tires.model = emulator::TireModelKind::saturating;
  if (!base.tire.empty()) emulator::validate_vehicle_parameters(parameters);

  manoeuvres::RunSettings settings;
  settings.step_size = base.step;
  if (base.model == "two_track") settings.model = emulator::ModelKind::two_track;
  if (base.model == "bicycle") settings.model = emulator::ModelKind::bicycle;
  settings.speed_controller = base.driver == "seed002" ? manoeuvres::SpeedControllerSettings::seed002()
                                                       : manoeuvres::SpeedControllerSettings::seed001();
  if (!base.road.empty()) {
    const std::filesystem::path road =
        emulator::find_road(is_path(base.road) ? file.resolve(base.road).string() : base.road, hil::road_directories());
    settings.road = emulator::load_road(road).road;
  }
  const manoeuvres::ScenarioResult result = manoeuvres::run_scenario(*definition, parameters, settings, given);
  for (const std::string& note : result.summary.notes) draft.log += "note: " + note + "\n";

  if (base.metrics.empty()) {
    for (const manoeuvres::Metric& metric : result.summary.metrics) {
      draft.metrics.push_back({metric.name, metric.value, metric.unit});
    }
  } else {
    std::vector<std::string> names;
    for (const auto& metric : result.summary.metrics) names.push_back(metric.name);
    for (const auto& metric : result.summary.peaks) names.push_back(metric.name);
    for (const std::string& name : base.metrics) {
      const manoeuvres::Metric* metric = result.summary.find(name);
      if (metric == nullptr) {
        const std::vector<std::string> best = common::closest_names(name, names, 1);
        throw SweepError("base.metrics: scenario " + definition->name + " reports no metric '" + name + "'" +
                         (best.empty() ? std::string{} : "; did you mean '" + best.front() + "'?"));
      }
      draft.metrics.push_back({metric->name, metric->value, metric->unit});
    }
  }
  draft.verdict = result.summary.verdict;
  if (result.summary.passed.has_value() && !*result.summary.passed) draft.status = CaseStatus::failed;
}

void replace_all(std::string& text, const std::string& from, const std::string& to) {
  if (from.empty()) return;
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

void run_replay_case(const SweepFile& file, const Case& sweep_case, Draft& draft) {
  hil::ReplayRequest request;
  request.source = file.resolve(sweep_case.recording).string();
  request.check = true;
  request.quiet = true;
  hil::ReplayOutcome outcome;
  try {
    outcome = hil::run_replay_request(request);
  } catch (const Error& error) {
    std::string message = error.what();
    replace_all(message, request.source, sweep_case.recording);
    throw SweepError(message);
  }
  for (const std::string& warning : outcome.warnings) draft.log += warning + "\n";
  draft.log += outcome.summary.render_text();
  // The report names the recording as the plan does, not where this machine keeps it.
  draft.difference = outcome.difference;
  replace_all(draft.difference, request.source, sweep_case.recording);
  for (const hil::SummarySection& section : outcome.summary.sections()) {
    if (section.key() != "check") continue;
    for (const hil::SummaryField& field : section.fields()) {
      if (const auto* count = std::get_if<std::uint64_t>(&field.value)) {
        draft.metrics.push_back({field.key, static_cast<double>(*count), "frames"});
      }
      if (const auto* text = std::get_if<std::string>(&field.value); text && field.style == hil::FieldStyle::verdict) {
        draft.verdict = *text;
      }
    }
  }
  if (outcome.exit_status == 1) draft.status = CaseStatus::failed;
  if (outcome.exit_status > 1) draft.status = CaseStatus::error;
}

std::string result_json(const Plan& plan, const Case& sweep_case, const Draft& draft) {
  std::string text = "{\n  \"index\": " + std::to_string(sweep_case.index) +
                     ",\n  \"status\": " + json_string(status_name(draft.status)) + ",\n";
  if (plan.regression()) {
    text += "  \"recording\": " + json_string(sweep_case.recording) + ",\n";
  } else {
    text += "  \"parameters\": {";
    for (std::size_t i = 0; i < sweep_case.parameters.size(); ++i) {
      text += std::string{i ? ", " : ""} + json_string(sweep_case.parameters[i].name) + ": " +
              json_number(sweep_case.parameters[i].value);
    }
    text += "},\n";
    if (plan.design() == Design::one_at_a_time) {
      text += "  \"varied\": " + (sweep_case.varied.empty() ? std::string{"null"} : json_string(sweep_case.varied)) +
              ",\n  \"percent\": " + json_number(sweep_case.percent) + ",\n";
    }
  }
  text += "  \"metrics\": [";
  for (std::size_t i = 0; i < draft.metrics.size(); ++i) {
    const MetricValue& metric = draft.metrics[i];
    text += std::string{i ? "," : ""} + "\n    {\"name\": " + json_string(metric.name) +
            ", \"value\": " + json_number(metric.value) + ", \"unit\": " + json_string(metric.unit) + "}";
  }
  text += draft.metrics.empty() ? "],\n" : "\n  ],\n";
  text += "  \"verdict\": " + json_string(draft.verdict) + ",\n";
  text += "  \"difference\": " + json_string(draft.difference) + ",\n";
  text += "  \"message\": " + json_string(draft.message) + "\n}\n";
  return text;
}

std::string read_whole(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

// Writes `text` to `target` by a temporary name in the same folder and a rename.
void write_atomically(const std::filesystem::path& target, const std::string& text) {
  const std::filesystem::path temporary =
      target.parent_path() / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
    stream << text;
    if (!stream.flush()) throw SweepError(temporary.string() + ": error: cannot write");
  }
  std::error_code error;
  std::filesystem::rename(temporary, target, error);
  if (error) throw SweepError(target.string() + ": error: cannot write: " + error.message());
}

// Puts `text` at `target` unless it is there already; refuses a different one. link() is the
// atomic "create if absent": of many cases starting together, one writes and the others compare.
void write_once(const std::filesystem::path& target, const std::string& text, const std::string& what) {
  if (!std::filesystem::exists(target)) {
    const std::filesystem::path temporary =
        target.parent_path() / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
    {
      std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
      stream << text;
      if (!stream.flush()) throw SweepError(temporary.string() + ": error: cannot write");
    }
    const int linked = ::link(temporary.c_str(), target.c_str());
    const int link_error = errno;
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    if (linked != 0 && link_error != EEXIST) {
      throw SweepError(target.string() + ": error: cannot write: " + std::strerror(link_error));
    }
  }
  if (read_whole(target) != text) {
    throw SweepError(target.string() + ": error: this directory holds the results of another sweep (" + what +
                     " differs); give another --out, or remove the directory");
  }
}

}  // namespace

CaseOutcome run_case(const SweepFile& file, const Plan& plan, std::size_t index) {
  const Case& sweep_case = plan.at(index);
  Draft draft;
  draft.log = "hilemu sweep case " + std::to_string(index) + " of " + std::to_string(plan.size()) + " (" + plan.name() +
              "): " + plan.describe(sweep_case) + "\n";
  try {
    if (plan.regression()) {
      run_replay_case(file, sweep_case, draft);
    } else {
      run_scenario_case(file, sweep_case, draft);
    }
  } catch (const std::exception& error) {
    draft.status = CaseStatus::error;
    draft.metrics.clear();
    draft.message = error.what();
  }
  if (!draft.difference.empty()) draft.log += draft.difference;
  if (!draft.verdict.empty()) draft.log += "verdict: " + draft.verdict + "\n";
  if (!draft.message.empty()) draft.log += "error: " + draft.message + "\n";
  draft.log += std::string{"status: "} + status_name(draft.status) + "\n";
  return {draft.status, result_json(plan, sweep_case, draft), draft.log};
}

void prepare_directory(const SweepFile& file, const Plan& plan, const std::filesystem::path& out) {
  std::error_code error;
  std::filesystem::create_directories(out / "cases", error);
  if (error) throw SweepError(out.string() + ": error: cannot create the sweep directory: " + error.message());
  write_once(out / "sweep.toml", file.text, "sweep.toml");
  write_once(out / "plan.json", plan.json(), "its plan.json: the sweep file, a preset or the recordings changed");
}

void write_case(const std::filesystem::path& out, std::size_t index, const CaseOutcome& outcome) {
  const std::filesystem::path folder = case_directory(out, index);
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) throw SweepError(folder.string() + ": error: cannot create: " + error.message());
  write_atomically(folder / "log.txt", outcome.log);
  write_atomically(folder / "result.json", outcome.result_json);
}

}  // namespace hilemu::sweep
