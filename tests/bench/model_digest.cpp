// A digest of long offline runs of the two-track model, to check that a change meant as a pure
// restructuring or speed-up leaves the numerics bit-identical: prints one line per preset with a
// 64-bit FNV-1a hash of every step's state vector and, separately, of every step's outputs table.
// Run it before and after a change and compare (docs/model.md "Speed").
//
//   build/release/tests/bench/model_digest

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "emulator/parameter_loader.hpp"
#include "emulator/portable_math.hpp"
#include "emulator/two_track_model.hpp"
#include "emulator/vehicle.hpp"

namespace {

using namespace hilemu::emulator;

struct Fnv1a {
  std::uint64_t value = 14695981039346656037ull;
  void add(double x) {
    unsigned char bytes[sizeof x];
    std::memcpy(bytes, &x, sizeof x);
    for (unsigned char b : bytes) value = (value ^ b) * 1099511628211ull;
  }
};

// Launch, cornering with a weave, braking to rest in a curve, a stand, reversing: every branch.
VehicleInputs inputs_at(double t, double speed) {
  VehicleInputs inputs;
  const double target = t < 20.0 ? 30.0 : t < 40.0 ? 15.0 : t < 50.0 ? 0.0 : t < 55.0 ? 0.0 : -3.0;
  const double error = target - speed;
  inputs.accelerator_pedal = std::clamp(0.1 + 0.8 * std::abs(error), 0.0, 1.0) * (std::abs(target) > 0.0);
  inputs.master_cylinder_pressure = std::clamp(-20e5 * error * (target >= 0.0 ? 1.0 : -1.0), 0.0, 80e5);
  if (target == 0.0) inputs.master_cylinder_pressure = 30e5;
  inputs.direction = target < 0.0 ? DirectionRequest::reverse : DirectionRequest::drive;
  inputs.steering_wheel_angle = t < 10.0 ? 0.0 : 1.5 * portable::sin(0.7 * t) + (t > 30.0 ? 2.0 : 0.0);
  if (t > 25.0 && t < 30.0) inputs.road.friction_coefficient = {0.3, 0.3, 0.3, 0.3};
  return inputs;
}

}  // namespace

int main() {
  // volvo_s90 twice: on its Magic Formula 6.1 tires and on seed 002's Magic Formula (tires.model =
  // magic_formula, the preset option), so that both Magic Formulas are covered.
  struct Run {
    const char* label;
    const char* preset;
    bool seed_magic_formula;
  };
  for (const Run& run : {Run{"semar_t", "semar_t", false}, Run{"b_segment", "b_segment", false},
                         Run{"volvo_s90", "volvo_s90", false}, Run{"volvo_mf", "volvo_s90", true}}) {
    const char* name = run.label;
    VehicleParameters parameters =
        load_vehicle_parameters(std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/" + run.preset + ".toml");
    if (run.seed_magic_formula) parameters.tires.model = TireModelKind::magic_formula;
    TwoTrackModel model{parameters, 0.001};
    model.reset(0.0);
    Fnv1a state, outputs;
    const std::span<const OutputSignal> signals = output_signals();
    for (int i = 0; i < 60000; ++i) {
      model.step(inputs_at(0.001 * i, model.state()[TwoTrackModel::longitudinal_velocity]));
      for (int k = 0; k < TwoTrackModel::state_size; ++k) state.add(model.state()[k]);
      for (const OutputSignal& signal : signals) outputs.add(signal.value(model.outputs()));
    }
    std::printf("%-10s state %016llx outputs %016llx\n", name, static_cast<unsigned long long>(state.value),
                static_cast<unsigned long long>(outputs.value));
  }
  // The bicycle model shares the RK4 step: its outputs (its state is private) on the same drive.
  const VehicleParameters bicycle =
      load_vehicle_parameters(std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/bicycle_carsim.toml");
  const auto model = make_vehicle_model(bicycle, 0.001, ModelKind::bicycle);
  model->reset(0.0);
  Fnv1a outputs;
  for (int i = 0; i < 60000; ++i) {
    model->step(inputs_at(0.001 * i, model->outputs().vehicle_speed));
    for (const OutputSignal& signal : output_signals()) outputs.add(signal.value(model->outputs()));
  }
  std::printf("%-10s outputs %016llx (bicycle)\n", "carsim", static_cast<unsigned long long>(outputs.value));
  return 0;
}
