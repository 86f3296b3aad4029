// The FMVSS 126 / UN R140 ESC test (fmvss126.hpp) on every preset: the slowly increasing steer finds
// the A the preset's own parameters predict, the sine-with-dwell series runs to its end with a table
// and a verdict, and the figures of the regulation (amplitudes, the steering pattern) are its own.

#include "emulator/manoeuvres/fmvss126.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/linear_handling.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

constexpr double degree = std::numbers::pi / 180.0;
const char* const presets[] = {"b_segment", "bicycle_carsim", "semar_t", "volvo_s90"};

// S7.9.2-S7.9.4: from 1.5 A (S7.9.3) in steps of 0.5 A (S7.9.2); the last run is the larger of 6.5 A
// and 270 deg, but 300 deg when 6.5 A exceeds 300 deg (S7.9.4).
TEST(Fmvss126, AmplitudesFollowS7_9) {
  const fmvss126::Procedure procedure;
  const auto small = fmvss126::amplitudes(procedure, 20.0 * degree);  // 6.5 A = 130 deg < 270
  ASSERT_EQ(small.size(), 25u);                                       // 30, 40, ... 260, then 270
  EXPECT_NEAR(small.front() / degree, 30.0, 1e-9);
  EXPECT_NEAR(small[small.size() - 2] / degree, 260.0, 1e-9);
  EXPECT_NEAR(small.back() / degree, 270.0, 1e-9);
  const auto middle = fmvss126::amplitudes(procedure, 45.0 * degree);  // 6.5 A = 292.5 deg: the last run
  EXPECT_NEAR(middle.back() / degree, 292.5, 1e-9);
  EXPECT_NEAR(middle[middle.size() - 2] / degree, 270.0, 1e-9);       // 6 A
  const auto large = fmvss126::amplitudes(procedure, 50.0 * degree);  // 6.5 A = 325 deg > 300
  EXPECT_NEAR(large.back() / degree, 300.0, 1e-9);
  EXPECT_NEAR(large[large.size() - 2] / degree, 275.0, 1e-9);  // 5.5 A; 6 A = 300 is the last run itself
}

// S7.9, Figure 2: 0.7 Hz sine, peak at a quarter period, 500 ms dwell at the second peak, back to zero
// at 1/0.7 + 0.5 = 1.929 s.
TEST(Fmvss126, SineWithDwellPattern) {
  const fmvss126::Procedure procedure;
  const double a = 100.0 * degree;
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 0.25 / 0.7), a, 1e-12);
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 0.5 / 0.7), 0.0, 1e-9);
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 0.75 / 0.7), -a, 1e-9);
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 0.75 / 0.7 + 0.499), -a, 1e-12);
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 0.75 / 0.7 + 0.6),
              -a * std::cos(2 * std::numbers::pi * 0.7 * 0.1), 1e-9);
  EXPECT_NEAR(fmvss126::sine_with_dwell_angle(procedure, a, 1.0 / 0.7 + 0.5 - 1e-6), 0.0, 1e-4);
  EXPECT_EQ(fmvss126::sine_with_dwell_angle(procedure, a, 2.5), 0.0);
  EXPECT_LT(fmvss126::sine_with_dwell_angle(procedure, -a, 0.1), 0.0);  // clockwise first
}

// S7.11.5.1: the zeroing range ends at the first rise of the (averaged) steering rate above 75 deg/s
// after which the rate stays above 75 deg/s for at least 200 ms; a shorter excursion is skipped. A burst
// whose samples span 199 ms (200 samples at 1 ms) was accepted before (the check ran one sample short);
// only the burst that spans the full 200 ms (201 samples) qualifies.
TEST(Fmvss126, ZeroingRangeNeedsTheRateAbove75DegPerSecondForTheFull200Ms) {
  const double step = 0.001;
  std::vector<double> rate(3000, 0.0);
  const std::vector<double> still(3000, 0.0);  // the angle: these bursts do not move it (the rule alone)
  for (std::size_t i = 1000; i < 1200; ++i) rate[i] = 100.0 * degree;   // 1.000 .. 1.199 s: 199 ms
  for (std::size_t i = 1500; i <= 1700; ++i) rate[i] = 74.0 * degree;   // long, but not above 75 deg/s
  for (std::size_t i = 2000; i <= 2200; ++i) rate[i] = -80.0 * degree;  // 2.000 .. 2.200 s, clockwise
  EXPECT_EQ(fmvss126::zeroing_range_end(rate, still, step).index, 2000u);
  rate[2200] = 0.0;  // now 199 ms as well: no rise qualifies
  EXPECT_EQ(fmvss126::zeroing_range_end(rate, still, step).index, rate.size());
  for (std::size_t i = 1000; i <= 1200; ++i) rate[i] = 100.0 * degree;  // the first burst lengthened to 200 ms
  const fmvss126::ZeroingRangeEnd end = fmvss126::zeroing_range_end(rate, still, step);
  EXPECT_EQ(end.index, 1000u);
  EXPECT_FALSE(end.steer_began);
}

