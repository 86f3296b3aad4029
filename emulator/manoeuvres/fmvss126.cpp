#include "emulator/manoeuvres/fmvss126.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "emulator/manoeuvres/butterworth_filter.hpp"
#include "emulator/manoeuvres/metrics.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/portable_math.hpp"

namespace hilemu::emulator::manoeuvres::fmvss126 {

namespace {

constexpr double degree = std::numbers::pi / 180.0;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double sis_lead = 3.0;                // s of straight driving before the ramp (the last second zeroes)
constexpr double sis_ramp = 10.0;               // s of ramp: 135 deg, beyond the ~0.5 g of S7.6 on every preset
constexpr double sis_window_low = 0.1;          // g, regression window (assumed, not in S7.6.1; see docs)
constexpr double sis_window_high = 0.375;       // g
constexpr double swd_approach = 2.0;            // s at speed + 2 km/h before coasting
constexpr double swd_coast_longest = 6.0;       // s
constexpr double swd_after = 3.0;               // s recorded after the steering ends (COS + 1.75 s + filter margin)
constexpr double zeroing_rate = 75.0 * degree;  // rad/s [S7.11.5.1]
constexpr double zeroing_hold = 0.2;            // s [S7.11.5.1]
constexpr double zeroing_length = 1.0;          // s [S7.11.5.2]
constexpr double bos_angle = 5.0 * degree;      // rad, towards the first steer [S7.11.6]
constexpr double peak_prominence = 0.001;       // share of a yaw-rate peak the rate must fall after it
constexpr double rate_average = 0.1;            // s running average of the steering rate [S7.11.4]

double round_to(double value, double step) { return std::round(value / step) * step; }

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

// The channels of S7.11, filtered zero-phase (6th order forward and backward = 12 poles): steering-wheel
// angle at 10 Hz [S7.11.1], yaw rate and lateral acceleration at 6 Hz [S7.11.2, S7.11.3]. The model's
// lateral acceleration is already the CG's, in the road plane (an ideal sensor: no roll, no mounting
// offset), so the S7.11.3 correction is the identity here.
struct Channels {
  std::vector<double> steering, yaw_rate, lateral_acceleration;
};

Channels filtered(const Recording& recording) {
  const double rate = 1.0 / recording.step_size;
  const ButterworthFilter steering{6, 10.0, rate};
  const ButterworthFilter motion{6, 6.0, rate};
  return {steering.filter_zero_phase(recording.steering_wheel_angle), motion.filter_zero_phase(recording.yaw_rate),
          motion.filter_zero_phase(recording.lateral_acceleration)};
}

void zero(Channels& channels, SampleRange range) {
  for (std::vector<double>* channel : {&channels.steering, &channels.yaw_rate, &channels.lateral_acceleration}) {
    const double offset = range.last > range.first ? mean(*channel, range) : 0.0;
    for (double& value : *channel) value -= offset;
  }
}

// Linear interpolation of `series` at time t (NaN outside the record).
double at_time(const Recording& recording, const std::vector<double>& series, double t) {
  if (!(t >= recording.time.front()) || !(t <= recording.time.back())) return nan;
  const auto upper = std::lower_bound(recording.time.begin(), recording.time.end(), t);
  const auto i = static_cast<std::size_t>(upper - recording.time.begin());
  if (i == 0) return series[0];
  const double w = (t - recording.time[i - 1]) / (recording.time[i] - recording.time[i - 1]);
  return series[i - 1] + w * (series[i] - series[i - 1]);
}

// Time where series[i-1] -> series[i] crosses `level`, interpolated; time[i-1] when series[i-1] is past
// it already (the first sample searched), never outside the two samples.
double crossing(const Recording& recording, const std::vector<double>& series, std::size_t i, double level) {
  const double w = std::clamp((level - series[i - 1]) / (series[i] - series[i - 1]), 0.0, 1.0);
  return recording.time[i - 1] + w * (recording.time[i] - recording.time[i - 1]);
}

std::size_t index_at(const Recording& recording, double t) {
  return static_cast<std::size_t>(std::lower_bound(recording.time.begin(), recording.time.end(), t - 1e-9) -
                                  recording.time.begin());
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Slowly increasing steer

Manoeuvre slowly_increasing_steer(const TestSettings& settings, int direction) {
  const Procedure& procedure = settings.procedure;
  Manoeuvre manoeuvre;
  manoeuvre.name = "slowly increasing steer";
  manoeuvre.initial_speed = procedure.speed;
  manoeuvre.road = settings.road;
  manoeuvre.stability_control = settings.stability_control;
  Phase lead;
  lead.name = "straight";
  lead.duration = sis_lead;
  lead.longitudinal = SpeedTracking{Profile::constant(procedure.speed)};
  lead.steering = SteeringProfile{Profile::constant(0.0)};
  Phase ramp = lead;
  ramp.name = "ramp";
  ramp.duration = sis_ramp;
  ramp.steering =
      SteeringProfile{Profile::ramp(0.0, sis_ramp, 0.0, direction * procedure.sis_steering_rate * sis_ramp)};
  manoeuvre.phases = {lead, ramp};
  return manoeuvre;
}

SlowlyIncreasingSteerResult analyse_slowly_increasing_steer(const Recording& recording, int direction) {
  SlowlyIncreasingSteerResult result;
  result.direction = direction;
  result.a = nan;
  Channels channels = filtered(recording);
  const PhaseSpan* ramp = recording.find_phase("ramp");
  if (!ramp) return result;
  // Zeroed on the straight second before the ramp (the "static pretest data" of S7.11.1-S7.11.3).
  zero(channels, {index_at(recording, ramp->start_time - zeroing_length), ramp->first});
  // Regression of |ay| on |steering-wheel angle| over 0.1 g <= |ay| <= 0.375 g, up to the first time
  // |ay| reaches 0.375 g (the rising part of the ramp).
  std::vector<double> x, y;
  double speed_sum = 0.0;
  for (std::size_t i = ramp->first; i < ramp->last; ++i) {
    const double ay = direction * channels.lateral_acceleration[i];
    if (ay > sis_window_high * standard_gravity) break;
    if (ay < sis_window_low * standard_gravity) continue;
    x.push_back(direction * channels.steering[i]);
    y.push_back(ay);
    speed_sum += recording.speed[i];
  }
  for (std::size_t i = ramp->first; i < ramp->last; ++i) {
    result.peak_lateral_acceleration =
        std::max(result.peak_lateral_acceleration, direction * channels.lateral_acceleration[i]);
  }
  if (result.peak_lateral_acceleration < sis_window_high * standard_gravity || x.size() < 3) return result;
  const LinearFit fit = fit_line(x, y, {0, x.size()});
  result.slope = fit.slope;
  result.intercept = fit.intercept;
  result.r_squared = fit.r_squared;
  result.samples = fit.samples;
  result.speed = speed_sum / static_cast<double>(x.size());
  result.a = (0.3 * standard_gravity - fit.intercept) / fit.slope;
  return result;
}

double combine_a(const std::vector<SlowlyIncreasingSteerResult>& runs) {
  if (runs.empty()) return nan;
  double sum = 0.0;
  for (const SlowlyIncreasingSteerResult& run : runs) sum += round_to(std::abs(run.a) / degree, 0.1);
  return round_to(sum / static_cast<double>(runs.size()), 0.1) * degree;
}

// ---------------------------------------------------------------------------------------------------
// Sine with dwell

std::vector<double> amplitudes(const Procedure& procedure, double a) {
  std::vector<double> result;
  if (!(a > 0.0)) return result;
  const double last_by_a = procedure.last_amplitude * a;
  double last = std::max(last_by_a, procedure.amplitude_floor);
  if (last_by_a > procedure.amplitude_cap) last = procedure.amplitude_cap;
  for (int k = 0;; ++k) {
    const double amplitude = (procedure.first_amplitude + k * procedure.amplitude_step) * a;
    if (amplitude >= last - 1e-9) break;
    result.push_back(amplitude);
  }
  result.push_back(last);
  return result;
}

double sine_with_dwell_angle(const Procedure& procedure, double amplitude, double time) {
  const double period = 1.0 / procedure.sine_frequency;
  const double omega = 2.0 * std::numbers::pi * procedure.sine_frequency;
  if (time <= 0.0) return 0.0;
  if (time < 0.75 * period) return amplitude * portable::sin(omega * time);
  if (time < 0.75 * period + procedure.dwell) return -amplitude;
  if (time < period + procedure.dwell) return amplitude * portable::sin(omega * (time - procedure.dwell));
  return 0.0;
}

ZeroingRangeEnd zeroing_range_end(std::span<const double> rate, std::span<const double> angle, double step) {
  const std::size_t n = std::min(rate.size(), angle.size());
  const auto hold = static_cast<std::size_t>(std::llround(zeroing_hold / step));
  // A rise shorter than 200 ms in which the angle moved 5 deg (`none` if there is none), while the angle
  // has not come back to within 5 deg of where it started (then it was a twitch of the wheel: forgotten).
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::size_t short_steer = none, moved_at = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (short_steer != none && i > moved_at && std::abs(angle[i] - angle[short_steer]) < bos_angle) short_steer = none;
    if (!(std::abs(rate[i]) > zeroing_rate) || std::abs(rate[i - 1]) > zeroing_rate) continue;
    // Above 75 deg/s from sample i through sample i + hold, i.e. for the full 200 ms.
    std::size_t j = i, moved = 0;
    while (j < n && j <= i + hold && std::abs(rate[j]) > zeroing_rate) {
      if (moved == 0 && std::abs(angle[j] - angle[i]) >= bos_angle) moved = j;
      ++j;
    }
    if (j > i + hold) return short_steer != none ? ZeroingRangeEnd{short_steer, true} : ZeroingRangeEnd{i, false};
    if (moved != 0 && short_steer == none) short_steer = i, moved_at = moved;
  }
  return short_steer != none ? ZeroingRangeEnd{short_steer, true} : ZeroingRangeEnd{rate.size(), false};
}

Manoeuvre sine_with_dwell(const TestSettings& settings, double amplitude) {
  const Procedure procedure = settings.procedure;
  Manoeuvre manoeuvre;
  manoeuvre.name = "sine with dwell";
  // Driven at the upper end of the speed tolerance, then coasting (throttle released) down to 80 km/h,
  // where the steering begins [S7.9.1: coasting in high gear at 80 +- 2 km/h].
  const double approach_speed = procedure.speed + procedure.speed_tolerance;
  manoeuvre.initial_speed = approach_speed;
  manoeuvre.road = settings.road;
  manoeuvre.stability_control = settings.stability_control;
  Phase approach;
  approach.name = "approach";
  approach.duration = swd_approach;
  approach.longitudinal = SpeedTracking{Profile::constant(approach_speed)};
  approach.steering = SteeringProfile{Profile::constant(0.0)};
  Phase coast;
  coast.name = "coast";
  coast.duration = swd_coast_longest;
  coast.longitudinal = PedalStep{0.0, 0.0, 0.1, false};
  coast.steering = SteeringProfile{Profile::constant(0.0)};
  coast.end.speed_at_most = procedure.speed;
  Phase steer = coast;
  steer.name = "steer";
  steer.end = {};
  steer.duration = 1.0 / procedure.sine_frequency + procedure.dwell + swd_after;
  steer.steering = SteeringProfile{Profile::function(
      [procedure, amplitude](double time) { return sine_with_dwell_angle(procedure, amplitude, time); })};
  manoeuvre.phases = {approach, coast, steer};
  return manoeuvre;
}

SineWithDwellResult analyse_sine_with_dwell(const Recording& recording, const TestSettings& settings, double amplitude,
                                            double a) {
  const Procedure& procedure = settings.procedure;
  SineWithDwellResult result;
  result.amplitude = amplitude;
  result.amplitude_in_a = std::abs(amplitude) / a;
  const double first = amplitude >= 0.0 ? 1.0 : -1.0;  // sign of the first half-wave
  Channels channels = filtered(recording);
  const std::size_t n = recording.size();
  const double dt = recording.step_size;
  std::vector<std::string> missed;   // criteria not met, or the run not valid: the run fails
  std::vector<std::string> remarks;  // how the processing had to deviate: reported, the run still judged
  auto reason = [&] {
    std::string text;
    for (const auto* list : {&missed, &remarks}) {
      for (const std::string& item : *list) text += (text.empty() ? "" : "; ") + item;
    }
    return text;
  };

  // Steering rate: the derivative of the filtered angle, then a 0.1 s running average [S7.11.4]
  // (centred, so that it does not shift the instant it is compared at).
  std::vector<double> rate(n, 0.0), averaged(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) rate[i] = (channels.steering[i + 1] - channels.steering[i - 1]) / (2.0 * dt);
  const auto half = static_cast<std::size_t>(std::llround(0.5 * rate_average / dt));
  {
    double sum = 0.0;
    std::size_t count = 0, low = 0, high = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t want_high = std::min(n, i + half + 1), want_low = i > half ? i - half : 0;
      while (high < want_high) sum += rate[high++], ++count;
      while (low < want_low) sum -= rate[low++], --count;
      averaged[i] = sum / static_cast<double>(count);
    }
  }
  // The zeroing range ends where |rate| first exceeds 75 deg/s and stays above for 200 ms [S7.11.5.1],
  // or at the steer's first rise if that is shorter.
  const ZeroingRangeEnd range_end = zeroing_range_end(averaged, channels.steering, dt);
  std::size_t zeroing_end = range_end.index;
  if (range_end.steer_began) {
    remarks.push_back(
        "the steering's first rise above 75 deg/s lasted less than 200 ms: the zeroing range ends "
        "there (the next rise is inside the manoeuvre)");
  }
  const PhaseSpan* steer = recording.find_phase("steer");
  if (zeroing_end == n) {
    // A steering rate below 75 deg/s throughout (1.5 A under ~17 deg): the range ends where the steering begins.
    zeroing_end = steer ? steer->first : 0;
    remarks.push_back("steering rate never above 75 deg/s for 200 ms: zeroed on the second before the steering");
  }
  result.zeroing_end = recording.time[std::min(zeroing_end, n - 1)];
  zero(channels, {index_at(recording, result.zeroing_end - zeroing_length), zeroing_end});

