#include "emulator/manoeuvres/profile.hpp"

#include <algorithm>
#include <stdexcept>

namespace hilemu::emulator::manoeuvres {

Profile Profile::constant(double value) {
  Profile profile;
  profile.constant_ = value;
  return profile;
}

Profile Profile::piecewise_linear(std::vector<std::pair<double, double>> points) {
  if (points.empty()) throw std::invalid_argument("piecewise-linear profile without breakpoints");
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (!(points[i].first >= points[i - 1].first)) {
      throw std::invalid_argument("piecewise-linear profile: breakpoint times must ascend");
    }
  }
  Profile profile;
  profile.kind_ = Kind::table;
  profile.points_ = std::move(points);
  return profile;
}

double Profile::interpolate(double time) const {
  if (time <= points_.front().first) return points_.front().second;
  if (time >= points_.back().first) return points_.back().second;
  const auto upper = std::upper_bound(points_.begin(), points_.end(), time,
                                      [](double t, const std::pair<double, double>& p) { return t < p.first; });
  const auto& [t1, v1] = *upper;
  const auto& [t0, v0] = *(upper - 1);
  if (t1 == t0) return v1;
  return v0 + (v1 - v0) * ((time - t0) / (t1 - t0));
}

Profile Profile::ramp(double start, double rise, double from, double to) {
  if (rise <= 0.0) return piecewise_linear({{start, from}, {start, to}});
  return piecewise_linear({{start, from}, {start + rise, to}});
}

Profile Profile::function(std::function<double(double)> value) {
  Profile profile;
  profile.kind_ = Kind::function;
  profile.value_ = std::move(value);
  return profile;
}

double Profile::derivative(double time, double half_width) const {
  const Profile& value = *this;
  return (value(time + half_width) - value(time - half_width)) / (2.0 * half_width);
}

}  // namespace hilemu::emulator::manoeuvres
