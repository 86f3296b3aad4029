// The metric computations on synthetic signals whose answers are known in closed form.

#include "emulator/manoeuvres/metrics.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace hilemu::emulator::manoeuvres {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> times(double end, double step) {
  std::vector<double> t;
  for (int i = 0; static_cast<double>(i) * step <= end + 1e-12; ++i) t.push_back(static_cast<double>(i) * step);
  return t;
}

SampleRange all(const std::vector<double>& v) { return {0, v.size()}; }

TEST(FitLine, RecoversAnExactLineAndSkipsNonFiniteSamples) {
  const std::vector<double> x{0.0, 1.0, 2.0, nan, 4.0, 5.0};
  const std::vector<double> y{1.0, 3.0, 5.0, 100.0, 9.0, nan};
  const LinearFit fit = fit_line(x, y, all(x));
  EXPECT_EQ(fit.samples, 4u);
  EXPECT_NEAR(fit.slope, 2.0, 1e-12);
  EXPECT_NEAR(fit.intercept, 1.0, 1e-12);
  EXPECT_NEAR(fit.r_squared, 1.0, 1e-12);
}

TEST(FitLine, TooFewSamplesIsNotANumberNotAGuess) {
  const std::vector<double> x{1.0, 2.0}, y{1.0, 2.0};
  const LinearFit fit = fit_line(x, y, all(x));
  EXPECT_FALSE(fit.valid());
  EXPECT_TRUE(std::isnan(fit.slope));
}

// Steady states of a linear single-track vehicle obey delta = L r / v + K ay exactly; the fit must
// return K whatever mix of speeds and radii produced the samples, and ignore samples outside the window.
TEST(UndersteerFit, RecoversTheGradientOfALinearBicycleFromMixedSpeedsAndRadii) {
  const double wheelbase = 2.5, gradient = 0.004;  // rad/(m/s^2)
  std::vector<double> steer, yaw_rate, speed, lateral, longitudinal;
  for (double v : {8.0, 15.0, 22.0, 30.0}) {
    for (double ay = -6.0; ay <= 6.0; ay += 0.25) {
      const double r = ay / v;
      speed.push_back(v);
      lateral.push_back(ay);
      yaw_rate.push_back(r);
      steer.push_back(wheelbase * r / v + gradient * ay);
      longitudinal.push_back(0.0);
    }
  }
  // Outside the window (saturated) and accelerating samples that would spoil the slope.
  speed.push_back(20.0), lateral.push_back(7.0), yaw_rate.push_back(0.35), steer.push_back(1.0),
      longitudinal.push_back(0.0);
  speed.push_back(20.0), lateral.push_back(2.0), yaw_rate.push_back(0.1), steer.push_back(1.0),
      longitudinal.push_back(2.0);
  const GradientWindow window{0.5, 4.0, 2.0, 0.5};
  const LinearFit fit = understeer_fit(steer, yaw_rate, {speed, lateral, longitudinal}, wheelbase, all(speed), window);
  EXPECT_NEAR(fit.slope, gradient, 1e-12);
  EXPECT_NEAR(fit.r_squared, 1.0, 1e-12);
}

TEST(LateralGradientFit, RollGradientOfALinearRollResponse) {
  std::vector<double> roll, speed, lateral;
  for (double ay = -8.0; ay <= 8.0; ay += 0.1) {
    lateral.push_back(ay);
    speed.push_back(20.0);
    roll.push_back(0.01 * ay + (std::abs(ay) > 4.0 ? 0.05 * ay : 0.0));  // nonlinear beyond the window
  }
  const LinearFit fit = lateral_gradient_fit(roll, {speed, lateral, {}}, all(speed), GradientWindow{});
  EXPECT_NEAR(fit.slope, 0.01, 1e-12);
}

TEST(CharacteristicSpeed, IsTheSpeedWhereUndersteerDoublesTheKinematicSteer) {
  // K = L / v_ch^2.
  EXPECT_NEAR(characteristic_speed(2.45 / (22.0 * 22.0), 2.45), 22.0, 1e-12);
  EXPECT_TRUE(std::isnan(characteristic_speed(-0.001, 2.45)));
  EXPECT_NEAR(critical_speed(-2.45 / (30.0 * 30.0), 2.45), 30.0, 1e-12);
  EXPECT_TRUE(std::isnan(critical_speed(0.001, 2.45)));
}