// Taken literally, S7.11.5.1 skips the steer's own first rise when it lasts less than 200 ms (a 1.5 A of
// 17-28 deg) and ends the zeroing range in the reversal, inside the manoeuvre: a 27.75 deg first
// half-wave (semar_t with a 15:1 steering ratio, A = 18.5 deg) then zeroed the angle on 10 deg of steer
// and its run failed with "no completion of steer". The rise in which the steering moved 5 deg, and
// did not come back before the next rise, ends the range; a 5 deg twitch of the wheel that comes back
// before the manoeuvre is still skipped, as the 200 ms rule intends.
TEST(Fmvss126, ZeroingRangeEndsAtTheSteersFirstRiseEvenWhenItIsShorterThan200Ms) {
  const double step = 0.001;
  const fmvss126::Procedure procedure;
  const double amplitude = 27.75 * degree;
  std::vector<double> angle(6000, 0.0), rate(6000, 0.0);
  for (std::size_t i = 0; i < angle.size(); ++i) {
    angle[i] = fmvss126::sine_with_dwell_angle(procedure, amplitude, static_cast<double>(i) * step - 3.0);
  }
  for (std::size_t i = 1; i + 1 < angle.size(); ++i) rate[i] = (angle[i + 1] - angle[i - 1]) / (2.0 * step);
  // Above 75 deg/s for acos(75 / (omega A)) / omega = 207 ms at first: shortened to 190 ms, as the
  // running average does (0.1 s centred: the rate ramps up from the still wheel).
  for (std::size_t i = 3190; i < 3300; ++i) rate[i] = std::min(rate[i], 70.0 * degree);
  const fmvss126::ZeroingRangeEnd steer = fmvss126::zeroing_range_end(rate, angle, step);
  EXPECT_EQ(steer.index, 3001u) << "the first sample above 75 deg/s, at the steer's start";
  EXPECT_TRUE(steer.steer_began);
  // The literal rule would have ended it in the reversal, where the angle is still 22 deg:
  const std::vector<double> still(angle.size(), 0.0);
  const std::size_t literal = fmvss126::zeroing_range_end(rate, still, step).index;
  EXPECT_GT(angle[literal], 20.0 * degree) << literal;

  // A twitch 1.5 s before: 6 deg out and back within 0.3 s, at 120 deg/s for 50 ms each way.
  for (std::size_t i = 1500; i < 1550; ++i)
    rate[i] = 120.0 * degree, angle[i] = static_cast<double>(i - 1500) * 0.12 * degree;
  for (std::size_t i = 1550; i < 1750; ++i) rate[i] = 0.0, angle[i] = 6.0 * degree;
  for (std::size_t i = 1750; i < 1800; ++i)
    rate[i] = -120.0 * degree, angle[i] = static_cast<double>(1800 - i) * 0.12 * degree;
  EXPECT_EQ(fmvss126::zeroing_range_end(rate, angle, step).index, 3001u) << "the twitch came back: skipped";
}

// A recording of a sine with dwell that no model produced: the steering pattern from 2 s on, a yaw rate
// proportional to the angle 0.1 s later (a car that stops turning), optionally held at `hold` x its
// peak after COS (a car that keeps spinning); a_y = v r at 80 km/h.
Recording synthetic_run(double amplitude, double hold) {
  const fmvss126::Procedure procedure;
  Recording recording;
  recording.step_size = 0.001;
  const double speed = 80.0 / 3.6, gain = 0.3;  // yaw rate per rad of steering
  const double end_of_steer = 2.0 + 1.0 / 0.7 + 0.5;
  for (int i = 0; i <= 8000; ++i) {
    const double t = i * 0.001;
    const double steer = fmvss126::sine_with_dwell_angle(procedure, amplitude, t - 2.0);
    double yaw = gain * fmvss126::sine_with_dwell_angle(procedure, amplitude, t - 2.1);
    if (hold > 0.0 && t > end_of_steer) yaw = -hold * gain * amplitude;
    recording.time.push_back(t);
    recording.steering_wheel_angle.push_back(steer);
    recording.yaw_rate.push_back(yaw);
    recording.lateral_acceleration.push_back(speed * yaw);
    recording.speed.push_back(speed);
    recording.position_y.push_back(0.0);
  }
  recording.phases.push_back({"steer", 2000, 8001, 2.0, 8.0});
  return recording;
}

