// The road scenarios (split-mu, mu-jump, braking in a turn) and a road under any scenario, checked
// against physics that must hold whatever the preset.

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"
#include "emulator/road_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

const char* const two_track_presets[] = {"semar_t", "b_segment", "volvo_s90"};

ScenarioResult run(const std::string& scenario, const std::string& preset, const OptionValues& options = {},
                   const RunSettings& settings = {}) {
  const ScenarioDefinition* definition = find_scenario(scenario);
  if (!definition) throw std::logic_error("no scenario " + scenario);
  return run_scenario(*definition, load_preset(preset), settings, options);
}

double metric(const ScenarioResult& result, const std::string& name) {
  const Metric* found = result.summary.find(name);
  if (!found) throw std::logic_error("no metric " + name);
  return found->value;
}

// Braking harder on the right (high mu) than on the left: the brake forces' yaw moment
// t/2 (F_x,right - F_x,left) is negative (their F_x are negative), and the car turns right, towards
// the high-mu side: heading change and yaw rate negative in ISO 8855 (z up, positive = left).
TEST(SplitMuBraking, WithoutAbsTheCarPullsTowardsTheHighMuSide) {
  for (const char* preset : two_track_presets) {
    const ScenarioResult result = run("split_mu_braking", preset, {{"abs", 0.0}});
    EXPECT_LT(metric(result, "yaw_moment_peak"), -500.0) << preset;
    EXPECT_LT(metric(result, "heading_change_at_stop"), -5.0) << preset;
    EXPECT_LT(metric(result, "yaw_rate_peak"), 0.0) << preset;
    const ScenarioResult mirrored =
        run("split_mu_braking", preset, {{"abs", 0.0}, {"mu-left", 0.9}, {"mu-right", 0.2}});
    EXPECT_GT(metric(mirrored, "heading_change_at_stop"), 5.0) << preset;
  }
}

// The same road mirrored left/right gives exactly the mirrored yaw response (the model is
// mirror-symmetric bit for bit), with the ABS stand-in and with the lane-keeping driver too.
TEST(SplitMuBraking, MirroredRoadGivesExactlyTheMirroredYawResponse) {
  for (double abs : {0.0, 2.0}) {
    for (double steering : {0.0, 1.0}) {
      const OptionValues right_high{{"abs", abs}, {"steering", steering}};
      OptionValues left_high = right_high;
      left_high["mu-left"] = 0.9;
      left_high["mu-right"] = 0.2;
      const ScenarioResult a = run("split_mu_braking", "b_segment", right_high);
      const ScenarioResult b = run("split_mu_braking", "b_segment", left_high);
      ASSERT_EQ(a.recording.size(), b.recording.size());
      for (std::size_t i = 0; i < a.recording.size(); ++i) {
        ASSERT_EQ(a.recording.yaw_rate[i], -b.recording.yaw_rate[i]) << "abs " << abs << " steering " << steering;
        ASSERT_EQ(a.recording.heading[i], -b.recording.heading[i]);
        ASSERT_EQ(a.recording.position_y[i], -b.recording.position_y[i]);
        ASSERT_EQ(a.recording.steering_wheel_angle[i], -b.recording.steering_wheel_angle[i]);
        ASSERT_EQ(a.recording.speed[i], b.recording.speed[i]);
      }
    }
  }
}

// With the ABS stand-in the car stops in less distance than on uniform low mu (the high-mu side
// brakes harder) and in more than on uniform high mu (the low-mu side brakes less), the same
// scenario with equal friction on both sides as the bounds.
TEST(SplitMuBraking, WithAbsTheStopIsLongerThanOnHighMuAndShorterThanOnLowMu) {
  for (const char* preset : two_track_presets) {
    for (double abs : {1.0, 2.0}) {
      const double split =
          metric(run("split_mu_braking", preset, {{"abs", abs}, {"steering", 1.0}}), "stopping_distance");
      const double high = metric(run("split_mu_braking", preset, {{"abs", abs}, {"mu-left", 0.9}, {"mu-right", 0.9}}),
                                 "stopping_distance");
      const double low = metric(run("split_mu_braking", preset, {{"abs", abs}, {"mu-left", 0.2}, {"mu-right", 0.2}}),
                                "stopping_distance");
      EXPECT_GT(split, high * 1.2) << preset << " abs " << abs;
      EXPECT_LT(split, low * 0.8) << preset << " abs " << abs;
    }
  }
}

