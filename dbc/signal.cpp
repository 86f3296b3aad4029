#include "dbc/signal.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace hilemu::dbc {

std::optional<double> Signal::start_value() const noexcept {
  if (!has_start_value_) return std::nullopt;
  return raw_to_physical(start_raw_);
}

bool Signal::selected_by(std::uint64_t multiplexer_raw) const noexcept {
  return std::any_of(multiplexer_values_.begin(), multiplexer_values_.end(), [&](const MultiplexRange& range) {
    return multiplexer_raw >= range.first && multiplexer_raw <= range.last;
  });
}

double Signal::raw_to_physical(std::uint64_t raw) const noexcept {
  switch (value_type_) {
    case ValueType::ieee_float:
      return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw))) * factor_ + offset_;
    case ValueType::ieee_double:
      return std::bit_cast<double>(raw) * factor_ + offset_;
    case ValueType::integer:
      break;
  }
  const double value = is_signed_ ? static_cast<double>(layout_.sign_extend(raw)) : static_cast<double>(raw);
  return value * factor_ + offset_;
}

EncodeStatus Signal::physical_to_raw(double physical, std::uint64_t& raw, bool check_range) const noexcept {
  if (!layout_.usable()) return EncodeStatus::signal_not_in_frame;
  if (value_type_ == ValueType::integer && !std::isfinite(physical)) return EncodeStatus::not_finite;
  if (check_range && has_range() && minimum_ <= maximum_) {
    // A little slack for values that went through decimal text or a decode/encode round trip.
    const double slack = 1e-9 * std::max({std::fabs(minimum_), std::fabs(maximum_), std::fabs(factor_)});
    if (!(physical >= minimum_ - slack && physical <= maximum_ + slack)) return EncodeStatus::out_of_range;
  }
  if (factor_ == 0.0) return EncodeStatus::not_representable;
  const double scaled = (physical - offset_) / factor_;
  switch (value_type_) {
    case ValueType::ieee_float: {
      const auto narrowed = static_cast<float>(scaled);
      if (std::isfinite(scaled) && !std::isfinite(narrowed)) return EncodeStatus::not_representable;
      raw = std::bit_cast<std::uint32_t>(narrowed);
      return EncodeStatus::ok;
    }
    case ValueType::ieee_double:
      raw = std::bit_cast<std::uint64_t>(scaled);
      return EncodeStatus::ok;
    case ValueType::integer:
      break;
  }
  const double rounded = std::round(scaled);  // to nearest, halves away from zero
  if (!std::isfinite(rounded)) return EncodeStatus::not_representable;
  const double limit = std::ldexp(1.0, static_cast<int>(length_));  // 2^length, exact
  if (is_signed_) {
    if (rounded < -limit / 2 || rounded >= limit / 2) return EncodeStatus::not_representable;
    raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(rounded));
  } else {
    if (rounded < 0.0 || rounded >= limit) return EncodeStatus::not_representable;
    raw = static_cast<std::uint64_t>(rounded);
  }
  if (length_ < 64) raw &= (std::uint64_t{1} << length_) - 1U;
  return EncodeStatus::ok;
}

EncodeStatus Signal::encode(double physical, Frame& frame, bool check_range) const noexcept {
  if (!fits_in(frame.length)) return EncodeStatus::signal_not_in_frame;
  std::uint64_t raw = 0;
  const EncodeStatus status = physical_to_raw(physical, raw, check_range);
  if (status == EncodeStatus::ok) insert_raw(raw, frame);
  return status;
}

}  // namespace hilemu::dbc
