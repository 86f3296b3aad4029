#include "emulator/road.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {

StepFunction::StepFunction(double value) : starts_{0.0}, values_{value} {}

StepFunction::StepFunction(std::vector<double> starts, std::vector<double> values)
    : starts_(std::move(starts)), values_(std::move(values)) {
  if (starts_.empty() || starts_.size() != values_.size()) {
    throw std::invalid_argument("step function: needs as many values as starts, at least one");
  }
  for (std::size_t i = 0; i < starts_.size(); ++i) {
    if (!std::isfinite(starts_[i]) || (i > 0 && !(starts_[i] > starts_[i - 1]))) {
      throw std::invalid_argument("step function: starts must be finite and strictly increasing");
    }
  }
}

double StepFunction::operator()(double distance) const {
  const auto after = std::upper_bound(starts_.begin(), starts_.end(), distance);
  const std::size_t index = after == starts_.begin() ? 0 : static_cast<std::size_t>(after - starts_.begin()) - 1;
  return values_[index];
}

void StepFunction::paint(double from, double to, double value) {
  if (!(std::isfinite(from) && std::isfinite(to) && from < to)) {
    throw std::invalid_argument("step function: a patch needs finite from < to");
  }
  const double after = (*this)(to);
  std::vector<double> starts, values;
  starts.reserve(starts_.size() + 2);
  values.reserve(starts_.size() + 2);
  bool inserted = false;
  for (std::size_t i = 0; i < starts_.size(); ++i) {
    if (!inserted && starts_[i] >= from) {
      starts.push_back(from);
      values.push_back(value);
      starts.push_back(to);
      values.push_back(after);
      inserted = true;
    }
    if (starts_[i] >= from && starts_[i] <= to) continue;  // covered by the patch (or its end)
    starts.push_back(starts_[i]);
    values.push_back(values_[i]);
  }
  if (!inserted) {
    starts.push_back(from);
    values.push_back(value);
    starts.push_back(to);
    values.push_back(after);
  }
  // A patch before the first start: the road behind it keeps the first value.
  if (from < starts_.front() && starts.front() == from) {
    starts.insert(starts.begin(), from - std::max(1.0, std::abs(from)));
    values.insert(values.begin(), values_.front());
  }
  starts_ = std::move(starts);
  values_ = std::move(values);
}

PiecewiseRoad::PiecewiseRoad(StepFunction left_friction, StepFunction right_friction, StepFunction grade,
                             StepFunction bank)
    : left_(std::move(left_friction)),
      right_(std::move(right_friction)),
      grade_(std::move(grade)),
      bank_(std::move(bank)) {}

PiecewiseRoad PiecewiseRoad::uniform(double friction) {
  return PiecewiseRoad{StepFunction{friction}, StepFunction{friction}, StepFunction{0.0}, StepFunction{0.0}};
}

PiecewiseRoad PiecewiseRoad::split(double left_friction, double right_friction) {
  return PiecewiseRoad{StepFunction{left_friction}, StepFunction{right_friction}, StepFunction{0.0}, StepFunction{0.0}};
}

double PiecewiseRoad::friction(RoadSide side, double distance) const {
  return side == RoadSide::left ? left_(distance) : right_(distance);
}

const StepFunction& PiecewiseRoad::friction_profile(RoadSide side) const {
  return side == RoadSide::left ? left_ : right_;
}

RoadTracker::RoadTracker(std::shared_ptr<const Road> road, const VehicleParameters& parameters)
    : road_(std::move(road)) {
  if (!road_) throw std::invalid_argument("road tracker: no road");
  const double front = parameters.chassis.cg_to_front_axle;
  const double rear = parameters.chassis.cg_to_rear_axle;
  offset_ = {front, front, -rear, -rear};
}

namespace {
double signed_path_speed(const VehicleOutputs& outputs) {
  const double speed = portable::hypot(outputs.vehicle_speed, outputs.lateral_velocity);
  return outputs.vehicle_speed < 0.0 ? -speed : speed;
}
}  // namespace

void RoadTracker::reset(const VehicleOutputs& outputs, double distance) {
  distance_ = distance;
  path_speed_ = signed_path_speed(outputs);
}

RoadConditions RoadTracker::conditions() const {
  RoadConditions road;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    road.friction_coefficient[i] =
        road_->friction(wheel::is_left(i) ? RoadSide::left : RoadSide::right, distance_ + offset_[i]);
  }
  road.grade = road_->grade(distance_);
  road.bank = road_->bank(distance_);
  return road;
}

void RoadTracker::advance(const VehicleOutputs& outputs, double dt) {
  const double speed = signed_path_speed(outputs);
  distance_ += 0.5 * (path_speed_ + speed) * dt;
  path_speed_ = speed;
}

}  // namespace hilemu::emulator
