#pragma once
// Converting between the unit a DBC signal declares ("deg", "km/h", "bar", ...) and the SI unit the
// model works in ("rad", "m/s", "Pa", ...), so that a mapping file rarely needs explicit factors.
// Only linear conversions between units of one physical dimension are offered; anything else
// (an unknown unit string, deg -> m/s) has no conversion and the mapping must give scale/offset.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hilemu::hil {

// value_in_target = value_in_source * scale + offset
struct LinearConversion {
  double scale = 1.0;
  double offset = 0.0;
  double apply(double value) const noexcept { return value * scale + offset; }
};

// The conversion from `from` to `to` (both unit strings as written in a DBC or in
// emulator::output_signals()); nullopt when either is unknown or their dimensions differ.
std::optional<LinearConversion> unit_conversion(std::string_view from, std::string_view to);

bool is_known_unit(std::string_view unit);
// The SI unit (as the model writes it) of a known unit's dimension, e.g. "rad" for "deg"; "" if unknown.
std::string_view si_unit_of(std::string_view unit);
// Every unit string understood, for "did you mean" and the docs.
std::vector<std::string> known_units();

}  // namespace hilemu::hil
