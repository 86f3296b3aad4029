#pragma once
// Wheel kinematics of the two-track model (docs/model.md section 4, seed 002 eqs. 2.19-2.22):
// wheel-centre velocities in the wheel frames and the kinematic slip the tire model sees, as the slip
// velocity of the rim over the road and the reference speed it is divided by. Computed for the two
// wheels of an axle at a time (wheel_pair.hpp): the same bits as wheel by wheel, fewer operations.

#include <cstddef>

#include "emulator/tires/tire_model.hpp"
#include "emulator/two_track/constants.hpp"
#include "emulator/wheel_pair.hpp"

namespace hilemu::emulator::two_track {

// The kinematic slip handed to the tire model is bounded by +-50 (a wheel spinning on the spot): the
// reference speed never falls below |slip velocity| / 50, so 0/0 never occurs while anything slides.
inline constexpr double inverse_slip_limit = 1.0 / 50.0;
inline constexpr double minimum_reference_speed = 1e-12;  // m/s

struct WheelSlip {
  PerWheel<TireInput> tire_input;  // slip velocities, reference speed, load, friction
  PerWheel<double> rolling_speed;  // m/s, |wheel-centre velocity along the wheel|
};

// `wheel_speed`: rim angular speeds, rad/s; `load`: vertical loads, N; `roll`: body roll, rad.
inline WheelSlip wheel_slip(const Constants& c, const StageContext& context, double vx, double vy, double r,
                            const PerWheel<double>& wheel_speed, const PerWheel<double>& sin_steer,
                            const PerWheel<double>& cos_steer, const PerWheel<double>& load, double roll) {
  using namespace wheel_pair;
  WheelSlip slip;
  for (std::size_t first = 0; first < wheel::count; first += 2) {
    const Pair vx_centre = vx - r * pair_of(c.y, first);
    const Pair vy_centre = vy + r * pair_of(c.x, first);
    const bool steered = wheel::is_front(first);  // rear wheels: cos = 1, sin = 0 exactly
    const Pair cosine = pair_of(cos_steer, first), sine = pair_of(sin_steer, first);
    const Pair vx_wheel = steered ? vx_centre * cosine + vy_centre * sine : vx_centre;
    const Pair vy_wheel = steered ? vy_centre * cosine - vx_centre * sine : vy_centre;
    const Pair speed = absolute(vx_wheel);
    const Pair slip_velocity_x = pair_of(wheel_speed, first) * c.radius - vx_wheel;  // positive driving
    const Pair slip_velocity_y = -vy_wheel;  // positive makes a positive (leftward) force
    // Below the static-friction speed a slip past the force peak is read as the peak slip: the
    // falling branch of a force-slip curve is a sliding-speed effect, absent while sliding slowly.
    const Pair sliding = maximum(absolute(slip_velocity_x), absolute(slip_velocity_y));
    // The floor only avoids 0/0 in the tire models: the slip then reads 0, and the relaxation rate
    // it sets is negligible.
    const Pair floor = broadcast(minimum_reference_speed);
    const Pair static_speed = broadcast(c.static_friction_speed);
    const Pair reference = maximum(
        maximum(maximum(speed, sliding * inverse_slip_limit), minimum(sliding * c.inverse_peak_slip, static_speed)),
        floor);
    store(speed, slip.rolling_speed, first);
    for (std::size_t lane = 0; lane < 2; ++lane) {
      const std::size_t i = first + lane;
      slip.tire_input[i] = {slip_velocity_x[lane], slip_velocity_y[lane], reference[lane], load[i],
                            context.friction[i]};
    }
  }
  if (c.camber) {
    for (std::size_t i = 0; i < wheel::count; ++i) {
      slip.tire_input[i].camber = c.inclination_static[i] + c.inclination_per_roll[i] * roll;
    }
  }
  return slip;
}

}  // namespace hilemu::emulator::two_track