  // BOS: the first instant after the zeroing range the angle reaches 5 deg towards the first steer
  // [S7.11.6; the regulation's -5 deg for a counter-clockwise first steer in its own sign convention].
  std::size_t bos = 0;
  for (std::size_t i = std::max<std::size_t>(zeroing_end, 1); i < n; ++i) {
    if (first * channels.steering[i] >= bos_angle) {
      bos = i;
      result.beginning_of_steer = crossing(recording, channels.steering, i, first * bos_angle);
      break;
    }
  }
  // The steering reversal (first sign change after BOS), the second peak, then COS: the angle back at
  // zero after the dwell [S7.11.7].
  std::size_t reversal = 0, cos = 0;
  if (bos > 0) {
    for (std::size_t i = bos; i < n; ++i) {
      if (first * channels.steering[i] < 0.0) {
        reversal = i;
        break;
      }
    }
  }
  if (reversal > 0) {
    std::size_t last_dwell = reversal;
    for (std::size_t i = reversal; i < n; ++i) {
      if (-first * channels.steering[i] >= 0.9 * std::abs(amplitude)) last_dwell = i;
    }
    for (std::size_t i = last_dwell + 1; i < n; ++i) {
      if (first * channels.steering[i] >= 0.0) {
        cos = i;
        result.completion_of_steer = crossing(recording, channels.steering, i, 0.0);
        break;
      }
    }
  }
  if (bos == 0 || cos == 0) {
    missed.push_back("no beginning or completion of steer found in the steering-wheel angle");
    result.reason = reason();
    return result;
  }
  result.speed_at_beginning = at_time(recording, recording.speed, result.beginning_of_steer);

