#include "emulator/two_track_model.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/aerodynamics.hpp"
#include "emulator/runge_kutta.hpp"
#include "emulator/vehicle_input_sanitizer.hpp"

namespace hilemu::emulator {

namespace {
constexpr double rolling_resistance_smoothing = 1.0;  // rad/s, sign regularisation of rolling resistance
// The kinematic slip handed to the tire model is bounded by +-50 (a wheel spinning on the spot): the
// reference speed never falls below |slip velocity| / 50, so 0/0 never occurs while anything slides.
constexpr double inverse_slip_limit = 1.0 / 50.0;
// Reported slip ratio and slip angle divide by at least this speed, so that they read 0 (not noise)
// on a car at rest; above it they are the exact kinematic values. m/s.
constexpr double slip_display_speed = 0.1;
constexpr double minimum_reference_speed = 1e-12;  // m/s

double series(double a, double b) { return a * b / (a + b); }

// sin and cos of (angle0 + delta) from those of angle0, for the small |delta| of one sub-step.
inline void rotate(double sin0, double cos0, double delta, double& sine, double& cosine) {
  const double d2 = delta * delta;
  const double cos_delta = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
  const double sin_delta = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
  sine = sin0 * cos_delta + cos0 * sin_delta;
  cosine = cos0 * cos_delta - sin0 * sin_delta;
}
}  // namespace

struct TwoTrackModel::Constants {
  double mass, inverse_mass, gravity;
  double front, rear, wheelbase, inverse_wheelbase, half_track_front, half_track_rear;
  double inverse_track_front, inverse_track_rear;
  PerWheel<double> x, y;                       // wheel positions relative to the CG
  double static_load_front, static_load_rear;  // N per axle on level ground
  double sprung_mass, roll_arm, pitch_arm;
  double roll_stiffness_front, roll_stiffness_rear, roll_damping_front, roll_damping_rear;
  double roll_stiffness, roll_damping, pitch_stiffness, pitch_damping;
  double geometric_lateral_front, geometric_lateral_rear, geometric_longitudinal;
  // Suspension travel (m, positive = compression) per rad of body roll / pitch: the suspension's share
  // of the angle (the tire is in series) times the lever arm; the stops (in series with the tire).
  double travel_per_roll_front, travel_per_roll_rear, travel_per_pitch_front, travel_per_pitch_rear;
  PerWheel<double> bump_travel, rebound_travel;
  double free_travel_front, free_travel_rear;  // m, the smaller of bump and rebound travel
  double stop_stiffness, stop_compliance;      // series(stop, tire) N/m; 1/stop m/N (the stop's own)
  double inverse_roll_inertia, inverse_pitch_inertia, inverse_yaw_inertia;
  double drag_height;
  double radius, rolling_resistance;
  PerWheel<double> inverse_wheel_inertia;
  // Tire carcass stiffness k = C/sigma (N/m), C the slip stiffness at the static load on a dry road.
  PerWheel<double> carcass_stiffness_x, carcass_stiffness_y;
  PerWheel<double> inverse_carcass_x, inverse_carcass_y;
  double inverse_relaxation_x, inverse_relaxation_y, damping_time, inverse_damping_speed;
  double max_relaxation_rate;  // 1/s, numerical floor of the deflection's time constant (half a sub-step)
  double inverse_peak_slip, static_friction_speed;  // falling force-slip curves at low speed
  double pneumatic_trail, mechanical_trail;
  double hold_stiffness, hold_damping, park_torque;
};

// Held over one sub-step.
struct TwoTrackModel::StageContext {
  double heading0, sin_heading0, cos_heading0;
  double steer0;  // mean road-wheel angle at the sub-step start
  PerWheel<double> steer_angle0, sin_steer0, cos_steer0, steer_gain;
  PerWheel<double> capacity;  // N·m, brake + park lock
  PerWheel<double> friction;
  double sin_grade;
  double normal_gravity_factor;               // cos(grade) cos(bank): the share of the weight on the road normal
  double lateral_gravity;                     // m/s^2, g cos(grade) sin(bank): gravity towards -y
  double specific_force_x, specific_force_y;  // previous sub-step, for geometric load transfer
  double wind_x, wind_y;                      // m/s, earth frame
};

// Everything the outputs need besides the state.
struct TwoTrackModel::Detail {
  PerWheel<double> longitudinal_force, lateral_force, vertical_force, brake_torque, drive_torque, road_wheel_angle;
  PerWheel<double> slip_ratio, slip_angle, suspension_travel;
  double longitudinal_acceleration, lateral_acceleration, specific_force_x, specific_force_y;
  double torsion_bar, assist, kingpin_torque;
  double aero_longitudinal, aero_lateral;
};

TwoTrackModel::TwoTrackModel(const VehicleParameters& parameters, double step_size)
    : parameters_(parameters),
      step_size_(step_size),
      substeps_(std::max(1, static_cast<int>(std::ceil(step_size / parameters.integration.max_internal_step - 1e-9)))),
      substep_(step_size / substeps_),
      tire_(make_tire(parameters.tires)),
      aerodynamics_(parameters.aero),
      brakes_(parameters.brakes, step_size),
      powertrain_(parameters.powertrain),
      differentials_(parameters.powertrain.differential, substep_),
      steering_(parameters.steering),
      constants_(std::make_unique<Constants>()),
      context_(std::make_unique<StageContext>()) {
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
  c.inverse_relaxation_x = 1.0 / parameters.tires.relaxation_length_longitudinal;
  c.inverse_relaxation_y = 1.0 / parameters.tires.relaxation_length_lateral;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    // The carcass is a structural spring: its stiffness is the tire's slip stiffness at the static
    // load on a dry road divided by the relaxation length (the relaxation length is quoted there).
    const Axle axle = axle_of(i);
    const double static_load = 0.5 * (wheel::is_front(i) ? c.static_load_front : c.static_load_rear);
    c.carcass_stiffness_x[i] = tire.longitudinal_stiffness(axle, static_load) * c.inverse_relaxation_x;
    c.carcass_stiffness_y[i] = tire.cornering_stiffness(axle, static_load) * c.inverse_relaxation_y;
    c.inverse_carcass_x[i] = 1.0 / c.carcass_stiffness_x[i];
    c.inverse_carcass_y[i] = 1.0 / c.carcass_stiffness_y[i];
  }
  c.max_relaxation_rate = 2.0 / substep_;
  c.inverse_peak_slip = 1.0 / tire.peak_slip();  // 0 for curves that never fall
  c.static_friction_speed = parameters.tires.static_friction_speed;
  c.damping_time = parameters.tires.low_speed_damping_time;
  c.inverse_damping_speed = 1.0 / parameters.tires.low_speed_damping_speed;
  c.pneumatic_trail = parameters.tires.pneumatic_trail;
  c.mechanical_trail = parameters.tires.mechanical_trail;
  c.hold_stiffness = parameters.brakes.hold_stiffness;
  c.hold_damping = parameters.brakes.hold_damping;
  c.park_torque = parameters.brakes.park_holding_torque;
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
  outputs_valid_ = false;
}

