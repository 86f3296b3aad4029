#include "hil/unit_conversion.hpp"

#include <array>
#include <numbers>

namespace hilemu::hil {
namespace {

enum class Dimension {
  dimensionless,
  angle,
  angular_speed,
  speed,
  acceleration,
  pressure,
  torque,
  force,
  length,
  time
};

struct Unit {
  std::string_view text;
  Dimension dimension;
  double to_si;  // value_si = value * to_si
};

constexpr double degree = std::numbers::pi / 180.0;
constexpr double standard_gravity = 9.80665;  // m/s^2, CGPM 1901

// The first unit of each dimension is the SI unit the model uses (the spelling of
// emulator::output_signals()). Byte strings cover UTF-8 and Windows-1252 spellings of ° and µ.
constexpr std::array units{
    Unit{"-", Dimension::dimensionless, 1.0},
    Unit{"", Dimension::dimensionless, 1.0},
    Unit{"1", Dimension::dimensionless, 1.0},
    Unit{"%", Dimension::dimensionless, 0.01},
    Unit{"rad", Dimension::angle, 1.0},
    Unit{"mrad", Dimension::angle, 1e-3},
    Unit{"deg", Dimension::angle, degree},
    Unit{"\xC2\xB0", Dimension::angle, degree},
    Unit{"\xB0", Dimension::angle, degree},
    Unit{"rad/s", Dimension::angular_speed, 1.0},
    Unit{"deg/s", Dimension::angular_speed, degree},
    Unit{"\xC2\xB0/s", Dimension::angular_speed, degree},
    Unit{"\xB0/s", Dimension::angular_speed, degree},
    Unit{"rpm", Dimension::angular_speed, 2.0 * std::numbers::pi / 60.0},
    Unit{"1/min", Dimension::angular_speed, 2.0 * std::numbers::pi / 60.0},
    Unit{"m/s", Dimension::speed, 1.0},
    Unit{"km/h", Dimension::speed, 1.0 / 3.6},
    Unit{"kph", Dimension::speed, 1.0 / 3.6},
    Unit{"mph", Dimension::speed, 0.44704},
    Unit{"m/s^2", Dimension::acceleration, 1.0},
    Unit{"m/s\xC2\xB2", Dimension::acceleration, 1.0},
    Unit{"m/s2", Dimension::acceleration, 1.0},
    Unit{"g", Dimension::acceleration, standard_gravity},
    Unit{"Pa", Dimension::pressure, 1.0},
    Unit{"hPa", Dimension::pressure, 100.0},
    Unit{"kPa", Dimension::pressure, 1e3},
    Unit{"MPa", Dimension::pressure, 1e6},
    Unit{"mbar", Dimension::pressure, 100.0},
    Unit{"bar", Dimension::pressure, 1e5},
    Unit{"psi", Dimension::pressure, 6894.757293168},
    Unit{"N*m", Dimension::torque, 1.0},
    Unit{"Nm", Dimension::torque, 1.0},
    Unit{"N.m", Dimension::torque, 1.0},
    Unit{"N\xC2\xB7m", Dimension::torque, 1.0},
    Unit{"N", Dimension::force, 1.0},
    Unit{"kN", Dimension::force, 1e3},
    Unit{"m", Dimension::length, 1.0},
    Unit{"mm", Dimension::length, 1e-3},
    Unit{"cm", Dimension::length, 1e-2},
    Unit{"km", Dimension::length, 1e3},
    Unit{"s", Dimension::time, 1.0},
    Unit{"ms", Dimension::time, 1e-3},
    Unit{"us", Dimension::time, 1e-6},
    Unit{"\xC2\xB5s", Dimension::time, 1e-6},
    Unit{"\xCE\xBCs", Dimension::time, 1e-6},
    Unit{"\xB5s", Dimension::time, 1e-6},
    Unit{"ns", Dimension::time, 1e-9},
};

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

const Unit* find_unit(std::string_view text) {
  text = trim(text);
  for (const Unit& unit : units) {
    if (unit.text == text) return &unit;
  }
  return nullptr;
}

}  // namespace

std::optional<LinearConversion> unit_conversion(std::string_view from, std::string_view to) {
  const Unit* source = find_unit(from);
  const Unit* target = find_unit(to);
  if (source == nullptr || target == nullptr || source->dimension != target->dimension) return std::nullopt;
  if (source->to_si == target->to_si) return LinearConversion{};
  return LinearConversion{source->to_si / target->to_si, 0.0};
}

bool is_known_unit(std::string_view unit) { return find_unit(unit) != nullptr; }

std::string_view si_unit_of(std::string_view unit) {
  const Unit* found = find_unit(unit);
  if (found == nullptr) return {};
  for (const Unit& candidate : units) {
    if (candidate.dimension == found->dimension) return candidate.text;
  }
  return {};
}

std::vector<std::string> known_units() {
  std::vector<std::string> names;
  for (const Unit& unit : units) {
    if (!unit.text.empty()) names.emplace_back(unit.text);
  }
  return names;
}

}  // namespace hilemu::hil
