#include "emulator/manoeuvres/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double projection_window = 40.0;  // m either side of the hint searched by project()
// Of project()'s leaps: far above the rounding of the stations and distances (relative 1e-16 per
// operation), so that no candidate is leapt over by it.
constexpr double skip_margin = 1e-6;           // m
constexpr double relative_skip_margin = 1e-9;  // of the coordinates and length
// Of project_with_memory(): the segments either side of the answer it keeps testing (at the usual
// 0.25 m spacing, a metre of path either way: the memory serves while the car moves about that far),
// and how far the hint may move from where the memory was made.
constexpr std::size_t near_segments = (ProjectionMemory::near_capacity - 1) / 2;
constexpr double memory_reach = 10.0;  // m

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
    stations_[i] = stations_[i - 1] + portable::hypot(points_[i].x - points_[i - 1].x, points_[i].y - points_[i - 1].y);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    points_[i].heading = portable::atan2(points_[b].y - points_[a].y, points_[b].x - points_[a].x);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    const double ds = stations_[b] - stations_[a];
    double turn = points_[b].heading - points_[a].heading;
    turn = std::remainder(turn, 2.0 * std::numbers::pi);
    points_[i].curvature = ds > 0.0 ? turn / ds : 0.0;
  }
  turns_.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    turns_[i] = std::remainder(points_[i + 1].heading - points_[i].heading, 2.0 * std::numbers::pi);
  }
  // A disc around each chunk of segments (centre of the points' bounding box, radius to the furthest
  // point): its segments lie inside, being the chords between those points.
  for (std::size_t first = 0; first + 1 < n; first += chunk_segments) {
    const std::size_t last = std::min(first + chunk_segments, n - 1);  // the chunk's last point
    double min_x = points_[first].x, max_x = min_x, min_y = points_[first].y, max_y = min_y;
    for (std::size_t i = first; i <= last; ++i) {
      min_x = std::min(min_x, points_[i].x), max_x = std::max(max_x, points_[i].x);
      min_y = std::min(min_y, points_[i].y), max_y = std::max(max_y, points_[i].y);
    }
    Disc disc{0.5 * (min_x + max_x), 0.5 * (min_y + max_y), 0.0};
    for (std::size_t i = first; i <= last; ++i) {
      disc.radius = std::max(disc.radius, portable::hypot(points_[i].x - disc.x, points_[i].y - disc.y));
    }
    discs_.push_back(disc);
  }
}

PathPoint PolylinePath::point_at(double s) const {
  if (s <= 0.0) return points_.front();
  if (s >= stations_.back()) {
    // Beyond the end: continue straight along the last heading.
    PathPoint end = points_.back();
    const double extra = s - stations_.back();
    end.x += extra * portable::cos(end.heading);
    end.y += extra * portable::sin(end.heading);
    end.curvature = 0.0;
    return end;
  }
  const auto upper = std::upper_bound(stations_.begin(), stations_.end(), s);
  const std::size_t i = static_cast<std::size_t>(upper - stations_.begin());
  const double w = (s - stations_[i - 1]) / (stations_[i] - stations_[i - 1]);
  const PathPoint& p = points_[i - 1];
  const PathPoint& q = points_[i];
  return {p.x + w * (q.x - p.x), p.y + w * (q.y - p.y), p.heading + w * turns_[i - 1],
          p.curvature + w * (q.curvature - p.curvature)};
}

double PolylinePath::heading_at(double s) const {
  if (s <= 0.0) return points_.front().heading;
  if (s >= stations_.back()) return points_.back().heading;
  const auto upper = std::upper_bound(stations_.begin(), stations_.end(), s);
  const std::size_t i = static_cast<std::size_t>(upper - stations_.begin());
  const double w = (s - stations_[i - 1]) / (stations_[i] - stations_[i - 1]);
  return points_[i - 1].heading + w * turns_[i - 1];
}

PolylinePath::Candidate PolylinePath::nearest_on_segment(std::size_t i, double x, double y) const {
  const PathPoint& p = points_[i];
  const PathPoint& q = points_[i + 1];
  const double dx = q.x - p.x, dy = q.y - p.y;
  const double length_squared = dx * dx + dy * dy;
  double t = length_squared > 0.0 ? ((x - p.x) * dx + (y - p.y) * dy) / length_squared : 0.0;
  // Before the first and after the last point the path extends straight.
  if (i != 0) t = std::max(t, 0.0);
  if (i + 2 != points_.size()) t = std::min(t, 1.0);
  const double px = p.x + t * dx, py = p.y + t * dy;
  return {portable::hypot(x - px, y - py), i, t};
}