// S7.11.5-S7.11.9 on a known signal: BOS where the angle reaches 5 deg, COS at the end of the pattern,
// the yaw peak of the reversal, the ratios and the double integral of a_y.
TEST(Fmvss126, SineWithDwellProcessingFindsTheRegulationsInstants) {
  const double amplitude = 100.0 * degree, a = 20.0 * degree;
  const fmvss126::TestSettings settings;
  const fmvss126::SineWithDwellResult result =
      fmvss126::analyse_sine_with_dwell(synthetic_run(amplitude, 0.0), settings, amplitude, a);
  EXPECT_NEAR(result.beginning_of_steer, 2.0 + std::asin(0.05) / (2.0 * std::numbers::pi * 0.7), 2e-3);
  // The 10 Hz filter rounds the corner where the angle meets zero; its ringing takes the filtered angle
  // back across zero about 15 ms after the commanded end (the regulation reads COS off the filtered angle).
  EXPECT_NEAR(result.completion_of_steer, 2.0 + 1.0 / 0.7 + 0.5 + 0.015, 5e-3);
  EXPECT_NEAR(result.zeroing_end, 2.0, 0.05);  // 75 deg/s is reached within 0.03 s at 100 deg amplitude
  EXPECT_NEAR(result.yaw_rate_peak, -0.3 * amplitude, 0.02 * 0.3 * amplitude);
  EXPECT_NEAR(result.yaw_ratio_1000, 0.0, 1e-3);
  EXPECT_NEAR(result.yaw_ratio_1750, 0.0, 1e-3);
  EXPECT_TRUE(result.displacement_checked);  // 5 A
  // y(BOS + 1.07 s) = integral of integral of v r, the unfiltered signal integrated finely here.
  double velocity = 0.0, displacement = 0.0;
  const double speed = 80.0 / 3.6;
  for (double t = result.beginning_of_steer; t < result.beginning_of_steer + 1.07; t += 1e-4) {
    velocity += 1e-4 * speed * 0.3 * fmvss126::sine_with_dwell_angle(fmvss126::Procedure{}, amplitude, t - 2.1);
    displacement += 1e-4 * velocity;
  }
  EXPECT_NEAR(result.lateral_displacement, displacement, 0.02 * std::abs(displacement));
  EXPECT_EQ(result.passed, displacement >= 1.83) << result.reason;

  // A car that keeps yawing at 50 % of its peak after COS fails both yaw criteria, and says so.
  const fmvss126::SineWithDwellResult spinning =
      fmvss126::analyse_sine_with_dwell(synthetic_run(amplitude, 0.5), settings, amplitude, a);
  EXPECT_NEAR(spinning.yaw_ratio_1000, 0.5, 0.02);
  EXPECT_FALSE(spinning.passed);
  EXPECT_NE(spinning.reason.find("COS + 1.000 s"), std::string::npos) << spinning.reason;
  EXPECT_NE(spinning.reason.find("COS + 1.750 s"), std::string::npos) << spinning.reason;
}

// S5.2: responsiveness is checked on the runs "of 5A or greater but limited as provided in S7.9.4". A
// car with A above 60 deg has no run of 5 A (S7.9.4 caps the series at 300 deg): its final run is the
// one checked, or a car that does not respond would pass. Below the cap, 4.8 A is not checked.
TEST(Fmvss126, ResponsivenessIsCheckedOnTheCappedFinalRunWhenFiveAIsAboveTheCap) {
  const fmvss126::TestSettings settings;
  const double final_amplitude = 300.0 * degree;
  const fmvss126::SineWithDwellResult capped =
      fmvss126::analyse_sine_with_dwell(synthetic_run(final_amplitude, 0.0), settings, final_amplitude, 70.0 * degree);
  EXPECT_LT(capped.amplitude_in_a, 5.0);
  EXPECT_TRUE(capped.displacement_checked);
  EXPECT_NE(capped.reason.find("the displacement is checked on it (S7.9.4)"), std::string::npos) << capped.reason;
  const double below = 240.0 * degree;  // 4.8 A of 50 deg: 5 A = 250 deg is within the series
  EXPECT_FALSE(fmvss126::analyse_sine_with_dwell(synthetic_run(below, 0.0), settings, below, 50.0 * degree)
                   .displacement_checked);
}

