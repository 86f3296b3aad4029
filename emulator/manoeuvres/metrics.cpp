#include "emulator/manoeuvres/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

SampleRange clamp_range(SampleRange range, std::size_t size) {
  range.last = std::min(range.last, size);
  range.first = std::min(range.first, range.last);
  return range;
}

bool in_window(const SteadyStateSignals& vehicle, std::size_t i, const GradientWindow& window) {
  const double lateral = vehicle.lateral_acceleration[i];
  const double speed = vehicle.speed[i];
  const double longitudinal = vehicle.longitudinal_acceleration.empty() ? 0.0 : vehicle.longitudinal_acceleration[i];
  const double magnitude = std::abs(lateral);
  return std::isfinite(lateral) && std::isfinite(speed) && magnitude >= window.minimum_lateral_acceleration &&
         magnitude <= window.maximum_lateral_acceleration && std::abs(speed) >= window.minimum_speed &&
         std::abs(longitudinal) <= window.maximum_longitudinal_acceleration;
}

std::size_t signal_size(const SteadyStateSignals& vehicle) {
  std::size_t size = std::min(vehicle.speed.size(), vehicle.lateral_acceleration.size());
  if (!vehicle.longitudinal_acceleration.empty()) size = std::min(size, vehicle.longitudinal_acceleration.size());
  return size;
}
}  // namespace

LinearFit fit_line(std::span<const double> x, std::span<const double> y, SampleRange range) {
  range = clamp_range(range, std::min(x.size(), y.size()));
  // Two passes (means first) for accuracy with large offsets.
  double sum_x = 0.0, sum_y = 0.0;
  std::size_t count = 0;
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    sum_x += x[i];
    sum_y += y[i];
    ++count;
  }
  LinearFit fit;
  fit.samples = count;
  fit.slope = fit.intercept = fit.r_squared = not_a_number;
  if (count < 3) return fit;
  const double mean_x = sum_x / static_cast<double>(count);
  const double mean_y = sum_y / static_cast<double>(count);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double dx = x[i] - mean_x, dy = y[i] - mean_y;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (!(sxx > 0.0)) return fit;
  fit.slope = sxy / sxx;
  fit.intercept = mean_y - fit.slope * mean_x;
  fit.r_squared = syy > 0.0 ? (sxy * sxy) / (sxx * syy) : 1.0;
  return fit;
}

LinearFit understeer_fit(std::span<const double> steer, std::span<const double> yaw_rate,
                         const SteadyStateSignals& vehicle, double wheelbase, SampleRange range,
                         const GradientWindow& window) {
  const std::size_t size = std::min({steer.size(), yaw_rate.size(), signal_size(vehicle)});
  range = clamp_range(range, size);
  // Samples outside the window stay NaN and are skipped by the fit.
  std::vector<double> excess(size, not_a_number);
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (in_window(vehicle, i, window)) {
      excess[i] = steer[i] - wheelbase * yaw_rate[i] / vehicle.speed[i];  // delta - L/R, ISO 4138
    }
  }
  return fit_line(vehicle.lateral_acceleration, excess, range);
}

LinearFit lateral_gradient_fit(std::span<const double> signal, const SteadyStateSignals& vehicle, SampleRange range,
                               const GradientWindow& window) {
  const std::size_t size = std::min(signal.size(), signal_size(vehicle));
  range = clamp_range(range, size);
  std::vector<double> selected(size, not_a_number);
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (in_window(vehicle, i, window)) selected[i] = signal[i];
  }
  return fit_line(vehicle.lateral_acceleration, selected, range);
}

double characteristic_speed(double understeer_gradient, double wheelbase) {
  return understeer_gradient > 0.0 ? std::sqrt(wheelbase / understeer_gradient) : not_a_number;
}

double critical_speed(double understeer_gradient, double wheelbase) {
  return understeer_gradient < 0.0 ? std::sqrt(-wheelbase / understeer_gradient) : not_a_number;
}

