#pragma once
// Shared helpers for the emulator tests: presets by name, a speed-holding pedal controller and the
// analytic steady-state bicycle result the acceptance point 1 compares against.

#include <string>

#include "emulator/parameter_loader.hpp"
#include "emulator/vehicle.hpp"

namespace hilemu::emulator::testing {

inline const char* const all_presets[] = {"semar_t", "b_segment", "volvo_s90", "bicycle_carsim"};

VehicleParameters preset(const std::string& name);

// Pedal (0..1) that holds `target` speed with a proportional controller: drag and rolling resistance
// are small, so the steady error is a few mm/s.
double hold_speed_pedal(const VehicleOutputs& outputs, double target);

// Understeer gradient K (rad/(m/s^2)) of the linear bicycle with the preset's linear tire stiffness:
// K = m/L * (l_r/C_f - l_f/C_r), C per axle.
double understeer_gradient(const VehicleParameters& parameters);

}  // namespace hilemu::emulator::testing