// S7.6.1 on every preset against the prediction from the preset's parameters (linear_handling.hpp,
// derivation in docs/validation.md "FMVSS 126"):
//   steady state   A_ss = i_s (L + K v^2) a_y / v^2,   a_y = 0.3 g, v = 80 km/h,
//                  K = m/L (b/C_f - a/C_r) + (t_p + t_m) m b / (L i_s^2 k_tb (1 + K_a e^(-alpha v)))
//                  with C the axle's secant stiffness at 0.3 g (static loads) and t_p at that utilisation;
//   the ramp       A = A_ss + 13.5 deg/s x lag, lag = -G'(0)/G(0) of the 2-DOF bicycle + sigma_y / v
//                  (a_y trails a slow ramp by that time: the regulation's A is not a steady state).
// Measured (this commit, step 1 ms, mu 1) against the prediction, deg (the test prints these lines):
//   preset          A (SIS)  A_ss(K at origin)  A_ss(K at 0.3 g)  lag [s]  A predicted   error
//   b_segment       34.5     26.19              29.88             0.269    33.51         +3.0 %
//   bicycle_carsim  29.4     28.56              28.56             0.038    29.08         +1.1 %
//   semar_t         19.3     16.07              15.51             0.282    19.32         -0.1 %
//   volvo_s90       22.3     20.86              19.92             0.166    22.16         +0.6 %
// With K at the origin and no ramp lag (the bare linear formula) the errors would be +32 %, +2.6 %,
// +20 % and +6.9 %: the 0.3 g operating point and the ramp both matter.
TEST(Fmvss126, SlowlyIncreasingSteerFindsThePredictedA) {
  for (const char* name : presets) {
    const VehicleParameters parameters = load_preset(name);
    fmvss126::TestSettings settings;
    std::vector<fmvss126::SlowlyIncreasingSteerResult> runs;
    for (int direction : {1, -1}) {
      for (int run = 0; run < 3; ++run) {
        const Recording recording =
            run_manoeuvre(fmvss126::slowly_increasing_steer(settings, direction), parameters, RunSettings{});
        runs.push_back(fmvss126::analyse_slowly_increasing_steer(recording, direction));
        ASSERT_TRUE(std::isfinite(runs.back().a)) << name;
        EXPECT_GT(runs.back().r_squared, 0.99) << name;
        EXPECT_NEAR(runs.back().speed, 80.0 / 3.6, 2.0 / 3.6) << name << ": S7.6 speed 80 +- 2 km/h";
      }
    }
    const double a = fmvss126::combine_a(runs);
    EXPECT_NEAR(std::remainder(a / degree, 0.1), 0.0, 1e-9) << "rounded to 0.1 deg";
    const double v = 80.0 / 3.6, ay = 0.3 * standard_gravity;
    const UndersteerGradient origin = understeer_gradient(parameters, v, 0.0);
    const UndersteerGradient operating = understeer_gradient(parameters, v, ay);
    const double steady_origin = steady_state_steering_wheel_angle(parameters, origin.total(), v, ay);
    const double steady = steady_state_steering_wheel_angle(parameters, operating.total(), v, ay);
    const double lag = ramp_lag(parameters, operating, v);
    const double predicted = steady + 13.5 * degree * lag;
    std::printf(
        "%-15s A %.1f deg  A_ss(origin K %.4f deg/(m/s^2)) %.2f  A_ss(0.3 g K %.4f) %.2f  lag %.3f s  "
        "predicted %.2f  error %+.1f %%\n",
        name, a / degree, origin.total() / degree, steady_origin / degree, operating.total() / degree, steady / degree,
        lag, predicted / degree, 100.0 * (a / predicted - 1.0));
    EXPECT_NEAR(a / predicted, 1.0, 0.05) << name;
  }
}

struct SeriesOutcome {
  bool passed = false;
  std::size_t runs = 0;
  double a = 0.0;  // deg
};

