#pragma once
// Handling and performance metrics computed from time series, as the standards define them:
// ISO 4138 (steady-state circular driving: understeer, roll and sideslip gradients), ISO 7401
// (transient response: response times, peak response time, overshoot, frequency response) and the
// longitudinal figures of seed 002 (0-100 km/h time, 100-0 km/h stopping time and distance).
// Pure functions over index ranges [first, last) of equally long series; SI units in and out
// (angles in rad). A metric that cannot be computed is NaN, never a made-up number.

#include <cstddef>
#include <span>

namespace hilemu::emulator::manoeuvres {

struct SampleRange {
  std::size_t first = 0;
  std::size_t last = 0;  // one past the end
};

struct LinearFit {
  double slope = 0.0;
  double intercept = 0.0;
  double r_squared = 0.0;
  std::size_t samples = 0;
  bool valid() const { return samples >= 3; }
};

// Least-squares y = slope*x + intercept over the samples of the range where x and y are finite.
LinearFit fit_line(std::span<const double> x, std::span<const double> y, SampleRange range);

// Which quasi-steady samples enter a gradient: |lateral acceleration| within [minimum, maximum]
// (the linear range), speed above minimum_speed and |longitudinal acceleration| below its maximum
// (ISO 4138 evaluates steady-state driving: traction or braking would shift the balance).
struct GradientWindow {
  double minimum_lateral_acceleration = 0.5;       // m/s²
  double maximum_lateral_acceleration = 4.0;       // m/s²
  double minimum_speed = 2.0;                      // m/s
  double maximum_longitudinal_acceleration = 0.5;  // m/s²
};

// The signals that decide whether a sample is quasi-steady.
struct SteadyStateSignals {
  std::span<const double> speed;
  std::span<const double> lateral_acceleration;
  std::span<const double> longitudinal_acceleration;
};

// Understeer gradient K (rad per m/s²) of ISO 4138 from delta = L/R + K*ay with the path curvature
// 1/R = yaw_rate/speed measured: the slope of (steer - L*yaw_rate/speed) against lateral acceleration.
// `steer` is the road-wheel angle: steering-wheel angle / overall ratio (the standard's definition,
// compliance included) or the mean front road-wheel angle (tire and load-transfer effects only). Works
// for constant radius, constant steering angle and constant speed methods alike.
LinearFit understeer_fit(std::span<const double> steer, std::span<const double> yaw_rate,
                         const SteadyStateSignals& vehicle, double wheelbase, SampleRange range,
                         const GradientWindow& window);

// Slope of `signal` (roll angle, sideslip angle ...) against lateral acceleration in the window.
LinearFit lateral_gradient_fit(std::span<const double> signal, const SteadyStateSignals& vehicle, SampleRange range,
                               const GradientWindow& window);

// Characteristic speed sqrt(L/K) of an understeering vehicle (K > 0), where the steady yaw-rate gain
// peaks; NaN for K <= 0 (see critical_speed).
double characteristic_speed(double understeer_gradient, double wheelbase);
// Critical speed sqrt(-L/K) of an oversteering vehicle (K < 0); NaN otherwise.
double critical_speed(double understeer_gradient, double wheelbase);

// Steady yaw-rate gain r/delta_sw against speed (constant steering-wheel angle, speed ramp): the speed
// of its maximum, from the gain averaged in speed bins and a parabola through the best bin and its
// neighbours. `found` is false when the maximum sits at either end of the speed range covered.
struct YawGainPeak {
  double speed = 0.0;  // m/s
  double gain = 0.0;   // 1/s, yaw rate per rad of steering-wheel angle
  bool found = false;
};
YawGainPeak yaw_rate_gain_peak(std::span<const double> speed, std::span<const double> yaw_rate,
                               std::span<const double> steering_wheel_angle, SampleRange range, double bin_width = 0.5);

struct Extremum {
  double value = 0.0;
  double time = 0.0;
  std::size_t index = 0;
};
Extremum maximum(std::span<const double> time, std::span<const double> y, SampleRange range);
Extremum minimum(std::span<const double> time, std::span<const double> y, SampleRange range);
// Largest |y| with its sign.
Extremum peak(std::span<const double> time, std::span<const double> y, SampleRange range);
double mean(std::span<const double> y, SampleRange range);
double root_mean_square(std::span<const double> y, SampleRange range);

// First time in the range where y reaches `level` coming from the other side (linear interpolation
// between samples); NaN if never.
double crossing_time(std::span<const double> time, std::span<const double> y, double level, SampleRange range);

// ISO 7401 step response of `output` to a step of `input` in `range`; the steady state is the mean over
// `steady` (a sub-range at the end). Times are measured from t0, when the input passes 50 % of its
// steady value (ISO 7401's time reference).
struct StepResponse {
  double input_steady_state = 0.0;
  double input_rise_time = 0.0;  // s, input 10 % -> 90 % (ISO 7401 asks for <= 0.15 s)
  double reference_time = 0.0;   // s, t0
  double steady_state = 0.0;
  double response_time = 0.0;  // s, t0 -> output first at 90 % of steady state
  double rise_time = 0.0;      // s, output 10 % -> 90 %
  double peak_value = 0.0;
  double peak_response_time = 0.0;  // s, t0 -> peak
  double overshoot = 0.0;           // (peak - steady state) / steady state
};
StepResponse step_response(std::span<const double> time, std::span<const double> input, std::span<const double> output,
                           SampleRange range, SampleRange steady);

// Least-squares y = amplitude*sin(2*pi*f*t + phase) + offset over the range.
struct SineFit {
  double amplitude = 0.0;
  double phase = 0.0;  // rad
  double offset = 0.0;
};
SineFit fit_sine(std::span<const double> time, std::span<const double> y, double frequency, SampleRange range);

// Time from the first sample of the range until the speed first reaches `speed` (m/s); NaN if never.
double time_to_speed(std::span<const double> time, std::span<const double> speed, double target, SampleRange range);

// Braking from the first sample of the range: time and distance until the speed falls to `threshold`.
struct StoppingPerformance {
  double initial_speed = 0.0;      // m/s
  double time = 0.0;               // s
  double distance = 0.0;           // m
  double mean_deceleration = 0.0;  // m/s², initial_speed^2 / (2 distance)
  bool stopped = false;
};
StoppingPerformance stopping_performance(std::span<const double> time, std::span<const double> speed, SampleRange range,
                                         double threshold = 0.05);

// Distance covered, trapezoidal integral of |speed|.
double distance_travelled(std::span<const double> time, std::span<const double> speed, SampleRange range);

}  // namespace hilemu::emulator::manoeuvres