  // The first yaw-rate peak produced by the reversal [S7.11.8]: the first local maximum of the yaw
  // rate in the second half-wave's direction after the steering changed sign, that the rate then falls
  // 1 % below (the filter's ripple on a still-rising rate, 1e-4 deg/s, is not a peak).
  std::size_t peak = 0;
  double largest = 0.0;
  std::size_t largest_index = 0;
  for (std::size_t i = reversal; i < n; ++i) {
    const double value = -first * channels.yaw_rate[i];
    if (value > largest) largest = value, largest_index = i;
    if (largest > 0.0 && value < (1.0 - peak_prominence) * largest) {
      peak = largest_index;
      break;
    }
  }
  if (peak == 0) {
    peak = largest_index;
    remarks.push_back("the yaw rate has no local peak after the reversal (the largest value is used)");
  }
  result.yaw_rate_peak = channels.yaw_rate[peak];
  result.yaw_rate_peak_time = recording.time[peak];
  if (!(-first * result.yaw_rate_peak > 0.0)) {
    missed.push_back("no yaw rate in the direction of the reversal");
  } else {
    result.yaw_ratio_1000 =
        at_time(recording, channels.yaw_rate, result.completion_of_steer + 1.000) / result.yaw_rate_peak;
    result.yaw_ratio_1750 =
        at_time(recording, channels.yaw_rate, result.completion_of_steer + 1.750) / result.yaw_rate_peak;
  }

