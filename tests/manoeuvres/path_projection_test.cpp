// PolylinePath::project leaps over the stretches of path that cannot hold the nearest point instead of
// testing every segment of its +-40 m window (issue 11: the double lane change and the slalom cost four
// times a CAN-driven tick). What a driver steers by must not change with that: the station and the
// lateral offset must be those of the exhaustive search, to the bit, on every path and for every
// hint, including where the answer is not where the driver is (a path curving back near itself, a
// hint far off, points beyond the ends where the end segments extend straight).

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/path.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

struct Projection {
  double station = 0.0;
  double offset = 0.0;
};

// The exhaustive search: every segment of the window around the hint (the whole path when the window
// holds none), the first of equal distances.
Projection exhaustive(const std::vector<PathPoint>& points, double x, double y, double hint) {
  const std::size_t n = points.size();
  std::vector<double> stations(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    stations[i] = stations[i - 1] + portable::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  }
  std::size_t begin =
      static_cast<std::size_t>(std::lower_bound(stations.begin(), stations.end(), hint - 40.0) - stations.begin());
  std::size_t end =
      static_cast<std::size_t>(std::upper_bound(stations.begin(), stations.end(), hint + 40.0) - stations.begin());
  begin = begin == 0 ? 0 : begin - 1;
  end = std::min(end, n - 1);
  if (end <= begin) {
    begin = 0;
    end = n - 1;
  }
  double best_distance = std::numeric_limits<double>::infinity();
  Projection best;
  for (std::size_t i = begin; i < end; ++i) {
    const PathPoint& p = points[i];
    const PathPoint& q = points[i + 1];
    const double dx = q.x - p.x, dy = q.y - p.y;
    const double length_squared = dx * dx + dy * dy;
    double t = length_squared > 0.0 ? ((x - p.x) * dx + (y - p.y) * dy) / length_squared : 0.0;
    if (i != 0) t = std::max(t, 0.0);
    if (i + 2 != n) t = std::min(t, 1.0);
    // The distance as Path computes it (emulator/portable_math.hpp): equal to the bit, so the search is what is
    // compared.
    const double distance = portable::hypot(x - (p.x + t * dx), y - (p.y + t * dy));
    if (distance < best_distance) {
      best_distance = distance;
      const double segment = std::sqrt(length_squared);
      best.station = stations[i] + t * segment;
      best.offset = segment > 0.0 ? (dx * (y - p.y) - dy * (x - p.x)) / segment : 0.0;
    }
  }
  return best;
}

// 50 m straight, a half circle of 3 m radius, 50 m straight back: the return leg runs 6 m from the
// outward one, well inside the search window, so the nearest point within it may be on either leg.
std::vector<PathPoint> hairpin() {
  std::vector<PathPoint> points;
  for (double x = 0.0; x < 50.0; x += 0.25) points.push_back({x, 0.0});
  for (int k = 0; k <= 36; ++k) {
    const double angle = std::numbers::pi * k / 36.0;
    points.push_back({50.0 + 3.0 * std::sin(angle), 3.0 - 3.0 * std::cos(angle)});
  }
  for (double x = 49.75; x >= 0.0; x -= 0.25) points.push_back({x, 6.0});
  return points;
}

// An uneven spacing (0.1 to 2 m) on a wavy line: leaps must not assume equal segments.
std::vector<PathPoint> uneven_wave() {
  std::vector<PathPoint> points;
  double x = 0.0;
  for (int i = 0; x < 300.0; ++i) {
    points.push_back({x, 4.0 * std::sin(x / 15.0)});
    x += 0.1 + 1.9 * (0.5 + 0.5 * std::sin(i * 0.7));
  }
  return points;
}

std::vector<PathPoint> samples(const std::function<double(double)>& lateral, double length) {
  std::vector<PathPoint> points;
  const auto count = static_cast<std::size_t>(std::ceil(length / 0.25)) + 1;
  for (std::size_t i = 0; i < count; ++i) {
    const double x = std::min(length, static_cast<double>(i) * 0.25);
    points.push_back({x, lateral(x)});
  }
  return points;
}

