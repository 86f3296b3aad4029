#include "emulator/manoeuvres/steering_calibration.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/manoeuvres/metrics.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double settle_time = 5.0;   // s at constant steer before measuring
constexpr double measure_time = 1.0;  // s averaged
constexpr int max_runs = 10;
constexpr double max_steering_wheel_angle = 10.0;  // rad, about 1.6 turns

double steady_lateral_acceleration(const VehicleParameters& parameters, const RunSettings& settings,
                                   const RoadConditions& road, double speed, double steering_wheel_angle) {
  Manoeuvre manoeuvre;
  manoeuvre.name = "steering calibration";
  manoeuvre.initial_speed = speed;
  manoeuvre.road = road;
  Phase phase;
  phase.name = "constant steer";
  phase.duration = settle_time + measure_time;
  phase.longitudinal = SpeedTracking{Profile::constant(speed)};
  phase.steering = SteeringProfile{Profile::ramp(0.0, 0.5, 0.0, steering_wheel_angle)};
  manoeuvre.phases.push_back(std::move(phase));
  const Recording recording = run_manoeuvre(manoeuvre, parameters, settings);
  const std::size_t window = static_cast<std::size_t>(std::llround(measure_time / recording.step_size));
  const std::size_t last = recording.size();
  return mean(recording.lateral_acceleration, {last > window ? last - window : 0, last});
}
}  // namespace

SteeringCalibration steering_for_lateral_acceleration(const VehicleParameters& parameters, const RunSettings& settings,
                                                      const RoadConditions& road, double speed, double target) {
  SteeringCalibration result;
  const double ratio = parameters.steering.ratio;
  const double wheelbase = parameters.wheelbase();
  // Probe: the kinematic (neutral-steer) angle for a quarter of the target, at least 1 m/s².
  const double probe_acceleration = std::copysign(std::max(1.0, std::abs(target) / 4.0), target);
  double angle_a = ratio * wheelbase * probe_acceleration / (speed * speed);
  double response_a = steady_lateral_acceleration(parameters, settings, road, speed, angle_a);
  result.runs = 1;
  // Linear extrapolation to the target, then secant steps on the nonlinear response.
  double angle_b = std::abs(response_a) > 1e-6 ? angle_a * target / response_a : 2.0 * angle_a;
  double response_b = 0.0;
  double best_angle = angle_a, best_response = response_a;
  const double tolerance = std::max(0.02, 0.01 * std::abs(target));
  while (result.runs < max_runs) {
    angle_b = std::clamp(angle_b, -max_steering_wheel_angle, max_steering_wheel_angle);
    response_b = steady_lateral_acceleration(parameters, settings, road, speed, angle_b);
    ++result.runs;
    if (std::abs(response_b - target) < std::abs(best_response - target)) {
      best_angle = angle_b;
      best_response = response_b;
    }
    if (std::abs(response_b - target) <= tolerance) {
      result.converged = true;
      break;
    }
    const double slope = (response_b - response_a) / (angle_b - angle_a);
    angle_a = angle_b;
    response_a = response_b;
    if (!std::isfinite(slope) || slope < 1e-6) break;  // saturated: the target is out of reach
    angle_b = angle_a + (target - response_a) / slope;
  }
  result.steering_wheel_angle = best_angle;
  result.lateral_acceleration = best_response;
  return result;
}

}  // namespace hilemu::emulator::manoeuvres
