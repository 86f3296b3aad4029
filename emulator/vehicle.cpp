#include "emulator/vehicle.hpp"

#include <stdexcept>
#include <string>

#include "emulator/bicycle_model.hpp"
#include "emulator/two_track_model.hpp"

namespace hilemu::emulator {

std::unique_ptr<VehicleModel> make_vehicle_model(const VehicleParameters& parameters, double step_size,
                                                 ModelKind kind) {
  if (!(step_size >= min_step_size && step_size <= max_step_size)) {
    throw std::invalid_argument("vehicle step size " + std::to_string(step_size) + " s is outside [" +
                                std::to_string(min_step_size) + ", " + std::to_string(max_step_size) + "] s");
  }
  if (kind == ModelKind::bicycle) return std::make_unique<BicycleModel>(parameters, step_size);
  return std::make_unique<TwoTrackModel>(parameters, step_size);
}

Vehicle::Vehicle(const VehicleParameters& parameters, double step_size, std::optional<ModelKind> kind)
    : model_(make_vehicle_model(parameters, step_size, kind.value_or(parameters.model))) {}

}  // namespace hilemu::emulator