  // Lateral displacement [S5.2.3.1, S5.2.3.2, S7.11.9]: lateral velocity = integral of the filtered,
  // zeroed ay from BOS (0 at BOS), displacement = its integral (0 at BOS), read at BOS + 1.07 s;
  // positive towards the first steer.
  {
    const double end = result.beginning_of_steer + procedure.displacement_time;
    double t = result.beginning_of_steer;
    double ay = at_time(recording, channels.lateral_acceleration, t);
    double velocity = 0.0, displacement = 0.0;
    for (std::size_t i = bos; i < n && t < end; ++i) {
      const double t_next = std::min(recording.time[i], end);
      if (t_next <= t) continue;
      const double ay_next = t_next == recording.time[i] ? channels.lateral_acceleration[i]
                                                         : at_time(recording, channels.lateral_acceleration, t_next);
      const double h = t_next - t;
      const double velocity_next = velocity + 0.5 * h * (ay + ay_next);
      displacement += 0.5 * h * (velocity + velocity_next);
      velocity = velocity_next;
      t = t_next;
      ay = ay_next;
    }
    result.lateral_displacement = t >= end - 1e-9 ? first * displacement : nan;
    result.path_lateral_displacement = first * (at_time(recording, recording.position_y, end) -
                                                at_time(recording, recording.position_y, result.beginning_of_steer));
  }

