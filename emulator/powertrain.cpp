#include "emulator/powertrain.hpp"

#include <algorithm>
#include <cmath>

namespace hilemu::emulator {
namespace {
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto upper = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = static_cast<std::size_t>(upper - x.begin());
  const double w = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + w * (y[i] - y[i - 1]);
}
}  // namespace

Powertrain::Powertrain(const PowertrainParameters& parameters) : parameters_(parameters) {
  const double front = parameters.layout == DriveLayout::front_wheel_drive  ? 1.0
                       : parameters.layout == DriveLayout::rear_wheel_drive ? 0.0
                                                                            : parameters.front_torque_share;
  // Open differentials: each driven wheel of an axle gets half of that axle's share.
  share_ = {front / 2.0, front / 2.0, (1.0 - front) / 2.0, (1.0 - front) / 2.0};
  for (double torque : parameters.combustion.full_load_torque) peak_torque_ = std::max(peak_torque_, torque);
}

double Powertrain::driveline_speed(const PerWheel<double>& w) const {
  // Kinematics of ideal torque-splitting differentials: the input speed is the share-weighted mean.
  return (share_[wheel::front_left] * w[wheel::front_left] + share_[wheel::front_right] * w[wheel::front_right]) +
         (share_[wheel::rear_left] * w[wheel::rear_left] + share_[wheel::rear_right] * w[wheel::rear_right]);
}

void Powertrain::reset(double wheel_speed) {
  time_since_shift_ = 1.0e9;
  gear_ = 1;
  if (parameters_.kind != PowertrainKind::combustion) return;
  const CombustionDriveParameters& engine = parameters_.combustion;
  // The highest gear that keeps the engine above the downshift speed.
  for (std::size_t i = engine.gear_ratios.size(); i >= 1; --i) {
    const double speed = std::abs(wheel_speed) * engine.gear_ratios[i - 1] * engine.final_drive_ratio;
    if (speed >= engine.downshift_speed * 1.2 || i == 1) {
      gear_ = static_cast<int>(i);
      break;
    }
  }
}

double Powertrain::engine_torque(double speed, double pedal) const {
  const CombustionDriveParameters& engine = parameters_.combustion;
  if (speed >= engine.max_speed) return -interpolate(engine.map_speed, engine.drag_torque, speed);  // fuel cut
  const double full = interpolate(engine.map_speed, engine.full_load_torque, speed);
  const double drag = interpolate(engine.map_speed, engine.drag_torque, speed);
  return -drag + pedal * (full + drag);
}

double Powertrain::motor_torque_limit(double speed) const {
  const ElectricDriveParameters& motor = parameters_.electric;
  const double magnitude = std::abs(speed);
  if (magnitude >= motor.max_speed) return 0.0;
  if (magnitude * motor.max_torque <= motor.max_power) return motor.max_torque;
  return motor.max_power / magnitude;
}

void Powertrain::select_gear(double speed, double pedal, double step_size) {
  const CombustionDriveParameters& engine = parameters_.combustion;
  time_since_shift_ += step_size;
  if (time_since_shift_ < engine.min_shift_interval) return;
  const int gears = static_cast<int>(engine.gear_ratios.size());
  const double engine_speed =
      std::abs(speed) * engine.gear_ratios[static_cast<std::size_t>(gear_ - 1)] * engine.final_drive_ratio;
  const double upshift = engine.upshift_speed_light + pedal * (engine.upshift_speed_full - engine.upshift_speed_light);
  if (engine_speed > upshift && gear_ < gears) {
    ++gear_;
    time_since_shift_ = 0.0;
  } else if (engine_speed < engine.downshift_speed && gear_ > 1) {
    --gear_;
    time_since_shift_ = 0.0;
  }
}

DriveCommand Powertrain::update(const PerWheel<double>& wheel_speeds, double pedal, DirectionRequest direction,
                                double step_size) {
  DriveCommand command;
  command.share = share_;
  const double speed = driveline_speed(wheel_speeds);
  const double efficiency = parameters_.driveline_efficiency;
  command.park_lock = direction == DirectionRequest::park;

  if (parameters_.kind == PowertrainKind::electric) {
    const ElectricDriveParameters& motor = parameters_.electric;
    const double motor_speed = speed * motor.reduction_ratio;
    command.engine_speed = motor_speed;
    command.driveline_inertia = motor.rotor_inertia * motor.reduction_ratio * motor.reduction_ratio;
    const double sign = direction == DirectionRequest::drive     ? 1.0
                        : direction == DirectionRequest::reverse ? -1.0
                                                                 : 0.0;
    command.gear = direction == DirectionRequest::drive ? 1 : direction == DirectionRequest::reverse ? -1 : 0;
    command.wheel_torque = sign * pedal * motor_torque_limit(motor_speed) * motor.reduction_ratio * efficiency;
    return command;
  }

  const CombustionDriveParameters& engine = parameters_.combustion;
  const double output_inertia = engine.transmission_inertia * engine.final_drive_ratio * engine.final_drive_ratio;
  if (direction == DirectionRequest::park || direction == DirectionRequest::neutral) {
    command.gear = 0;
    command.engine_speed = engine.idle_speed;
    command.driveline_inertia = output_inertia;  // seed 002 eq. (6.2): the gearbox output stays coupled
    return command;
  }

  double ratio = 0.0;
  double sign = 1.0;
  if (direction == DirectionRequest::reverse) {
    ratio = engine.reverse_ratio * engine.final_drive_ratio;
    sign = -1.0;
    command.gear = -1;
  } else {
    select_gear(speed, pedal, step_size);
    ratio = engine.gear_ratios[static_cast<std::size_t>(gear_ - 1)] * engine.final_drive_ratio;
    command.gear = gear_;
  }
  // Engine speed if the clutch/converter were locked: seed 002 eq. (2.11).
  const double locked_speed = sign * speed * ratio;
  double engine_torque_value = 0.0;
  if (locked_speed >= engine.idle_speed) {
    // Locked: engine inertia rides on the wheels (seed 002 eq. 2.7), engine braking possible.
    command.engine_speed = locked_speed;
    command.driveline_inertia = output_inertia + engine.engine_inertia * ratio * ratio;
    engine_torque_value = engine_torque(locked_speed, pedal);
  } else {
    // Launch: the clutch/converter slips with the engine held at idle and transmits the engine's
    // positive torque only (it cannot pull the car backwards); engine inertia decoupled.
    command.engine_speed = engine.idle_speed;
    command.driveline_inertia = output_inertia;
    engine_torque_value = std::max(0.0, engine_torque(engine.idle_speed, pedal));
  }
  // seed 002 section 6.2: first gear is limited to ~75 % of the engine's peak torque
  if (command.gear == 1)
    engine_torque_value = std::min(engine_torque_value, engine.first_gear_torque_limit * peak_torque_);
  command.wheel_torque = sign * engine_torque_value * ratio * efficiency;  // seed 002 eq. (2.10)
  return command;
}

}  // namespace hilemu::emulator
