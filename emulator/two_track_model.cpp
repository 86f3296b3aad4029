#include "emulator/two_track_model.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "emulator/aerodynamics.hpp"
#include "emulator/portable_math.hpp"
#include "emulator/runge_kutta.hpp"
#include "emulator/two_track/body.hpp"
#include "emulator/two_track/constants.hpp"
#include "emulator/two_track/kingpin.hpp"
#include "emulator/two_track/suspension.hpp"
#include "emulator/two_track/wheel_slip.hpp"
#include "emulator/two_track/wheels.hpp"
#include "emulator/vehicle_input_sanitizer.hpp"

namespace hilemu::emulator {

namespace {
// Reported slip ratio and slip angle divide by at least this speed, so that they read 0 (not noise)
// on a car at rest; above it they are the exact kinematic values. m/s.
constexpr double slip_display_speed = 0.1;

double series(double a, double b) { return a * b / (a + b); }

// The carcass constants are quoted at the static load of each wheel on level ground.
TireCarcass make_carcass(const VehicleParameters& parameters, const TireModelVariant& tire, double substep) {
  const double front = parameters.chassis.cg_to_front_axle, rear = parameters.chassis.cg_to_rear_axle;
  const double inverse_wheelbase = 1.0 / (front + rear);
  const double weight = parameters.total_mass() * standard_gravity;
  const double load_front = 0.5 * (weight * rear * inverse_wheelbase);
  const double load_rear = 0.5 * (weight * front * inverse_wheelbase);
  const TireModel& model = std::visit([](const auto& m) -> const TireModel& { return m; }, tire);
  return TireCarcass{parameters.tires, model, {load_front, load_front, load_rear, load_rear}, substep};
}
}  // namespace

TwoTrackModel::TwoTrackModel(const VehicleParameters& parameters, double step_size)
    : parameters_(parameters),
      step_size_(step_size),
      substeps_(std::max(1, static_cast<int>(std::ceil(step_size / parameters.integration.max_internal_step - 1e-9)))),
      substep_(step_size / substeps_),
      tire_(make_tire(parameters.tires)),
      carcass_(make_carcass(parameters, tire_, substep_)),
      aerodynamics_(parameters.aero),
      brakes_(parameters.brakes, step_size),
      powertrain_(parameters.powertrain),
      differentials_(parameters.powertrain.differential, substep_),
      steering_(parameters.steering),
      constants_(std::make_unique<Constants>()),
      context_(std::make_unique<StageContext>()),
      detail_(std::make_unique<Detail>()) {
  const ChassisParameters& chassis = parameters.chassis;
  const SuspensionParameters& suspension = parameters.suspension;
  Constants& c = *constants_;
  const TireModel& tire = std::visit([](const auto& model) -> const TireModel& { return model; }, tire_);
  c.mass = parameters.total_mass();
  c.inverse_mass = 1.0 / c.mass;
  c.gravity = standard_gravity;
  c.front = chassis.cg_to_front_axle;
  c.rear = chassis.cg_to_rear_axle;
  c.wheelbase = c.front + c.rear;
  c.inverse_wheelbase = 1.0 / c.wheelbase;
  c.half_track_front = 0.5 * chassis.track_front;
  c.half_track_rear = 0.5 * chassis.track_rear;
  c.inverse_track_front = 1.0 / chassis.track_front;
  c.inverse_track_rear = 1.0 / chassis.track_rear;
  c.x = {c.front, c.front, -c.rear, -c.rear};
  c.y = {c.half_track_front, -c.half_track_front, c.half_track_rear, -c.half_track_rear};
  c.static_load_front = c.mass * c.gravity * c.rear * c.inverse_wheelbase;
  c.static_load_rear = c.mass * c.gravity * c.front * c.inverse_wheelbase;

  c.sprung_mass = chassis.sprung_mass;
  const double unsprung = c.mass - c.sprung_mass;
  const double radius = parameters.wheels.radius;
  const double sprung_height = (c.mass * chassis.cg_height - unsprung * radius) / c.sprung_mass;
  const double roll_axis_height =
      (suspension.roll_centre_height_front * c.rear + suspension.roll_centre_height_rear * c.front) *
      c.inverse_wheelbase;
  c.roll_arm = sprung_height - roll_axis_height;
  c.pitch_arm = sprung_height - suspension.pitch_centre_height;
  // Roll stiffness per axle: springs (k t^2/2) + anti-roll bar, in series with the tires (k_t t^2/2).
  const double tf2 = chassis.track_front * chassis.track_front / 2.0;
  const double tr2 = chassis.track_rear * chassis.track_rear / 2.0;
  const double kt = suspension.tire_vertical_stiffness;
  c.roll_stiffness_front = series(suspension.spring_rate_front * tf2 + suspension.anti_roll_bar_front, kt * tf2);
  c.roll_stiffness_rear = series(suspension.spring_rate_rear * tr2 + suspension.anti_roll_bar_rear, kt * tr2);
  c.roll_damping_front = suspension.damping_front * tf2;
  c.roll_damping_rear = suspension.damping_rear * tr2;
  c.roll_stiffness = c.roll_stiffness_front + c.roll_stiffness_rear;
  c.roll_damping = c.roll_damping_front + c.roll_damping_rear;
  const double lf2 = c.front * c.front, lr2 = c.rear * c.rear;
  c.pitch_stiffness =
      series(2.0 * (suspension.spring_rate_front * lf2 + suspension.spring_rate_rear * lr2), 2.0 * kt * (lf2 + lr2));
  c.pitch_damping = 2.0 * (suspension.damping_front * lf2 + suspension.damping_rear * lr2);
  const double suspension_roll_front = suspension.spring_rate_front * tf2 + suspension.anti_roll_bar_front;
  const double suspension_roll_rear = suspension.spring_rate_rear * tr2 + suspension.anti_roll_bar_rear;
  const double suspension_pitch = 2.0 * (suspension.spring_rate_front * lf2 + suspension.spring_rate_rear * lr2);
  c.travel_per_roll_front = c.half_track_front * c.roll_stiffness_front / suspension_roll_front;
  c.travel_per_roll_rear = c.half_track_rear * c.roll_stiffness_rear / suspension_roll_rear;
  c.travel_per_pitch_front = c.front * c.pitch_stiffness / suspension_pitch;
  c.travel_per_pitch_rear = c.rear * c.pitch_stiffness / suspension_pitch;
  c.bump_travel = {suspension.bump_travel_front, suspension.bump_travel_front, suspension.bump_travel_rear,
                   suspension.bump_travel_rear};
  c.rebound_travel = {suspension.rebound_travel_front, suspension.rebound_travel_front, suspension.rebound_travel_rear,
                      suspension.rebound_travel_rear};
  c.free_travel_front = std::min(suspension.bump_travel_front, suspension.rebound_travel_front);
  c.free_travel_rear = std::min(suspension.bump_travel_rear, suspension.rebound_travel_rear);
  c.stop_stiffness = series(suspension.travel_stop_stiffness, kt);
  c.stop_compliance = 1.0 / suspension.travel_stop_stiffness;
  // Load transfer that bypasses the springs: through the roll/pitch centres and the unsprung masses.
  c.geometric_lateral_front = c.sprung_mass * (c.rear * c.inverse_wheelbase) * suspension.roll_centre_height_front +
                              2.0 * chassis.unsprung_mass_front * radius;
  c.geometric_lateral_rear = c.sprung_mass * (c.front * c.inverse_wheelbase) * suspension.roll_centre_height_rear +
                             2.0 * chassis.unsprung_mass_rear * radius;
  c.geometric_longitudinal = c.sprung_mass * suspension.pitch_centre_height + unsprung * radius;
  c.inverse_roll_inertia = 1.0 / chassis.roll_inertia;
  c.inverse_pitch_inertia = 1.0 / chassis.pitch_inertia;
  c.inverse_yaw_inertia = 1.0 / chassis.yaw_inertia;
  c.drag_height = parameters.aero.drag_height;
  c.radius = radius;
  c.rolling_resistance = parameters.wheels.rolling_resistance_coefficient;
  c.inverse_wheel_inertia = {1.0 / parameters.wheels.inertia_front, 1.0 / parameters.wheels.inertia_front,
                             1.0 / parameters.wheels.inertia_rear, 1.0 / parameters.wheels.inertia_rear};
  c.inverse_peak_slip = 1.0 / tire.peak_slip();  // 0 for curves that never fall
  c.static_friction_speed = parameters.tires.static_friction_speed;
  c.pneumatic_trail = parameters.tires.pneumatic_trail;
  c.mechanical_trail = parameters.tires.mechanical_trail;
  c.tire_aligning = parameters.tires.aligning_torque == AligningTorqueSource::tir;
  c.hold_stiffness = parameters.brakes.hold_stiffness;
  c.hold_damping = parameters.brakes.hold_damping;
  c.park_torque = parameters.brakes.park_holding_torque;
  // ISO inclination: a negative camber (top towards the car) leans a left wheel's top to the right (+)
  // and a right wheel's to the left (-); body roll (right side down) leans both to the right.
  const double front_camber = suspension.static_camber_front, rear_camber = suspension.static_camber_rear;
  c.inclination_static = {-front_camber, front_camber, -rear_camber, rear_camber};
  c.inclination_per_roll = {suspension.roll_camber_front, suspension.roll_camber_front, suspension.roll_camber_rear,
                            suspension.roll_camber_rear};
  c.camber = front_camber != 0.0 || rear_camber != 0.0 || suspension.roll_camber_front != 0.0 ||
             suspension.roll_camber_rear != 0.0;
  reset(0.0);
}

TwoTrackModel::~TwoTrackModel() = default;

void TwoTrackModel::reset(double initial_speed) {
  const double speed = std::isfinite(initial_speed) ? initial_speed : 0.0;
  state_.setZero();
  state_[longitudinal_velocity] = speed;
  for (int i = 0; i < 4; ++i) state_[wheel_speed + i] = speed / constants_->radius;
  steps_ = 0;
  brakes_.reset();
  powertrain_.reset(speed / constants_->radius);
  inputs_ = VehicleInputs{};
  drive_ = DriveCommand{};
  drive_.share = powertrain_.share();
  driveline_coupling_ = 1.0;
  steering_command_ = SteeringCommand{};
  specific_force_x_ = specific_force_y_ = 0.0;
  anchors_ = Anchors{};
  anchors_.heading = 1.0e9;  // force a first evaluation
  anchors_.steer = 1.0e9;
  update_anchors();
  // The outputs at rest before the first step: the detail of one evaluation on the reset state.
  prepare_context(*context_);
  State rate;
  std::visit([&](const auto& tire) { derivative<true>(tire, state_, *context_, rate, detail_.get()); }, tire_);
  outputs_valid_ = false;
}

void TwoTrackModel::update_anchors() {
  constexpr double tolerance = 0.02;  // rad; series error below 1e-15 relative (see rotate())
  Anchors& a = anchors_;
  const double psi = state_[heading];
  if (!(std::abs(psi - a.heading) <= tolerance)) {
    a.heading = psi;
    a.sin_heading = portable::sin(psi);
    a.cos_heading = portable::cos(psi);
  }
  const double steer = steering_.road_wheel_angle(state_[column_angle]);
  if (!(std::abs(steer - a.steer) <= tolerance)) {
    double left = 0.0, right = 0.0, left_gain = 1.0, right_gain = 1.0;
    steering_.ackermann(steer, constants_->wheelbase, parameters_.chassis.track_front, left, right, left_gain,
                        right_gain);
    a.steer = steer;
    a.steer_angle = {left, right, 0.0, 0.0};
    a.steer_gain = {left_gain, right_gain, 0.0, 0.0};
    a.sin_steer = {portable::sin(left), portable::sin(right), 0.0, 0.0};
    a.cos_steer = {portable::cos(left), portable::cos(right), 1.0, 1.0};
  }
  if (inputs_.road.grade != a.grade) {
    a.grade = inputs_.road.grade;
    a.sin_grade = portable::sin(a.grade);
    a.cos_grade = portable::cos(a.grade);
  }
  if (inputs_.road.bank != a.bank) {
    a.bank = inputs_.road.bank;
    a.sin_bank = portable::sin(a.bank);
    a.cos_bank = portable::cos(a.bank);
  }
}

void TwoTrackModel::prepare_context(StageContext& context) const {
  const Constants& c = *constants_;
  const Anchors& a = anchors_;
  context.heading0 = a.heading;
  context.sin_heading0 = a.sin_heading;
  context.cos_heading0 = a.cos_heading;
  context.steer0 = a.steer;
  context.steer_angle0 = a.steer_angle;
  context.steer_gain = a.steer_gain;
  context.sin_steer0 = a.sin_steer;
  context.cos_steer0 = a.cos_steer;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const bool driven = drive_.share[i] > 0.0;
    context.capacity[i] = brakes_.capacity(i) + (drive_.park_lock && driven ? c.park_torque : 0.0);
    context.friction[i] = inputs_.road.friction_coefficient[i];
  }
  context.sin_grade = a.sin_grade;
  // Gravity in the road plane's frame (grade about y, then bank about x): -g sin(grade) along x,
  // -g cos(grade) sin(bank) along y, -g cos(grade) cos(bank) along the road normal.
  context.normal_gravity_factor = a.cos_grade * a.cos_bank;
  context.lateral_gravity = c.gravity * a.cos_grade * a.sin_bank;
  context.specific_force_x = specific_force_x_;
  context.specific_force_y = specific_force_y_;
  context.wind_x = inputs_.wind.velocity_x;
  context.wind_y = inputs_.wind.velocity_y;
}

