#include "emulator/manoeuvres/manoeuvre_driver.hpp"

#include <algorithm>
#include <cmath>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

bool condition_holds(const PhaseEnd& end, const VehicleOutputs& outputs, const PathFollower* follower) {
  if (end.speed_at_least && outputs.vehicle_speed >= *end.speed_at_least) return true;
  if (end.speed_at_most && outputs.vehicle_speed <= *end.speed_at_most) return true;
  if (end.ground_speed_at_most &&
      portable::hypot(outputs.vehicle_speed, outputs.lateral_velocity) <= *end.ground_speed_at_most)
    return true;
  if (end.path_offset_above && follower && std::abs(follower->lateral_offset()) > *end.path_offset_above) return true;
  return false;
}

}  // namespace

ManoeuvreDriver::ManoeuvreDriver(const Manoeuvre& manoeuvre, const VehicleParameters& parameters,
                                 const SpeedControllerSettings& speed_controller, std::shared_ptr<const Road> road,
                                 double dt)
    : manoeuvre_(manoeuvre),
      parameters_(&parameters),
      speed_settings_(speed_controller),
      layout_(road ? std::move(road) : manoeuvre.road_layout),
      dt_(dt),
      speed_controller_(parameters, speed_settings_) {}

void ManoeuvreDriver::reset(const VehicleOutputs& outputs) {
  speed_controller_ = SpeedController(*parameters_, speed_settings_);
  follower_.reset();
  stability_.reset();
  anti_lock_.reset();
  target_now_ = target_ahead_ = ProfileSample{};
  if (manoeuvre_.stability_control) stability_.emplace(*manoeuvre_.stability_control);
  road_conditions_ = manoeuvre_.road;
  road_.reset();
  // A road layout (the run's, else the manoeuvre's own) is looked up under the wheels each step;
  // without one the road stays exactly manoeuvre.road.
  if (layout_) {
    road_.emplace(layout_, *parameters_);
    road_->reset(outputs);
    road_conditions_ = road_->conditions();
  }
  command_ = DriverCommand{};
  pedals_ = PedalCommand{};
  entry_pedals_ = PedalCommand{};
  esc_ = EscRequest{};
  phase_ = -1;
  step_ = 0;
  steps_ = 0;
  condition_step_ = -1;
  phase_ended_ = false;
}

bool ManoeuvreDriver::begin_next_phase(const VehicleOutputs& entry) {
  if (phase_ + 1 >= static_cast<int>(manoeuvre_.phases.size())) {
    phase_ = static_cast<int>(manoeuvre_.phases.size());
    return false;
  }
  const auto p = static_cast<std::size_t>(++phase_);
  const Phase& phase = manoeuvre_.phases[p];
  entry_pedals_ = pedals_;
  // The speed controller keeps its state across consecutive closed-loop phases and starts empty at the
  // beginning. After an open-loop phase it starts empty too when its feed-forward carries the steady
  // state (a driver lifting off after a full-throttle launch); without feed-forward it takes over
  // bumplessly, from the pedal and pressure then held.
  const bool closed_loop = std::holds_alternative<SpeedTracking>(phase.longitudinal);
  const bool was_closed_loop = p > 0 && std::holds_alternative<SpeedTracking>(manoeuvre_.phases[p - 1].longitudinal);
  if (closed_loop && !was_closed_loop) {
    if (p == 0 || speed_settings_.feedforward) {
      speed_controller_.reset(entry);
    } else {
      speed_controller_.reset(entry, pedals_);
    }
  }
  if (const auto* follow = std::get_if<FollowPath>(&phase.steering)) {
    if (!follower_ || &follower_->path() != follow->path.get()) {
      follower_ = std::make_unique<PathFollower>(follow->path, *parameters_, follow->settings);
      follower_->reset(entry);
    }
  }
  anti_lock_.reset();
  if (const auto* step = std::get_if<PedalStep>(&phase.longitudinal); step && step->anti_lock) {
    anti_lock_.emplace(*parameters_, step->anti_lock_settings);
  }
  target_now_ = target_ahead_ = ProfileSample{};
  steps_ = std::max(0LL, std::llround(phase.duration / dt_));
  step_ = 0;
  condition_step_ = -1;
  phase_ended_ = false;
  return true;
}

bool ManoeuvreDriver::phase_running() const noexcept {
  return phase_ >= 0 && phase_ < static_cast<int>(manoeuvre_.phases.size()) && step_ < steps_ && !phase_ended_;
}

bool ManoeuvreDriver::next_step(const VehicleOutputs& outputs) {
  while (!phase_running()) {
    if (!begin_next_phase(outputs)) return false;
  }
  return true;
}

