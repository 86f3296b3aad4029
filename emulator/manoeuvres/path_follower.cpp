#include "emulator/manoeuvres/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "emulator/bicycle_model.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double integral_limit = 0.2;  // rad of road-wheel angle
constexpr int feedforward_samples = 8;
}  // namespace

PathFollower::PathFollower(std::shared_ptr<const Path> path, const VehicleParameters& parameters,
                           const PathFollowerSettings& settings)
    : path_(std::move(path)),
      settings_(settings),
      wheelbase_(parameters.wheelbase()),
      front_(parameters.chassis.cg_to_front_axle),
      ratio_(parameters.steering.ratio) {
  if (!path_) throw std::invalid_argument("path follower without a path");
  if (settings_.understeer_compensation) {
    // Linear single-track understeer gradient: K = m/L (l_r/C_f - l_f/C_r), axle stiffnesses.
    const BicycleConstants linear = bicycle_constants(parameters);
    const double front_axle = 2.0 * linear.cornering_front;
    const double rear_axle = 2.0 * linear.cornering_rear;
    if (front_axle > 0.0 && rear_axle > 0.0) {
      understeer_gradient_ = linear.mass / wheelbase_ * (linear.rear / front_axle - linear.front / rear_axle);
    }
  }
}

void PathFollower::reset(const VehicleOutputs& outputs) {
  double offset = 0.0;
  projection_ = ProjectionMemory{};
  station_ = path_->project_with_memory(outputs.position_x, outputs.position_y, 0.0, offset, projection_);
  lateral_offset_ = offset;
  integral_ = 0.0;
  steering_ = outputs.steering_wheel_angle;
}

double PathFollower::update(const VehicleOutputs& outputs, double dt) {
  double offset = 0.0;
  station_ = path_->project_with_memory(outputs.position_x, outputs.position_y, station_, offset, projection_);
  lateral_offset_ = offset;
  const double speed = std::abs(outputs.vehicle_speed);

  const double heading_error = std::remainder(outputs.heading - path_->heading_at(station_), 2.0 * std::numbers::pi);
  const double preview = std::max(settings_.minimum_preview, settings_.preview_time * speed);
  const double preview_offset = offset + preview * portable::sin(heading_error);
  const double feedback = -settings_.feedback_gain * 2.0 * wheelbase_ / (preview * preview) * preview_offset;

  const double ahead = station_ + front_ + settings_.feedforward_time * speed;
  const double window = std::max(2.0, settings_.feedforward_window * speed);
  const double curvature = path_->mean_curvature(ahead, window, feedforward_samples);
  const double feedforward = (wheelbase_ + understeer_gradient_ * speed * speed) * curvature;

  double road_wheel = feedforward + feedback;
  if (settings_.offset_integral_gain > 0.0) {
    integral_ = std::clamp(integral_ - settings_.offset_integral_gain * offset * dt, -integral_limit, integral_limit);
    road_wheel += integral_;
  }
  const double wanted = std::clamp(ratio_ * road_wheel, -settings_.max_steering_angle, settings_.max_steering_angle);
  const double step = settings_.max_steering_rate * dt;
  steering_ = std::clamp(wanted, steering_ - step, steering_ + step);
  return steering_;
}

}  // namespace hilemu::emulator::manoeuvres
