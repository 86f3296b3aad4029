#include "sweep/number_text.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include <nlohmann/json.hpp>

namespace hilemu::sweep {

std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0.0 ? "inf" : "-inf";
  if (value == 0.0) return "0";  // -0 and 0 alike
  char text[64];
  const std::to_chars_result result = std::to_chars(text, text + sizeof text, value);
  return {text, result.ptr};
}

std::string json_number(double value) { return std::isfinite(value) ? number_text(value) : std::string{"null"}; }

std::string json_string(const std::string& text) { return nlohmann::json(text).dump(); }

}  // namespace hilemu::sweep
