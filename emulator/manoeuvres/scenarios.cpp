#include "emulator/manoeuvres/scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"
#include "emulator/manoeuvres/steering_calibration.hpp"

namespace hilemu::emulator::manoeuvres {

namespace support {

std::vector<OptionSpec> road_options(double default_friction) {
  return {{"mu", "-", default_friction, "peak tire-road friction coefficient of all wheels"},
          {"mu-right", "-", unset, "friction of the right-hand wheels (split mu); default: same as --mu"}};
}

std::vector<OptionSpec> gradient_window_options(double minimum, double maximum) {
  return {{"ay-min", "m/s^2", minimum, "lower |lateral acceleration| of the gradient fits"},
          {"ay-max", "m/s^2", maximum, "upper |lateral acceleration| of the gradient fits (linear range)"}};
}

GradientWindow gradient_window(const ScenarioContext& context) {
  GradientWindow window;
  window.minimum_lateral_acceleration = context.option("ay-min");
  window.maximum_lateral_acceleration = context.option("ay-max");
  require(window.minimum_lateral_acceleration >= 0.0, "ay-min", "be >= 0");
  require(window.maximum_lateral_acceleration > window.minimum_lateral_acceleration, "ay-max", "exceed --ay-min");
  return window;
}

void require(bool condition, std::string_view option, std::string_view what) {
  if (!condition) throw ScenarioError("--" + std::string{option} + ": must " + std::string{what});
}

Phase cruise(std::string name, double speed, double duration) {
  Phase phase;
  phase.name = std::move(name);
  phase.duration = duration;
  phase.longitudinal = SpeedTracking{Profile::constant(speed)};
  phase.steering = SteeringProfile{Profile::constant(0.0)};
  return phase;
}

SampleRange phase_range(const Recording& recording, std::string_view phase) {
  for (const PhaseSpan& span : recording.phases) {
    if (span.name == phase) return {span.first, std::min(span.last + 1, recording.size())};
  }
  return {0, 0};
}

SampleRange time_range(const Recording& recording, double start, double end) {
  const auto first = std::lower_bound(recording.time.begin(), recording.time.end(), start - 1e-9);
  const auto last = std::lower_bound(recording.time.begin(), recording.time.end(), end - 1e-9);
  return {static_cast<std::size_t>(first - recording.time.begin()),
          static_cast<std::size_t>(last - recording.time.begin())};
}

SampleRange tail(const Recording& recording, SampleRange range, double seconds) {
  const auto count = static_cast<std::size_t>(std::llround(seconds / recording.step_size));
  range.last = std::min(range.last, recording.size());
  range.first = range.last > range.first + count ? range.last - count : range.first;
  return range;
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

void add_steady_state_gradients(const ScenarioContext& context, const Recording& recording, SampleRange range,
                                Summary& summary, const std::string& prefix) {
  const VehicleParameters& parameters = context.parameters();
  const GradientWindow window = gradient_window(context);
  const double wheelbase = parameters.wheelbase();
  const double ratio = parameters.steering.ratio;
  std::vector<double> steer(recording.size());
  for (std::size_t i = 0; i < recording.size(); ++i) steer[i] = recording.steering_wheel_angle[i] / ratio;
  const SteadyStateSignals vehicle{recording.speed, recording.lateral_acceleration,
                                   recording.longitudinal_acceleration};
  const LinearFit standard = understeer_fit(steer, recording.yaw_rate, vehicle, wheelbase, range, window);
  const LinearFit road =
      understeer_fit(recording.road_wheel_angle, recording.yaw_rate, vehicle, wheelbase, range, window);
  const LinearFit steering_gradient = lateral_gradient_fit(recording.steering_wheel_angle, vehicle, range, window);
  const LinearFit roll = lateral_gradient_fit(recording.roll_angle, vehicle, range, window);
  const LinearFit sideslip = lateral_gradient_fit(recording.sideslip_angle, vehicle, range, window);
  const std::string p = prefix;
  summary.add(p + "understeer_gradient", to_degrees(standard.slope), "deg/(m/s^2)",
              "ISO 4138: slope of (steering-wheel angle / steering ratio - L*r/v) against ay");
  summary.add(p + "understeer_gradient_road_wheel", to_degrees(road.slope), "deg/(m/s^2)",
              "the same with the mean front road-wheel angle (without steering compliance)");
  summary.add(p + "understeer_fit_r_squared", standard.r_squared, "-", "");
  summary.add(p + "understeer_fit_samples", static_cast<double>(standard.samples), "-",
              "samples with |ay| in [" + number(window.minimum_lateral_acceleration) + ", " +
                  number(window.maximum_lateral_acceleration) +
                  "] m/s^2 and |ax| <= " + number(window.maximum_longitudinal_acceleration) + " m/s^2");
  summary.add(p + "steering_wheel_angle_gradient", to_degrees(steering_gradient.slope), "deg/(m/s^2)",
              "slope of the steering-wheel angle against ay");
  summary.add(p + "characteristic_speed", characteristic_speed(standard.slope, wheelbase), "m/s",
              "sqrt(L/K) from the understeer gradient (NaN when not understeering)");
  summary.add(p + "critical_speed", critical_speed(standard.slope, wheelbase), "m/s",
              "sqrt(-L/K) (NaN when not oversteering)");
  summary.add(p + "roll_gradient", to_degrees(roll.slope), "deg/(m/s^2)", "slope of the roll angle against ay");
  summary.add(p + "sideslip_gradient", to_degrees(sideslip.slope), "deg/(m/s^2)",
              "slope of the sideslip angle at the CG against ay");
  // The slopes at the origin (|ay| <= 1 m/s^2): where a saturating tire is still nearly linear.
  GradientWindow origin = window;
  origin.minimum_lateral_acceleration = 0.1;
  origin.maximum_lateral_acceleration = 1.0;
  const LinearFit origin_standard = understeer_fit(steer, recording.yaw_rate, vehicle, wheelbase, range, origin);
  const LinearFit origin_roll = lateral_gradient_fit(recording.roll_angle, vehicle, range, origin);
  summary.add(
      p + "understeer_gradient_at_origin", to_degrees(origin_standard.slope), "deg/(m/s^2)",
      "as understeer_gradient, over 0.1 <= |ay| <= 1 m/s^2 (" + std::to_string(origin_standard.samples) + " samples)");
  summary.add(p + "characteristic_speed_at_origin", characteristic_speed(origin_standard.slope, wheelbase), "m/s",
              "sqrt(L/K) from understeer_gradient_at_origin");
  summary.add(p + "roll_gradient_at_origin", to_degrees(origin_roll.slope), "deg/(m/s^2)",
              "as roll_gradient, over 0.1 <= |ay| <= 1 m/s^2");
}

double calibrated_steering(const ScenarioContext& context, double speed, double target, Manoeuvre& manoeuvre) {
  const SteeringCalibration calibration =
      steering_for_lateral_acceleration(context.parameters(), context.settings(), context.road(), speed, target);
  manoeuvre.notes.push_back("steering-wheel angle " + number(to_degrees(calibration.steering_wheel_angle)) +
                            " deg found for a steady-state lateral acceleration of " + number(target) + " m/s^2 at " +
                            number(speed / km_per_h) + " km/h (reached " + number(calibration.lateral_acceleration) +
                            " m/s^2 in " + std::to_string(calibration.runs) + " runs" +
                            (calibration.converged ? ")" : "; the target is out of reach)"));
  return calibration.steering_wheel_angle;
}

}  // namespace support

double ScenarioContext::option(std::string_view name) const {
  const auto found = options_.find(name);
  if (found == options_.end()) throw std::logic_error("scenario option --" + std::string{name} + " is not declared");
  return found->second;
}

bool ScenarioContext::is_set(std::string_view name) const { return !std::isnan(option(name)); }

RoadConditions ScenarioContext::road() const {
  RoadConditions road;
  const double left = option("mu");
  const double right = is_set("mu-right") ? option("mu-right") : left;
  support::require(left >= 0.0 && left <= 3.0, "mu", "be within [0, 3]");
  support::require(right >= 0.0 && right <= 3.0, "mu-right", "be within [0, 3]");
  road.friction_coefficient = {left, right, left, right};
  return road;
}

std::span<const ScenarioDefinition> scenario_catalogue() {
  static const std::vector<ScenarioDefinition> catalogue = [] {
    std::vector<ScenarioDefinition> all{
        definitions::step_steer(),
        definitions::seed000_step_steer(),
        definitions::sine_sweep(),
        definitions::double_lane_change(),
        definitions::slalom(),
        definitions::steady_state_circular(),
        definitions::constant_steer_ramp(),
        definitions::sudden_braking(),
        definitions::sudden_acceleration(),
        definitions::acceleration_0_100(),
        definitions::braking_100_0(),
        definitions::campaign_180s(),
        definitions::fmvss126(),
        definitions::split_mu_braking(),
        definitions::mu_jump_braking(),
        definitions::braking_in_turn(),
    };
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return all;
  }();
  return catalogue;
}

const ScenarioDefinition* find_scenario(std::string_view name) {
  for (const ScenarioDefinition& definition : scenario_catalogue()) {
    if (definition.name == name) return &definition;
  }
  return nullptr;
}

std::vector<Metric> standard_peaks(const Recording& recording) {
  using support::to_degrees;
  const SampleRange all{0, recording.size()};
  const auto series = peak_series(recording);
  // Over every step of the run: the samples kept and the extremes of those a long run left out.
  const auto highest = [&](std::size_t index) {
    return std::max(maximum(recording.time, *series[index], all).value, recording.unkept_maximum[index]);
  };
  const auto lowest = [&](std::size_t index) {
    return std::min(minimum(recording.time, *series[index], all).value, recording.unkept_minimum[index]);
  };
  std::vector<Metric> peaks;
  auto add_extremes = [&](const std::string& name, std::size_t index, double scale, const std::string& unit) {
    peaks.push_back({name + "_max", highest(index) * scale, unit, ""});
    peaks.push_back({name + "_min", lowest(index) * scale, unit, ""});
  };
  add_extremes("lateral_acceleration", peak_lateral_acceleration, 1.0, "m/s^2");
  add_extremes("longitudinal_acceleration", peak_longitudinal_acceleration, 1.0, "m/s^2");
  add_extremes("yaw_rate", peak_yaw_rate, 1.0 / support::degree, "deg/s");
  add_extremes("roll_angle", peak_roll_angle, 1.0 / support::degree, "deg");
  add_extremes("pitch_rate", peak_pitch_rate, 1.0 / support::degree, "deg/s");
  add_extremes("sideslip_angle", peak_sideslip_angle, 1.0 / support::degree, "deg");
  add_extremes("steering_wheel_angle", peak_steering_wheel_angle, 1.0 / support::degree, "deg");
  add_extremes("speed", peak_speed, 3.6, "km/h");
  double lowest_load = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < wheel::count; ++i) lowest_load = std::min(lowest_load, lowest(peak_vertical_force + i));
  peaks.push_back({"tire_vertical_force_min", lowest_load, "N", "lowest load of any tire (0 = a wheel lifted)"});
  auto axle_extremes = [&](const std::string& name, std::size_t left, std::size_t right) {
    peaks.push_back(
        {name + "_max", std::max(highest(peak_slip_ratio + left), highest(peak_slip_ratio + right)), "-", ""});
    peaks.push_back(
        {name + "_min", std::min(lowest(peak_slip_ratio + left), lowest(peak_slip_ratio + right)), "-", ""});
  };
  axle_extremes("slip_ratio_front", wheel::front_left, wheel::front_right);
  axle_extremes("slip_ratio_rear", wheel::rear_left, wheel::rear_right);
  return peaks;
}

OptionValues scenario_options(const ScenarioDefinition& definition, const OptionValues& given) {
  OptionValues options;
  for (const OptionSpec& spec : definition.options) options[spec.name] = spec.default_value;
  for (const auto& [name, value] : given) {
    const auto found = options.find(name);
    if (found == options.end()) {
      std::string accepted;
      for (const OptionSpec& spec : definition.options) accepted += " --" + spec.name;
      throw ScenarioError("scenario " + definition.name + " has no option --" + name + " (its options:" + accepted +
                          ")");
    }
    if (!std::isfinite(value)) throw ScenarioError("--" + name + ": not a finite number");
    found->second = value;
  }
  return options;
}

namespace {

// A scenario of one run: built when the series is made (bad options fail then), analysed when it finishes.
class SingleRunSeries final : public Series {
 public:
  SingleRunSeries(const ScenarioDefinition& definition, const VehicleParameters& parameters,
                  const RunSettings& settings, OptionValues options)
      : definition_(definition), parameters_(parameters), settings_(settings), options_(std::move(options)) {
    run_.name = definition.name;
    run_.manoeuvre = definition.build(context());
  }
  const SeriesRun* next() override {
    if (begun_) return nullptr;
    begun_ = true;
    return &run_;
  }
  void finished(const Recording& recording) override {
    summary_ = Summary{};
    summary_.notes = run_.manoeuvre.notes;
    definition_.analyse(context(), run_.manoeuvre, recording, summary_);
    summary_.peaks = standard_peaks(recording);
    finished_ = true;
  }
  const std::string& error() const override { return error_; }
  void summarise(Summary& summary) const override {
    if (finished_) summary = summary_;
  }
  std::size_t runs_finished() const override { return finished_ ? 1 : 0; }