void TwoTrackModel::update_anchors() {
  constexpr double tolerance = 0.02;  // rad; series error below 1e-15 relative (see rotate())
  Anchors& a = anchors_;
  const double psi = state_[heading];
  if (!(std::abs(psi - a.heading) <= tolerance)) {
    a.heading = psi;
    a.sin_heading = std::sin(psi);
    a.cos_heading = std::cos(psi);
  }
  const double steer = steering_.road_wheel_angle(state_[column_angle]);
  if (!(std::abs(steer - a.steer) <= tolerance)) {
    double left = 0.0, right = 0.0, left_gain = 1.0, right_gain = 1.0;
    steering_.ackermann(steer, constants_->wheelbase, parameters_.chassis.track_front, left, right, left_gain,
                        right_gain);
    a.steer = steer;
    a.steer_angle = {left, right, 0.0, 0.0};
    a.steer_gain = {left_gain, right_gain, 0.0, 0.0};
    a.sin_steer = {std::sin(left), std::sin(right), 0.0, 0.0};
    a.cos_steer = {std::cos(left), std::cos(right), 1.0, 1.0};
  }
  if (inputs_.road.grade != a.grade) {
    a.grade = inputs_.road.grade;
    a.sin_grade = std::sin(a.grade);
    a.cos_grade = std::cos(a.grade);
  }
  if (inputs_.road.bank != a.bank) {
    a.bank = inputs_.road.bank;
    a.sin_bank = std::sin(a.bank);
    a.cos_bank = std::cos(a.bank);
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

template <bool with_detail, typename Tire>
void TwoTrackModel::derivative(const Tire& tire, const State& x, const StageContext& context, State& result,
                               Detail* detail) const {
  using namespace wheel;
  const Constants& c = *constants_;
  // Rates are collected in a local (which nothing else can alias, so the compiler keeps constants
  // and states in registers across the stores) and copied out at the end.
  State rate;
  const double vx = x[longitudinal_velocity];
  const double vy = x[lateral_velocity];
  const double r = x[yaw_rate];

  // Road-wheel angles and their sin/cos, corrected from the sub-step start (no trig per stage).
  const double steer_delta = steering_.road_wheel_angle(x[column_angle]) - context.steer0;
  PerWheel<double> sin_steer{0.0, 0.0, 0.0, 0.0}, cos_steer{1.0, 1.0, 1.0, 1.0};
  for (std::size_t i = 0; i < 2; ++i) {
    rotate(context.sin_steer0[i], context.cos_steer0[i], context.steer_gain[i] * steer_delta, sin_steer[i],
           cos_steer[i]);
  }

  // Suspension travel at each wheel from body roll (positive = right side down) and pitch (nose
  // down), and the bump/rebound stop forces beyond the travel limits (positive pushes the body up).
  // Their moments resist roll and pitch and transfer load like the springs do.
  const double roll_front = c.travel_per_roll_front * x[roll], roll_rear = c.travel_per_roll_rear * x[roll];
  const double pitch_front = c.travel_per_pitch_front * x[pitch], pitch_rear = c.travel_per_pitch_rear * x[pitch];
  const PerWheel<double> travel{pitch_front - roll_front, pitch_front + roll_front, -pitch_rear - roll_rear,
                                -pitch_rear + roll_rear};
  PerWheel<double> stop{0.0, 0.0, 0.0, 0.0};
  double stop_roll_front = 0.0, stop_roll_rear = 0.0, stop_pitch = 0.0;
  // Skipped (with exactly the same zero result) while no wheel can be past a stop.
  if (std::abs(roll_front) + std::abs(pitch_front) > c.free_travel_front ||
      std::abs(roll_rear) + std::abs(pitch_rear) > c.free_travel_rear) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      stop[i] = c.stop_stiffness *
                (std::max(0.0, travel[i] - c.bump_travel[i]) + std::min(0.0, travel[i] + c.rebound_travel[i]));
    }
    stop_roll_front = c.half_track_front * (stop[front_right] - stop[front_left]);
    stop_roll_rear = c.half_track_rear * (stop[rear_right] - stop[rear_left]);
    stop_pitch = c.front * (stop[front_left] + stop[front_right]) - c.rear * (stop[rear_left] + stop[rear_right]);
  }

  // Aerodynamics from the air-relative velocity (the wind turned into the vehicle frame).
  double sin_heading = 0.0, cos_heading = 1.0;
  rotate(context.sin_heading0, context.cos_heading0, x[heading] - context.heading0, sin_heading, cos_heading);
  double wind_along = 0.0, wind_across = 0.0;
  wind_in_vehicle_frame(context.wind_x, context.wind_y, sin_heading, cos_heading, wind_along, wind_across);
  const AeroForces aero = aerodynamics_.forces(vx, vy, wind_along, wind_across);
  const double drag = -aero.longitudinal;

  // Vertical loads: static + elastic transfer (roll/pitch states and the stops) + geometric transfer
  // (previous sub-step's specific force) + aero drag; clipped at zero (a lifted wheel).
  // A transfer larger than an axle's (or a wheel's) load lifts it: the transfer is clipped there, so
  // the lifted wheel carries exactly zero and the total stays m*g*cos(grade)*cos(bank).
  const double static_front = c.static_load_front * context.normal_gravity_factor;
  const double static_rear = c.static_load_rear * context.normal_gravity_factor;
  const double pitch_transfer =
      std::clamp(((c.pitch_stiffness * x[pitch] + c.pitch_damping * x[pitch_rate] + stop_pitch) -
                  (c.geometric_longitudinal * context.specific_force_x + c.drag_height * drag)) *
                     c.inverse_wheelbase,
                 -static_front, static_rear);
  const double axle_front = static_front + pitch_transfer;
  const double axle_rear = static_rear - pitch_transfer;
  const double half_front = 0.5 * axle_front, half_rear = 0.5 * axle_rear;
  const double lateral_front = std::clamp((c.roll_stiffness_front * x[roll] + c.roll_damping_front * x[roll_rate] +
                                           stop_roll_front + c.geometric_lateral_front * context.specific_force_y) *
                                              c.inverse_track_front,
                                          -half_front, half_front);
  const double lateral_rear = std::clamp((c.roll_stiffness_rear * x[roll] + c.roll_damping_rear * x[roll_rate] +
                                          stop_roll_rear + c.geometric_lateral_rear * context.specific_force_y) *
                                             c.inverse_track_rear,
                                         -half_rear, half_rear);
  const PerWheel<double> load{half_front - lateral_front, half_front + lateral_front, half_rear - lateral_rear,
                              half_rear + lateral_rear};

  // Wheel-centre velocities in the wheel frames and the kinematic slips the tire model sees: slip
  // velocity of the rim over the road divided by the rolling speed (docs/model.md section 4).
  PerWheel<TireInput> tire_input;
  PerWheel<double> rolling_speed, reference_speed, slip_velocity_longitudinal, slip_velocity_lateral;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const double vx_centre = vx - r * c.y[i];
    const double vy_centre = vy + r * c.x[i];
    const bool steered = wheel::is_front(i);  // rear wheels: cos = 1, sin = 0 exactly
    const double vx_wheel = steered ? vx_centre * cos_steer[i] + vy_centre * sin_steer[i] : vx_centre;
    const double vy_wheel = steered ? vy_centre * cos_steer[i] - vx_centre * sin_steer[i] : vy_centre;
    const double speed = std::abs(vx_wheel);
    const double slip_velocity_x = x[wheel_speed + static_cast<int>(i)] * c.radius - vx_wheel;  // positive driving
    const double slip_velocity_y = -vy_wheel;  // positive makes a positive (leftward) force
    // Below the static-friction speed a slip past the force peak is read as the peak slip: the
    // falling branch of a force-slip curve is a sliding-speed effect, absent while sliding slowly.
    const double sliding = std::max(std::abs(slip_velocity_x), std::abs(slip_velocity_y));
    // The floor only avoids 0/0 in the tire models: the slip then reads 0, and the relaxation rate
    // it sets is negligible.
    rolling_speed[i] = speed;
    reference_speed[i] = std::max(std::max(std::max(speed, sliding * inverse_slip_limit),
                                           std::min(sliding * c.inverse_peak_slip, c.static_friction_speed)),
                                  minimum_reference_speed);
    slip_velocity_longitudinal[i] = slip_velocity_x;
    slip_velocity_lateral[i] = slip_velocity_y;
  }
  for (std::size_t i = 0; i < wheel::count; ++i) {
    tire_input[i] = {slip_velocity_longitudinal[i], slip_velocity_lateral[i], reference_speed[i], load[i],
                     context.friction[i]};
  }
  const PerWheel<TireForces> steady = tire.forces(tire_input);

  // Carcass: a massless contact point on a spring-damper (k, c = k*tau) that the road drags with the
  // steady-state force law. The deflection u relaxes towards F_ss/k at the rate |V_s| k/|F_ss|
  // (= |v|/sigma in the linear range: the classical relaxation length; faster by the secant ratio
  // once the patch slides, so it never holds more deflection than friction can load it with); the
  // force is k*u + c*du/dt (docs/model.md section 4).
  PerWheel<TireForces> force;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const int s = static_cast<int>(i);
    double relax_x = steady[i].longitudinal_relaxation_speed * c.inverse_relaxation_x;
    double relax_y = steady[i].lateral_relaxation_speed * c.inverse_relaxation_y;
    // Below v_d the carcass damper tau(v) = tau0 (1 - v/v_d)^2 (C1 at v_d) acts; in series with it
    // the deflection relaxes at most at 1/tau.
    const double speed_fraction = rolling_speed[i] * c.inverse_damping_speed;
    const double fade = speed_fraction < 1.0 ? 1.0 - speed_fraction : 0.0;
    const double damping = c.damping_time * fade * fade;
    if (damping > 0.0) {
      relax_x = relax_x / (1.0 + damping * relax_x);
      relax_y = relax_y / (1.0 + damping * relax_y);
    }
    relax_x = std::min(relax_x, c.max_relaxation_rate);
    relax_y = std::min(relax_y, c.max_relaxation_rate);
    const double deflection_x = x[tire_deflection_longitudinal + s];
    const double deflection_y = x[tire_deflection_lateral + s];
    const double deflection_rate_x = relax_x * (steady[i].longitudinal * c.inverse_carcass_x[i] - deflection_x);
    const double deflection_rate_y = relax_y * (steady[i].lateral * c.inverse_carcass_y[i] - deflection_y);
    rate[tire_deflection_longitudinal + s] = deflection_rate_x;
    rate[tire_deflection_lateral + s] = deflection_rate_y;
    double fx = c.carcass_stiffness_x[i] * deflection_x;
    double fy = c.carcass_stiffness_y[i] * deflection_y;
    if (damping > 0.0) {
      fx = c.carcass_stiffness_x[i] * (deflection_x + damping * deflection_rate_x);
      fy = c.carcass_stiffness_y[i] * (deflection_y + damping * deflection_rate_y);
    }
    // The contact patch transmits at most mu*Fz (a lifted wheel: exactly nothing).
    const double limit = context.friction[i] * load[i];
    const double squared = fx * fx + fy * fy;
    if (!(limit > 0.0)) {
      fx = fy = 0.0;
    } else if (squared > limit * limit) {
      const double scale = limit / std::sqrt(squared);
      fx *= scale;
      fy *= scale;
    }
    force[i] = {fx, fy};
  }

  // Forces in the vehicle frame.
  PerWheel<double> fx_body, fy_body;
  for (std::size_t i = 0; i < 2; ++i) {
    fx_body[i] = force[i].longitudinal * cos_steer[i] - force[i].lateral * sin_steer[i];
    fy_body[i] = force[i].longitudinal * sin_steer[i] + force[i].lateral * cos_steer[i];
  }
  for (std::size_t i = 2; i < wheel::count; ++i) {
    fx_body[i] = force[i].longitudinal;
    fy_body[i] = force[i].lateral;
  }
  // Left/right pairs are summed first so that mirrored inputs give exactly mirrored results.
  const double sum_fx = (fx_body[front_left] + fx_body[front_right]) + (fx_body[rear_left] + fx_body[rear_right]);
  const double sum_fy = (fy_body[front_left] + fy_body[front_right]) + (fy_body[rear_left] + fy_body[rear_right]);
  const double yaw_moment =
      ((c.front * (fy_body[front_left] + fy_body[front_right]) - c.rear * (fy_body[rear_left] + fy_body[rear_right])) +
       (c.half_track_front * (fx_body[front_right] - fx_body[front_left]) +
        c.half_track_rear * (fx_body[rear_right] - fx_body[rear_left]))) +
      aero.yaw_moment;
  const double specific_x = (sum_fx - drag) * c.inverse_mass;  // what an accelerometer reads
  const double specific_y = (sum_fy + aero.lateral) * c.inverse_mass;

  // seed 000 eqs. (1)-(4) corrected (docs/model.md section 3), with gravity in the road plane: the grade
  // as seed 002 eq. (2.3), the bank decomposed the same way one axis on.
  rate[longitudinal_velocity] = specific_x - c.gravity * context.sin_grade + r * vy;
  rate[lateral_velocity] = specific_y - context.lateral_gravity - r * vx;
  rate[yaw_rate] = yaw_moment * c.inverse_yaw_inertia;

  rate[position_x] = vx * cos_heading - vy * sin_heading;
  rate[position_y] = vx * sin_heading + vy * cos_heading;
  rate[heading] = r;

  // Roll and pitch of the sprung mass (seed 000 eqs. 14-15 with ISO signs, a_x in the pitch equation).
  const double gravity_roll = c.sprung_mass * c.roll_arm;
  const double gravity_pitch = c.sprung_mass * c.pitch_arm;
  rate[roll] = x[roll_rate];
  rate[roll_rate] = (gravity_roll * (specific_y + c.gravity * x[roll]) - c.roll_stiffness * x[roll] -
                     c.roll_damping * x[roll_rate] - (stop_roll_front + stop_roll_rear)) *
                    c.inverse_roll_inertia;
  rate[pitch] = x[pitch_rate];
  rate[pitch_rate] = (gravity_pitch * (c.gravity * x[pitch] - specific_x) - c.pitch_stiffness * x[pitch] -
                      c.pitch_damping * x[pitch_rate] - stop_pitch) *
                     c.inverse_pitch_inertia;

  // Wheels: external torque on each, then the driveline couples the driven wheels (seed 002 eq. 2.7
  // generalised to open differentials: the driveline inertia resists only the share-weighted speed).
  PerWheel<double> external, brake;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const int s = static_cast<int>(i);
    const double omega = x[wheel_speed + s];
    brake[i] = brake_torque(x[brake_deflection + s], omega, context.capacity[i], c.hold_stiffness, c.hold_damping);
    rate[brake_deflection + s] =
        brake_deflection_rate(x[brake_deflection + s], omega, context.capacity[i], c.hold_stiffness);
    // Rolling resistance opposes the rotation; its sign is regularised linearly near standstill.
    const double direction = std::clamp(omega * (1.0 / rolling_resistance_smoothing), -1.0, 1.0);
    const double rolling = -c.rolling_resistance * load[i] * c.radius * direction;
    // seed 000 eqs. (16)-(17) with the tire force opposing the rotation: I*domega = T_drive - T_brake - Fx*R
    external[i] = brake[i] + rolling - force[i].longitudinal * c.radius;
  }
  const PerWheel<double>& share = drive_.share;
  const double weighted = (share[front_left] * external[front_left] * c.inverse_wheel_inertia[front_left] +
                           share[front_right] * external[front_right] * c.inverse_wheel_inertia[front_right]) +
                          (share[rear_left] * external[rear_left] * c.inverse_wheel_inertia[rear_left] +
                           share[rear_right] * external[rear_right] * c.inverse_wheel_inertia[rear_right]);
  const double shaft = (drive_.wheel_torque - drive_.driveline_inertia * weighted) * driveline_coupling_;
  PerWheel<double> wheel_torque;
  for (std::size_t i = 0; i < wheel::count; ++i) wheel_torque[i] = share[i] * shaft + external[i];
  if (!differentials_.all_open()) {  // limited-slip / locked axles move torque between their wheels
    PerWheel<double> speed, drive;
    for (std::size_t i = 0; i < wheel::count; ++i) {
      speed[i] = x[wheel_speed + static_cast<int>(i)];
      drive[i] = share[i] * shaft;
    }
    differentials_.couple(speed, drive, c.inverse_wheel_inertia, wheel_torque);
  }
  for (std::size_t i = 0; i < wheel::count; ++i) {
    rate[wheel_speed + static_cast<int>(i)] = wheel_torque[i] * c.inverse_wheel_inertia[i];
  }

  // Steering: aligning torque of the front tires about the kingpins, pneumatic trail falling with
  // lateral utilisation |F_y|/(mu Fz) (<= 1: the carcass force is limited to mu Fz above), seed 001
  // eq. (2.4): sum of (t_p (1 - |F_y|/(mu Fz)) + t_m) F_y, with one division for both wheels.
  double kingpin = 0.0;
  {
    const double left = force[front_left].lateral, right = force[front_right].lateral;
    const double limit_left = context.friction[front_left] * load[front_left];
    const double limit_right = context.friction[front_right] * load[front_right];
    double utilised_left = 0.0, utilised_right = 0.0;  // F_y |F_y| / (mu Fz)
    if (limit_left > 0.0 && limit_right > 0.0) {
      const double inverse = 1.0 / (limit_left * limit_right);
      utilised_left = left * std::abs(left) * limit_right * inverse;
      utilised_right = right * std::abs(right) * limit_left * inverse;
    }
    const double trail = c.pneumatic_trail + c.mechanical_trail;
    kingpin = (trail * left - c.pneumatic_trail * utilised_left) + (trail * right - c.pneumatic_trail * utilised_right);
    if (!(limit_left > 0.0 && limit_right > 0.0)) {  // a lifted front wheel: only the other one acts
      kingpin = 0.0;
      if (limit_left > 0.0) kingpin = trail * left - c.pneumatic_trail * left * std::abs(left) / limit_left;
      if (limit_right > 0.0) kingpin = trail * right - c.pneumatic_trail * right * std::abs(right) / limit_right;
    }
  }
  const SteeringTorques torques = steering_.derivative_in(x, steering_wheel_angle, steering_command_, kingpin, rate);

  if constexpr (with_detail) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      detail->longitudinal_force[i] = force[i].longitudinal;
      detail->lateral_force[i] = force[i].lateral;
      detail->vertical_force[i] = load[i];
      // Past a stop the linear share over-reads the travel (the tire takes the rest): report the
      // stop's position plus its compression.
      detail->suspension_travel[i] =
          std::clamp(travel[i], -c.rebound_travel[i], c.bump_travel[i]) + stop[i] * c.stop_compliance;
      detail->brake_torque[i] = std::abs(brake[i]);
      detail->drive_torque[i] = share[i] * shaft;
      detail->road_wheel_angle[i] = i < 2 ? context.steer_angle0[i] + context.steer_gain[i] * steer_delta : 0.0;
      // Kinematic slip (slip velocity over rolling speed), with the rolling speed floored for display.
      const double sliding = std::max(std::abs(slip_velocity_longitudinal[i]), std::abs(slip_velocity_lateral[i]));
      const double display =
          1.0 / std::max(std::max(rolling_speed[i], sliding * inverse_slip_limit), slip_display_speed);
      detail->slip_ratio[i] = slip_velocity_longitudinal[i] * display;
      detail->slip_angle[i] = std::atan(slip_velocity_lateral[i] * display);
    }
    detail->longitudinal_acceleration = rate[longitudinal_velocity] - r * vy;
    detail->lateral_acceleration = rate[lateral_velocity] + r * vx;
    detail->specific_force_x = specific_x;
    detail->specific_force_y = specific_y;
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
    runge_kutta_step(
        state_, substep_, [&](const State& x, State& rate) { derivative<false>(tire, x, context, rate, nullptr); }, k);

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
  StageContext context;
  prepare_context(context);
  State rate;
  Detail detail;
  std::visit([&](const auto& tire) { derivative<true>(tire, state_, context, rate, &detail); }, tire_);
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
    o.slip_angle[i] = detail.slip_angle[i];
    o.slip_ratio[i] = detail.slip_ratio[i];
    o.brake_pressure[i] = brakes_.pressure()[i];
    o.brake_torque[i] = detail.brake_torque[i];
    o.drive_torque[i] = detail.drive_torque[i];
  }
  o.vehicle_speed = state_[longitudinal_velocity];
  o.lateral_velocity = state_[lateral_velocity];
  o.yaw_rate = state_[yaw_rate];
  o.longitudinal_acceleration = detail.longitudinal_acceleration;
  o.lateral_acceleration = detail.lateral_acceleration;
  o.sideslip_angle = std::atan2(state_[lateral_velocity], std::abs(state_[longitudinal_velocity]));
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