// A driver holding the lane on split mu with the production-like ABS stand-in (select-low rear, 0.8
// utilisation) keeps the car within the lane: a correction of tens of degrees, not a spin.
TEST(SplitMuBraking, WithSelectLowAbsALaneKeepingDriverHoldsTheLaneWithAModerateCorrection) {
  const ScenarioResult result = run("split_mu_braking", "volvo_s90", {{"abs", 2.0}, {"steering", 1.0}});
  const double steering = metric(result, "steering_wheel_angle_peak");
  EXPECT_GT(steering, 10.0) << "counter-steer to the left, against the pull to the right";
  EXPECT_LT(steering, 180.0);
  EXPECT_LT(std::abs(metric(result, "heading_change_at_stop")), 5.0);
  EXPECT_LT(std::abs(metric(result, "lateral_deviation_at_stop")), 0.5);
}

// Braking from high onto low mu: the deceleration falls with the friction, and the stop is longer than
// on high mu throughout; the front axle meets the change `jump-after` metres into the stop.
TEST(MuJumpBraking, TheDecelerationFallsWithTheFrictionAtTheJump) {
  for (const char* preset : two_track_presets) {
    for (double abs : {0.0, 1.0}) {
      const ScenarioResult result = run("mu_jump_braking", preset, {{"abs", abs}});
      const double before = metric(result, "deceleration_before_jump");
      const double after = metric(result, "deceleration_after_jump");
      // (drag and rolling resistance add a few percent of the lower one)
      EXPECT_LT(before, 0.9 * standard_gravity * 1.05) << preset;
      EXPECT_GT(before, 0.5 * 0.9 * standard_gravity) << preset;
      EXPECT_LT(after, 0.2 * standard_gravity * 1.1) << preset;
      EXPECT_GT(after, 0.5 * 0.2 * standard_gravity) << preset;
      const double speed = 100.0 / 3.6;
      EXPECT_NEAR(metric(result, "jump_time"), 15.0 / speed, 0.2) << preset;
      const double high_only =
          metric(run("mu_jump_braking", preset, {{"abs", abs}, {"mu-after", 0.9}}), "stopping_distance");
      EXPECT_GT(metric(result, "stopping_distance"), 1.5 * high_only) << preset;
    }
  }
}

// An ABS lets a wheel go that locks: at the jump the front wheels meet 0.2 under a brake torque set
// for 0.9 and lock, and a Magic Formula tire slides at about two thirds of its peak, below the stand-in's
// cap (0.8 mu Fz R): held at the cap they would stay locked to the stop (18.5 s of 20 s locked, 1.22
// m/s^2 after the jump). Released, they come back below the peak and brake at the cap, 0.8 mu g.
TEST(MuJumpBraking, TheAbsStandInReleasesAWheelThatLocksAtTheJumpSoItBrakesAtItsCapAgain) {
  const ScenarioResult result = run("mu_jump_braking", "volvo_s90", {{"abs", 2.0}});
  EXPECT_GT(metric(result, "deceleration_after_jump"), 0.75 * 0.2 * standard_gravity);
  EXPECT_LT(metric(result, "wheel_locked_time"), 1.5);
}

// ISO 7975: braking in a turn with the wheel held. Under braking the car slows, so on the held
// steering-wheel angle its path curvature rises or falls with its balance; whatever it does, the
// metrics exist, the car stops and the initial circle is the one the calibration aimed at.
TEST(BrakingInTurn, RunsToAStopFromTheCalibratedCircle) {
  for (const char* preset : two_track_presets) {
    const ScenarioResult result = run("braking_in_turn", preset);
    EXPECT_NEAR(metric(result, "initial_radius"), 100.0, 10.0) << preset;
    EXPECT_TRUE(std::isfinite(metric(result, "stopping_distance"))) << preset;
    EXPECT_TRUE(std::isfinite(metric(result, "yaw_rate_ratio_1s"))) << preset;
    EXPECT_GT(metric(result, "yaw_rate_at_application"), 0.0) << preset << ": a left turn";
  }
}

// A road given to the run (hilemu scenario --road) replaces the scenario's own: straight full braking
// on the shipped split-mu road pulls to the right like the split-mu scenario does.
TEST(RoadOverride, AnyScenarioRunsOnARoadFile) {
  RunSettings settings;
  settings.road = load_road(find_road("split_mu")).road;
  const ScenarioResult split = run("braking_100_0", "volvo_s90", {}, settings);
  const ScenarioResult uniform = run("braking_100_0", "volvo_s90");
  EXPECT_LT(split.recording.heading.back(), -0.05);
  EXPECT_EQ(uniform.recording.heading.back(), 0.0);
  EXPECT_EQ(split.recording.friction_coefficient[0][0], 0.2);
  EXPECT_EQ(split.recording.friction_coefficient[1][0], 0.9);
  EXPECT_GT(split.recording.road_distance.back(), 20.0);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
