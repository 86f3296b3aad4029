// The catalogue entry `fmvss126`: the FMVSS 126 / UN R140 / GTR 8 ESC test (fmvss126.hpp) as a
// series scenario, with its options, tables and verdict.

#include <cmath>
#include <memory>

#include "emulator/manoeuvres/fmvss126.hpp"
#include "emulator/manoeuvres/linear_handling.hpp"
#include "emulator/manoeuvres/scenario_definitions.hpp"
#include "emulator/manoeuvres/scenario_support.hpp"

namespace hilemu::emulator::manoeuvres::definitions {

using namespace support;

namespace {

std::vector<OptionSpec> join_options(std::initializer_list<std::vector<OptionSpec>> parts) {
  std::vector<OptionSpec> all;
  for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

fmvss126::TestSettings test_settings(const ScenarioContext& context) {
  fmvss126::TestSettings settings;
  settings.road = context.road();
  const double esc = context.option("esc");
  require(esc == 0.0 || esc == 1.0, "esc", "be 0 (no ESC) or 1 (the example ESC stand-in)");
  if (esc == 1.0) settings.stability_control = StabilityControlSettings::from_vehicle(context.parameters());
  settings.gross_vehicle_weight_rating =
      context.is_set("gvwr") ? context.option("gvwr") : context.parameters().total_mass();
  require(settings.gross_vehicle_weight_rating > 0.0 && settings.gross_vehicle_weight_rating <= 100000.0, "gvwr",
          "be within (0, 100000] kg");
  return settings;
}

// The test as a Series: fmvss126::TestSequence runs it, summarise() turns its results into the tables
// and the verdict.
class Fmvss126Series final : public Series {
 public:
  Fmvss126Series(const ScenarioContext& context, bool gvwr_given)
      : parameters_(context.parameters()), sequence_(test_settings(context)), gvwr_given_(gvwr_given) {}
  const SeriesRun* next() override { return sequence_.next(); }
  void finished(const Recording& recording) override { sequence_.finished(recording); }
  const std::string& error() const override { return sequence_.error(); }
  std::size_t runs_finished() const override { return sequence_.runs_finished(); }
  void summarise(Summary& summary) const override;

 private:
  VehicleParameters parameters_;
  fmvss126::TestSequence sequence_;
  bool gvwr_given_;
};

void Fmvss126Series::summarise(Summary& summary) const {
  const fmvss126::TestSettings& settings = sequence_.settings();
  const fmvss126::Procedure& procedure = settings.procedure;
  const fmvss126::TestResult& test = sequence_.result();
  const VehicleParameters& parameters = parameters_;

  const double speed = procedure.speed;
  const double ay = procedure.sis_lateral_acceleration * standard_gravity;
  const UndersteerGradient origin = understeer_gradient(parameters, speed, 0.0, settings.road.friction_coefficient[0]);
  const UndersteerGradient operating =
      understeer_gradient(parameters, speed, ay, settings.road.friction_coefficient[0]);
  summary.add("a", to_degrees(test.a), "deg",
              "S7.6.1: steering-wheel angle of 0.3 g, mean of the six SIS regressions, to 0.1 deg");
  summary.add("a_predicted_linear",
              to_degrees(steady_state_steering_wheel_angle(parameters, origin.total(), speed, ay)), "deg",
              "i_s (L + K v^2) a_y / v^2 with the preset's understeer gradient at the origin (linear_handling.hpp)");
  summary.add("a_predicted_at_0_3_g",
              to_degrees(steady_state_steering_wheel_angle(parameters, operating.total(), speed, ay)), "deg",
              "the same with the tires' secant stiffness and trail at 0.3 g (the linear car equivalent there)");
  const double lag = ramp_lag(parameters, operating, speed);
  summary.add("a_predicted_ramp",
              to_degrees(steady_state_steering_wheel_angle(parameters, operating.total(), speed, ay) +
                         procedure.sis_steering_rate * lag),
              "deg",
              "a_predicted_at_0_3_g + 13.5 deg/s x the ramp lag " + number(lag) +
                  " s of the linear bicycle: what the SIS regression should find");
  summary.add("understeer_gradient_origin", to_degrees(origin.total()), "deg/(m/s^2)",
              "road-wheel based: tires " + number(to_degrees(origin.tires)) + " + steering compliance " +
                  number(to_degrees(origin.compliance)));
  summary.add(
      "understeer_gradient_at_0_3_g", to_degrees(operating.total()), "deg/(m/s^2)",
      "tires " + number(to_degrees(operating.tires)) + " + compliance " + number(to_degrees(operating.compliance)));
  const double required = settings.gross_vehicle_weight_rating > procedure.heavy_gvwr ? procedure.displacement_heavy
                                                                                      : procedure.displacement_light;
  summary.add("gvwr", settings.gross_vehicle_weight_rating, "kg",
              gvwr_given_ ? "--gvwr" : "not given: the preset's total mass is taken as GVWR");
  summary.add("lateral_displacement_required", required, "m", "S5.2.3, at BOS + 1.07 s; S5.2: runs from 5 A");

  SummaryTable sis;
  sis.name = "slowly_increasing_steer";
  sis.columns = {"direction[-]", "a[deg]",      "slope[(m/s^2)/deg]",         "intercept[m/s^2]",
                 "r_squared[-]", "speed[km/h]", "lateral_acceleration_max[g]"};
  for (std::size_t i = 0; i < test.sis.size(); ++i) {
    const auto& run = test.sis[i];
    sis.labels.push_back(test.sis_names[i]);
    sis.rows.push_back({static_cast<double>(run.direction), to_degrees(run.a), run.slope * degree, run.intercept,
                        run.r_squared, run.speed / km_per_h, run.peak_lateral_acceleration / standard_gravity});
  }
  summary.tables.push_back(std::move(sis));
  Check a_check{"slowly_increasing_steer", "a_determination", std::isfinite(test.a), "", {}};
  a_check.values.push_back({"a", to_degrees(test.a), "deg", "S7.6.1: mean of the six SIS regressions"});
  for (std::size_t i = 0; i < test.sis.size(); ++i) {
    a_check.values.push_back({test.sis_names[i] + "_a", to_degrees(test.sis[i].a), "deg", ""});
  }
  if (!a_check.passed) {
    a_check.message = "A was not determined: " + std::to_string(test.sis.size()) +
                      " of 6 slowly-increasing-steer runs" +
                      (sequence_.error().empty() ? std::string{} : ": " + sequence_.error());
  }
  summary.checks.push_back(std::move(a_check));

  SummaryTable swd;
  swd.name = "sine_with_dwell";
  // The last four: the instants the criteria are read at (s from the run's start, NaN when not found),
  // appended for tools/plot, which marks them on each run's figure instead of recomputing them.
  swd.columns = {"series[-]",
                 "direction[-]",
                 "amplitude[deg]",
                 "amplitude[A]",
                 "speed_at_bos[km/h]",
                 "yaw_rate_peak[deg/s]",
                 "yaw_ratio_1000ms[%]",
                 "yaw_ratio_1750ms[%]",
                 "lateral_displacement[m]",
                 "lateral_displacement_path[m]",
                 "displacement_checked[-]",
                 "passed[-]",
                 "zeroing_end[s]",
                 "beginning_of_steer[s]",
                 "completion_of_steer[s]",
                 "yaw_rate_peak_time[s]"};
  std::size_t failed = 0, checked = 0;
  double worst_1000 = -INFINITY, worst_1750 = -INFINITY, least_displacement = INFINITY;
  for (std::size_t i = 0; i < test.swd.size(); ++i) {
    const auto& run = test.swd[i];
    swd.labels.push_back(test.swd_names[i]);
    swd.rows.push_back({static_cast<double>(test.swd_series[i]), run.amplitude >= 0.0 ? 1.0 : -1.0,
                        to_degrees(std::abs(run.amplitude)), run.amplitude_in_a, run.speed_at_beginning / km_per_h,
                        to_degrees(run.yaw_rate_peak), 100.0 * run.yaw_ratio_1000, 100.0 * run.yaw_ratio_1750,
                        run.lateral_displacement, run.path_lateral_displacement, run.displacement_checked ? 1.0 : 0.0,
                        run.passed ? 1.0 : 0.0, run.zeroing_end, run.beginning_of_steer, run.completion_of_steer,
                        run.yaw_rate_peak_time});
    swd.remarks.push_back(run.passed ? (run.reason.empty() ? "pass" : "pass (" + run.reason + ")")
                                     : "FAIL: " + run.reason);
    Check check{"sine_with_dwell", test.swd_names[i], run.passed, run.passed ? run.reason : "FAIL: " + run.reason, {}};
    check.values = {{"amplitude", to_degrees(std::abs(run.amplitude)), "deg", number(run.amplitude_in_a) + " A"},
                    {"yaw_ratio_1000ms", 100.0 * run.yaw_ratio_1000, "%", "S5.2.1: <= 35 %"},
                    {"yaw_ratio_1750ms", 100.0 * run.yaw_ratio_1750, "%", "S5.2.2: <= 20 %"},
                    {"lateral_displacement", run.lateral_displacement, "m",
                     run.displacement_checked ? "S5.2.3: checked from 5 A" : "not checked below 5 A"}};
    summary.checks.push_back(std::move(check));
    if (!run.passed) ++failed;
    worst_1000 = std::max(worst_1000, run.yaw_ratio_1000);
    worst_1750 = std::max(worst_1750, run.yaw_ratio_1750);
    if (run.displacement_checked) {
      ++checked;
      least_displacement = std::min(least_displacement, run.lateral_displacement);
    }
  }
  summary.tables.push_back(std::move(swd));
  summary.add("runs", static_cast<double>(test.swd.size()), "-", "sine-with-dwell runs, both series");
  summary.add("runs_failed", static_cast<double>(failed), "-", "");
  summary.add("yaw_ratio_1000ms_max", 100.0 * worst_1000, "%", "S5.2.1: <= 35 %");
  summary.add("yaw_ratio_1750ms_max", 100.0 * worst_1750, "%", "S5.2.2: <= 20 %");
  summary.add("lateral_displacement_min", checked ? least_displacement : NAN, "m",
              "S5.2.3: smallest over the " + std::to_string(checked) + " runs from 5 A");
  const bool complete = sequence_.complete();
  summary.passed = complete && test.passed;
  const std::string counted =
      std::to_string(test.swd.size() - failed) + " of " + std::to_string(test.swd.size()) +
      " sine-with-dwell runs meet the criteria (A = " + number(to_degrees(test.a)) + " deg, " +
      (settings.stability_control ? "with the example ESC stand-in" : "without the built-in ESC stand-in") + ")";
  summary.verdict = complete ? std::string{test.passed ? "PASS" : "FAIL"} + ": " + counted
                             : "INCOMPLETE: the test stopped after " + std::to_string(sequence_.runs_finished()) +
                                   " runs (" + (sequence_.error().empty() ? "the run ended" : sequence_.error()) +
                                   "); " + counted;
  summary.notes.push_back(
      "FMVSS 126 S7.6/S7.9/S7.11; the simulation's deviations from the track procedure are listed in "
      "docs/manoeuvres.md (fmvss126): ideal sensors at the CG, no cool-down or tire conditioning, the SIS ramp "
      "runs to 135 deg, the SWD coasts from 82 km/h and steers on reaching 80 km/h");
}

std::unique_ptr<Series> make_fmvss126(const ScenarioContext& context) {
  return std::make_unique<Fmvss126Series>(context, context.is_set("gvwr"));
}

}  // namespace

ScenarioDefinition fmvss126() {
  ScenarioDefinition definition{
      "fmvss126",
      "ESC test: slowly increasing steer (A), sine-with-dwell series, yaw-rate and displacement criteria, verdict",
      "FMVSS 126 S5.2, S7.6, S7.9, S7.11; UN R140; GTR 8",
      join_options({{{"esc", "-", 0.0, "1: the example ESC stand-in (stability_control.hpp) acts; 0: none"},
                     {"gvwr", "kg", unset,
                      "gross vehicle weight rating (S5.2.3: > 3500 kg needs 1.52 m, else 1.83 m); "
                      "default: the preset's total mass"}},
                    road_options()}),
      nullptr,
      nullptr};
  definition.make_series = &make_fmvss126;
  return definition;
}

}  // namespace hilemu::emulator::manoeuvres::definitions
