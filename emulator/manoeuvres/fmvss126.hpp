#pragma once
// The ESC test of FMVSS 126 (49 CFR 571.126), which UN R140 and GTR 8 carry with their own paragraph
// numbers: the slowly increasing steer (SIS) that finds A, the steering-wheel angle of 0.3 g, and the
// sine with dwell (SWD) series from 1.5 A up to 6.5 A / 270 deg / 300 deg, with the lateral-stability
// (yaw-rate ratio) and responsiveness (lateral displacement) criteria computed from the data the
// regulation's way (S7.11: 12-pole phaseless Butterworth, zeroing range, BOS, COS, double integration).
// Paragraph and figure numbers are FMVSS 126's, checked against the eCFR text of 49 CFR 571.126; the
// table "figure - value - paragraph" and what this simulation does where the regulation leaves room
// are in docs/manoeuvres.md ("fmvss126").
//
// Sign convention: ISO 8855 here (counter-clockwise steering, a left turn, is positive). The regulation
// counts steering the other way round (its BOS is -5 deg for a counter-clockwise first steer, +5 deg for
// a clockwise one, S7.11.6); only magnitudes towards the first steer are compared, so the two agree.

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "emulator/manoeuvres/manoeuvre.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/series.hpp"
#include "emulator/manoeuvres/stability_control.hpp"

