// The model's own elementary functions (emulator/portable_math.hpp): as accurate as the physics
// needs, measured against glibc (within a few ulp of its nearly correctly rounded results), the
// special values C gives them, and bits that do not depend on the machine.

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "emulator/portable_math.hpp"

namespace hilemu::emulator {
namespace {

// Distance in units in the last place, across zero too.
std::int64_t ulps_between(double a, double b) {
  if (a == b || (std::isnan(a) && std::isnan(b))) return 0;
  const auto ordered = [](double x) {
    const auto bits = std::bit_cast<std::int64_t>(x);
    return bits < 0 ? std::numeric_limits<std::int64_t>::min() - bits : bits;
  };
  const std::int64_t difference = ordered(a) - ordered(b);
  return difference < 0 ? -difference : difference;
}

struct Range {
  double low;
  double high;
};

// Largest ulp distance to glibc over 200 000 uniform arguments of the range.
std::int64_t worst_ulps(const std::function<double(double)>& ours, const std::function<double(double)>& glibc,
                        Range range, std::string* where) {
  std::mt19937_64 random(20261217);
  std::uniform_real_distribution<double> argument(range.low, range.high);
  std::int64_t worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = argument(random);
    const std::int64_t distance = ulps_between(ours(x), glibc(x));
    if (distance > worst) {
      worst = distance;
      *where = std::to_string(x);
    }
  }
  return worst;
}

void expect_within(int ulps, const std::function<double(double)>& ours, const std::function<double(double)>& glibc,
                   Range range, const char* name) {
  std::string where;
  EXPECT_LE(worst_ulps(ours, glibc, range, &where), ulps) << name << " at " << where;
}

TEST(PortableMath, TrigonometryIsWithinTwoUlpOfGlibcOverEveryAngleTheModelMeets) {
  // Steering and slip angles are within a turn, headings grow with laps: 1e5 rad is 16 000 laps.
  for (const Range range : {Range{-4.0, 4.0}, Range{-100.0, 100.0}, Range{-1e5, 1e5}}) {
    expect_within(
        2, [](double x) { return portable::sin(x); }, [](double x) { return std::sin(x); }, range, "sin");
    expect_within(
        2, [](double x) { return portable::cos(x); }, [](double x) { return std::cos(x); }, range, "cos");
  }
  // A quotient of the two: one more rounding.
  expect_within(
      3, [](double x) { return portable::tan(x); }, [](double x) { return std::tan(x); }, {-1.5, 1.5}, "tan");
}

TEST(PortableMath, ArcTangentsAreWithinTwoUlpOfGlibcInEveryQuadrant) {
  // Slip angles and Magic Formula arguments: small and large ratios alike.
  for (const Range range : {Range{-1.0, 1.0}, Range{-50.0, 50.0}, Range{-1e6, 1e6}}) {
    expect_within(
        2, [](double x) { return portable::atan(x); }, [](double x) { return std::atan(x); }, range, "atan");
  }
  for (const double x : {0.7, -0.7, 3e-3, -3e-3, 40.0, -40.0}) {
    expect_within(
        2, [x](double y) { return portable::atan2(y, x); }, [x](double y) { return std::atan2(y, x); }, {-5.0, 5.0},
        "atan2");
  }
}

TEST(PortableMath, ExpLogPowAndHypotAreWithinAFewUlpOfGlibc) {
  expect_within(
      1, [](double x) { return portable::exp(x); }, [](double x) { return std::exp(x); }, {-5.0, 5.0}, "exp");
  // The whole range, subnormal results included.
  expect_within(
      1, [](double x) { return portable::exp(x); }, [](double x) { return std::exp(x); }, {-745.0, 709.7}, "exp");
  expect_within(
      2, [](double x) { return portable::log(x); }, [](double x) { return std::log(x); }, {1e-3, 1e3}, "log");
  expect_within(
      2, [](double x) { return portable::log(x); }, [](double x) { return std::log(x); }, {0.5, 2.0}, "log");
  // exp(y log x): the error of log x grows by |y log x|.
  expect_within(
      3, [](double x) { return portable::pow(x, 0.37); }, [](double x) { return std::pow(x, 0.37); }, {0.01, 100.0},
      "pow");
  expect_within(
      1, [](double x) { return portable::hypot(x, 1.3); }, [](double x) { return std::hypot(x, 1.3); }, {-5.0, 5.0},
      "hypot");
  // No overflow or underflow where the result itself is representable.
  EXPECT_EQ(portable::hypot(3e300, 4e300), std::hypot(3e300, 4e300));
  EXPECT_LE(ulps_between(portable::hypot(3e-310, 4e-310), std::hypot(3e-310, 4e-310)), 1);
  EXPECT_EQ(portable::hypot(1e300, 1e-300), 1e300);
}

TEST(PortableMath, SpecialValuesAreThoseOfC) {
  constexpr double infinity = std::numeric_limits<double>::infinity();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  // Signed zeros pass through the odd functions.
  EXPECT_TRUE(std::signbit(portable::sin(-0.0)));
  EXPECT_TRUE(std::signbit(portable::atan(-0.0)));
  EXPECT_TRUE(std::signbit(portable::tan(-0.0)));
  EXPECT_EQ(portable::cos(-0.0), 1.0);
  EXPECT_TRUE(std::isnan(portable::sin(infinity)));
  EXPECT_TRUE(std::isnan(portable::cos(nan)));
  EXPECT_EQ(portable::atan(infinity), std::atan(infinity));
  EXPECT_EQ(portable::atan(-infinity), -std::atan(infinity));
  // atan2: every signed zero and infinity case, against glibc's, which follows C Annex F.
  for (const double y : {0.0, -0.0, 1.0, -1.0, infinity, -infinity}) {
    for (const double x : {0.0, -0.0, 1.0, -1.0, infinity, -infinity}) {
      const double ours = portable::atan2(y, x);
      const double glibc = std::atan2(y, x);
      EXPECT_EQ(ours, glibc) << "atan2(" << y << ", " << x << ")";
      EXPECT_EQ(std::signbit(ours), std::signbit(glibc)) << "atan2(" << y << ", " << x << ")";
    }
  }
  EXPECT_TRUE(std::isnan(portable::atan2(nan, 1.0)));
  EXPECT_EQ(portable::exp(0.0), 1.0);
  EXPECT_EQ(portable::exp(710.0), infinity);
  EXPECT_EQ(portable::exp(-746.0), 0.0);
  EXPECT_EQ(portable::exp(-infinity), 0.0);
  EXPECT_EQ(portable::log(1.0), 0.0);
  EXPECT_EQ(portable::log(0.0), -infinity);
  EXPECT_TRUE(std::isnan(portable::log(-1.0)));
  EXPECT_EQ(portable::log(infinity), infinity);
  EXPECT_TRUE(std::isnan(portable::pow(-2.0, 0.5)));
  EXPECT_EQ(portable::hypot(nan, infinity), infinity);
  EXPECT_TRUE(std::isnan(portable::hypot(nan, 1.0)));
}

TEST(PortableMath, GivesThePinnedBitsWhateverTheMachineAndItsLibm) {
  // A digest of the bits of each function over fixed arguments, pinned. It was computed on this
  // project's x86-64 machine; a machine that computes other bits (a compiler that fuses a multiply
  // and an add, another rounding mode, a changed coefficient) fails here.
  std::uint64_t digest = 14695981039346656037ull;
  const auto add = [&digest](double value) {
    const auto bits = std::bit_cast<std::uint64_t>(value);
    for (int shift = 0; shift < 64; shift += 8) digest = (digest ^ ((bits >> shift) & 0xff)) * 1099511628211ull;
  };
  for (int i = -2000; i <= 2000; ++i) {
    const double x = i * 0.01234567;
    add(portable::sin(x));
    add(portable::cos(x));
    add(portable::tan(x));
    add(portable::atan(x));
    add(portable::atan2(x, 0.3));
    add(portable::atan2(0.3, x));
    add(portable::exp(x));
    add(portable::log(std::abs(x) + 1e-3));
    add(portable::pow(std::abs(x) + 1e-3, 0.37));
    add(portable::hypot(x, 0.3));
  }
  EXPECT_EQ(digest, 0xa784de641683f5afull) << std::hex << digest;
}

}  // namespace
}  // namespace hilemu::emulator