YawGainPeak yaw_rate_gain_peak(std::span<const double> speed, std::span<const double> yaw_rate,
                               std::span<const double> steering_wheel_angle, SampleRange range, double bin_width) {
  range = clamp_range(range, std::min({speed.size(), yaw_rate.size(), steering_wheel_angle.size()}));
  struct Bin {
    double gain_sum = 0.0;
    double speed_sum = 0.0;
    std::size_t count = 0;
  };
  std::map<long long, Bin> bins;  // ordered: deterministic
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!(std::abs(steering_wheel_angle[i]) > 1e-3) || !(speed[i] > 1.0)) continue;
    const auto key = static_cast<long long>(std::floor(speed[i] / bin_width));
    Bin& bin = bins[key];
    bin.gain_sum += yaw_rate[i] / steering_wheel_angle[i];
    bin.speed_sum += speed[i];
    ++bin.count;
  }
  std::vector<std::pair<double, double>> curve;  // (speed, gain) of bins with enough samples
  for (const auto& [key, bin] : bins) {
    if (bin.count < 5) continue;
    curve.emplace_back(bin.speed_sum / static_cast<double>(bin.count), bin.gain_sum / static_cast<double>(bin.count));
  }
  YawGainPeak result;
  if (curve.empty()) {
    result.speed = result.gain = not_a_number;
    return result;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < curve.size(); ++i) {
    if (curve[i].second > curve[best].second) best = i;
  }
  result.speed = curve[best].first;
  result.gain = curve[best].second;
  if (best == 0 || best + 1 == curve.size()) return result;
  result.found = true;
  // Parabola through the three points around the maximum.
  const auto [x0, y0] = curve[best - 1];
  const auto [x1, y1] = curve[best];
  const auto [x2, y2] = curve[best + 1];
  const double denominator = (x0 - x1) * (x0 - x2) * (x1 - x2);
  if (denominator == 0.0) return result;
  const double a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denominator;
  const double b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / denominator;
  const double c = (x1 * x2 * (x1 - x2) * y0 + x2 * x0 * (x2 - x0) * y1 + x0 * x1 * (x0 - x1) * y2) / denominator;
  if (a < 0.0) {
    const double vertex = -b / (2.0 * a);
    if (vertex >= x0 && vertex <= x2) {
      result.speed = vertex;
      result.gain = c - b * b / (4.0 * a);
    }
  }
  return result;
}

Extremum maximum(std::span<const double> time, std::span<const double> y, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), y.size()));
  Extremum best{not_a_number, not_a_number, range.first};
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (std::isfinite(y[i]) && !(y[i] <= best.value)) best = {y[i], time[i], i};
  }
  return best;
}

Extremum minimum(std::span<const double> time, std::span<const double> y, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), y.size()));
  Extremum best{not_a_number, not_a_number, range.first};
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (std::isfinite(y[i]) && !(y[i] >= best.value)) best = {y[i], time[i], i};
  }
  return best;
}

Extremum peak(std::span<const double> time, std::span<const double> y, SampleRange range) {
  const Extremum high = maximum(time, y, range);
  const Extremum low = minimum(time, y, range);
  if (!std::isfinite(high.value)) return low;
  if (!std::isfinite(low.value)) return high;
  return std::abs(low.value) > std::abs(high.value) ? low : high;
}

double mean(std::span<const double> y, SampleRange range) {
  range = clamp_range(range, y.size());
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!std::isfinite(y[i])) continue;
    sum += y[i];
    ++count;
  }
  return count > 0 ? sum / static_cast<double>(count) : not_a_number;
}

double root_mean_square(std::span<const double> y, SampleRange range) {
  range = clamp_range(range, y.size());
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!std::isfinite(y[i])) continue;
    sum += y[i] * y[i];
    ++count;
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : not_a_number;
}

double crossing_time(std::span<const double> time, std::span<const double> y, double level, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), y.size()));
  if (range.last <= range.first || !std::isfinite(level)) return not_a_number;
  if (y[range.first] == level) return time[range.first];
  for (std::size_t i = range.first + 1; i < range.last; ++i) {
    const double a = y[i - 1] - level;
    const double b = y[i] - level;
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    if ((a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0)) {
      const double w = a / (a - b);
      return time[i - 1] + w * (time[i] - time[i - 1]);
    }
  }
  return not_a_number;
}