SeriesOutcome series(const char* preset, double esc) {
  const ScenarioDefinition* definition = find_scenario("fmvss126");
  if (!definition) throw std::logic_error("no fmvss126");
  const ScenarioResult result = run_scenario(*definition, load_preset(preset), RunSettings{}, {{"esc", esc}});
  const Metric* a = result.summary.find("a");
  EXPECT_TRUE(a && std::isfinite(a->value)) << preset;
  EXPECT_EQ(result.summary.tables.size(), 2u);
  const SummaryTable& swd = result.summary.tables.at(1);
  const std::size_t per_series = fmvss126::amplitudes(fmvss126::Procedure{}, a->value * degree).size();
  EXPECT_EQ(swd.rows.size(), 2 * per_series) << preset << ": both series to their last amplitude";
  EXPECT_EQ(swd.labels.size(), swd.rows.size());
  EXPECT_EQ(swd.remarks.size(), swd.rows.size());
  EXPECT_TRUE(result.summary.passed.has_value());
  EXPECT_FALSE(result.summary.verdict.empty());
  return {result.summary.passed.value_or(false), swd.rows.size(), a ? a->value : 0.0};
}

// Without ESC every preset spins at the larger amplitudes (the rear axle saturates while the
// steering reverses and the yaw rate does not decay: yaw ratios 70-165 %, docs/validation.md), the
// bicycle too now that its axles are bounded by mu Fz. With the example ESC stand-in braking the
// outer front wheel every two-track preset passes; the bicycle cannot: its single track has no left
// and right wheel, so braking one wheel gives no yaw moment, only deceleration.
TEST(Fmvss126, SineWithDwellSeriesRunsToTheEndWithAVerdict) {
  for (const char* name : presets) {
    const SeriesOutcome without = series(name, 0.0);
    const SeriesOutcome with = series(name, 1.0);
    const bool single_track = std::string{name} == "bicycle_carsim";
    EXPECT_FALSE(without.passed) << name << " without ESC";
    EXPECT_EQ(with.passed, !single_track) << name << " with the ESC stand-in";
    // Below the limit the ESC stays passive: the slowly increasing steer finds the same A.
    EXPECT_EQ(with.a, without.a) << name;
  }
}

// The stand-in brakes the front wheel on the outside of the yaw when the car yaws more than the
// reference (oversteer), and nothing while it follows the reference.
TEST(Fmvss126, StabilityControlBrakesTheOuterFrontWheelOnOversteer) {
  const StabilityControl control{StabilityControlSettings::from_vehicle(load_preset("semar_t"))};
  VehicleOutputs outputs;
  outputs.wheel_circumferential_speed = {22.0, 22.0, 22.0, 22.0};
  outputs.steering_wheel_angle = 0.0;  // steering straight (after the sine with dwell) ...
  outputs.yaw_rate = 0.5;              // ... while the car still yaws left
  const EscRequest left = control.update(outputs, 0.0);
  ASSERT_TRUE(left.active);
  EXPECT_GT(left.brake_pressure[wheel::front_right], 0.0);
  EXPECT_EQ(left.brake_pressure[wheel::front_left], 0.0);
  EXPECT_EQ(left.brake_pressure[wheel::rear_left] + left.brake_pressure[wheel::rear_right], 0.0);
  outputs.yaw_rate = -0.5;
  EXPECT_GT(control.update(outputs, 0.0).brake_pressure[wheel::front_left], 0.0);
  outputs.steering_wheel_angle = 20.0 * degree;
  outputs.yaw_rate = control.reference_yaw_rate(22.0, outputs.steering_wheel_angle);
  EXPECT_FALSE(control.update(outputs, 0.0).active);
  EXPECT_LE(control.reference_yaw_rate(22.0, 300.0 * degree), standard_gravity / 22.0 + 1e-12);  // mu g / v
}

// The reference is the steady-state bicycle: at the steering-wheel angle that the same gradient predicts
// for a_y, it asks for r = a_y / v. (With K v^2 inside L (1 + K v^2), K taken per m/s^2 rather than as
// the stability factor K/L, the reference was 35 % low at 80 km/h and the ESC braked through the whole
// slowly increasing steer, moving A by 1.7 deg on b_segment.)
TEST(Fmvss126, StabilityControlReferenceIsTheSteadyStateYawRate) {
  for (const char* name : presets) {
    const VehicleParameters parameters = load_preset(name);
    const StabilityControlSettings settings = StabilityControlSettings::from_vehicle(parameters);
    const StabilityControl control{settings};
    const double v = 80.0 / 3.6, ay = 2.0;
    const double steer = steady_state_steering_wheel_angle(parameters, settings.understeer_gradient, v, ay);
    EXPECT_NEAR(control.reference_yaw_rate(v, steer), ay / v, 1e-9 * ay / v) << name;
  }
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
