#include "emulator/bicycle_model.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/portable_math.hpp"
#include "emulator/runge_kutta.hpp"
#include "emulator/tires/tire_registry.hpp"
#include "emulator/vehicle_input_sanitizer.hpp"

namespace hilemu::emulator {

namespace {
inline void rotate(double sin0, double cos0, double delta, double& sine, double& cosine) {
  const double d2 = delta * delta;
  const double cos_delta = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0));
  const double sin_delta = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
  sine = sin0 * cos_delta + cos0 * sin_delta;
  cosine = cos0 * cos_delta - sin0 * sin_delta;
}

// Clips an axle's force (longitudinal, lateral) onto its friction circle of radius `limit`, keeping its
// direction: a tire can transmit at most mu Fz in any direction, and while it slides the force points
// along the demanded one (drive or brake and the linear side force together).
inline void bound_by_friction(double limit, double& longitudinal, double& lateral) {
  const double squared = longitudinal * longitudinal + lateral * lateral;
  if (squared > limit * limit) {
    const double scale = limit / std::sqrt(squared);
    longitudinal *= scale;
    lateral *= scale;
  }
}
}  // namespace

BicycleConstants bicycle_constants(const VehicleParameters& parameters) {
  BicycleConstants c;
  c.mass = parameters.total_mass();
  c.yaw_inertia = parameters.chassis.yaw_inertia;
  c.front = parameters.chassis.cg_to_front_axle;
  c.rear = parameters.chassis.cg_to_rear_axle;
  const auto tire = make_tire_model(parameters.tires);
  const double wheelbase = c.front + c.rear;
  const double load_front = c.mass * standard_gravity * c.rear / wheelbase / 2.0;
  const double load_rear = c.mass * standard_gravity * c.front / wheelbase / 2.0;
  c.cornering_front = tire->cornering_stiffness(Axle::front, load_front);
  c.cornering_rear = tire->cornering_stiffness(Axle::rear, load_rear);
  return c;
}

BicycleModel::BicycleModel(const VehicleParameters& parameters, double step_size)
    : parameters_(parameters),
      constants_(bicycle_constants(parameters)),
      step_size_(step_size),
      substeps_(std::max(1, static_cast<int>(std::ceil(step_size / parameters.integration.max_internal_step - 1e-9)))),
      substep_(step_size / substeps_),
      brakes_(parameters.brakes, step_size),
      powertrain_(parameters.powertrain),
      steering_(parameters.steering),
      aerodynamics_(parameters.aero) {
  reset(0.0);
}

void BicycleModel::reset(double initial_speed) {
  state_.setZero();
  state_[longitudinal_velocity] = std::isfinite(initial_speed) ? initial_speed : 0.0;
  steps_ = 0;
  brakes_.reset();
  powertrain_.reset(state_[longitudinal_velocity] / parameters_.wheels.radius);
  inputs_ = VehicleInputs{};
  drive_ = DriveCommand{};
  drive_.share = powertrain_.share();
  steering_command_ = SteeringCommand{};
  specific_force_x_ = specific_force_y_ = 0.0;
  outputs_valid_ = false;
}

BicycleModel::AxleLoads BicycleModel::axle_loads(double normal_gravity_factor) const {
  // The weight normal to the road plane in the static split, plus the longitudinal load transfer of
  // the last step's specific force, m a_x h / L (quasi-static: the bicycle has no pitch state). Each
  // load stays within [0, weight]: a lifted axle carries nothing, and the two always carry the weight.
  const BicycleConstants& c = constants_;
  const double wheelbase = c.front + c.rear;
  const double weight = c.mass * standard_gravity * normal_gravity_factor;
  const double transfer = c.mass * specific_force_x_ * parameters_.chassis.cg_height / wheelbase;
  AxleLoads loads;
  loads.front = std::clamp(weight * c.rear / wheelbase - transfer, 0.0, weight);
  loads.rear = weight - loads.front;
  return loads;
}