StepResponse step_response(std::span<const double> time, std::span<const double> input, std::span<const double> output,
                           SampleRange range, SampleRange steady) {
  StepResponse result;
  result.input_steady_state = mean(input, steady);
  result.steady_state = mean(output, steady);
  const double in = result.input_steady_state;
  const double out = result.steady_state;
  result.reference_time = crossing_time(time, input, 0.5 * in, range);
  result.input_rise_time = crossing_time(time, input, 0.9 * in, range) - crossing_time(time, input, 0.1 * in, range);
  const double t10 = crossing_time(time, output, 0.1 * out, range);
  const double t90 = crossing_time(time, output, 0.9 * out, range);
  result.response_time = t90 - result.reference_time;
  result.rise_time = t90 - t10;
  SampleRange after = range;
  for (std::size_t i = range.first; i < std::min(range.last, time.size()); ++i) {
    if (time[i] >= result.reference_time) {
      after.first = i;
      break;
    }
  }
  const Extremum extreme = out >= 0.0 ? maximum(time, output, after) : minimum(time, output, after);
  result.peak_value = extreme.value;
  result.peak_response_time = extreme.time - result.reference_time;
  result.overshoot = out != 0.0 ? (extreme.value - out) / out : not_a_number;
  return result;
}

SineFit fit_sine(std::span<const double> time, std::span<const double> y, double frequency, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), y.size()));
  const double omega = 2.0 * std::numbers::pi * frequency;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d right = Eigen::Vector3d::Zero();
  for (std::size_t i = range.first; i < range.last; ++i) {
    if (!std::isfinite(y[i])) continue;
    const Eigen::Vector3d basis{portable::sin(omega * time[i]), portable::cos(omega * time[i]), 1.0};
    normal += basis * basis.transpose();
    right += basis * y[i];
  }
  SineFit fit;
  if (range.last - range.first < 4 || std::abs(normal.determinant()) < 1e-12) {
    fit.amplitude = fit.phase = fit.offset = not_a_number;
    return fit;
  }
  const Eigen::Vector3d solution = normal.ldlt().solve(right);
  // a sin + b cos = A sin(wt + phi) with A cos(phi) = a, A sin(phi) = b
  fit.amplitude = portable::hypot(solution[0], solution[1]);
  fit.phase = portable::atan2(solution[1], solution[0]);
  fit.offset = solution[2];
  return fit;
}

double time_to_speed(std::span<const double> time, std::span<const double> speed, double target, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), speed.size()));
  if (range.last <= range.first) return not_a_number;
  return crossing_time(time, speed, target, range) - time[range.first];
}

double distance_travelled(std::span<const double> time, std::span<const double> speed, SampleRange range) {
  range = clamp_range(range, std::min(time.size(), speed.size()));
  double distance = 0.0;
  for (std::size_t i = range.first + 1; i < range.last; ++i) {
    distance += 0.5 * (std::abs(speed[i]) + std::abs(speed[i - 1])) * (time[i] - time[i - 1]);
  }
  return distance;
}

StoppingPerformance stopping_performance(std::span<const double> time, std::span<const double> speed, SampleRange range,
                                         double threshold) {
  range = clamp_range(range, std::min(time.size(), speed.size()));
  StoppingPerformance result;
  if (range.last <= range.first) {
    result.initial_speed = result.time = result.distance = result.mean_deceleration = not_a_number;
    return result;
  }
  result.initial_speed = speed[range.first];
  const double stop = crossing_time(time, speed, threshold, range);
  if (!std::isfinite(stop)) {
    result.time = result.distance = result.mean_deceleration = not_a_number;
    return result;
  }
  result.stopped = true;
  result.time = stop - time[range.first];
  double distance = 0.0;
  for (std::size_t i = range.first + 1; i < range.last; ++i) {
    if (time[i] <= stop) {
      distance += 0.5 * (std::abs(speed[i]) + std::abs(speed[i - 1])) * (time[i] - time[i - 1]);
    } else {
      distance += 0.5 * (std::abs(speed[i - 1]) + threshold) * (stop - time[i - 1]);
      break;
    }
  }
  result.distance = distance;
  result.mean_deceleration =
      distance > 0.0 ? result.initial_speed * result.initial_speed / (2.0 * distance) : not_a_number;
  return result;
}

}  // namespace hilemu::emulator::manoeuvres