double PolylinePath::mean_curvature(double from, double length, int samples) const {
  // As point_at for each station; the stations ascend, so the segment of one is searched from the
  // segment of the one before (the first point beyond s: as std::upper_bound from there).
  double sum = 0.0;
  std::size_t i = 1;
  for (int k = 0; k < samples; ++k) {
    const double s = from + length * k / (samples - 1);
    if (std::isnan(s)) return std::numeric_limits<double>::quiet_NaN();
    if (s <= 0.0) {
      sum += points_.front().curvature;
      continue;
    }
    if (s >= stations_.back()) {
      sum += 0.0;
      continue;
    }
    if (k == 0 || stations_[i - 1] > s) {
      i = static_cast<std::size_t>(std::upper_bound(stations_.begin(), stations_.end(), s) - stations_.begin());
    } else {
      while (stations_[i] <= s) ++i;
    }
    const double w = (s - stations_[i - 1]) / (stations_[i] - stations_[i - 1]);
    sum += points_[i - 1].curvature + w * (points_[i].curvature - points_[i - 1].curvature);
  }
  return sum / samples;
}

bool PolylinePath::better(const Candidate& a, const Candidate& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.segment < b.segment);
}

void PolylinePath::scan(std::size_t begin, std::size_t end, double x, double y, double margin, Candidate& best) const {
  // The distance to the path changes at most as fast as the station: a point of segment j is no
  // further than stations_[j + 1] - stations_[i] from point i (j >= i, chord <= arc). So from point
  // i at distance d, the segments ending before stations_[i] + d - best cannot be nearer than the
  // best found: the scan leaps over them. It visits a few segments where the path passes near
  // (x, y) and a logarithmic number elsewhere.
  std::size_t i = begin;
  while (i < end) {
    const double ex = x - points_[i].x, ey = y - points_[i].y;
    double point_distance = std::sqrt(ex * ex + ey * ey);  // the margin covers its rounding
    if (!(point_distance < std::numeric_limits<double>::infinity())) point_distance = portable::hypot(ex, ey);
    const double reach = stations_[i] + (point_distance - best.distance - margin);
    if (stations_[i + 1] < reach) {
      if (i + 1 == end) return;  // segment i was the last
      // The first point at or beyond `reach`, galloping from i + 1: most leaps are short.
      std::size_t below = i + 1;  // stations_[below] < reach
      std::size_t stride = 1;
      while (below + stride < end && stations_[below + stride] < reach) {
        below += stride;
        stride *= 2;
      }
      const auto next =
          std::lower_bound(stations_.begin() + static_cast<std::ptrdiff_t>(below + 1),
                           stations_.begin() + static_cast<std::ptrdiff_t>(std::min(below + stride, end)), reach);
      i = static_cast<std::size_t>(next - stations_.begin()) - 1;  // the first segment reaching `reach`
      if (stations_[i + 1] < reach) return;                        // none left
      continue;
    }
    best = std::min(best, nearest_on_segment(i, x, y), better);
    ++i;
  }
}

void PolylinePath::window(double from, double to, std::size_t& begin, std::size_t& end) const {
  const auto first = std::lower_bound(stations_.begin(), stations_.end(), from);
  const auto last = std::upper_bound(stations_.begin(), stations_.end(), to);
  begin = static_cast<std::size_t>(first - stations_.begin());
  end = static_cast<std::size_t>(last - stations_.begin());
  begin = begin == 0 ? 0 : begin - 1;
  end = std::min(end, points_.size() - 1);
  if (end <= begin) {
    begin = 0;
    end = points_.size() - 1;
  }
}

double PolylinePath::margin(double x, double y) const {
  return skip_margin + relative_skip_margin * (std::abs(x) + std::abs(y) + stations_.back());
}