namespace {
// The tires' steady-state forces; with `with_aligning` (MF 6.1 only) the front tires' aligning moments
// too (the rear ones' act on nothing modelled).
template <typename Tire>
PerWheel<TireForces> steady_forces(const Tire& tire, const PerWheel<TireInput>& inputs, bool with_aligning,
                                   PerWheel<TireAligning>& aligning) {
  if constexpr (std::is_same_v<Tire, MagicFormula6Tire>) {
    if (with_aligning) {
      return {tire.evaluate_with_aligning(inputs[wheel::front_left], wheel::front_left, aligning[wheel::front_left]),
              tire.evaluate_with_aligning(inputs[wheel::front_right], wheel::front_right, aligning[wheel::front_right]),
              tire.evaluate_on_wheel(inputs[wheel::rear_left], wheel::rear_left),
              tire.evaluate_on_wheel(inputs[wheel::rear_right], wheel::rear_right)};
    }
  }
  return tire.forces(inputs);
}
}  // namespace

template <bool with_detail, typename Tire>
void TwoTrackModel::derivative(const Tire& tire, const State& x, const StageContext& context, State& result,
                               Detail* detail) const {
  const Constants& c = *constants_;
  // Rates are collected in a local (which nothing else can alias, so the compiler keeps constants
  // and states in registers across the stores) and copied out at the end.
  State rate;
  const double vx = x[longitudinal_velocity];
  const double vy = x[lateral_velocity];
  const double r = x[yaw_rate];
  PerWheel<double> wheel_speeds, brake_deflections;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    wheel_speeds[i] = x[wheel_speed + static_cast<int>(i)];
    brake_deflections[i] = x[brake_deflection + static_cast<int>(i)];
  }

  // Road-wheel angles and their sin/cos, corrected from the sub-step start (no trig per stage).
  const double steer_delta = steering_.road_wheel_angle(x[column_angle]) - context.steer0;
  PerWheel<double> sin_steer{0.0, 0.0, 0.0, 0.0}, cos_steer{1.0, 1.0, 1.0, 1.0};
  for (std::size_t i = 0; i < 2; ++i) {
    two_track::rotate(context.sin_steer0[i], context.cos_steer0[i], context.steer_gain[i] * steer_delta, sin_steer[i],
                      cos_steer[i]);
  }

  const two_track::SuspensionTravel suspension = two_track::suspension_travel(c, x[roll], x[pitch]);

  // Aerodynamics from the air-relative velocity (the wind turned into the vehicle frame).
  double sin_heading = 0.0, cos_heading = 1.0;
  two_track::rotate(context.sin_heading0, context.cos_heading0, x[heading] - context.heading0, sin_heading,
                    cos_heading);
  double wind_along = 0.0, wind_across = 0.0;
  wind_in_vehicle_frame(context.wind_x, context.wind_y, sin_heading, cos_heading, wind_along, wind_across);
  const AeroForces aero = aerodynamics_.forces(vx, vy, wind_along, wind_across);
  const double drag = -aero.longitudinal;

  const PerWheel<double> load =
      two_track::wheel_loads(c, context, suspension, x[roll], x[roll_rate], x[pitch], x[pitch_rate], drag);

  // Tires: the steady-state forces the slip asks for, then what each carcass (the tire's own state)
  // transmits and how its deflection moves.
  const two_track::WheelSlip slip =
      two_track::wheel_slip(c, context, vx, vy, r, wheel_speeds, sin_steer, cos_steer, load, x[roll]);
  // With tires.aligning_torque = "tir" the tire also gives its aligning moment's parts (MF 6.1 only:
  // the loader allows it for no other tire).
  const bool tire_aligning = std::is_same_v<Tire, MagicFormula6Tire> && c.tire_aligning;
  PerWheel<TireAligning> aligning;  // filled only where tire_aligning
  const PerWheel<TireForces> steady = steady_forces(tire, slip.tire_input, tire_aligning, aligning);
  PerWheel<ContactForce> force;
  PerWheel<double> limit;  // N, the friction circle of each tire (mu Fz, or the tire model's own)
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const int s = static_cast<int>(i);
    limit[i] = tire.force_limit(slip.tire_input[i], steady[i]);
    const CarcassResponse response =
        carcass_.respond(i, steady[i], {x[tire_deflection_longitudinal + s], x[tire_deflection_lateral + s]},
                         slip.rolling_speed[i], limit[i]);
    rate[tire_deflection_longitudinal + s] = response.rate.longitudinal;
    rate[tire_deflection_lateral + s] = response.rate.lateral;
    force[i] = response.force;
  }

  const two_track::BodyForces body = two_track::body_forces(c, force, sin_steer, cos_steer, aero, drag);
  const two_track::BodyRates body_rate = two_track::body_rates(
      c, context, {vx, vy, r, sin_heading, cos_heading, x[roll], x[roll_rate], x[pitch], x[pitch_rate]}, body,
      suspension);
  rate[longitudinal_velocity] = body_rate.vx;
  rate[lateral_velocity] = body_rate.vy;
  rate[yaw_rate] = body_rate.r;
  rate[position_x] = body_rate.position_x;
  rate[position_y] = body_rate.position_y;
  rate[heading] = body_rate.heading;
  rate[roll] = body_rate.roll;
  rate[roll_rate] = body_rate.roll_rate;
  rate[pitch] = body_rate.pitch;
  rate[pitch_rate] = body_rate.pitch_rate;

  const two_track::WheelRates wheels = two_track::wheel_rates(c, context, drive_, driveline_coupling_, differentials_,
                                                              wheel_speeds, brake_deflections, load, force);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    rate[wheel_speed + static_cast<int>(i)] = wheels.wheel_acceleration[i];
    rate[brake_deflection + static_cast<int>(i)] = wheels.brake_deflection[i];
  }

  const double kingpin = tire_aligning ? two_track::kingpin_torque_of_tire(c, force, aligning)
                                       : two_track::kingpin_torque(c, force, limit);
  const SteeringTorques torques = steering_.derivative_in(x, steering_wheel_angle, steering_command_, kingpin, rate);

  if constexpr (with_detail) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      detail->longitudinal_force[i] = force[i].longitudinal;
      detail->lateral_force[i] = force[i].lateral;
      detail->vertical_force[i] = load[i];
      // Past a stop the linear share over-reads the travel (the tire takes the rest): report the
      // stop's position plus its compression.
      detail->suspension_travel[i] = std::clamp(suspension.travel[i], -c.rebound_travel[i], c.bump_travel[i]) +
                                     suspension.stop[i] * c.stop_compliance;
      detail->brake_torque[i] = std::abs(wheels.brake_torque[i]);
      detail->drive_torque[i] = drive_.share[i] * wheels.shaft;
      detail->road_wheel_angle[i] = i < 2 ? context.steer_angle0[i] + context.steer_gain[i] * steer_delta : 0.0;
      // Kinematic slip (slip velocity over rolling speed), with the rolling speed floored for display.
      const TireInput& input = slip.tire_input[i];
      const double sliding =
          std::max(std::abs(input.slip_velocity_longitudinal), std::abs(input.slip_velocity_lateral));
      const double display =
          1.0 / std::max(std::max(slip.rolling_speed[i], sliding * two_track::inverse_slip_limit), slip_display_speed);
      detail->slip_ratio[i] = input.slip_velocity_longitudinal * display;
      detail->camber[i] = input.camber;
      detail->tan_slip_angle[i] = input.slip_velocity_lateral * display;
    }
    detail->longitudinal_acceleration = rate[longitudinal_velocity] - r * vy;
    detail->lateral_acceleration = rate[lateral_velocity] + r * vx;
    detail->specific_force_x = body.specific_x;
    detail->specific_force_y = body.specific_y;
    detail->torsion_bar = torques.torsion_bar;
    detail->assist = torques.assist;
    detail->kingpin_torque = kingpin;
    detail->aero_longitudinal = aero.longitudinal;
    detail->aero_lateral = aero.lateral;
  } else {
    (void)detail;
  }
  result = rate;
}