// Bit-identical to the exhaustive search for points near and far, with hints near and far.
void expect_as_exhaustive(const std::vector<PathPoint>& points, std::uint32_t seed) {
  const PolylinePath path(points);
  double min_x = points.front().x, max_x = min_x, min_y = points.front().y, max_y = min_y;
  for (const PathPoint& p : points) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  std::mt19937 random(seed);
  // Beyond either end and beside the path, not only on it.
  std::uniform_real_distribution<double> along_x(min_x - 30.0, max_x + 30.0);
  std::uniform_real_distribution<double> along_y(min_y - 15.0, max_y + 15.0);
  std::uniform_real_distribution<double> hint_station(-60.0, path.length() + 60.0);
  const double far_hints[] = {-1e6, 1e6, -45.0, path.length() + 45.0};
  int checked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const double x = along_x(random), y = along_y(random);
    const double hint = trial % 10 == 0 ? far_hints[(trial / 10) % 4] : hint_station(random);
    double offset = 0.0;
    const double station = path.project(x, y, hint, offset);
    const Projection expected = exhaustive(points, x, y, hint);
    ASSERT_EQ(station, expected.station) << "point (" << x << ", " << y << "), hint " << hint;
    ASSERT_EQ(offset, expected.offset) << "point (" << x << ", " << y << "), hint " << hint;
    ++checked;
  }
  EXPECT_EQ(checked, 4000);
}

TEST(PolylinePathProjection, EqualsTheExhaustiveSearchOnAPathCurvingBackNearItself) {
  expect_as_exhaustive(hairpin(), 1);
}

TEST(PolylinePathProjection, EqualsTheExhaustiveSearchOnUnevenSegments) { expect_as_exhaustive(uneven_wave(), 2); }

TEST(PolylinePathProjection, EqualsTheExhaustiveSearchOnTheShippedTracks) {
  const DoubleLaneChangeTrack lane_change{.approach = 20.0};
  expect_as_exhaustive(samples([&](double x) { return lane_change.lateral(x); }, lane_change.total_length()), 3);
  const SlalomTrack slalom;
  expect_as_exhaustive(samples([&](double x) { return slalom.lateral(x); }, slalom.total_length()), 4);
}

// The path follower projects the car's CG each step with a memory of the last steps
// (project_with_memory): it must answer as the exhaustive search to the bit, while the car drives
// along, wanders up to 3 m off the path, reverses, or appears elsewhere (a reset, a far hint), and it
// must spare the search on most steps of a smooth drive (the cost of a live path-following tick).
void expect_memory_as_exhaustive(const std::vector<PathPoint>& points, std::uint32_t seed) {
  const PolylinePath path(points);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ProjectionMemory memory;
  double station = 0.0, along = 0.0, hint = 0.0;
  int served = 0, smooth_steps = 0;
  for (int step = 0; step < 6000; ++step) {
    const bool jump = step % 1500 == 1499;
    if (jump) {
      along = unit(random) * path.length();
      hint = unit(random) < 0.5 ? along : -1e6;
    } else {
      // 0 to 40 m/s at 1 ms steps, backwards for a while, the offset swinging by up to 3 m.
      const double speed = 40.0 * unit(random) * (step % 2000 < 1700 ? 1.0 : -0.5);
      along = std::clamp(along + speed * 0.001, -5.0, path.length() + 5.0);
      hint = station;
    }
    const PathPoint centre = path.point_at(along);
    const double offset_wanted = 3.0 * std::sin(step * 0.002) * std::sin(step * 0.0007);
    const double x = centre.x - offset_wanted * std::sin(centre.heading);
    const double y = centre.y + offset_wanted * std::cos(centre.heading);
    double offset = 0.0;
    station = path.project_with_memory(x, y, hint, offset, memory);
    const Projection expected = exhaustive(points, x, y, hint);
    ASSERT_EQ(station, expected.station) << "step " << step << ", point (" << x << ", " << y << "), hint " << hint;
    ASSERT_EQ(offset, expected.offset) << "step " << step << ", point (" << x << ", " << y << "), hint " << hint;
    if (!jump) {
      ++smooth_steps;
      if (memory.x != x || memory.y != y) ++served;  // answered from a memory made at an earlier step
    }
  }
  EXPECT_GT(served, smooth_steps * 8 / 10);
}

