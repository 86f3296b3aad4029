#include "dbc/signal.hpp"

#include <algorithm>

namespace hilemu::dbc {

std::optional<double> Signal::start_value() const noexcept {
  if (!has_start_value_) return std::nullopt;
  return raw_to_physical(limits_.start_raw);
}

bool Signal::selected_by(std::uint64_t multiplexer_raw) const noexcept {
  return std::any_of(multiplexer_values_.begin(), multiplexer_values_.end(), [&](const MultiplexRange& range) {
    return multiplexer_raw >= range.first && multiplexer_raw <= range.last;
  });
}

EncodeStatus Signal::encode(double physical, Frame& frame, bool check_range) const noexcept {
  if (!fits_in(frame.length)) return EncodeStatus::signal_not_in_frame;
  std::uint64_t raw = 0;
  const EncodeStatus status = physical_to_raw(physical, raw, check_range);
  if (status == EncodeStatus::ok) insert_raw(raw, frame);
  return status;
}

}  // namespace hilemu::dbc
