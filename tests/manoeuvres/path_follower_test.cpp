// Paths and the path-following driver.

#include "emulator/manoeuvres/path_follower.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/metrics.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

TEST(PolylinePath, ProjectionGivesStationAndSignedOffset) {
  const auto path = PolylinePath::from_lateral_profile([](double) { return 1.0; }, 100.0);
  double offset = 0.0;
  EXPECT_NEAR(path->project(30.0, 3.0, 25.0, offset), 30.0, 1e-9);
  EXPECT_NEAR(offset, 2.0, 1e-9);  // left of the path
  path->project(30.0, -1.0, 25.0, offset);
  EXPECT_NEAR(offset, -2.0, 1e-9);
  EXPECT_NEAR(path->point_at(50.0).y, 1.0, 1e-12);
  EXPECT_NEAR(path->point_at(50.0).curvature, 0.0, 1e-12);
}

TEST(CirclePath, PointsLieOnTheCircleAndProjectBack) {
  for (double radius : {45.5, -12.0}) {
    const CirclePath circle{radius};
    const double s = 0.7 * std::abs(radius) * 2.0 * std::numbers::pi;  // most of a lap
    const PathPoint p = circle.point_at(s);
    EXPECT_NEAR(std::hypot(p.x, p.y - radius), std::abs(radius), 1e-9);
    EXPECT_NEAR(p.curvature, 1.0 / radius, 1e-15);
    double offset = 1.0;
    EXPECT_NEAR(circle.project(p.x, p.y, s - 1.0, offset), s, 1e-9);
    EXPECT_NEAR(offset, 0.0, 1e-9);
    // A point 1 m towards the centre is to the left of a left turn and to the right of a right turn.
    const double inward = radius > 0.0 ? 1.0 : -1.0;
    circle.project(p.x * (1.0 - 1.0 / std::abs(radius)), radius + (p.y - radius) * (1.0 - 1.0 / std::abs(radius)), s,
                   offset);
    EXPECT_NEAR(offset, inward, 1e-9);
  }
}

TEST(DoubleLaneChangeTrack, FollowsTheIso3888Sections) {
  DoubleLaneChangeTrack track;
  track.approach = 10.0;
  EXPECT_EQ(track.lateral(10.0 + 10.0), 0.0);                   // section 1
  EXPECT_NEAR(track.lateral(10.0 + 15.0 + 15.0), 1.75, 1e-12);  // half-way through section 2
  EXPECT_EQ(track.lateral(10.0 + 50.0), 3.5);                   // section 3
  EXPECT_EQ(track.lateral(10.0 + 100.0), 0.0);                  // section 5
  EXPECT_NEAR(track.total_length(), 10.0 + 125.0 + 30.0, 1e-12);
}

Recording follow(const std::string& preset, std::shared_ptr<const Path> path, double speed, double duration) {
  Manoeuvre manoeuvre;
  manoeuvre.initial_speed = speed;
  Phase phase;
  phase.name = "follow";
  phase.duration = duration;
  phase.longitudinal = SpeedTracking{Profile::constant(speed)};
  phase.steering = FollowPath{std::move(path), PathFollowerSettings{}};
  manoeuvre.phases.push_back(std::move(phase));
  return run_manoeuvre(manoeuvre, load_preset(preset), RunSettings{});
}

// The car starts 1 m right of a straight line: the driver must converge onto it without growing
// oscillation, at town and motorway speed.
TEST(PathFollower, ConvergesOntoAStraightLineFromAOneMetreOffset) {
  for (double speed : {10.0, 30.0}) {
    const auto line = PolylinePath::from_lateral_profile([](double) { return 1.0; }, 400.0);
    const Recording run = follow("volvo_s90", line, speed, 12.0);
    double overshoot = 0.0, late = 0.0;
    for (std::size_t i = 0; i < run.size(); ++i) {
      overshoot = std::max(overshoot, run.path_lateral_offset[i]);  // crossing to the left of the line
      if (run.time[i] > 8.0) late = std::max(late, std::abs(run.path_lateral_offset[i]));
    }
    EXPECT_NEAR(run.path_lateral_offset.front(), -1.0, 1e-9) << speed;
    EXPECT_LT(overshoot, 0.25) << "m beyond the line at " << speed << " m/s";
    EXPECT_LT(late, 0.02) << "m off the line after 8 s at " << speed << " m/s";
  }
}

TEST(PathFollower, HoldsACircleWithTheOffsetIntegral) {
  Manoeuvre manoeuvre;
  manoeuvre.initial_speed = 12.0;
  Phase phase;
  phase.name = "circle";
  phase.duration = 30.0;
  phase.longitudinal = SpeedTracking{Profile::constant(12.0)};
  PathFollowerSettings driver;
  driver.offset_integral_gain = 0.01;
  phase.steering = FollowPath{std::make_shared<CirclePath>(40.0), driver};
  manoeuvre.phases.push_back(std::move(phase));
  const Recording run = run_manoeuvre(manoeuvre, load_preset("b_segment"), RunSettings{});
  double late = 0.0;
  for (std::size_t i = 0; i < run.size(); ++i) {
    if (run.time[i] > 20.0) late = std::max(late, std::abs(run.path_lateral_offset[i]));
  }
  EXPECT_LT(late, 0.1) << "m off a 40 m circle at 12 m/s (3.6 m/s^2)";
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
