#include "emulator/manoeuvres/speed_controller.hpp"

#include <algorithm>
#include <cmath>

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double minimum_drive_span = 1.0;  // N·m, below this the pedal has no authority (fuel cut)
}

SpeedControllerSettings SpeedControllerSettings::seed001() { return SpeedControllerSettings{}; }

SpeedControllerSettings SpeedControllerSettings::seed002() {
  SpeedControllerSettings settings;
  settings.proportional_gain = 200.0;  // seed 002 Table 2.1
  settings.integral_gain = 20.0;
  settings.derivative_gain = 10.0;
  settings.units = SpeedControllerUnits::percent;
  return settings;
}

ActuatorRange actuator_range(const VehicleParameters& parameters, const Powertrain& powertrain,
                             const VehicleOutputs& outputs) {
  ActuatorRange range;
  const BrakeParameters& brakes = parameters.brakes;
  range.brake_torque_per_pressure = 2.0 * (brakes.torque_per_pressure_front + brakes.torque_per_pressure_rear);
  range.max_pressure = brakes.max_pressure;
  const PowertrainParameters& drive = parameters.powertrain;
  const double efficiency = drive.driveline_efficiency;
  if (outputs.gear < 0) return range;  // reverse: no forward drive to command
  // Gear 0 right after a reset (the model reports its powertrain only after a step): estimate the
  // driveline speed from the driven wheels.
  const bool unknown = outputs.gear == 0;
  const PerWheel<double>& share = powertrain.share();
  double wheel_speed = 0.0;
  for (std::size_t i = 0; i < wheel::count; ++i) wheel_speed += share[i] * outputs.wheel_angular_speed[i];
  if (drive.kind == PowertrainKind::electric) {
    const ElectricDriveParameters& motor = drive.electric;
    const double motor_speed = unknown ? wheel_speed * motor.reduction_ratio : outputs.engine_speed;
    range.drive_at_full_pedal = powertrain.motor_torque_limit(motor_speed) * motor.reduction_ratio * efficiency;
    return range;
  }
  const CombustionDriveParameters& engine = drive.combustion;
  std::size_t gear = static_cast<std::size_t>(std::max(outputs.gear, 1));
  double engine_speed = outputs.engine_speed;
  if (unknown) {
    // The model's reset rule: the highest gear that keeps the engine above 1.2 x the downshift speed.
    gear = 1;
    for (std::size_t g = engine.gear_ratios.size(); g >= 1; --g) {
      if (std::abs(wheel_speed) * engine.gear_ratios[g - 1] * engine.final_drive_ratio >=
          1.2 * engine.downshift_speed) {
        gear = g;
        break;
      }
    }
    engine_speed = std::abs(wheel_speed) * engine.gear_ratios[gear - 1] * engine.final_drive_ratio;
  }
  gear = std::min(gear, engine.gear_ratios.size());
  const double ratio = engine.gear_ratios[gear - 1] * engine.final_drive_ratio;
  double zero = 0.0;
  double full = 0.0;
  if (engine_speed <= engine.idle_speed) {
    // Launch: the clutch slips with the engine at idle and passes positive torque only.
    full = std::max(0.0, powertrain.engine_torque(engine.idle_speed, 1.0));
  } else {
    zero = powertrain.engine_torque(engine_speed, 0.0);
    full = powertrain.engine_torque(engine_speed, 1.0);
  }
  if (gear == 1) {
    double peak = 0.0;
    for (double torque : engine.full_load_torque) peak = std::max(peak, torque);
    full = std::min(full, engine.first_gear_torque_limit * peak);
  }
  range.drive_at_zero_pedal = zero * ratio * efficiency;
  range.drive_at_full_pedal = full * ratio * efficiency;
  return range;
}

SpeedController::SpeedController(const VehicleParameters& parameters, const SpeedControllerSettings& settings)
    : parameters_(&parameters), settings_(settings), powertrain_(parameters.powertrain) {
  const double radius = parameters.wheels.radius;
  equivalent_mass_ = parameters.total_mass() +
                     2.0 * (parameters.wheels.inertia_front + parameters.wheels.inertia_rear) / (radius * radius);
  drag_factor_ = 0.5 * parameters.aero.air_density * parameters.aero.drag_coefficient * parameters.aero.frontal_area;
  rolling_force_ = parameters.wheels.rolling_resistance_coefficient * parameters.total_mass() * standard_gravity;
}

double SpeedController::feedforward_torque(double target_speed, double target_acceleration,
                                           const VehicleOutputs& outputs) const {
  if (!settings_.feedforward) return 0.0;
  const double radius = parameters_->wheels.radius;
  // Driveline inertia reflected to the wheels at the gear engaged (seed 002 eq. 2.7).
  const PowertrainParameters& drive = parameters_->powertrain;
  double driveline = 0.0;
  if (drive.kind == PowertrainKind::electric) {
    driveline = drive.electric.rotor_inertia * drive.electric.reduction_ratio * drive.electric.reduction_ratio;
  } else if (outputs.gear >= 1 && static_cast<std::size_t>(outputs.gear) <= drive.combustion.gear_ratios.size()) {
    const CombustionDriveParameters& engine = drive.combustion;
    const double final_drive = engine.final_drive_ratio;
    const double ratio = engine.gear_ratios[static_cast<std::size_t>(outputs.gear - 1)] * final_drive;
    driveline = engine.engine_inertia * ratio * ratio + engine.transmission_inertia * final_drive * final_drive;
  }
  const double resistance =
      drag_factor_ * target_speed * std::abs(target_speed) + (target_speed > 0.1 ? rolling_force_ : 0.0);
  return ((equivalent_mass_ + driveline / (radius * radius)) * target_acceleration + resistance) * radius;
}

