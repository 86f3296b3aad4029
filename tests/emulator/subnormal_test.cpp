// A car left to coast straight (the driver's frames lost: steering and pedals on their fail-safe
// zeros) has states that decay exponentially toward zero: lateral velocity, yaw rate, roll, the
// carcass deflections. Left alone they pass below 2.2e-308 and become subnormal numbers, which cost
// some hundred cycles per operation on x86: a session tick measured 17 times slower
// (tests/bench/session_bench BM_SessionTickFaultCost). The model flushes them to zero
// (emulator/flush_subnormals.hpp), so no output may ever be subnormal, on either model.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "emulator/vehicle.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

// The first output signal that is subnormal after `seconds` of coasting from a 2 s sine steer at
// 20 m/s, or "" when none ever is.
std::string first_subnormal_output(const std::string& preset_name, double seconds) {
  Vehicle vehicle(testing::preset(preset_name), 0.001);
  vehicle.reset(20.0);
  VehicleInputs inputs;
  const auto steps = static_cast<int>(seconds * 1000.0);
  for (int step = 0; step < steps; ++step) {
    inputs.steering_wheel_angle = step < 2000 ? 0.5 * std::sin(step * 0.003) : 0.0;
    vehicle.step(inputs);
    const VehicleOutputs& outputs = vehicle.outputs();
    for (const OutputSignal& signal : output_signals()) {
      if (std::fpclassify(signal.value(outputs)) == FP_SUBNORMAL) {
        return std::string(signal.name) + " at " + std::to_string(step) + " ms";
      }
    }
  }
  return "";
}

TEST(Subnormals, ACarCoastingStraightForMinutesNeverComputesWithSubnormalStates) {
  // Without the flush the two-track car's outputs become subnormal within these 5 minutes (measured:
  // at 125 s); the bicycle car's within 2 (at 45 s).
  EXPECT_EQ(first_subnormal_output("semar_t", 300.0), "");
}

TEST(Subnormals, TheBicycleModelCoastingStraightNeverComputesWithSubnormalStates) {
  EXPECT_EQ(first_subnormal_output("bicycle_carsim", 120.0), "");
}

}  // namespace
}  // namespace hilemu::emulator