// r/delta = v / (L + K v^2) peaks at v = sqrt(L/K).
TEST(YawRateGainPeak, FindsTheCharacteristicSpeedOnASpeedRamp) {
  const double wheelbase = 2.45, gradient = 2.45 / (20.0 * 20.0), steer = 0.2;
  std::vector<double> speed, yaw_rate, steering;
  for (double v = 5.0; v <= 40.0; v += 0.01) {
    speed.push_back(v);
    steering.push_back(steer);
    yaw_rate.push_back(v * steer / (wheelbase + gradient * v * v));
  }
  const YawGainPeak peak = yaw_rate_gain_peak(speed, yaw_rate, steering, all(speed));
  ASSERT_TRUE(peak.found);
  EXPECT_NEAR(peak.speed, 20.0, 0.2);
  EXPECT_NEAR(peak.gain, 20.0 / (2.0 * wheelbase), 1e-3);
}

TEST(YawRateGainPeak, ReportsNotFoundWhenTheGainStillRisesAtTheEnd) {
  const double wheelbase = 2.45, gradient = 2.45 / (40.0 * 40.0);
  std::vector<double> speed, yaw_rate, steering;
  for (double v = 5.0; v <= 25.0; v += 0.01) {
    speed.push_back(v);
    steering.push_back(0.1);
    yaw_rate.push_back(v * 0.1 / (wheelbase + gradient * v * v));
  }
  EXPECT_FALSE(yaw_rate_gain_peak(speed, yaw_rate, steering, all(speed)).found);
}

TEST(CrossingTime, InterpolatesBetweenSamplesAndIsNanWhenNeverReached) {
  const std::vector<double> t{0.0, 1.0, 2.0, 3.0}, y{0.0, 1.0, 3.0, 4.0};
  EXPECT_NEAR(crossing_time(t, y, 2.0, all(t)), 1.5, 1e-12);
  EXPECT_NEAR(crossing_time(t, y, 0.0, all(t)), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(crossing_time(t, y, 5.0, all(t))));
  const std::vector<double> falling{4.0, 3.0, 1.0, 0.0};
  EXPECT_NEAR(crossing_time(t, falling, 2.0, all(t)), 1.5, 1e-12);
}

// First-order response y = 1 - exp(-(t - t0)/tau) to an instantaneous step at t0: 90 % after tau ln 10,
// 10 -> 90 % in tau ln 9, no overshoot.
TEST(StepResponse, FirstOrderLagGivesTheClosedFormTimes) {
  const double tau = 0.2, t0 = 1.0;
  const std::vector<double> t = times(4.0, 0.0005);
  std::vector<double> input(t.size()), output(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    input[i] = t[i] >= t0 ? 2.0 : 0.0;
    output[i] = t[i] >= t0 ? 5.0 * (1.0 - std::exp(-(t[i] - t0) / tau)) : 0.0;
  }
  const SampleRange steady{t.size() - 200, t.size()};
  const StepResponse response = step_response(t, input, output, all(t), steady);
  EXPECT_NEAR(response.input_steady_state, 2.0, 1e-12);
  EXPECT_NEAR(response.steady_state, 5.0, 1e-5);
  EXPECT_NEAR(response.reference_time, t0, 1e-3);
  EXPECT_NEAR(response.response_time, tau * std::log(10.0), 1e-3);
  EXPECT_NEAR(response.rise_time, tau * std::log(9.0), 1e-3);
  EXPECT_NEAR(response.overshoot, 0.0, 1e-5);
}