double SpeedController::to_units(double wheel_torque, const ActuatorRange& range) const {
  if (settings_.units == SpeedControllerUnits::wheel_torque) return wheel_torque;
  const double span = range.drive_at_full_pedal - range.drive_at_zero_pedal;
  if (wheel_torque >= range.drive_at_zero_pedal) {
    return span > minimum_drive_span ? 100.0 * (wheel_torque - range.drive_at_zero_pedal) / span : 0.0;
  }
  const double brake_span = range.brake_torque_per_pressure * range.max_pressure;
  return brake_span > 0.0 ? -100.0 * (range.drive_at_zero_pedal - wheel_torque) / brake_span : 0.0;
}

PedalCommand SpeedController::actuate(double demand, const ActuatorRange& range, double& applied) const {
  PedalCommand command;
  if (settings_.units == SpeedControllerUnits::percent) {
    applied = std::clamp(demand, -100.0, 100.0);
    if (applied >= 0.0) {
      command.accelerator_pedal = applied / 100.0;
    } else {
      command.master_cylinder_pressure = -applied / 100.0 * range.max_pressure;
    }
    return command;
  }
  const double span = range.drive_at_full_pedal - range.drive_at_zero_pedal;
  if (demand >= range.drive_at_zero_pedal) {
    command.accelerator_pedal =
        span > minimum_drive_span ? std::clamp((demand - range.drive_at_zero_pedal) / span, 0.0, 1.0) : 0.0;
    applied = range.drive_at_zero_pedal + command.accelerator_pedal * std::max(span, 0.0);
  } else {
    const double pressure = range.brake_torque_per_pressure > 0.0
                                ? (range.drive_at_zero_pedal - demand) / range.brake_torque_per_pressure
                                : 0.0;
    command.master_cylinder_pressure = std::clamp(pressure, 0.0, range.max_pressure);
    applied = range.drive_at_zero_pedal - command.master_cylinder_pressure * range.brake_torque_per_pressure;
  }
  return command;
}

double SpeedController::demand_of(const PedalCommand& command, const ActuatorRange& range) const {
  const double span = std::max(range.drive_at_full_pedal - range.drive_at_zero_pedal, 0.0);
  const double torque = range.drive_at_zero_pedal + command.accelerator_pedal * span -
                        command.master_cylinder_pressure * range.brake_torque_per_pressure;
  if (settings_.units == SpeedControllerUnits::wheel_torque) return torque;
  if (command.master_cylinder_pressure > 0.0) {
    return range.max_pressure > 0.0 ? -100.0 * command.master_cylinder_pressure / range.max_pressure : 0.0;
  }
  return 100.0 * command.accelerator_pedal;
}

void SpeedController::reset(const VehicleOutputs& outputs) {
  previous_speed_ = outputs.vehicle_speed;
  filtered_acceleration_ = 0.0;
  started_ = true;
  integral_ = demand_ = applied_ = 0.0;
}

void SpeedController::reset(const VehicleOutputs& outputs, const PedalCommand& current) {
  const ActuatorRange range = actuator_range(*parameters_, powertrain_, outputs);
  previous_speed_ = outputs.vehicle_speed;
  filtered_acceleration_ = 0.0;
  started_ = true;
  // Bumpless: with zero error and the feed-forward of the current speed, the output equals `current`.
  integral_ = demand_of(current, range) - to_units(feedforward_torque(outputs.vehicle_speed, 0.0, outputs), range);
  demand_ = applied_ = demand_of(current, range);
}

PedalCommand SpeedController::update(double target_speed, double target_acceleration, const VehicleOutputs& outputs,
                                     double dt) {
  const double speed = outputs.vehicle_speed;
  if (!started_) {
    previous_speed_ = speed;
    started_ = true;
  }
  const double measured_acceleration = (speed - previous_speed_) / dt;
  previous_speed_ = speed;
  filtered_acceleration_ +=
      dt / (settings_.derivative_filter_time + dt) * (measured_acceleration - filtered_acceleration_);

  const ActuatorRange range = actuator_range(*parameters_, powertrain_, outputs);
  const double error = target_speed - speed;
  const double feedforward = to_units(feedforward_torque(target_speed, target_acceleration, outputs), range);
  demand_ = feedforward + settings_.proportional_gain * error + integral_ -
            settings_.derivative_gain * filtered_acceleration_;
  const PedalCommand command = actuate(demand_, range, applied_);
  // Conditional integration: hold while saturated in the direction the error pushes.
  const bool pushing_up = applied_ < demand_ && error > 0.0;
  const bool pushing_down = applied_ > demand_ && error < 0.0;
  if (!settings_.anti_windup || !(pushing_up || pushing_down)) integral_ += dt * settings_.integral_gain * error;
  return command;
}

}  // namespace hilemu::emulator::manoeuvres