void PolylinePath::search(std::size_t begin, std::size_t end, std::size_t first, double x, double y, double margin,
                          Candidate& best) const {
  // A chunk is passed over whole when (x, y) is further from its disc than the best; within a chunk,
  // scan() leaps.
  const auto scan_chunk = [&](std::size_t chunk) {
    const std::size_t from = std::max(begin, chunk * chunk_segments);
    const std::size_t to = std::min(end, (chunk + 1) * chunk_segments);
    const Disc& disc = discs_[chunk];
    const double cx = x - disc.x, cy = y - disc.y;
    if (std::sqrt(cx * cx + cy * cy) - disc.radius > best.distance + margin) return;
    scan(from, to, x, y, margin, best);
  };
  const std::size_t first_chunk = first / chunk_segments;
  scan_chunk(first_chunk);
  for (std::size_t chunk = begin / chunk_segments; chunk * chunk_segments < end; ++chunk) {
    if (chunk != first_chunk) scan_chunk(chunk);
  }
}

PolylinePath::Candidate PolylinePath::nearest_in_window(double x, double y, double hint) const {
  std::size_t begin = 0, end = 0;
  window(hint - projection_window, hint + projection_window, begin, end);
  // The nearest of the segments [begin, end), the first one of equal distances, without testing them
  // all. Starting from the segment of the hint (near the answer while driving), the best is small at
  // once; a stretch of path is then passed over whole when it cannot hold a nearer point: a chunk
  // when (x, y) is further from its disc than the best, within a chunk the segments up to where the
  // station has grown by the distance to a point less the best (scan()). The extensions of the end
  // segments beyond the end points are outside these bounds: those two are always tested.
  const auto hint_point = std::upper_bound(stations_.begin() + static_cast<std::ptrdiff_t>(begin),
                                           stations_.begin() + static_cast<std::ptrdiff_t>(end), hint);
  const std::size_t hint_segment =
      std::clamp(static_cast<std::size_t>(hint_point - stations_.begin()), begin + 1, end) - 1;
  Candidate best = nearest_on_segment(hint_segment, x, y);
  if (begin == 0) best = std::min(best, nearest_on_segment(0, x, y), better);
  if (end == points_.size() - 1) best = std::min(best, nearest_on_segment(end - 1, x, y), better);
  search(begin, end, hint_segment, x, y, margin(x, y), best);
  return best;
}

double PolylinePath::station_and_offset(const Candidate& best, double x, double y, double& lateral_offset) const {
  if (!(best.distance < std::numeric_limits<double>::infinity())) {  // (x, y) not finite
    lateral_offset = 0.0;
    return 0.0;
  }
  const PathPoint& p = points_[best.segment];
  const PathPoint& q = points_[best.segment + 1];
  const double dx = q.x - p.x, dy = q.y - p.y;
  const double segment = std::sqrt(dx * dx + dy * dy);
  lateral_offset = segment > 0.0 ? (dx * (y - p.y) - dy * (x - p.x)) / segment : 0.0;
  return stations_[best.segment] + best.t * segment;
}

double PolylinePath::project(double x, double y, double hint, double& lateral_offset) const {
  return station_and_offset(nearest_in_window(x, y, hint), x, y, lateral_offset);
}

void PolylinePath::remember(const Candidate& best, double x, double y, double hint, ProjectionMemory& memory) const {
  memory.valid = false;
  if (!(best.distance < std::numeric_limits<double>::infinity()) || !std::isfinite(hint)) return;
  // The cover: the windows of every hint the memory serves (within memory_reach of this one, a metre
  // more against rounding). The near segments: those around the answer.
  std::size_t cover_begin = 0, cover_end = 0;
  window(hint - (projection_window + memory_reach + 1.0), hint + (projection_window + memory_reach + 1.0), cover_begin,
         cover_end);
  const std::size_t near_begin =
      best.segment > cover_begin + near_segments ? best.segment - near_segments : cover_begin;
  const std::size_t near_end = std::min(cover_end, best.segment + near_segments + 1);
  // The clearance: the least distance to the cover's other segments (the end segments, extended
  // beyond the end points, tested on their own as in project()).
  const std::size_t last = points_.size() - 2;
  Candidate outside{std::numeric_limits<double>::infinity(), 0, 0.0};
  const auto outside_near = [&](std::size_t i) {
    return i >= cover_begin && i < cover_end && (i < near_begin || i >= near_end);
  };
  if (outside_near(0)) outside = std::min(outside, nearest_on_segment(0, x, y), better);
  if (outside_near(last)) outside = std::min(outside, nearest_on_segment(last, x, y), better);
  const double search_margin = margin(x, y);
  if (cover_begin < near_begin) search(cover_begin, near_begin, near_begin - 1, x, y, search_margin, outside);
  if (near_end < cover_end) search(near_end, cover_end, near_end, x, y, search_margin, outside);
  memory.valid = true;
  memory.x = x;
  memory.y = y;
  memory.hint = hint;
  // What scan() may have leapt over is no nearer than the least found less its margin.
  memory.clearance = outside.distance - search_margin;
  memory.near_begin = near_begin;
  memory.near_end = near_end;
  for (std::size_t i = near_begin; i < near_end; ++i) {
    memory.near_bound[i - near_begin] = nearest_on_segment(i, x, y).distance;
  }
  memory.last_x = x;
  memory.last_y = y;
  memory.last = best.segment;
}

