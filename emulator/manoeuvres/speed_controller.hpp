#pragma once
// The longitudinal driver of the offline manoeuvres: a PID on the speed error (seed 001 eq. 3.1,
// seed 002 section 2.2.6) with anti-windup, derivative on the filtered measured
// speed (a target step gives no derivative kick) and an optional feed-forward of the force the target
// profile needs (inertia, rolling resistance, drag), so the PID only corrects what the feed-forward
// misses.
//
// Two output conventions, both from the seeds:
//  - wheel_torque (seed 001 section 3.1, default gains Kp = 150, Ki = 20, Kd = 5): the output is a total
//    wheel torque demand in N·m, so Kp is in N·m/(m/s), Ki in N·m/m, Kd in N·m·s²/m. Positive demand
//    becomes accelerator pedal through the powertrain's torque at zero and full pedal at the current
//    gear and engine speed; what zero pedal (engine drag) cannot take off becomes master-cylinder
//    pressure through the brakes' torque per pascal.
//  - percent (seed 002 Table 2.1, Kp = 200, Ki = 20, Kd = 10): the output is -100..+100 %, positive
//    = accelerator pedal travel, negative = fraction of the maximum brake pressure.
// Anti-windup by conditional integration: while an actuator is saturated and the error pushes further
// into the saturation, the integrator holds, so a long stretch at full pedal does not leave a wound-up
// integrator that overshoots the target afterwards.

#include "emulator/vehicle_outputs.hpp"
#include "emulator/vehicle_parameters.hpp"
#include "emulator/powertrain.hpp"

namespace hilemu::emulator::manoeuvres {

enum class SpeedControllerUnits { wheel_torque, percent };

struct SpeedControllerSettings {
  double proportional_gain = 150.0;  // per m/s of speed error (N·m or %)
  double integral_gain = 20.0;       // per m of integrated error
  double derivative_gain = 5.0;      // per m/s² of measured acceleration
  SpeedControllerUnits units = SpeedControllerUnits::wheel_torque;
  double derivative_filter_time = 0.05;  // s, first-order filter on the measured acceleration
  bool anti_windup = true;
  bool feedforward = true;

  static SpeedControllerSettings seed001();  // Kp 150, Ki 20, Kd 5, wheel torque (the default)
  static SpeedControllerSettings seed002();  // Kp 200, Ki 20, Kd 10, percent
};

struct PedalCommand {
  double accelerator_pedal = 0.0;         // 0..1
  double master_cylinder_pressure = 0.0;  // Pa
};

// What the actuators can do right now, as total wheel torque (N·m, positive driving).
struct ActuatorRange {
  double drive_at_zero_pedal = 0.0;  // engine drag (negative) or 0
  double drive_at_full_pedal = 0.0;
  double brake_torque_per_pressure = 0.0;  // N·m/Pa, all four brakes together
  double max_pressure = 0.0;               // Pa
};

// From the powertrain map at the gear and engine speed the model reports (an estimate: the gearbox
// may shift within the step). The model's own Powertrain class supplies the maps.
ActuatorRange actuator_range(const VehicleParameters& parameters, const Powertrain& powertrain,
                             const VehicleOutputs& outputs);

class SpeedController {
 public:
  // `parameters` must outlive the controller (a copy per run would allocate in a live series' tick).
  SpeedController(const VehicleParameters& parameters, const SpeedControllerSettings& settings);

  // Starts tracking from the vehicle state in `outputs` with an empty integrator.
  void reset(const VehicleOutputs& outputs);
  // Starts tracking with the actuators at `current`: the integrator takes the value that reproduces
  // `current` (bumpless hand-over from an open-loop phase).
  void reset(const VehicleOutputs& outputs, const PedalCommand& current);
  // One control step of `dt` seconds towards `target_speed` (m/s); `target_acceleration` (m/s²) feeds
  // the feed-forward.
  PedalCommand update(double target_speed, double target_acceleration, const VehicleOutputs& outputs, double dt);

  // Last demand before saturation, and after it, in the controller's units (N·m or %).
  double demand() const { return demand_; }
  double applied_demand() const { return applied_; }
  double integral() const { return integral_; }
  const SpeedControllerSettings& settings() const { return settings_; }

 private:
  // Controller units <-> actuator commands.
  PedalCommand actuate(double demand, const ActuatorRange& range, double& applied) const;
  double demand_of(const PedalCommand& command, const ActuatorRange& range) const;
  double feedforward_torque(double target_speed, double target_acceleration, const VehicleOutputs& outputs) const;
  double to_units(double wheel_torque, const ActuatorRange& range) const;

  const VehicleParameters* parameters_;
  SpeedControllerSettings settings_;
  Powertrain powertrain_;         // maps only (engine torque curve, motor limit); its gearbox state is unused
  double equivalent_mass_ = 0.0;  // kg, vehicle + wheel inertias (driveline added per gear)
  double drag_factor_ = 0.0;      // N/(m/s)²
  double rolling_force_ = 0.0;    // N
  double integral_ = 0.0;
  double previous_speed_ = 0.0;
  double filtered_acceleration_ = 0.0;
  bool started_ = false;
  double demand_ = 0.0;
  double applied_ = 0.0;
};

}  // namespace hilemu::emulator::manoeuvres
