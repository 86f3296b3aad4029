#pragma once
// Internal to the dbc library: the per-signal conversion plan, built once at load time and shared by
// Signal (one value) and Message (the contiguous per-frame loop). Everything here is inline and
// branch-light because it runs for every signal of every frame; it calls no library functions.

#include <bit>
#include <cmath>
#include <cstdint>

#include "dbc/bit_layout.hpp"
#include "dbc/codec.hpp"

namespace hilemu::dbc {

enum class ValueType : std::uint8_t {
  integer,      // two's complement when signed
  ieee_float,   // SIG_VALTYPE_ 1: 32-bit IEEE 754
  ieee_double,  // SIG_VALTYPE_ 2: 64-bit IEEE 754
};

namespace detail {

// What decoding needs: kept small so a message's plans stay in few cache lines.
struct FieldCodec {
  BitLayout layout;
  ValueType value_type = ValueType::integer;
  bool is_signed = false;
  bool identity = true;           // factor 1, offset 0: IEEE values pass unchanged (keeps -0.0 and NaN bits)
  std::int32_t multiplexer = -1;  // index of the switch signal in the message, -1 if not multiplexed
  std::uint32_t range_begin = 0;  // multiplexer values that select the signal, in the message's pool
  std::uint32_t range_count = 0;
  double factor = 1.0;
  double offset = 0.0;
};

// What encoding needs in addition.
struct FieldLimits {
  bool checked = false;        // the DBC gives a range ([0|0] means none)
  double minimum = -INFINITY;  // physical range including a small slack
  double maximum = INFINITY;
  double raw_lowest = 0.0;  // integer raw values: [raw_lowest, raw_limit)
  double raw_limit = 0.0;
  std::uint64_t start_raw = 0;  // written when the caller gives no value
};

inline double raw_to_physical(const FieldCodec& codec, std::uint64_t raw) noexcept {
  switch (codec.value_type) {
    case ValueType::ieee_float: {
      const auto value = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)));
      return codec.identity ? value : value * codec.factor + codec.offset;
    }
    case ValueType::ieee_double: {
      const double value = std::bit_cast<double>(raw);
      return codec.identity ? value : value * codec.factor + codec.offset;
    }
    case ValueType::integer:
      break;
  }
  const double value = codec.is_signed ? static_cast<double>(codec.layout.sign_extend(raw)) : static_cast<double>(raw);
  return value * codec.factor + codec.offset;
}

// Precondition: the layout is usable and `data` is a 64-byte buffer.
inline double decode_field(const FieldCodec& codec, const std::uint8_t* data) noexcept {
  if (codec.value_type == ValueType::integer) {
    const double raw = codec.is_signed ? static_cast<double>(codec.layout.extract_signed(data))
                                       : static_cast<double>(codec.layout.extract(data));
    return raw * codec.factor + codec.offset;
  }
  return raw_to_physical(codec, codec.layout.extract(data));
}

// Round half away from zero, exactly, without calling libm.
inline double round_to_nearest(double value) noexcept {
  if (!(std::fabs(value) < 4503599627370496.0)) return value;  // 2^52 and above are integers (or NaN/inf)
  const auto truncated = static_cast<std::int64_t>(value);
  const double fraction = value - static_cast<double>(truncated);  // exact
  const double step = fraction >= 0.5 ? 1.0 : (fraction <= -0.5 ? -1.0 : 0.0);
  return static_cast<double>(truncated) + step;
}

inline EncodeStatus physical_to_raw(const FieldCodec& codec, const FieldLimits& limits, double physical,
                                    std::uint64_t& raw, bool check_range) noexcept {
  if (!codec.layout.usable()) return EncodeStatus::signal_not_in_frame;
  if (codec.value_type == ValueType::integer && !std::isfinite(physical)) return EncodeStatus::not_finite;
  if (check_range && limits.checked && !(physical >= limits.minimum && physical <= limits.maximum)) {
    return EncodeStatus::out_of_range;
  }
  if (codec.factor == 0.0) return EncodeStatus::not_representable;
  const double scaled = (physical - codec.offset) / codec.factor;
  if (codec.value_type == ValueType::ieee_float) {
    const auto narrowed = static_cast<float>(scaled);
    if (std::isfinite(scaled) && !std::isfinite(narrowed)) return EncodeStatus::not_representable;
    raw = std::bit_cast<std::uint32_t>(narrowed);
    return EncodeStatus::ok;
  }
  if (codec.value_type == ValueType::ieee_double) {
    raw = std::bit_cast<std::uint64_t>(scaled);
    return EncodeStatus::ok;
  }
  const double rounded = round_to_nearest(scaled);
  if (!(rounded >= limits.raw_lowest && rounded < limits.raw_limit)) return EncodeStatus::not_representable;
  raw = rounded < 0.0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(rounded))
                      : static_cast<std::uint64_t>(rounded);
  const std::uint32_t length = codec.layout.length();
  if (length < 64) raw &= (std::uint64_t{1} << length) - 1U;
  return EncodeStatus::ok;
}

}  // namespace detail
}  // namespace hilemu::dbc
