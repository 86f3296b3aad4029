// Automatic unit conversion between DBC unit strings and the model's SI units.

#include <numbers>

#include <gtest/gtest.h>

#include "hil/unit_conversion.hpp"

namespace hilemu::hil {
namespace {

double convert(std::string_view from, std::string_view to, double value) {
  const auto conversion = unit_conversion(from, to);
  EXPECT_TRUE(conversion) << from << " -> " << to;
  return conversion ? conversion->apply(value) : 0.0;
}

TEST(UnitConversion, CommonDbcUnitsToSi) {
  EXPECT_DOUBLE_EQ(convert("deg", "rad", 180.0), std::numbers::pi);
  EXPECT_DOUBLE_EQ(convert("deg/s", "rad/s", 90.0), std::numbers::pi / 2.0);
  EXPECT_DOUBLE_EQ(convert("km/h", "m/s", 36.0), 10.0);
  EXPECT_DOUBLE_EQ(convert("bar", "Pa", 2.5), 250000.0);
  EXPECT_DOUBLE_EQ(convert("%", "-", 40.0), 0.4) << "a pedal in % is the model's 0..1 fraction";
  EXPECT_DOUBLE_EQ(convert("Nm", "N*m", 3.0), 3.0);
  EXPECT_DOUBLE_EQ(convert("m/s^2", "m/s^2", 1.5), 1.5);
  EXPECT_DOUBLE_EQ(convert("g", "m/s^2", 1.0), 9.80665);
  EXPECT_DOUBLE_EQ(convert("\xC2\xB0", "rad", 180.0), std::numbers::pi) << "degree sign in UTF-8";
  EXPECT_DOUBLE_EQ(convert("\xB0", "rad", 180.0), std::numbers::pi) << "degree sign in Windows-1252";
}

TEST(UnitConversion, SiToDbcUnits) {
  EXPECT_DOUBLE_EQ(convert("m/s", "km/h", 10.0), 36.0);
  EXPECT_DOUBLE_EQ(convert("rad/s", "deg/s", std::numbers::pi), 180.0);
  EXPECT_DOUBLE_EQ(convert("s", "us", 0.000125), 125.0);
  EXPECT_DOUBLE_EQ(convert("Pa", "bar", 1e5), 1.0);
}

TEST(UnitConversion, DifferentDimensionsOrUnknownUnitsHaveNoConversion) {
  EXPECT_FALSE(unit_conversion("deg", "m/s"));
  EXPECT_FALSE(unit_conversion("%", "rad"));
  EXPECT_FALSE(unit_conversion("furlong", "m"));
  EXPECT_FALSE(unit_conversion("nm", "N*m")) << "nm is not Nm: units are case-sensitive";
}

TEST(UnitConversion, SiUnitOfADimension) {
  EXPECT_EQ(si_unit_of("km/h"), "m/s");
  EXPECT_EQ(si_unit_of("bar"), "Pa");
  EXPECT_EQ(si_unit_of("parsec"), "");
}

}  // namespace
}  // namespace hilemu::hil