void TwoTrackModel::step(const VehicleInputs& raw_inputs) {
  inputs_ = sanitize_inputs(raw_inputs);
  brakes_.update(inputs_);
  PerWheel<double> wheel_speeds;
  for (int i = 0; i < 4; ++i) wheel_speeds[static_cast<std::size_t>(i)] = state_[wheel_speed + i];
  drive_ = powertrain_.update(wheel_speeds, inputs_.accelerator_pedal, inputs_.direction, step_size_);
  {
    using namespace wheel;
    const PerWheel<double>& share = drive_.share;
    const PerWheel<double>& inverse = constants_->inverse_wheel_inertia;
    const double share_squared = (share[front_left] * share[front_left] * inverse[front_left] +
                                  share[front_right] * share[front_right] * inverse[front_right]) +
                                 (share[rear_left] * share[rear_left] * inverse[rear_left] +
                                  share[rear_right] * share[rear_right] * inverse[rear_right]);
    driveline_coupling_ = 1.0 / (1.0 + drive_.driveline_inertia * share_squared);
  }
  steering_command_ =
      steering_.begin_step(inputs_, state_, steering_wheel_angle, step_size_, state_[longitudinal_velocity]);

  std::visit([this](const auto& tire) { integrate(tire); }, tire_);
  SteeringSystem::end_step(steering_command_, inputs_, state_, steering_wheel_angle);
  ++steps_;
  outputs_valid_ = false;
}

