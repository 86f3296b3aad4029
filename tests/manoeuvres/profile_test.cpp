#include "emulator/manoeuvres/profile.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace hilemu::emulator::manoeuvres {
namespace {

TEST(Profile, PiecewiseLinearInterpolatesAndHoldsBeyondTheEnds) {
  const Profile profile = Profile::piecewise_linear({{1.0, 10.0}, {3.0, 20.0}, {3.0, 0.0}, {4.0, 0.0}});
  EXPECT_EQ(profile(0.0), 10.0);
  EXPECT_EQ(profile(2.0), 15.0);
  EXPECT_EQ(profile(3.5), 0.0);  // a step at t = 3
  EXPECT_EQ(profile(9.0), 0.0);
  EXPECT_NEAR(profile.derivative(2.0, 0.001), 5.0, 1e-9);
}

TEST(Profile, RampAndConstant) {
  const Profile ramp = Profile::ramp(2.0, 0.5, 0.0, 1.0);
  EXPECT_EQ(ramp(1.0), 0.0);
  EXPECT_EQ(ramp(2.25), 0.5);
  EXPECT_EQ(ramp(3.0), 1.0);
  EXPECT_EQ(Profile::constant(7.0)(123.0), 7.0);
}

TEST(Profile, RefusesDescendingOrEmptyTables) {
  EXPECT_THROW(Profile::piecewise_linear({}), std::invalid_argument);
  EXPECT_THROW(Profile::piecewise_linear({{2.0, 0.0}, {1.0, 1.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
