#pragma once
// The catalogue of named offline scenarios (`hilemu scenario NAME`): seed 000's five validation
// manoeuvres, ISO 7401 step steer and sine sweep, ISO 4138 steady-state circular driving, ISO 3888-1
// double lane change, seed 002's 0-100 km/h and 100-0 km/h runs, seed 001's 180 s campaign, the
// FMVSS 126 / UN R140 ESC test (a series of runs with a verdict). Each
// definition declares its numeric options (name, unit, default), builds a Manoeuvre from them and
// turns the Recording into a Summary of the metrics that scenario exists to measure.

#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.hpp"
#include "emulator/manoeuvres/manoeuvre.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/series.hpp"
#include "emulator/manoeuvres/summary.hpp"

namespace hilemu::emulator::manoeuvres {

// Bad scenario input (unknown option, impossible value); the message names the option. Exit status 2.
class ScenarioError : public Error {
 public:
  using Error::Error;
};

struct OptionSpec {
  std::string name;            // as on the command line without "--", e.g. "lateral-acceleration"
  std::string unit;            // unit the user gives it in, e.g. "km/h", "deg", "m/s^2"
  double default_value = 0.0;  // NaN: "not set" (the help says what happens then)
  std::string help;
};

using OptionValues = std::map<std::string, double, std::less<>>;

class ScenarioContext {
 public:
  ScenarioContext(const VehicleParameters& parameters, const RunSettings& settings, OptionValues options)
      : parameters_(parameters), settings_(settings), options_(std::move(options)) {}
  const VehicleParameters& parameters() const { return parameters_; }
  const RunSettings& settings() const { return settings_; }
  const OptionValues& options() const { return options_; }
  // Value of a declared option (default or given). Throws std::logic_error for an undeclared name.
  double option(std::string_view name) const;
  bool is_set(std::string_view name) const;  // not NaN
  // Road friction from --mu and --mu-right (split mu when they differ).
  RoadConditions road() const;

 private:
  const VehicleParameters& parameters_;
  const RunSettings& settings_;
  OptionValues options_;
};

struct ScenarioDefinition {
  std::string name;
  std::string title;      // one line for `--list`
  std::string reference;  // seed section / standard it reproduces
  std::vector<OptionSpec> options;
  // One run: the manoeuvre, and its metrics from the run's recording.
  Manoeuvre (*build)(const ScenarioContext& context);
  void (*analyse)(const ScenarioContext& context, const Manoeuvre& manoeuvre, const Recording& recording,
                  Summary& summary);
  // A series of runs (FMVSS 126), instead of build and analyse: it may throw ScenarioError for bad options.
  std::unique_ptr<Series> (*make_series)(const ScenarioContext& context) = nullptr;
};

std::span<const ScenarioDefinition> scenario_catalogue();
const ScenarioDefinition* find_scenario(std::string_view name);

struct ScenarioResult {
  OptionValues options;         // every option of the scenario with the value used
  Manoeuvre manoeuvre;          // of the last run
  Recording recording;          // of the last run
  std::size_t runs = 0;         // runs of the series (1 for a single-run scenario)
  double simulated_time = 0.0;  // s, over every run
  std::size_t samples = 0;      // recorded samples, over every run
  Summary summary;
};

// Checks `given` against the definition (unknown names, non-finite values -> ScenarioError) and
// fills in the defaults: every option of the scenario with the value to use.
OptionValues scenario_options(const ScenarioDefinition& definition, const OptionValues& given);

// The scenario as a Series (series.hpp): the definition's own, or a series of one run (build, then
// analyse and the standard peaks when it finishes). `options` as scenario_options returns them. Throws
// ScenarioError for an impossible option value.
std::unique_ptr<Series> make_series(const ScenarioDefinition& definition, const VehicleParameters& parameters,
                                    const RunSettings& settings, const OptionValues& options);

// Checks `given` against the definition (unknown names, non-finite values -> ScenarioError), fills in
// defaults, builds, runs and analyses: every run of its series (make_series) from a reset vehicle. The observer sees
// every sample (e.g. a CSV writer); a series reports its runs to `series_observer` instead.
ScenarioResult run_scenario(const ScenarioDefinition& definition, const VehicleParameters& parameters,
                            const RunSettings& settings, const OptionValues& given, RunObserver* observer = nullptr,
                            SeriesObserver* series_observer = nullptr);

// Peaks every run reports (lateral and longitudinal acceleration, yaw rate, roll, pitch rate, sideslip,
// steering, speed, lowest tire load, slip ratios), over the whole recording.
std::vector<Metric> standard_peaks(const Recording& recording);

}  // namespace hilemu::emulator::manoeuvres