template <typename Tire>
void TwoTrackModel::integrate(const Tire& tire) {
  RungeKuttaStages<State> k;
  for (int sub = 0; sub < substeps_; ++sub) {
    update_anchors();
    const StageContext& context = *context_;
    prepare_context(*context_);
    const auto stage = [&](const State& x, State& rate) { derivative<false>(tire, x, context, rate, nullptr); };
    if (sub + 1 < substeps_) {
      runge_kutta_step(state_, substep_, stage, k);
    } else {
      // The step's last stage (at its end time) also records what the outputs report.
      runge_kutta_step(
          state_, substep_, stage,
          [&](const State& x, State& rate) { derivative<true>(tire, x, context, rate, detail_.get()); }, k);
    }

    // Projection that keeps a discrete physical limit exact: a brake holds at most its capacity.
    for (int i = 0; i < 4; ++i) {
      const double limit = context.capacity[static_cast<std::size_t>(i)] / constants_->hold_stiffness;
      state_[brake_deflection + i] = std::clamp(state_[brake_deflection + i], -limit, limit);
    }
    // Specific forces for the next sub-step's geometric load transfer: RK4-weighted mean over this one.
    specific_force_x_ = k.mean_rate(longitudinal_velocity) - state_[yaw_rate] * state_[lateral_velocity] +
                        constants_->gravity * context.sin_grade;
    specific_force_y_ = k.mean_rate(lateral_velocity) + state_[yaw_rate] * state_[longitudinal_velocity];
    // (skipped on a level road, where adding +0 would turn a -0 into +0 and break bitwise mirroring)
    if (context.lateral_gravity != 0.0) specific_force_y_ += context.lateral_gravity;
  }
}

