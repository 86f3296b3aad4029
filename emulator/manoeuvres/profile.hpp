#pragma once
// Time histories of what a manoeuvre prescribes (steering-wheel angle, target speed, wind ...). A
// manoeuvre is data: its signals are stateless functions of the phase time, built once from options
// (piecewise-linear tables or closed forms) and evaluated every step without allocating.

#include <functional>
#include <utility>
#include <vector>

namespace hilemu::emulator::manoeuvres {

class Profile {
 public:
  Profile() = default;  // constant 0

  static Profile constant(double value);
  // Linear interpolation between (time, value) breakpoints; times must ascend; held beyond the ends.
  // Throws std::invalid_argument for an empty table or descending times.
  static Profile piecewise_linear(std::vector<std::pair<double, double>> points);
  // `from` until `start`, then a linear ramp lasting `rise` seconds to `to`, held after.
  static Profile ramp(double start, double rise, double from, double to);
  // Any closed form of time.
  static Profile function(std::function<double(double)> value);

  // Constants and tables are evaluated here, without a call through std::function: the driver
  // evaluates its profiles several times every step.
  double operator()(double time) const {
    if (kind_ == Kind::constant) return constant_;
    if (kind_ == Kind::table) return interpolate(time);
    return value_(time);
  }
  // Central difference over +-half_width seconds (the target acceleration of a speed profile).
  double derivative(double time, double half_width) const;

 private:
  enum class Kind { constant, table, function };
  double interpolate(double time) const;

  Kind kind_ = Kind::constant;
  double constant_ = 0.0;
  std::vector<std::pair<double, double>> points_;  // Kind::table
  std::function<double(double)> value_;            // Kind::function
};

}  // namespace hilemu::emulator::manoeuvres
