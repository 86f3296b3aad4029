#include "emulator/manoeuvres/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double projection_window = 40.0;  // m either side of the hint searched by project()

double smoothstep(double u) {
  const double t = std::clamp(u, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

std::shared_ptr<PolylinePath> PolylinePath::from_lateral_profile(const std::function<double(double)>& lateral,
                                                                 double length, double spacing) {
  if (!(length > 0.0) || !(spacing > 0.0)) throw std::invalid_argument("path length and spacing must be positive");
  const auto count = static_cast<std::size_t>(std::ceil(length / spacing)) + 1;
  std::vector<PathPoint> points(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double x = std::min(length, static_cast<double>(i) * spacing);
    points[i].x = x;
    points[i].y = lateral(x);
  }
  return std::make_shared<PolylinePath>(std::move(points));
}

PolylinePath::PolylinePath(std::vector<PathPoint> points) : points_(std::move(points)) {
  if (points_.size() < 2) throw std::invalid_argument("a polyline path needs at least two points");
  const std::size_t n = points_.size();
  stations_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    stations_[i] = stations_[i - 1] + std::hypot(points_[i].x - points_[i - 1].x, points_[i].y - points_[i - 1].y);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    points_[i].heading = std::atan2(points_[b].y - points_[a].y, points_[b].x - points_[a].x);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    const double ds = stations_[b] - stations_[a];
    double turn = points_[b].heading - points_[a].heading;
    turn = std::remainder(turn, 2.0 * std::numbers::pi);
    points_[i].curvature = ds > 0.0 ? turn / ds : 0.0;
  }
}

PathPoint PolylinePath::point_at(double s) const {
  if (s <= 0.0) return points_.front();
  if (s >= stations_.back()) {
    // Beyond the end: continue straight along the last heading.
    PathPoint end = points_.back();
    const double extra = s - stations_.back();
    end.x += extra * std::cos(end.heading);
    end.y += extra * std::sin(end.heading);
    end.curvature = 0.0;
    return end;
  }
  const auto upper = std::upper_bound(stations_.begin(), stations_.end(), s);
  const std::size_t i = static_cast<std::size_t>(upper - stations_.begin());
  const double w = (s - stations_[i - 1]) / (stations_[i] - stations_[i - 1]);
  const PathPoint& p = points_[i - 1];
  const PathPoint& q = points_[i];
  return {p.x + w * (q.x - p.x), p.y + w * (q.y - p.y),
          p.heading + w * std::remainder(q.heading - p.heading, 2.0 * std::numbers::pi),
          p.curvature + w * (q.curvature - p.curvature)};
}

double PolylinePath::project(double x, double y, double hint, double& lateral_offset) const {
  const auto first = std::lower_bound(stations_.begin(), stations_.end(), hint - projection_window);
  const auto last = std::upper_bound(stations_.begin(), stations_.end(), hint + projection_window);
  std::size_t begin = static_cast<std::size_t>(first - stations_.begin());
  std::size_t end = static_cast<std::size_t>(last - stations_.begin());
  begin = begin == 0 ? 0 : begin - 1;
  end = std::min(end, points_.size() - 1);
  if (end <= begin) {
    begin = 0;
    end = points_.size() - 1;
  }
  double best_distance = std::numeric_limits<double>::infinity();
  double best_station = 0.0;
  double best_offset = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const PathPoint& p = points_[i];
    const PathPoint& q = points_[i + 1];
    const double dx = q.x - p.x, dy = q.y - p.y;
    const double length_squared = dx * dx + dy * dy;
    double t = length_squared > 0.0 ? ((x - p.x) * dx + (y - p.y) * dy) / length_squared : 0.0;
    // Before the first and after the last point the path extends straight.
    if (i != 0) t = std::max(t, 0.0);
    if (i + 2 != points_.size()) t = std::min(t, 1.0);
    const double px = p.x + t * dx, py = p.y + t * dy;
    const double distance = std::hypot(x - px, y - py);
    if (distance < best_distance) {
      best_distance = distance;
      const double segment = std::sqrt(length_squared);
      best_station = stations_[i] + t * segment;
      const double cross = segment > 0.0 ? (dx * (y - p.y) - dy * (x - p.x)) / segment : 0.0;
      best_offset = cross;
    }
  }
  lateral_offset = best_offset;
  return best_station;
}

CirclePath::CirclePath(double radius) : radius_(radius) {
  if (!(std::abs(radius) > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("circle radius must be non-zero");
}

PathPoint CirclePath::point_at(double s) const {
  const double angle = s / radius_;
  return {radius_ * std::sin(angle), radius_ * (1.0 - std::cos(angle)), angle, 1.0 / radius_};
}

double CirclePath::project(double x, double y, double hint, double& lateral_offset) const {
  const double dx = x, dy = y - radius_;  // from the centre (0, radius)
  const double distance = std::hypot(dx, dy);
  const double sign = radius_ > 0.0 ? 1.0 : -1.0;
  lateral_offset = sign * (std::abs(radius_) - distance);
  const double angle = std::atan2(dx / radius_, -dy / radius_);
  const double hint_angle = hint / radius_;
  const double turns = std::round((hint_angle - angle) / (2.0 * std::numbers::pi));
  return (angle + turns * 2.0 * std::numbers::pi) * radius_;
}

double CirclePath::length() const { return std::numeric_limits<double>::infinity(); }

double DoubleLaneChangeTrack::total_length() const {
  double length = approach + run_out;
  for (double section : section_length) length += section;
  return length;
}

double DoubleLaneChangeTrack::section_start(int section) const {
  double x = approach;
  for (int i = 1; i < section && i <= 6; ++i) x += section_length[i - 1];
  return x;
}

double DoubleLaneChangeTrack::lateral(double x) const {
  const double s2 = section_start(2), s3 = section_start(3), s4 = section_start(4), s5 = section_start(5);
  if (x <= s2 || x >= s5) return 0.0;
  if (x < s3) return offset * 0.5 * (1.0 - std::cos(std::numbers::pi * (x - s2) / (s3 - s2)));
  if (x <= s4) return offset;
  return offset * 0.5 * (1.0 + std::cos(std::numbers::pi * (x - s4) / (s5 - s4)));
}

double SlalomTrack::total_length() const { return approach + cones * spacing + run_out; }

double SlalomTrack::lateral(double x) const {
  const double u = x - approach;
  const double course = cones * spacing;
  if (u <= 0.0 || u >= course) return 0.0;
  // Smooth envelope over the first and last half-wave: heading and curvature start and end at zero.
  const double envelope = std::min(smoothstep(u / spacing), smoothstep((course - u) / spacing));
  return amplitude * envelope * std::sin(std::numbers::pi * u / spacing);
}

}  // namespace hilemu::emulator::manoeuvres