const VehicleOutputs& TwoTrackModel::outputs() const {
  if (!outputs_valid_) fill_outputs();
  return outputs_;
}

void TwoTrackModel::fill_outputs() const {
  const Detail& detail = *detail_;
  const Constants& c = *constants_;
  VehicleOutputs& o = outputs_;
  o.time = time();
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const int s = static_cast<int>(i);
    o.wheel_angular_speed[i] = state_[wheel_speed + s];
    o.wheel_circumferential_speed[i] = state_[wheel_speed + s] * c.radius;
    o.road_wheel_angle[i] = detail.road_wheel_angle[i];
    o.tire_longitudinal_force[i] = detail.longitudinal_force[i];
    o.tire_lateral_force[i] = detail.lateral_force[i];
    o.tire_vertical_force[i] = detail.vertical_force[i];
    o.suspension_travel[i] = detail.suspension_travel[i];
    o.slip_angle[i] = portable::atan(detail.tan_slip_angle[i]);
    o.slip_ratio[i] = detail.slip_ratio[i];
    o.camber[i] = detail.camber[i];
    o.brake_pressure[i] = brakes_.pressure()[i];
    o.brake_torque[i] = detail.brake_torque[i];
    o.drive_torque[i] = detail.drive_torque[i];
  }
  o.vehicle_speed = state_[longitudinal_velocity];
  o.lateral_velocity = state_[lateral_velocity];
  o.yaw_rate = state_[yaw_rate];
  o.longitudinal_acceleration = detail.longitudinal_acceleration;
  o.lateral_acceleration = detail.lateral_acceleration;
  o.sideslip_angle = portable::atan2(state_[lateral_velocity], std::abs(state_[longitudinal_velocity]));
  o.roll_angle = state_[roll];
  o.roll_rate = state_[roll_rate];
  o.pitch_angle = state_[pitch];
  o.pitch_rate = state_[pitch_rate];
  o.position_x = state_[position_x];
  o.position_y = state_[position_y];
  o.heading = state_[heading];
  o.steering_wheel_angle = state_[steering_wheel_angle];
  o.steering_wheel_rate = state_[steering_wheel_rate];
  o.column_torque = detail.torsion_bar;
  o.self_aligning_torque = detail.kingpin_torque;
  o.assist_torque = detail.assist;
  o.gear = drive_.gear;
  o.engine_speed = drive_.engine_speed;
  o.aerodynamic_force_longitudinal = detail.aero_longitudinal;
  o.aerodynamic_force_lateral = detail.aero_lateral;
  outputs_valid_ = true;
}

}  // namespace hilemu::emulator