// Under-damped second order: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) at t_p = pi / omega_d.
TEST(StepResponse, SecondOrderOvershootAndPeakTimeMatchTheTextbook) {
  const double zeta = 0.3, omega = 8.0, t0 = 0.5;
  const double damped = omega * std::sqrt(1.0 - zeta * zeta);
  const std::vector<double> t = times(8.0, 0.0002);
  std::vector<double> input(t.size()), output(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double s = t[i] - t0;
    input[i] = s >= 0.0 ? 1.0 : 0.0;
    output[i] = s >= 0.0 ? 1.0 - std::exp(-zeta * omega * s) *
                                     (std::cos(damped * s) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(damped * s))
                         : 0.0;
  }
  const StepResponse response = step_response(t, input, output, all(t), {t.size() - 1000, t.size()});
  EXPECT_NEAR(response.overshoot, std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta)), 2e-3);
  EXPECT_NEAR(response.peak_response_time, std::numbers::pi / damped, 1e-3);
}

TEST(StepResponse, NegativeStepsAreMeasuredTheSameWay) {
  const std::vector<double> t = times(4.0, 0.001);
  std::vector<double> input(t.size()), output(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    input[i] = t[i] >= 1.0 ? -1.0 : 0.0;
    output[i] = t[i] >= 1.0 ? -3.0 * (1.0 - std::exp(-(t[i] - 1.0) / 0.1)) : 0.0;
  }
  const StepResponse response = step_response(t, input, output, all(t), {t.size() - 200, t.size()});
  EXPECT_NEAR(response.steady_state, -3.0, 1e-6);
  EXPECT_NEAR(response.response_time, 0.1 * std::log(10.0), 2e-3);
}

TEST(FitSine, RecoversAmplitudePhaseAndOffset) {
  const std::vector<double> t = times(6.0, 0.001);
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) y[i] = 3.0 * std::sin(2.0 * std::numbers::pi * 0.5 * t[i] + 0.4) + 1.0;
  const SineFit fit = fit_sine(t, y, 0.5, {2000, 4000});  // one full cycle
  EXPECT_NEAR(fit.amplitude, 3.0, 1e-9);
  EXPECT_NEAR(fit.phase, 0.4, 1e-9);
  EXPECT_NEAR(fit.offset, 1.0, 1e-9);
}

// Constant deceleration a from v0: stops after v0/a in v0^2/(2a).
TEST(StoppingPerformance, ConstantDecelerationGivesTheKinematicTimeAndDistance) {
  const double v0 = 27.78, a = 9.0;
  const std::vector<double> t = times(5.0, 0.001);
  std::vector<double> v(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) v[i] = std::max(0.0, v0 - a * t[i]);
  const StoppingPerformance stop = stopping_performance(t, v, all(t), 1e-9);
  ASSERT_TRUE(stop.stopped);
  EXPECT_NEAR(stop.time, v0 / a, 1e-3);  // within one sample
  EXPECT_NEAR(stop.distance, v0 * v0 / (2.0 * a), 1e-4);
  EXPECT_NEAR(stop.mean_deceleration, a, 1e-4);
}

TEST(StoppingPerformance, NotStoppingIsReportedAsSuch) {
  const std::vector<double> t{0.0, 1.0, 2.0}, v{10.0, 9.0, 8.0};
  const StoppingPerformance stop = stopping_performance(t, v, all(t));
  EXPECT_FALSE(stop.stopped);
  EXPECT_TRUE(std::isnan(stop.time));
}

TEST(TimeToSpeed, UniformAccelerationReachesTheTargetAtTargetOverAcceleration) {
  const std::vector<double> t = times(20.0, 0.001);
  std::vector<double> v(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) v[i] = 2.5 * t[i];
  EXPECT_NEAR(time_to_speed(t, v, 27.78, all(t)), 27.78 / 2.5, 1e-9);
  EXPECT_NEAR(distance_travelled(t, v, {0, 4001}), 0.5 * 2.5 * 16.0, 1e-9);
}

TEST(Peaks, MaximumMinimumAndSignedPeak) {
  const std::vector<double> t{0.0, 1.0, 2.0, 3.0}, y{1.0, -5.0, 4.0, nan};
  EXPECT_EQ(maximum(t, y, all(t)).value, 4.0);
  EXPECT_EQ(minimum(t, y, all(t)).time, 1.0);
  EXPECT_EQ(peak(t, y, all(t)).value, -5.0);
  EXPECT_NEAR(mean(y, all(y)), 0.0, 1e-12);
  EXPECT_NEAR(root_mean_square(y, all(y)), std::sqrt(14.0), 1e-12);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