double PolylinePath::project_with_memory(double x, double y, double hint, double& lateral_offset,
                                         ProjectionMemory& memory) const {
  // The memory serves when the hint is within its reach (the window lies in its cover) and the near
  // segments lie in this hint's window (as window() would find them: the first station at or beyond
  // its start is at most one past near_begin, the last station up to its end at least near_end - 1).
  if (memory.valid && std::isfinite(x) && std::isfinite(y) && std::abs(hint - memory.hint) <= memory_reach &&
      stations_[memory.near_begin + 1] >= hint - projection_window &&
      stations_[memory.near_end - 1] <= hint + projection_window) {
    const double ex = x - memory.x, ey = y - memory.y;
    const double moved = std::sqrt(ex * ex + ey * ey);
    const double sx = x - memory.last_x, sy = y - memory.last_y;
    const double step = std::sqrt(sx * sx + sy * sy);
    const double rounding = margin(x, y) + margin(memory.x, memory.y);
    // The nearest of the near segments, from the last answer's: another is tested only where its
    // bound, less the step since the last call, is not above the best. A tested segment's bound
    // becomes its distance; an untested one's is lowered by the step.
    Candidate best = nearest_on_segment(memory.last, x, y);
    memory.near_bound[memory.last - memory.near_begin] = best.distance;
    for (std::size_t i = memory.near_begin; i < memory.near_end; ++i) {
      if (i == memory.last) continue;
      double& bound = memory.near_bound[i - memory.near_begin];
      bound -= step + rounding;
      if (bound <= best.distance) {
        const Candidate candidate = nearest_on_segment(i, x, y);
        bound = candidate.distance;
        best = std::min(best, candidate, better);
      }
    }
    memory.last_x = x;
    memory.last_y = y;
    if (best.distance + rounding < memory.clearance - moved) {
      memory.last = best.segment;
      return station_and_offset(best, x, y, lateral_offset);
    }
  }
  const Candidate best = nearest_in_window(x, y, hint);
  remember(best, x, y, hint, memory);
  return station_and_offset(best, x, y, lateral_offset);
}

CirclePath::CirclePath(double radius) : radius_(radius) {
  if (!(std::abs(radius) > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("circle radius must be non-zero");
}

PathPoint CirclePath::point_at(double s) const {
  const double angle = s / radius_;
  return {radius_ * portable::sin(angle), radius_ * (1.0 - portable::cos(angle)), angle, 1.0 / radius_};
}

double CirclePath::mean_curvature(double, double, int samples) const {
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) sum += 1.0 / radius_;  // as point_at(s).curvature, summed alike
  return sum / samples;
}

double CirclePath::project(double x, double y, double hint, double& lateral_offset) const {
  const double dx = x, dy = y - radius_;  // from the centre (0, radius)
  const double distance = portable::hypot(dx, dy);
  const double sign = radius_ > 0.0 ? 1.0 : -1.0;
  lateral_offset = sign * (std::abs(radius_) - distance);
  const double angle = portable::atan2(dx / radius_, -dy / radius_);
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
  if (x < s3) return offset * 0.5 * (1.0 - portable::cos(std::numbers::pi * (x - s2) / (s3 - s2)));
  if (x <= s4) return offset;
  return offset * 0.5 * (1.0 + portable::cos(std::numbers::pi * (x - s4) / (s5 - s4)));
}

double SlalomTrack::total_length() const { return approach + cones * spacing + run_out; }

double SlalomTrack::lateral(double x) const {
  const double u = x - approach;
  const double course = cones * spacing;
  if (u <= 0.0 || u >= course) return 0.0;
  // Smooth envelope over the first and last half-wave: heading and curvature start and end at zero.
  const double envelope = std::min(smoothstep(u / spacing), smoothstep((course - u) / spacing));
  return amplitude * envelope * portable::sin(std::numbers::pi * u / spacing);
}

}  // namespace hilemu::emulator::manoeuvres