void BicycleModel::prepare_context(Context& context) const {
  context.heading0 = state_[heading];
  context.sin_heading0 = portable::sin(context.heading0);
  context.cos_heading0 = portable::cos(context.heading0);
  context.sin_grade = portable::sin(inputs_.road.grade);
  // Gravity in the road plane's frame, as in the two-track model (docs/model.md section 3).
  context.normal_gravity_factor = portable::cos(inputs_.road.grade) * portable::cos(inputs_.road.bank);
  const AxleLoads loads = axle_loads(context.normal_gravity_factor);
  const PerWheel<double>& mu = inputs_.road.friction_coefficient;
  // An axle can transmit the sum of its two tires' mu * Fz/2: the mean friction times the axle load.
  context.friction_limit_front = 0.5 * (mu[wheel::front_left] + mu[wheel::front_right]) * loads.front;
  context.friction_limit_rear = 0.5 * (mu[wheel::rear_left] + mu[wheel::rear_right]) * loads.rear;
  context.rolling_front_fraction = loads.front / std::max(loads.front + loads.rear, 1e-9);

  // Brake capacity per axle, each at most what its tires can take from the road: past that the
  // axle's wheels lock and it slides at mu Fz (the sticking element then slides at that force too).
  double front = 0.0, total = 0.0;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const double park = drive_.park_lock && drive_.share[i] > 0.0 ? parameters_.brakes.park_holding_torque : 0.0;
    const double capacity = brakes_.capacity(i) + park;
    total += capacity;
    if (wheel::is_front(i)) front += capacity;
  }
  const double radius = parameters_.wheels.radius;
  const double front_force = std::min(front / radius, context.friction_limit_front);
  const double rear_force = std::min((total - front) / radius, context.friction_limit_rear);
  context.brake_force_capacity = front_force + rear_force;
  context.front_brake_fraction = context.brake_force_capacity > 0.0 ? front_force / context.brake_force_capacity : 0.5;
  context.lateral_gravity = standard_gravity * portable::cos(inputs_.road.grade) * portable::sin(inputs_.road.bank);
  context.wind_x = inputs_.wind.velocity_x;
  context.wind_y = inputs_.wind.velocity_y;
}

