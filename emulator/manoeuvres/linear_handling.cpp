#include "emulator/manoeuvres/linear_handling.hpp"

#include <cmath>
#include <memory>

#include <Eigen/Dense>

#include "emulator/portable_math.hpp"
#include "emulator/tires/tire_registry.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {

// Secant cornering stiffness F_y/alpha of one tire at load `load` carrying `force` (N) on `friction`,
// found by bisection on tan(alpha) (the models are monotonic up to their peak).
double secant_stiffness(const TireModel& tire, Axle axle, double load, double force, double friction) {
  const double linear = tire.cornering_stiffness(axle, load);
  if (!(force > 0.0)) return linear;
  double low = 0.0, high = std::min(1.0, tire.peak_slip());
  if (tire.forces(TireInput::from_slip(0.0, high, load, friction), axle).lateral < force) return 0.0;  // beyond grip
  for (int iteration = 0; iteration < 80; ++iteration) {
    const double middle = 0.5 * (low + high);
    const double lateral = tire.forces(TireInput::from_slip(0.0, middle, load, friction), axle).lateral;
    (lateral < force ? low : high) = middle;
  }
  return force / (0.5 * (low + high));  // per unit tan(alpha), as the slope at zero slip
}

}  // namespace

UndersteerGradient understeer_gradient(const VehicleParameters& parameters, double speed, double lateral_acceleration,
                                       double friction) {
  const double mass = parameters.total_mass();
  const double front = parameters.chassis.cg_to_front_axle;  // a
  const double rear = parameters.chassis.cg_to_rear_axle;    // b
  const double wheelbase = front + rear;
  const double load_front = mass * standard_gravity * rear / wheelbase / 2.0;  // per tire, static
  const double load_rear = mass * standard_gravity * front / wheelbase / 2.0;
  const auto tire = make_tire_model(parameters.tires);
  const bool linear_tires = parameters.model == ModelKind::bicycle;
  const double ay = std::abs(lateral_acceleration);
  // In a steady turn each axle carries the lateral force its static load share needs: F = Fz a_y / g.
  auto axle_stiffness = [&](Axle axle, double load) {
    const double force = load * ay / standard_gravity;
    return 2.0 * (linear_tires ? tire->cornering_stiffness(axle, load)
                               : secant_stiffness(*tire, axle, load, force, friction));
  };
  UndersteerGradient gradient;
  gradient.front_axle_stiffness = axle_stiffness(Axle::front, load_front);
  gradient.rear_axle_stiffness = axle_stiffness(Axle::rear, load_rear);
  gradient.tires = mass / wheelbase * (rear / gradient.front_axle_stiffness - front / gradient.rear_axle_stiffness);
  // Aligning moment of the front axle, (t_p + t_m) F_yf with F_yf = m (b/L) a_y; the two-track model lets the
  // pneumatic trail fall with the utilisation |F_y| / (mu F_z) = a_y / (mu g).
  const SteeringParameters& steering = parameters.steering;
  const double utilisation = linear_tires ? 0.0 : std::min(1.0, ay / (friction * standard_gravity));
  const double trail = parameters.tires.pneumatic_trail * (1.0 - utilisation) + parameters.tires.mechanical_trail;
  const double assist = steering.assist_gain * portable::exp(-steering.assist_speed_decay * std::abs(speed));
  gradient.compliance = trail * mass * rear / wheelbase /
                        (steering.ratio * steering.ratio * steering.torsion_bar_stiffness * (1.0 + assist));
  return gradient;
}

double ramp_lag(const VehicleParameters& parameters, const UndersteerGradient& gradient, double speed) {
  const double m = parameters.total_mass();
  const double iz = parameters.chassis.yaw_inertia;
  const double a = parameters.chassis.cg_to_front_axle;
  const double b = parameters.chassis.cg_to_rear_axle;
  const double cf = gradient.front_axle_stiffness;
  const double cr = gradient.rear_axle_stiffness;
  const double v = speed;
  // x' = A x + B delta, a_y = C x + D delta (a_y = v_y' + v r).
  Eigen::Matrix2d system;
  system << -(cf + cr) / (m * v), -v - (a * cf - b * cr) / (m * v), -(a * cf - b * cr) / (iz * v),
      -(a * a * cf + b * b * cr) / (iz * v);
  const Eigen::Vector2d input{cf / m, a * cf / iz};
  const Eigen::RowVector2d output{system(0, 0), system(0, 1) + v};
  const double feedthrough = input(0);
  const Eigen::Matrix2d inverse = system.inverse();
  const double gain = feedthrough - output * inverse * input;  // G(0)
  const double slope = -output * inverse * inverse * input;    // G'(0)
  const double relaxation =
      parameters.model == ModelKind::bicycle ? 0.0 : parameters.tires.relaxation_length_lateral / v;
  return -slope / gain + relaxation;
}

double steady_state_steering_wheel_angle(const VehicleParameters& parameters, double gradient, double speed,
                                         double lateral_acceleration) {
  return parameters.steering.ratio * (parameters.wheelbase() + gradient * speed * speed) * lateral_acceleration /
         (speed * speed);
}

}  // namespace hilemu::emulator::manoeuvres