  // Criteria [S5.2: S5.2.1 and S5.2.2 on every run, S5.2.3 on the runs of 5 A and more].
  const double tolerance = procedure.speed_tolerance;
  if (!(std::abs(result.speed_at_beginning - procedure.speed) <= tolerance + 1e-9)) {
    missed.push_back("speed at BOS " + format("%.1f", result.speed_at_beginning * 3.6) +
                     " km/h outside 80 +- 2 km/h (run not valid)");
  }
  if (!(result.yaw_ratio_1000 <= procedure.yaw_ratio_limit_1000)) {
    missed.push_back("yaw rate at COS + 1.000 s " + format("%.1f", 100.0 * result.yaw_ratio_1000) +
                     " % of the peak > 35 %");
  }
  if (!(result.yaw_ratio_1750 <= procedure.yaw_ratio_limit_1750)) {
    missed.push_back("yaw rate at COS + 1.750 s " + format("%.1f", 100.0 * result.yaw_ratio_1750) +
                     " % of the peak > 20 %");
  }
  // "5A or greater but limited as provided in S7.9.4": where 5 A is above the series' cap (A > 60 deg),
  // the capped largest run is the one checked.
  const double largest_amplitude = amplitudes(procedure, a).back();
  const bool five_a_capped = procedure.displacement_from_amplitude * a > largest_amplitude + 1e-9 &&
                             std::abs(amplitude) >= largest_amplitude - 1e-9;
  result.displacement_checked = result.amplitude_in_a >= procedure.displacement_from_amplitude - 1e-9 || five_a_capped;
  if (five_a_capped) {
    remarks.push_back("5 A (" + format("%.0f", procedure.displacement_from_amplitude * a / degree) +
                      " deg) is above the series' largest amplitude: the displacement is checked on it (S7.9.4)");
  }
  if (result.displacement_checked) {
    const double required = settings.gross_vehicle_weight_rating > procedure.heavy_gvwr ? procedure.displacement_heavy
                                                                                        : procedure.displacement_light;
    if (!(result.lateral_displacement >= required)) {
      missed.push_back("lateral displacement at BOS + 1.07 s " + format("%.2f", result.lateral_displacement) + " m < " +
                       format("%.2f", required) + " m");
    }
  }
  result.passed = missed.empty();
  result.reason = reason();
  return result;
}

// ---------------------------------------------------------------------------------------------------
// The whole test

namespace {

std::string two_digits(std::size_t value) {
  char text[24];
  std::snprintf(text, sizeof text, "%02zu", value);
  return text;
}

}  // namespace

TestSequence::TestSequence(TestSettings settings) : settings_(std::move(settings)) {}

bool TestSequence::complete() const noexcept {
  return error_.empty() && !amplitudes_.empty() && result_.swd.size() == 2 * amplitudes_.size();
}

const SeriesRun* TestSequence::next() {
  if (!error_.empty()) return nullptr;
  const int sis_runs = 2 * settings_.procedure.sis_runs_per_direction;
  if (sis_index_ < sis_runs) {
    const int per_direction = settings_.procedure.sis_runs_per_direction;
    const int direction = sis_index_ < per_direction ? 1 : -1;
    const int run = sis_index_ % per_direction + 1;
    run_.name = direction > 0 ? "sis_ccw_" : "sis_cw_";
    run_.name += std::to_string(run);
    run_.manoeuvre = slowly_increasing_steer(settings_, direction);
    ++sis_index_;
    return &run_;
  }
  if (amplitudes_.empty()) {
    result_.a = combine_a(result_.sis);
    amplitudes_ = amplitudes(settings_.procedure, result_.a);
    result_.passed = true;
  }
  if (swd_index_ >= 2 * amplitudes_.size()) return nullptr;
  // One series steers counter-clockwise first, the other clockwise first [S7.9]; running the
  // counter-clockwise series first is our choice (the regulation sets no order).
  const int number = swd_index_ < amplitudes_.size() ? 1 : 2;
  const std::size_t k = swd_index_ % amplitudes_.size();
  const double direction = number == 1 ? 1.0 : -1.0;
  run_.name = number == 1 ? "swd_ccw_" : "swd_cw_";
  run_.name += two_digits(k + 1);
  run_.manoeuvre = sine_with_dwell(settings_, direction * amplitudes_[k]);
  ++swd_index_;
  return &run_;
}

void TestSequence::finished(const Recording& recording) {
  if (amplitudes_.empty()) {
    const int direction = sis_index_ <= settings_.procedure.sis_runs_per_direction ? 1 : -1;
    const SlowlyIncreasingSteerResult sis = analyse_slowly_increasing_steer(recording, direction);
    if (!std::isfinite(sis.a)) {
      error_ = "fmvss126: slowly increasing steer " + run_.name + " reached only " +
               format("%.3f", sis.peak_lateral_acceleration / standard_gravity) +
               " g; A needs 0.375 g (more friction, --mu)";
      return;
    }
    result_.sis_names.push_back(run_.name);
    result_.sis.push_back(sis);
    return;
  }
  const std::size_t k = (swd_index_ - 1) % amplitudes_.size();
  const double amplitude = (swd_index_ <= amplitudes_.size() ? 1.0 : -1.0) * amplitudes_[k];
  SineWithDwellResult swd = analyse_sine_with_dwell(recording, settings_, amplitude, result_.a);
  result_.passed = result_.passed && swd.passed;
  result_.swd_names.push_back(run_.name);
  result_.swd_series.push_back(swd_index_ <= amplitudes_.size() ? 1 : 2);
  result_.swd.push_back(std::move(swd));
}

}  // namespace hilemu::emulator::manoeuvres::fmvss126