template <bool with_detail>
void BicycleModel::derivative(const State& x, const Context& context, State& rate, Detail* detail) const {
  const BicycleConstants& c = constants_;
  const double radius = parameters_.wheels.radius;
  const double vx = x[longitudinal_velocity];
  const double vy = x[lateral_velocity];
  const double r = x[yaw_rate];
  const double delta = steering_.road_wheel_angle(x[column_angle]);
  const double speed = std::max(std::abs(vx), parameters_.bicycle.min_speed);
  // seed 003: alpha_f = delta - (vy + a r)/vx, alpha_r = -(vy - b r)/vx, written with |vx| so that the
  // force opposes the lateral sliding also when reversing.
  const double alpha_front = (vx * delta - (vy + c.front * r)) / speed;
  const double alpha_rear = -(vy - c.rear * r) / speed;
  double lateral_front = 2.0 * c.cornering_front * alpha_front;  // seed 003: 2*cfc*alpha_f
  double lateral_rear = 2.0 * c.cornering_rear * alpha_rear;

  // Longitudinal: driveline torque at the wheels, sticking brake at vehicle level, resistances.
  const double hold_stiffness = 4.0 * parameters_.brakes.hold_stiffness / (radius * radius);
  const double hold_damping = 4.0 * parameters_.brakes.hold_damping / (radius * radius);
  const double brake =
      brake_torque(x[brake_deflection], vx, context.brake_force_capacity, hold_stiffness, hold_damping);
  rate[brake_deflection] = brake_deflection_rate(x[brake_deflection], vx, context.brake_force_capacity, hold_stiffness);
  const double drive_front =
      drive_.wheel_torque * (drive_.share[wheel::front_left] + drive_.share[wheel::front_right]) / radius;
  const double drive_rear =
      drive_.wheel_torque * (drive_.share[wheel::rear_left] + drive_.share[wheel::rear_right]) / radius;
  const double weight = c.mass * standard_gravity;
  // Rolling resistance acts in the contact patches: shared by the axles' loads, within their circles.
  const double rolling = -parameters_.wheels.rolling_resistance_coefficient * weight * context.normal_gravity_factor *
                         vx / (std::abs(vx) + 0.5 * radius);
  double longitudinal_front =
      drive_front + context.front_brake_fraction * brake + context.rolling_front_fraction * rolling;
  double longitudinal_rear =
      drive_rear + (1.0 - context.front_brake_fraction) * brake + (1.0 - context.rolling_front_fraction) * rolling;
  bound_by_friction(context.friction_limit_front, longitudinal_front, lateral_front);
  bound_by_friction(context.friction_limit_rear, longitudinal_rear, lateral_rear);
  double sin_heading = 0.0, cos_heading = 1.0;
  rotate(context.sin_heading0, context.cos_heading0, x[heading] - context.heading0, sin_heading, cos_heading);
  double wind_along = 0.0, wind_across = 0.0;
  wind_in_vehicle_frame(context.wind_x, context.wind_y, sin_heading, cos_heading, wind_along, wind_across);
  const AeroForces aero = aerodynamics_.forces(vx, vy, wind_along, wind_across);

  // seed 003 §1 (its s-function takes the small-angle form F_y delta), plus the aerodynamic forces. The
  // front axle's force is turned by cos/sin delta: the small-angle resolution would lengthen it by
  // sqrt(1 + delta^2), past its friction circle at large steer (7 % at 0.38 rad).
  const double cos_delta = portable::cos(delta);
  const double sin_delta = portable::sin(delta);
  const double front_x = longitudinal_front * cos_delta - lateral_front * sin_delta;
  const double front_y = lateral_front * cos_delta + longitudinal_front * sin_delta;
  const double sum_x = front_x + longitudinal_rear + aero.longitudinal;
  const double sum_y = front_y + lateral_rear + aero.lateral;
  const double specific_x = sum_x / c.mass;
  const double specific_y = sum_y / c.mass;
  // Gravity in the road plane: grade as seed 002 eq. (2.3), bank the same way (docs/model.md section 3).
  rate[longitudinal_velocity] = vy * r + specific_x - standard_gravity * context.sin_grade;
  rate[lateral_velocity] = -vx * r + (specific_y - context.lateral_gravity);
  rate[yaw_rate] = (c.front * front_y - c.rear * lateral_rear + aero.yaw_moment) / c.yaw_inertia;
  rate[position_x] = vx * cos_heading - vy * sin_heading;
  rate[position_y] = vx * sin_heading + vy * cos_heading;
  rate[heading] = r;

  const double kingpin = (parameters_.tires.pneumatic_trail + parameters_.tires.mechanical_trail) * lateral_front;
  const SteeringTorques torques = steering_.derivative_in(x, steering_wheel_angle, steering_command_, kingpin, rate);

  if constexpr (with_detail) {
    detail->front_lateral = lateral_front;
    detail->rear_lateral = lateral_rear;
    detail->front_longitudinal = longitudinal_front;
    detail->rear_longitudinal = longitudinal_rear;
    detail->brake_force = brake;
    detail->kingpin = kingpin;
    detail->torsion_bar = torques.torsion_bar;
    detail->assist = torques.assist;
    detail->longitudinal_acceleration = rate[longitudinal_velocity] - vy * r;
    detail->lateral_acceleration = rate[lateral_velocity] + vx * r;
    detail->specific_x = specific_x;
    detail->specific_y = specific_y;
    detail->aero_longitudinal = aero.longitudinal;
    detail->aero_lateral = aero.lateral;
  } else {
    (void)detail;
  }
}

void BicycleModel::step(const VehicleInputs& raw_inputs) {
  inputs_ = sanitize_inputs(raw_inputs);
  brakes_.update(inputs_);
  const double wheel = state_[longitudinal_velocity] / parameters_.wheels.radius;
  drive_ = powertrain_.update({wheel, wheel, wheel, wheel}, inputs_.accelerator_pedal, inputs_.direction, step_size_);
  steering_command_ =
      steering_.begin_step(inputs_, state_, steering_wheel_angle, step_size_, state_[longitudinal_velocity]);

  RungeKuttaStages<State> k;
  Context context;
  for (int sub = 0; sub < substeps_; ++sub) {
    prepare_context(context);
    runge_kutta_step(
        state_, substep_, [&](const State& x, State& rate) { derivative<false>(x, context, rate, nullptr); }, k);
    const double hold_stiffness =
        4.0 * parameters_.brakes.hold_stiffness / (parameters_.wheels.radius * parameters_.wheels.radius);
    const double limit = context.brake_force_capacity / hold_stiffness;
    state_[brake_deflection] = std::clamp(state_[brake_deflection], -limit, limit);
    specific_force_x_ = k.mean_rate(longitudinal_velocity) - state_[yaw_rate] * state_[lateral_velocity] +
                        standard_gravity * context.sin_grade;
    specific_force_y_ = k.mean_rate(lateral_velocity) + state_[yaw_rate] * state_[longitudinal_velocity];
    if (context.lateral_gravity != 0.0) specific_force_y_ += context.lateral_gravity;  // keeps -0 on level roads
  }
  SteeringSystem::end_step(steering_command_, inputs_, state_, steering_wheel_angle);
  ++steps_;
  outputs_valid_ = false;
}

