#include "dbc/message.hpp"

#include <algorithm>
#include <bit>

namespace hilemu::dbc {

std::optional<std::chrono::milliseconds> Message::cycle_time() const noexcept {
  if (cycle_time_ms_ == 0) return std::nullopt;
  return std::chrono::milliseconds(cycle_time_ms_);
}

const Signal* Message::find_signal(std::string_view name) const noexcept {
  const auto index = signal_index(name);
  return index ? &signals_[*index] : nullptr;
}

std::optional<std::uint32_t> Message::signal_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < signals_.size(); ++i) {
    if (signals_[i].name() == name) return static_cast<std::uint32_t>(i);
  }
  for (std::size_t i = 0; i < signals_.size(); ++i) {
    if (signals_[i].short_name() == name) return static_cast<std::uint32_t>(i);
  }
  return std::nullopt;
}

Frame Message::empty_frame(std::uint8_t fill_byte) const noexcept {
  Frame frame;
  frame.id = id_;
  frame.extended = extended_;
  frame.fd = fd_;
  frame.bitrate_switch = bitrate_switch_;
  frame.length = static_cast<std::uint8_t>(std::min<std::uint32_t>(length_, Frame::max_fd_length));
  // A CAN FD frame has one of the lengths its DLC gives: a 10- or 22-byte message goes in the next one
  // (12, 24), its last bytes filled, as a decoder of the message reads it.
  while (fd_ && !is_valid_fd_length(frame.length)) ++frame.length;
  std::fill(frame.data.begin(), frame.data.begin() + frame.length, fill_byte);
  return frame;
}

Message::Selection Message::selection(const detail::FieldCodec& codec, const std::uint8_t* data,
                                      std::uint32_t length) const noexcept {
  const detail::FieldCodec* current = &codec;
  // The chain of multiplexers is acyclic (checked when loading); the bound is a second guard.
  for (std::size_t depth = 0; current->multiplexer >= 0 && depth < codecs_.size(); ++depth) {
    const detail::FieldCodec& multiplexer = codecs_[static_cast<std::size_t>(current->multiplexer)];
    if (multiplexer.layout.required_length() > length) return Selection::unknown;
    const std::uint64_t value = multiplexer.layout.extract(data);
    const MultiplexRange* range = multiplex_ranges_.data() + current->range_begin;
    const MultiplexRange* end = range + current->range_count;
    bool selected = false;
    for (; range != end; ++range) selected |= value >= range->first && value <= range->last;
    if (!selected) return Selection::not_selected;
    current = &multiplexer;
  }
  return Selection::selected;
}

DecodeResult Message::decode(const Frame& frame, std::span<double> values,
                             std::span<SignalState> states) const noexcept {
  const std::size_t count = codecs_.size();
  if (values.size() < count || states.size() < count) return {DecodeStatus::storage_too_small, this, 0};
  if (frame.remote) return {DecodeStatus::remote_frame, this, 0};
  const std::uint8_t* data = frame.data.data();
  const std::uint32_t length = std::min<std::uint32_t>(frame.length, Frame::max_fd_length);
  std::uint32_t valid = 0;
  bool missing = false;
  const detail::FieldCodec* codecs = codecs_.data();
  if (!multiplexed_) {
    for (std::size_t i = 0; i < count; ++i) {
      const detail::FieldCodec& codec = codecs[i];
      if (codec.layout.required_length() > length) [[unlikely]] {
        states[i] = SignalState::missing;
        missing = true;
        continue;
      }
      values[i] = detail::decode_field(codec, data);
      states[i] = SignalState::valid;
      ++valid;
    }
  } else {
    for (std::size_t i = 0; i < count; ++i) {
      const detail::FieldCodec& codec = codecs[i];
      if (codec.layout.required_length() > length) {
        states[i] = SignalState::missing;
        missing = true;
        continue;
      }
      if (codec.multiplexer >= 0) {
        const Selection selected = selection(codec, data, length);
        if (selected != Selection::selected) {
          states[i] = selected == Selection::unknown ? SignalState::missing : SignalState::inactive;
          missing |= selected == Selection::unknown;
          continue;
        }
      }
      values[i] = detail::decode_field(codec, data);
      states[i] = SignalState::valid;
      ++valid;
    }
  }
  const bool short_frame = missing || length < length_;
  return {short_frame ? DecodeStatus::short_frame : DecodeStatus::ok, this, valid};
}

namespace {

struct AllValues {
  std::span<const double> values;
  bool has(std::size_t) const noexcept { return true; }
  double get(std::size_t i) const noexcept { return values[i]; }
  static constexpr bool reject_inactive = false;
};

struct OptionalValues {
  std::span<const std::optional<double>> values;
  bool has(std::size_t i) const noexcept { return i < values.size() && values[i].has_value(); }
  double get(std::size_t i) const noexcept { return *values[i]; }
  static constexpr bool reject_inactive = true;
};

}  // namespace

template <class ValueSource>
EncodeResult Message::encode_with(const ValueSource& source, Frame& frame,
                                  const EncodeOptions& options) const noexcept {
  frame = empty_frame(options.fill_byte);
  std::uint8_t* data = frame.data.data();
  const std::uint32_t length = frame.length;
  for (const std::uint32_t i : encode_order_) {
    const detail::FieldCodec& codec = codecs_[i];
    const bool raw_given = i < options.raw_values.size() && options.raw_values[i].has_value();
    const bool given = raw_given || source.has(i);
    if (codec.layout.required_length() > length) {
      if (given && ValueSource::reject_inactive) return {EncodeStatus::signal_not_in_frame, i};
      continue;  // reported when the database was loaded
    }
    if (codec.multiplexer >= 0 && selection(codec, data, length) != Selection::selected) {
      if (given && ValueSource::reject_inactive) return {EncodeStatus::inactive_signal, i};
      continue;
    }
    std::uint64_t raw = limits_[i].start_raw;
    if (raw_given) {
      raw = *options.raw_values[i];
    } else if (given) {
      const EncodeStatus status = detail::physical_to_raw(codec, limits_[i], source.get(i), raw, options.check_range);
      if (status != EncodeStatus::ok) return {status, i};
    }
    codec.layout.insert(data, raw);
  }
  return {EncodeStatus::ok, 0};
}

EncodeResult Message::encode(std::span<const double> values, Frame& frame,
                             const EncodeOptions& options) const noexcept {
  if (values.size() < signals_.size()) return {EncodeStatus::too_few_values, static_cast<std::uint32_t>(values.size())};
  return encode_with(AllValues{values}, frame, options);
}

EncodeResult Message::encode(std::span<const std::optional<double>> values, Frame& frame,
                             const EncodeOptions& options) const noexcept {
  return encode_with(OptionalValues{values}, frame, options);
}

}  // namespace hilemu::dbc
