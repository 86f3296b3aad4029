#pragma once
// The vehicle as the rest of hilemu sees it: a two-track (7-DOF + roll, pitch) or a 3-DOF bicycle
// model chosen at run time, behind one handle (movable, not copyable; build a second Vehicle from the
// same parameters for a second run).
//
//   auto parameters = hilemu::emulator::load_preset("semar_t");
//   hilemu::emulator::Vehicle vehicle{parameters, 0.001};
//   vehicle.reset(50.0 / 3.6);
//   vehicle.step(inputs);                 // one fixed step, allocation-free
//   double r = vehicle.outputs().yaw_rate;

#include <memory>
#include <optional>

#include "emulator/flush_subnormals.hpp"
#include "emulator/vehicle_model.hpp"

namespace hilemu::emulator {

inline constexpr double default_step_size = 0.001;  // s
inline constexpr double min_step_size = 0.0001;     // s
inline constexpr double max_step_size = 0.01;       // s

class Vehicle {
 public:
  // Throws std::invalid_argument when step_size is outside [min_step_size, max_step_size].
  // `kind` overrides the model named in the parameters.
  explicit Vehicle(const VehicleParameters& parameters, double step_size = default_step_size,
                   std::optional<ModelKind> kind = std::nullopt);

  // Each call computes with subnormals flushed to zero (flush_subnormals.hpp).
  void reset(double initial_speed) {
    const FlushSubnormals flush;
    model_->reset(initial_speed);
  }
  void step(const VehicleInputs& inputs) {
    const FlushSubnormals flush;
    model_->step(inputs);
  }
  const VehicleOutputs& outputs() const {
    const FlushSubnormals flush;
    return model_->outputs();
  }
  double time() const { return model_->time(); }
  double step_size() const { return model_->step_size(); }
  ModelKind kind() const { return model_->kind(); }
  const VehicleParameters& parameters() const { return model_->parameters(); }

 private:
  std::unique_ptr<VehicleModel> model_;
};

// Builds the model directly (for callers that want the interface pointer).
std::unique_ptr<VehicleModel> make_vehicle_model(const VehicleParameters& parameters, double step_size, ModelKind kind);

}  // namespace hilemu::emulator
