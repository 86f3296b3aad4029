// The axle differentials on their own: what each moves between the wheels of an axle.

#include "emulator/differential.hpp"

#include <gtest/gtest.h>

namespace hilemu::emulator {
namespace {

constexpr double substep = 0.001;
const PerWheel<double> inverse_inertia{1.0 / 1.8, 1.0 / 1.8, 1.0 / 1.8, 1.0 / 1.8};

DifferentialParameters both(DifferentialKind kind, double ratio = 1.0, double preload = 0.0) {
  DifferentialParameters p;
  p.front = {kind, ratio, preload};
  p.rear = {kind, ratio, preload};
  return p;
}

// The left front wheel on ice: its tire takes almost nothing, the right one 1000 N*m.
const PerWheel<double> drive{600.0, 600.0, 0.0, 0.0};
const PerWheel<double> net{600.0 - 50.0, 600.0 - 1000.0, 0.0, 0.0};

TEST(Differentials, OpenMovesNothing) {
  const Differentials open{both(DifferentialKind::open), substep};
  EXPECT_TRUE(open.all_open());
  PerWheel<double> torque = net;
  open.couple({10.0, 5.0, 0.0, 0.0}, drive, inverse_inertia, torque);
  EXPECT_EQ(torque, net);
}

// Locked: the wheels accelerate alike (equal speeds stay equal), the axle's total torque unchanged.
TEST(Differentials, LockedGivesBothWheelsTheSameAccelerationAndKeepsTheTotal) {
  const Differentials locked{both(DifferentialKind::locked), substep};
  PerWheel<double> torque = net;
  locked.couple({5.0, 5.0, 0.0, 0.0}, drive, inverse_inertia, torque);
  EXPECT_DOUBLE_EQ(torque[0], torque[1]);
  EXPECT_DOUBLE_EQ(torque[0] + torque[1], net[0] + net[1]);
  // A speed difference is pulled back at 0.5 / substep: d(w_l - w_r)/dt = -500/s * 0.1 rad/s.
  torque = net;
  locked.couple({5.1, 5.0, 0.0, 0.0}, drive, inverse_inertia, torque);
  EXPECT_NEAR((torque[0] - torque[1]) / 1.8, -0.5 / substep * 0.1, 1e-9);
}

// Limited slip, TBR 3 and 100 N*m preload, while the ice wheel spins: the clutch slides and moves its
// full locking torque T = 100 + (3-1)/(3+1) * 1200 = 700 N*m of difference, from the fast wheel to the slow.
TEST(Differentials, LimitedSlipMovesItsLockingTorqueFromTheFasterWheel) {
  const Differentials lsd{both(DifferentialKind::limited_slip, 3.0, 100.0), substep};
  PerWheel<double> torque = net;
  lsd.couple({30.0, 5.0, 0.0, 0.0}, drive, inverse_inertia, torque);
  EXPECT_DOUBLE_EQ(torque[0], net[0] - 350.0);
  EXPECT_DOUBLE_EQ(torque[1], net[1] + 350.0);
  // Stuck (equal speeds) and asked for less than its capacity: it holds the wheels together.
  const PerWheel<double> mild{600.0 - 500.0, 600.0 - 700.0, 0.0, 0.0};
  torque = mild;
  lsd.couple({5.0, 5.0, 0.0, 0.0}, drive, inverse_inertia, torque);
  EXPECT_DOUBLE_EQ(torque[0], torque[1]);
}

}  // namespace
}  // namespace hilemu::emulator