namespace hilemu::emulator::manoeuvres::fmvss126 {

// The regulation's figures (FMVSS 126 paragraph in brackets), in SI units.
struct Procedure {
  double speed = 80.0 / 3.6;                               // m/s [S7.6, S7.9.1: 80 +- 2 km/h]
  double speed_tolerance = 2.0 / 3.6;                      // m/s
  double sis_steering_rate = 13.5 * 0.017453292519943295;  // rad/s [S7.6]
  int sis_runs_per_direction = 3;                          // [S7.6]
  double sis_lateral_acceleration = 0.3;                   // g, defines A [S7.6.1]
  double sine_frequency = 0.7;                             // Hz [S7.9, Figure 2]
  double dwell = 0.5;                                      // s at the second peak [S7.9, Figure 2]
  double first_amplitude = 1.5;                            // x A [S7.9.3]
  double amplitude_step = 0.5;                             // x A [S7.9.2]
  double last_amplitude = 6.5;                             // x A [S7.9.4]
  double amplitude_floor = 270.0 * 0.017453292519943295;   // rad: the last run is at least this [S7.9.4]
  double amplitude_cap = 300.0 * 0.017453292519943295;     // rad: ... and at most this [S7.9.4]
  double yaw_ratio_limit_1000 = 0.35;                      // at COS + 1.000 s [S5.2.1]
  double yaw_ratio_limit_1750 = 0.20;                      // at COS + 1.750 s [S5.2.2]
  double displacement_time = 1.07;                         // s after BOS [S5.2.3]
  double displacement_light = 1.83;                        // m, GVWR <= 3500 kg [S5.2.3]
  double displacement_heavy = 1.52;                        // m, GVWR > 3500 kg [S5.2.3]
  double heavy_gvwr = 3500.0;                              // kg: 1.83 m up to and at it, 1.52 m above [S5.2.3]
  double displacement_from_amplitude = 5.0;                // x A: responsiveness checked from here [S5.2]
};

struct TestSettings {
  Procedure procedure;
  RoadConditions road;
  double gross_vehicle_weight_rating = 0.0;                   // kg
  std::optional<StabilityControlSettings> stability_control;  // the example ESC, or none
};

// ---- slowly increasing steer [S7.6] ----
// direction +1: counter-clockwise (left, positive ISO 8855), -1: clockwise.
Manoeuvre slowly_increasing_steer(const TestSettings& settings, int direction);

struct SlowlyIncreasingSteerResult {
  int direction = 1;
  double a = 0.0;          // rad, |steering-wheel angle| at 0.3 g from the regression, NaN if 0.375 g was not reached
  double slope = 0.0;      // (m/s^2)/rad, of |ay| against |steering-wheel angle|
  double intercept = 0.0;  // m/s^2
  double r_squared = 0.0;
  std::size_t samples = 0;
  double speed = 0.0;                      // m/s, mean over the regression window
  double peak_lateral_acceleration = 0.0;  // m/s^2, |ay| largest in the ramp
};
SlowlyIncreasingSteerResult analyse_slowly_increasing_steer(const Recording& recording, int direction);

// A from the six runs [S7.6.1]: each |A| to 0.1 deg, their mean to 0.1 deg. Returns rad.
double combine_a(const std::vector<SlowlyIncreasingSteerResult>& runs);

// ---- sine with dwell [S7.9] ----
// The amplitudes of one series (rad, positive) for A (rad) [S7.9.2-S7.9.4].
std::vector<double> amplitudes(const Procedure& procedure, double a);
// The steering-wheel angle of the sine with dwell at time t after its start, first half-wave towards
// `amplitude`'s sign (rad) [S7.9, Figure 2].
double sine_with_dwell_angle(const Procedure& procedure, double amplitude, double time);
Manoeuvre sine_with_dwell(const TestSettings& settings, double amplitude);

// The end of the zeroing range [S7.11.5.1, S7.11.5.2]: the first sample where |rate| rises above 75 deg/s
// and then stays above it for at least 200 ms (every sample up to and including the one 200 ms later);
// a rise that falls back sooner is skipped and the next one tried. The 200 ms rule keeps a twitch of
// the wheel before the test out of the manoeuvre; taken literally it also skips the steer's own first
// rise when that lasts less (1.5 A of about 17-28 deg: the averaged rate is above 75 deg/s for only
// 150-200 ms) and ends the range inside the manoeuvre, zeroing on steered data where S7.11.1-3 zero on
// pre-test data. So a shorter rise in which the angle moves 5 deg (the BOS threshold: the steer has
// begun) ends the range (`steer_began`) when the angle has not come back to within 5 deg of where it
// started before the next rise that lasts 200 ms (a wheel twitched and let go is still skipped). `rate` is the
// steering-wheel rate after the 0.1 s running average of S7.11.4 and `angle` the filtered angle (rad/s, rad), one
// sample every `step` s. `index` is rate.size() when no rise qualifies.
struct ZeroingRangeEnd {
  std::size_t index = 0;
  bool steer_began = false;  // ended by the angle's 5 deg in a rise shorter than 200 ms
};
ZeroingRangeEnd zeroing_range_end(std::span<const double> rate, std::span<const double> angle, double step);

struct SineWithDwellResult {
  double amplitude = 0.0;  // rad, signed: the first half-wave's direction
  double amplitude_in_a = 0.0;
  double zeroing_end = 0.0;  // s, steering rate first above 75 deg/s for 200 ms [S7.11.5.1, S7.11.5.2]
  // Checked: 5 A and more [S5.2.3], or the series' largest run where 5 A is above its cap [S7.9.4].
  double beginning_of_steer = std::numeric_limits<double>::quiet_NaN();   // s [S7.11.6]
  double completion_of_steer = std::numeric_limits<double>::quiet_NaN();  // s [S7.11.7]
  double speed_at_beginning = std::numeric_limits<double>::quiet_NaN();   // m/s
  double yaw_rate_peak = std::numeric_limits<double>::quiet_NaN();        // rad/s, signed [S7.11.8]
  double yaw_rate_peak_time = std::numeric_limits<double>::quiet_NaN();   // s
  double yaw_ratio_1000 = std::numeric_limits<double>::quiet_NaN();       // -, r(COS + 1.000 s) / peak
  double yaw_ratio_1750 = std::numeric_limits<double>::quiet_NaN();       // -, r(COS + 1.750 s) / peak
  // m, at BOS + 1.07 s towards the first steer: from the double integral of ay from BOS [S5.2.3.1,
  // S5.2.3.2, S7.11.9] and, for reference, from the model's own earth-frame path.
  double lateral_displacement = std::numeric_limits<double>::quiet_NaN();
  double path_lateral_displacement = std::numeric_limits<double>::quiet_NaN();
  bool displacement_checked = false;
  bool passed = false;
  std::string reason;  // every criterion missed, then any deviation of the processing ("" when neither)
};
SineWithDwellResult analyse_sine_with_dwell(const Recording& recording, const TestSettings& settings, double amplitude,
                                            double a);

// ---- the whole test ----
struct TestResult {
  std::vector<std::string> sis_names;
  std::vector<SlowlyIncreasingSteerResult> sis;
  double a = std::numeric_limits<double>::quiet_NaN();  // rad, rounded to 0.1 deg
  std::vector<std::string> swd_names;
  std::vector<int> swd_series;  // 1: counter-clockwise first, 2: clockwise first
  std::vector<SineWithDwellResult> swd;
  bool passed = false;  // every SWD run finished so far passed (the verdict once the test is complete)
};

// The test run by run (a Series, series.hpp, drives it offline and live): the six SIS runs, A, then
// both SWD series. Each run's recording is analysed as it finishes, and only the results are kept.
class TestSequence {
 public:
  explicit TestSequence(TestSettings settings);
  // The next run, or nullptr when the test is complete or stopped: a SIS run that does not reach the
  // 0.375 g its regression needs stops it (error() says so).
  const SeriesRun* next();
  void finished(const Recording& recording);
  const std::string& error() const noexcept { return error_; }
  const TestResult& result() const noexcept { return result_; }
  const TestSettings& settings() const noexcept { return settings_; }
  std::size_t runs_finished() const noexcept { return result_.sis.size() + result_.swd.size(); }
  // Every run of both series has finished (result().passed is the verdict only then).
  bool complete() const noexcept;

 private:
  TestSettings settings_;
  TestResult result_;
  SeriesRun run_;
  std::vector<double> amplitudes_;  // of one series, once A is known
  int sis_index_ = 0;               // SIS runs begun
  std::size_t swd_index_ = 0;       // SWD runs begun
  std::string error_;
};

}  // namespace hilemu::emulator::manoeuvres::fmvss126
