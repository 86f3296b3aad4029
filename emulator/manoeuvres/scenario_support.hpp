#pragma once
// Shared pieces of the scenario definitions (internal to the manoeuvres library): unit conversions at
// the option edge, the options every scenario has, sample ranges by phase or time.

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "emulator/manoeuvres/metrics.hpp"
#include "emulator/manoeuvres/scenarios.hpp"

namespace hilemu::emulator::manoeuvres::support {

inline constexpr double degree = std::numbers::pi / 180.0;  // rad
inline constexpr double km_per_h = 1.0 / 3.6;               // m/s
inline constexpr double bar = 1.0e5;                        // Pa
inline constexpr double unset = std::numeric_limits<double>::quiet_NaN();

inline double to_degrees(double radians) { return radians / degree; }

// --mu and --mu-right.
std::vector<OptionSpec> road_options(double default_friction = 1.0);
// --ay-min / --ay-max: the lateral-acceleration window of the gradient fits.
std::vector<OptionSpec> gradient_window_options(double minimum = 0.5, double maximum = 4.0);
GradientWindow gradient_window(const ScenarioContext& context);

// Throws ScenarioError "--name: must be ..." unless `condition`.
void require(bool condition, std::string_view option, std::string_view what);

// Straight driving at constant target speed.
Phase cruise(std::string name, double speed, double duration);

SampleRange phase_range(const Recording& recording, std::string_view phase);
// Samples with start <= time < end.
SampleRange time_range(const Recording& recording, double start, double end);
// The last `seconds` of a range.
SampleRange tail(const Recording& recording, SampleRange range, double seconds);

// Adds understeer gradient (steering-wheel and road-wheel based), steering-wheel angle gradient,
// characteristic (or critical) speed, roll and sideslip gradients over `range`.
void add_steady_state_gradients(const ScenarioContext& context, const Recording& recording, SampleRange range,
                                Summary& summary, const std::string& prefix = {});

// The steering-wheel angle (rad) that gives `target` steady-state lateral acceleration at `speed`
// (see steering_calibration.hpp); notes the result in the manoeuvre.
double calibrated_steering(const ScenarioContext& context, double speed, double target, Manoeuvre& manoeuvre);

// Format a number for notes ("%.3g").
std::string number(double value);

}  // namespace hilemu::emulator::manoeuvres::support