 private:
  ScenarioContext context() const { return ScenarioContext{parameters_, settings_, options_}; }
  const ScenarioDefinition& definition_;
  VehicleParameters parameters_;
  RunSettings settings_;
  OptionValues options_;
  SeriesRun run_;
  Summary summary_;
  std::string error_;
  bool begun_ = false;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<Series> make_series(const ScenarioDefinition& definition, const VehicleParameters& parameters,
                                    const RunSettings& settings, const OptionValues& options) {
  if (definition.make_series) return definition.make_series(ScenarioContext{parameters, settings, options});
  return std::make_unique<SingleRunSeries>(definition, parameters, settings, options);
}

ScenarioResult run_scenario(const ScenarioDefinition& definition, const VehicleParameters& parameters,
                            const RunSettings& settings, const OptionValues& given, RunObserver* observer,
                            SeriesObserver* series_observer) {
  ScenarioResult result;
  result.options = scenario_options(definition, given);
  const std::unique_ptr<Series> series = make_series(definition, parameters, settings, result.options);
  while (const SeriesRun* run = series->next()) {
    RunObserver* run_observer = series_observer ? series_observer->begin_run(run->name) : observer;
    result.recording = run_manoeuvre(run->manoeuvre, parameters, settings, run_observer);
    if (series_observer) series_observer->end_run();
    result.manoeuvre = run->manoeuvre;
    ++result.runs;
    result.samples += result.recording.size();
    if (!result.recording.time.empty()) result.simulated_time += result.recording.time.back();
    series->finished(result.recording);
  }
  if (!series->error().empty()) throw ScenarioError(series->error());
  series->summarise(result.summary);
  return result;
}

}  // namespace hilemu::emulator::manoeuvres
