#include "emulator/differential.hpp"

#include <algorithm>
#include <cmath>

namespace hilemu::emulator {
namespace {
// rad/s: a clutch whose wheels differ by less than this is stuck (1.7 cm/s at a 0.34 m wheel); beyond
// it, it slides and passes its full locking torque against the speed difference.
constexpr double stuck_speed_difference = 0.05;
}  // namespace

Differentials::Differentials(const DifferentialParameters& parameters, double substep)
    : correction_rate_(0.5 / substep) {
  const AxleDifferentialParameters* given[2] = {&parameters.front, &parameters.rear};
  for (int a = 0; a < 2; ++a) {
    const double ratio = given[a]->torque_bias_ratio;
    axles_[a] = {given[a]->kind, (ratio - 1.0) / (ratio + 1.0), given[a]->preload};
  }
  all_open_ = parameters.front.kind == DifferentialKind::open && parameters.rear.kind == DifferentialKind::open;
}

void Differentials::couple(const PerWheel<double>& wheel_speed, const PerWheel<double>& drive_torque,
                           const PerWheel<double>& inverse_inertia, PerWheel<double>& torque) const {
  for (int a = 0; a < 2; ++a) {
    const Axle& axle = axles_[a];
    if (axle.kind == DifferentialKind::open) continue;
    const std::size_t left = 2 * static_cast<std::size_t>(a), right = left + 1;
    const double inverse_sum = 1.0 / (inverse_inertia[left] + inverse_inertia[right]);
    const double difference = wheel_speed[left] - wheel_speed[right];
    // The torque moved to the left wheel (taken from the right) that makes both accelerate alike,
    // and the correction that makes d(difference)/dt = -rate * difference.
    const double equalising =
        (torque[right] * inverse_inertia[right] - torque[left] * inverse_inertia[left]) * inverse_sum;
    const double held = equalising - correction_rate_ * difference * inverse_sum;
    double transfer = held;
    if (axle.kind == DifferentialKind::limited_slip) {
      // |T_left - T_right| <= T_lock: the transfer (half the difference) is at most T_lock / 2.
      const double limit = 0.5 * (axle.preload + axle.bias * std::abs(drive_torque[left] + drive_torque[right]));
      transfer = std::abs(difference) <= stuck_speed_difference ? std::clamp(held, -limit, limit)
                                                                : (difference > 0.0 ? -limit : limit);
    }
    torque[left] += transfer;
    torque[right] -= transfer;
  }
}

}  // namespace hilemu::emulator
