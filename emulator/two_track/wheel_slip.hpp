#pragma once
// Wheel kinematics of the two-track model (docs/model.md section 4, seed 002 eqs. 2.19-2.22):
// wheel-centre velocities in the wheel frames and the kinematic slip the tire model sees, as the slip
// velocity of the rim over the road and the reference speed it is divided by.

#include <algorithm>
#include <cmath>

#include "emulator/tires/tire_model.hpp"
#include "emulator/two_track/constants.hpp"

namespace hilemu::emulator::two_track {

// The kinematic slip handed to the tire model is bounded by +-50 (a wheel spinning on the spot): the
// reference speed never falls below |slip velocity| / 50, so 0/0 never occurs while anything slides.
inline constexpr double inverse_slip_limit = 1.0 / 50.0;
inline constexpr double minimum_reference_speed = 1e-12;  // m/s

struct WheelSlip {
  PerWheel<TireInput> tire_input;  // slip velocities, reference speed, load, friction
  PerWheel<double> rolling_speed;  // m/s, |wheel-centre velocity along the wheel|
};

// `wheel_speed`: rim angular speeds, rad/s; `load`: vertical loads, N.
inline WheelSlip wheel_slip(const Constants& c, const StageContext& context, double vx, double vy, double r,
                            const PerWheel<double>& wheel_speed, const PerWheel<double>& sin_steer,
                            const PerWheel<double>& cos_steer, const PerWheel<double>& load) {
  WheelSlip slip;
  PerWheel<double> reference_speed, slip_velocity_longitudinal, slip_velocity_lateral;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    const double vx_centre = vx - r * c.y[i];
    const double vy_centre = vy + r * c.x[i];
    const bool steered = wheel::is_front(i);  // rear wheels: cos = 1, sin = 0 exactly
    const double vx_wheel = steered ? vx_centre * cos_steer[i] + vy_centre * sin_steer[i] : vx_centre;
    const double vy_wheel = steered ? vy_centre * cos_steer[i] - vx_centre * sin_steer[i] : vy_centre;
    const double speed = std::abs(vx_wheel);
    const double slip_velocity_x = wheel_speed[i] * c.radius - vx_wheel;  // positive driving
    const double slip_velocity_y = -vy_wheel;                             // positive makes a positive (leftward) force
    // Below the static-friction speed a slip past the force peak is read as the peak slip: the
    // falling branch of a force-slip curve is a sliding-speed effect, absent while sliding slowly.
    const double sliding = std::max(std::abs(slip_velocity_x), std::abs(slip_velocity_y));
    // The floor only avoids 0/0 in the tire models: the slip then reads 0, and the relaxation rate
    // it sets is negligible.
    slip.rolling_speed[i] = speed;
    reference_speed[i] = std::max(std::max(std::max(speed, sliding * inverse_slip_limit),
                                           std::min(sliding * c.inverse_peak_slip, c.static_friction_speed)),
                                  minimum_reference_speed);
    slip_velocity_longitudinal[i] = slip_velocity_x;
    slip_velocity_lateral[i] = slip_velocity_y;
  }
  for (std::size_t i = 0; i < wheel::count; ++i) {
    slip.tire_input[i] = {slip_velocity_longitudinal[i], slip_velocity_lateral[i], reference_speed[i], load[i],
                          context.friction[i]};
  }
  return slip;
}

}  // namespace hilemu::emulator::two_track