TEST(PolylinePathProjection, WithAMemoryEqualsTheExhaustiveSearchAlongADrive) {
  expect_memory_as_exhaustive(hairpin(), 11);
  expect_memory_as_exhaustive(uneven_wave(), 12);
  const DoubleLaneChangeTrack lane_change{.approach = 20.0};
  expect_memory_as_exhaustive(samples([&](double x) { return lane_change.lateral(x); }, lane_change.total_length()),
                              13);
  const SlalomTrack slalom;
  expect_memory_as_exhaustive(samples([&](double x) { return slalom.lateral(x); }, slalom.total_length()), 14);
}

TEST(PolylinePathProjection, AFarHintFindsTheNearestPointOfTheWholePathANearOneKeepsItsLeg) {
  // From between the legs of the hairpin, 1 m from the return leg and 5 m from the outward one. A hint
  // outside the path's stations leaves no segment in the window: the whole path is searched and the
  // return leg is nearest (at x = 20: 50 m out, 36 chords of the half circle, 30 m back; the point is
  // to the left of the leg, which runs towards -x).
  const PolylinePath path(hairpin());
  double offset = 0.0;
  const double return_leg = 50.0 + 36.0 * 6.0 * std::sin(std::numbers::pi / 72.0) + 30.0;
  EXPECT_NEAR(path.project(20.0, 5.0, -1e6, offset), return_leg, 1e-9);
  EXPECT_NEAR(offset, 1.0, 1e-9);
  EXPECT_NEAR(path.project(20.0, 5.0, 1e6, offset), return_leg, 1e-9);
  // A hint on the outward leg (the driver's previous station) keeps the answer on that leg: its window
  // of +-40 m does not reach x = 20 on the way back.
  EXPECT_NEAR(path.project(20.0, 5.0, 20.0, offset), 20.0, 1e-9);
  EXPECT_NEAR(offset, 5.0, 1e-9);
}

TEST(PolylinePathProjection, PointsBeyondTheEndsProjectOntoTheStraightExtensions) {
  const PolylinePath path(samples([](double) { return 0.0; }, 100.0));
  double offset = 0.0;
  EXPECT_DOUBLE_EQ(path.project(-12.0, 2.0, 0.0, offset), -12.0);
  EXPECT_DOUBLE_EQ(offset, 2.0);
  EXPECT_DOUBLE_EQ(path.project(117.0, -3.0, 100.0, offset), 117.0);
  EXPECT_DOUBLE_EQ(offset, -3.0);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres

namespace hilemu::emulator::manoeuvres {
namespace {

// The feed-forward's look-ahead reads the curvature of a stretch of road each step; the walk from
// sample to sample must give the mean of point_at's curvatures, to the bit, also where the stretch
// starts before the path or runs beyond its end (curvature 0 there: straight on).
TEST(PolylinePathCurvature, MeanCurvatureEqualsTheMeanOfThePointsCurvatures) {
  const PolylinePath path(uneven_wave());
  std::mt19937 random(5);
  std::uniform_real_distribution<double> start(-10.0, path.length() + 5.0);
  std::uniform_real_distribution<double> stretch(0.0, 30.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double from = start(random), length = stretch(random);
    double expected = 0.0;
    for (int k = 0; k < 8; ++k) expected += path.point_at(from + length * k / 7).curvature;
    expected /= 8;
    ASSERT_EQ(path.mean_curvature(from, length, 8), expected) << "from " << from << " over " << length;
  }
  const CirclePath circle(-25.0);
  EXPECT_EQ(circle.mean_curvature(3.0, 10.0, 8), circle.point_at(3.0).curvature);
}

// The heading error is read by heading_at: it must be point_at's heading, to the bit, on and off the
// path's ends.
TEST(PolylinePathHeading, HeadingAtEqualsThePointsHeading) {
  const PolylinePath path(hairpin());
  for (double s = -5.0; s < path.length() + 5.0; s += 0.0371)
    ASSERT_EQ(path.heading_at(s), path.point_at(s).heading) << s;
  const CirclePath circle(12.0);
  for (double s = -5.0; s < 200.0; s += 0.37) ASSERT_EQ(circle.heading_at(s), circle.point_at(s).heading) << s;
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