const DriverCommand& ManoeuvreDriver::command(const VehicleOutputs& outputs, VehicleInputs& inputs,
                                              bool keep_active_esc) {
  const Phase& phase = manoeuvre_.phases[static_cast<std::size_t>(phase_)];
  const double phase_time = static_cast<double>(step_) * dt_;
  command_ = DriverCommand{};
  command_.phase = phase_;
  if (const auto* tracking = std::get_if<SpeedTracking>(&phase.longitudinal)) {
    double target_acceleration = 0.0;
    const double target = target_speed(tracking->target_speed, phase_time, target_acceleration);
    pedals_ = speed_controller_.update(target, target_acceleration, outputs, dt_);
    command_.target_speed = target;
  } else {
    const auto& step = std::get<PedalStep>(phase.longitudinal);
    const double fraction = step.rise_time > 0.0 ? std::min(1.0, phase_time / step.rise_time) : 1.0;
    pedals_.accelerator_pedal =
        entry_pedals_.accelerator_pedal + fraction * (step.accelerator_pedal - entry_pedals_.accelerator_pedal);
    pedals_.master_cylinder_pressure =
        entry_pedals_.master_cylinder_pressure +
        fraction * (step.master_cylinder_pressure - entry_pedals_.master_cylinder_pressure);
  }
  if (const auto* profile = std::get_if<SteeringProfile>(&phase.steering)) {
    command_.steering_wheel_angle = profile->steering_wheel_angle(phase_time);
  } else {
    command_.steering_wheel_angle = follower_->update(outputs, dt_);
    command_.path_lateral_offset = follower_->lateral_offset();
  }
  if (phase.crosswind) command_.crosswind_speed = (*phase.crosswind)(phase_time);
  command_.accelerator_pedal = pedals_.accelerator_pedal;
  command_.master_cylinder_pressure = pedals_.master_cylinder_pressure;
  if (road_) {
    road_conditions_ = road_->conditions();
    command_.road_distance = road_->distance();
  }
  command_.road = road_conditions_;

  esc_ = anti_lock_ ? anti_lock_->update(command_.master_cylinder_pressure, outputs, road_conditions_) : EscRequest{};
  if (stability_) {
    const EscRequest intervention = stability_->update(outputs, command_.master_cylinder_pressure);
    if (intervention.active) esc_ = intervention;
  }
  apply(inputs, keep_active_esc);
  return command_;
}

double ManoeuvreDriver::target_speed(const Profile& profile, double time, double& acceleration) {
  const double ahead = time + dt_, behind = time - dt_;  // as Profile::derivative(time, dt)
  const double now = time == target_ahead_.time ? target_ahead_.value : profile(time);
  const double before = behind == target_now_.time ? target_now_.value : profile(behind);
  target_now_ = {time, now};
  target_ahead_ = {ahead, profile(ahead)};
  acceleration = (target_ahead_.value - before) / (2.0 * dt_);
  return now;
}

void ManoeuvreDriver::apply(VehicleInputs& inputs, bool keep_active_esc) const {
  inputs.road = road_conditions_;
  inputs.steering_wheel_angle = command_.steering_wheel_angle;
  inputs.wind.velocity_y = std::isfinite(command_.crosswind_speed) ? command_.crosswind_speed : 0.0;
  inputs.accelerator_pedal = command_.accelerator_pedal;
  inputs.master_cylinder_pressure = command_.master_cylinder_pressure;
  if (!(keep_active_esc && inputs.esc.active)) inputs.esc = esc_;
}

void ManoeuvreDriver::hold(VehicleInputs& inputs, bool keep_active_esc) const { apply(inputs, keep_active_esc); }

void ManoeuvreDriver::stepped(const VehicleOutputs& outputs) {
  if (road_) road_->advance(outputs, dt_);
  const Phase& phase = manoeuvre_.phases[static_cast<std::size_t>(phase_)];
  if (condition_step_ < 0 && condition_holds(phase.end, outputs, follower_.get())) condition_step_ = step_;
  if (condition_step_ >= 0 && static_cast<double>(step_ - condition_step_) * dt_ >= phase.end.hold - 0.5 * dt_) {
    phase_ended_ = true;
  }
  ++step_;
}

const DriverCommand& ManoeuvreDriver::final_command() {
  if (road_) {
    road_conditions_ = road_->conditions();
    command_.road_distance = road_->distance();
  }
  command_.road = road_conditions_;
  return command_;
}

}  // namespace hilemu::emulator::manoeuvres