const VehicleOutputs& BicycleModel::outputs() const {
  if (!outputs_valid_) fill_outputs();
  return outputs_;
}

void BicycleModel::fill_outputs() const {
  Context context;
  prepare_context(context);
  State rate;
  Detail detail;
  derivative<true>(state_, context, rate, &detail);
  const BicycleConstants& c = constants_;
  const double radius = parameters_.wheels.radius;
  const double wheelbase = c.front + c.rear;
  const double h = parameters_.chassis.cg_height;
  VehicleOutputs& o = outputs_;
  o = VehicleOutputs{};
  o.time = time();
  const double vx = state_[longitudinal_velocity];
  const double r = state_[yaw_rate];
  const double delta = steering_.road_wheel_angle(state_[column_angle]);
  const PerWheel<double> y{0.5 * parameters_.chassis.track_front, -0.5 * parameters_.chassis.track_front,
                           0.5 * parameters_.chassis.track_rear, -0.5 * parameters_.chassis.track_rear};
  // The axle loads that bound the forces; split left/right by the quasi-static lateral transfer
  // (reporting only: the bound is linear in the load, so the split does not change an axle's).
  const AxleLoads axles = axle_loads(context.normal_gravity_factor);
  const double axle_front = axles.front;
  const double axle_rear = axles.rear;
  const double lateral_front = c.mass * specific_force_y_ * h * (c.rear / wheelbase) / parameters_.chassis.track_front;
  const double lateral_rear = c.mass * specific_force_y_ * h * (c.front / wheelbase) / parameters_.chassis.track_rear;
  const PerWheel<double> load{0.5 * axle_front - lateral_front, 0.5 * axle_front + lateral_front,
                              0.5 * axle_rear - lateral_rear, 0.5 * axle_rear + lateral_rear};
  const double speed = std::max(std::abs(vx), parameters_.bicycle.min_speed);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const bool front = wheel::is_front(i);
    o.wheel_circumferential_speed[i] = vx - r * y[i];
    o.wheel_angular_speed[i] = o.wheel_circumferential_speed[i] / radius;
    o.road_wheel_angle[i] = front ? delta : 0.0;
    o.tire_longitudinal_force[i] = 0.5 * (front ? detail.front_longitudinal : detail.rear_longitudinal);
    o.tire_lateral_force[i] = 0.5 * (front ? detail.front_lateral : detail.rear_lateral);
    o.tire_vertical_force[i] = std::max(0.0, load[i]);
    o.slip_angle[i] = front ? (vx * delta - (state_[lateral_velocity] + c.front * r)) / speed
                            : -(state_[lateral_velocity] - c.rear * r) / speed;
    o.slip_ratio[i] = 0.0;
    o.camber[i] = 0.0;
    o.brake_pressure[i] = brakes_.pressure()[i];
    o.brake_torque[i] = brakes_.capacity(i) > 0.0
                            ? std::abs(detail.brake_force) * radius *
                                  (brakes_.capacity(i) / std::max(1e-9, context.brake_force_capacity * radius))
                            : 0.0;
    o.drive_torque[i] = drive_.share[i] * drive_.wheel_torque;
  }
  o.vehicle_speed = vx;
  o.lateral_velocity = state_[lateral_velocity];
  o.yaw_rate = r;
  o.longitudinal_acceleration = detail.longitudinal_acceleration;
  o.lateral_acceleration = detail.lateral_acceleration;
  o.sideslip_angle = portable::atan2(state_[lateral_velocity], std::abs(vx));
  o.position_x = state_[position_x];
  o.position_y = state_[position_y];
  o.heading = state_[heading];
  o.steering_wheel_angle = state_[steering_wheel_angle];
  o.steering_wheel_rate = state_[steering_wheel_rate];
  o.column_torque = detail.torsion_bar;
  o.self_aligning_torque = detail.kingpin;
  o.assist_torque = detail.assist;
  o.gear = drive_.gear;
  o.engine_speed = drive_.engine_speed;
  o.aerodynamic_force_longitudinal = detail.aero_longitudinal;
  o.aerodynamic_force_lateral = detail.aero_lateral;
  outputs_valid_ = true;
}

}  // namespace hilemu::emulator
