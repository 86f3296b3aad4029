// Speed of the vehicle models: one fixed step (ns/step and real-time factor at 1 kHz), and seed 001's
// 180 s campaign twice: through the real manoeuvre runner (`hilemu scenario campaign_180s`: the PID
// speed driver, the steering profile, the crosswind, the full-rate recording and the metrics, no
// CSV), and as a scripted input profile of the same shape (the model alone with a trivial driver).
//
//   build/release/tests/bench/model_bench                 # all
//   build/release/tests/bench/model_bench --benchmark_filter=Step

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/vehicle.hpp"

namespace {

using namespace hilemu::emulator;

VehicleParameters preset(const std::string& name) {
  return load_vehicle_parameters(std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/" + name + ".toml");
}

constexpr double step_size = 0.001;

// Steady cornering with a gentle weave: keeps every branch of the model busy. `tire`: the preset's tire
// model unless given (volvo_s90 runs both Magic Formulas: seed 002's and MF 6.1 from its .tir file).
void run_steps(benchmark::State& state, const std::string& name, ModelKind kind, bool read_outputs,
               std::optional<TireModelKind> tire = std::nullopt,
               AligningTorqueSource aligning = AligningTorqueSource::trail) {
  VehicleParameters parameters = preset(name);
  if (tire) parameters.tires.model = *tire;
  parameters.tires.aligning_torque = aligning;
  Vehicle vehicle{parameters, step_size, kind};
  vehicle.reset(20.0);
  VehicleInputs inputs;
  inputs.accelerator_pedal = 0.25;
  // Inputs precomputed so that the timed loop measures the model, not std::sin.
  std::vector<double> angles(100000);
  for (std::size_t k = 0; k < angles.size(); ++k) angles[k] = 0.8 * std::sin(0.002 * static_cast<double>(k));
  std::size_t i = 0;
  for (auto _ : state) {
    inputs.steering_wheel_angle = angles[i];
    i = i + 1 == angles.size() ? 0 : i + 1;
    vehicle.step(inputs);
    if (read_outputs) benchmark::DoNotOptimize(vehicle.outputs().yaw_rate);
  }
  benchmark::DoNotOptimize(vehicle.outputs());
  state.counters["ns_per_step"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * step_size, benchmark::Counter::kIsRate);
}

void BM_TwoTrackStep_Dugoff(benchmark::State& state) { run_steps(state, "semar_t", ModelKind::two_track, false); }
void BM_TwoTrackStepAndOutputs_Dugoff(benchmark::State& state) {
  run_steps(state, "semar_t", ModelKind::two_track, true);
}
void BM_TwoTrackStep_Saturating(benchmark::State& state) { run_steps(state, "b_segment", ModelKind::two_track, false); }
void BM_TwoTrackStep_MagicFormula(benchmark::State& state) {
  run_steps(state, "volvo_s90", ModelKind::two_track, false, TireModelKind::magic_formula);
}
void BM_TwoTrackStepAndOutputs_MagicFormula(benchmark::State& state) {
  run_steps(state, "volvo_s90", ModelKind::two_track, true, TireModelKind::magic_formula);
}
void BM_TwoTrackStep_MagicFormula6(benchmark::State& state) {
  run_steps(state, "volvo_s90", ModelKind::two_track, false, TireModelKind::magic_formula_6);
}
void BM_TwoTrackStepAndOutputs_MagicFormula6(benchmark::State& state) {
  run_steps(state, "volvo_s90", ModelKind::two_track, true, TireModelKind::magic_formula_6);
}
// The steering's aligning torque from the .tir file's MF 6.1 moment (tires.aligning_torque = "tir").
void BM_TwoTrackStepAndOutputs_MagicFormula6TirAligning(benchmark::State& state) {
  run_steps(state, "volvo_s90", ModelKind::two_track, true, TireModelKind::magic_formula_6, AligningTorqueSource::tir);
}
void BM_BicycleStep(benchmark::State& state) { run_steps(state, "bicycle_carsim", ModelKind::bicycle, false); }
void BM_BicycleStepAndOutputs(benchmark::State& state) { run_steps(state, "bicycle_carsim", ModelKind::bicycle, true); }

// Seed 001 section 3 phases, open loop in steering, a proportional speed controller for pedal and brake.
struct Profile {
  double target_speed = 0.0;  // m/s
  double wheel_angle = 0.0;   // rad
};

Profile campaign_profile(double t) {
  constexpr double degree = std::numbers::pi / 180.0;
  Profile p;
  if (t < 15.0)
    p.target_speed = 5.0 + 35.0 * t / 15.0;  // straight-line acceleration
  else if (t < 20.0)
    p.target_speed = 40.0 - 30.0 * (t - 15.0) / 5.0;  // braking to 10 m/s
  else if (t < 30.0)
    p.target_speed = 10.0;  // straight (crosswind phase)
  else if (t < 90.0) {      // steady-state cornering
    p.target_speed = 10.0 + 12.0 * (t - 30.0) / 60.0;
    p.wheel_angle = 40.0 * degree;
  } else if (t < 110.0) {  // tight turn, ramp in 2 s
    p.target_speed = 8.0;
    p.wheel_angle = std::min(1.0, (t - 90.0) / 2.0) * 300.0 * degree;
  } else if (t < 120.0) {  // braking in the curve
    p.target_speed = std::max(3.0, 8.0 - 4.9 * (t - 110.0));
    p.wheel_angle = 300.0 * degree;
  } else if (t < 130.0) {  // accelerating in the curve
    p.target_speed = 3.0 + 1.2 * (t - 120.0);
    p.wheel_angle = 100.0 * degree;
  } else {  // quasi-static sweep
    p.target_speed = 20.0;
    p.wheel_angle = (300.0 - 1500.0 * (t - 130.0) / 50.0) * degree * 0.1;
  }
  return p;
}

void BM_Campaign180s(benchmark::State& state, const std::string& name, ModelKind kind) {
  const VehicleParameters parameters = preset(name);
  const long long steps = static_cast<long long>(180.0 / step_size);
  for (auto _ : state) {
    Vehicle vehicle{parameters, step_size, kind};
    vehicle.reset(5.0);
    VehicleInputs inputs;
    for (long long i = 0; i < steps; ++i) {
      const Profile p = campaign_profile(static_cast<double>(i) * step_size);
      const double error = p.target_speed - vehicle.outputs().vehicle_speed;
      inputs.accelerator_pedal = std::clamp(0.1 + 0.8 * error, 0.0, 1.0);
      inputs.master_cylinder_pressure = std::clamp(-20e5 * error, 0.0, 60e5);
      inputs.steering_wheel_angle = p.wheel_angle;
      vehicle.step(inputs);
    }
    benchmark::DoNotOptimize(vehicle.outputs());
  }
  state.counters["ns_per_step"] = benchmark::Counter(static_cast<double>(state.iterations() * steps),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 180.0, benchmark::Counter::kIsRate);
}

// The real campaign: hilemu scenario campaign_180s without the CSV writer.
void BM_CampaignRunner180s(benchmark::State& state, const std::string& name, ModelKind kind) {
  const VehicleParameters parameters = preset(name);
  const manoeuvres::ScenarioDefinition* campaign = manoeuvres::find_scenario("campaign_180s");
  manoeuvres::RunSettings settings;
  settings.model = kind;
  long long steps = 0;
  for (auto _ : state) {
    const manoeuvres::ScenarioResult result = manoeuvres::run_scenario(*campaign, parameters, settings, {});
    steps = static_cast<long long>(result.recording.size()) - 1;
    benchmark::DoNotOptimize(result.summary.metrics.data());
  }
  state.counters["ns_per_step"] = benchmark::Counter(static_cast<double>(state.iterations() * steps),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations() * steps) * step_size, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_TwoTrackStep_Dugoff);
BENCHMARK(BM_TwoTrackStepAndOutputs_Dugoff);
BENCHMARK(BM_TwoTrackStep_Saturating);
BENCHMARK(BM_TwoTrackStep_MagicFormula);
BENCHMARK(BM_TwoTrackStepAndOutputs_MagicFormula);
BENCHMARK(BM_TwoTrackStep_MagicFormula6);
BENCHMARK(BM_TwoTrackStepAndOutputs_MagicFormula6);
BENCHMARK(BM_TwoTrackStepAndOutputs_MagicFormula6TirAligning);
BENCHMARK(BM_BicycleStep);
BENCHMARK(BM_BicycleStepAndOutputs);
BENCHMARK_CAPTURE(BM_Campaign180s, semar_t_two_track, std::string{"semar_t"}, ModelKind::two_track)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Campaign180s, b_segment_two_track, std::string{"b_segment"}, ModelKind::two_track)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Campaign180s, b_segment_bicycle, std::string{"b_segment"}, ModelKind::bicycle)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CampaignRunner180s, semar_t_two_track, std::string{"semar_t"}, ModelKind::two_track)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CampaignRunner180s, b_segment_two_track, std::string{"b_segment"}, ModelKind::two_track)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CampaignRunner180s, volvo_s90_two_track, std::string{"volvo_s90"}, ModelKind::two_track)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CampaignRunner180s, b_segment_bicycle, std::string{"b_segment"}, ModelKind::bicycle)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
