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
  Profile() : Profile(constant(0.0)) {}

  static Profile constant(double value);
  // Linear interpolation between (time, value) breakpoints; times must ascend; held beyond the ends.
  // Throws std::invalid_argument for an empty table or descending times.
  static Profile piecewise_linear(std::vector<std::pair<double, double>> points);
  // `from` until `start`, then a linear ramp lasting `rise` seconds to `to`, held after.
  static Profile ramp(double start, double rise, double from, double to);
  // Any closed form of time.
  static Profile function(std::function<double(double)> value);

  double operator()(double time) const { return value_(time); }
  // Central difference over +-half_width seconds (the target acceleration of a speed profile).
  double derivative(double time, double half_width) const;

 private:
  explicit Profile(std::function<double(double)> value) : value_(std::move(value)) {}
  std::function<double(double)> value_;
};

}  // namespace hilemu::emulator::manoeuvres
