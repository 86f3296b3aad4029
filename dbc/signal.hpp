#pragma once
// One signal of a message (SG_), with everything the DBC says about it, and the codec for one value:
// raw bits <-> physical value (physical = raw * factor + offset). Message decodes and encodes whole
// frames with the same code; use Signal directly to read or patch a single value (e.g. a CRC).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dbc/attribute.hpp"
#include "dbc/bit_layout.hpp"
#include "dbc/codec.hpp"
#include "dbc/field_codec.hpp"
#include "can/frame.hpp"
#include "dbc/value_table.hpp"

namespace hilemu::dbc {

namespace detail {
class BuildContext;
}

// Raw values of the multiplexer that select a multiplexed signal: [first, last], inclusive.
struct MultiplexRange {
  std::uint64_t first = 0;
  std::uint64_t last = 0;
};

class Signal {
 public:
  // The name: the long name of SystemSignalLongSymbol when it has one, else the SG_ name.
  const std::string& name() const noexcept { return name_; }
  // The name as written after SG_ (differs from name() only for a long name); lookups accept it too.
  const std::string& short_name() const noexcept { return short_name_; }
  std::uint32_t start_bit() const noexcept { return start_bit_; }  // as written in the DBC
  std::uint32_t length() const noexcept { return length_; }        // bits
  ByteOrder byte_order() const noexcept { return byte_order_; }
  bool is_signed() const noexcept { return is_signed_; }
  ValueType value_type() const noexcept { return value_type_; }
  double factor() const noexcept { return factor_; }
  double offset() const noexcept { return offset_; }
  double minimum() const noexcept { return minimum_; }
  double maximum() const noexcept { return maximum_; }
  // True when [minimum, maximum] constrains values (DBC writes [0|0] for "no range").
  bool has_range() const noexcept { return minimum_ != maximum_ || minimum_ != 0.0; }
  const std::string& unit() const noexcept { return unit_; }  // bytes as in the file (see text_encoding.hpp)
  const std::vector<std::string>& receivers() const noexcept { return receivers_; }
  const std::string& comment() const noexcept { return comment_; }
  const ValueDescriptions& value_descriptions() const noexcept { return value_descriptions_; }
  // Explicit BA_ values; Database::attribute() also resolves BA_DEF_DEF_ defaults.
  const std::vector<Attribute>& attributes() const noexcept { return attributes_; }
  SourceLocation location() const noexcept { return location_; }

  // GenSigStartValue as a physical value (it is a raw value in the file), including the
  // BA_DEF_DEF_ default; nullopt when the database defines neither.
  std::optional<double> start_value() const noexcept;
  // The raw bits the encoder writes for this signal when the caller gives no value:
  // GenSigStartValue (raw) when present and representable, else 0.
  std::uint64_t start_raw() const noexcept { return limits_.start_raw; }

  // Multiplexing. A multiplexer (switch) is `M` (or `mNM` for extended multiplexing); a multiplexed
  // signal is present only when its multiplexer is present and holds one of multiplexer_values().
  bool is_multiplexer() const noexcept { return is_multiplexer_; }
  bool is_multiplexed() const noexcept { return multiplexer_index_ >= 0; }
  // Index (in Message::signals()) of the multiplexer of this signal.
  std::optional<std::uint32_t> multiplexer_index() const noexcept {
    if (multiplexer_index_ < 0) return std::nullopt;
    return static_cast<std::uint32_t>(multiplexer_index_);
  }
  std::span<const MultiplexRange> multiplexer_values() const noexcept { return multiplexer_values_; }
  bool selected_by(std::uint64_t multiplexer_raw) const noexcept;

  const BitLayout& layout() const noexcept { return codec_.layout; }
  // Bytes a payload needs to hold this signal (BitLayout::unusable if no payload can).
  std::uint32_t required_length() const noexcept { return codec_.layout.required_length(); }
  bool fits_in(std::size_t payload_length) const noexcept { return codec_.layout.required_length() <= payload_length; }

  // --- codec -------------------------------------------------------------------------------------
  // Precondition for the frame readers: fits_in(frame.length).
  std::uint64_t extract_raw(const Frame& frame) const noexcept { return codec_.layout.extract(frame.data.data()); }
  // The raw field as an integer: sign-extended when signed, else zero-extended (wraps above INT64_MAX).
  std::int64_t raw_to_integer(std::uint64_t raw) const noexcept {
    return is_signed_ ? codec_.layout.sign_extend(raw) : static_cast<std::int64_t>(raw);
  }
  double raw_to_physical(std::uint64_t raw) const noexcept { return detail::raw_to_physical(codec_, raw); }
  double decode(const Frame& frame) const noexcept { return raw_to_physical(extract_raw(frame)); }

  // Physical value -> raw bits (round to nearest). Fails for non-finite input to integer signals,
  // values outside [minimum, maximum] (when check_range), and raw values the bits cannot hold.
  // The range check allows a relative slack of 1e-9 for values that went through decimal text.
  EncodeStatus physical_to_raw(double physical, std::uint64_t& raw, bool check_range = true) const noexcept {
    return detail::physical_to_raw(codec_, limits_, physical, raw, check_range);
  }
  // Writes the low length() bits of `raw` into the frame. Precondition: fits_in(frame.length).
  void insert_raw(std::uint64_t raw, Frame& frame) const noexcept { codec_.layout.insert(frame.data.data(), raw); }
  // physical_to_raw + insert_raw; the frame is unchanged on failure.
  EncodeStatus encode(double physical, Frame& frame, bool check_range = true) const noexcept;

 private:
  friend class detail::BuildContext;

  std::string name_;
  std::string short_name_;
  std::uint32_t start_bit_ = 0;
  std::uint32_t length_ = 0;
  ByteOrder byte_order_ = ByteOrder::little_endian;
  bool is_signed_ = false;
  bool is_multiplexer_ = false;
  bool has_start_value_ = false;
  ValueType value_type_ = ValueType::integer;
  double factor_ = 1.0;
  double offset_ = 0.0;
  double minimum_ = 0.0;
  double maximum_ = 0.0;
  std::string unit_;
  std::vector<std::string> receivers_;
  std::string comment_;
  ValueDescriptions value_descriptions_;
  std::vector<Attribute> attributes_;
  SourceLocation location_;
  std::int32_t multiplexer_index_ = -1;
  std::vector<MultiplexRange> multiplexer_values_;
  detail::FieldCodec codec_;
  detail::FieldLimits limits_;
};

}  // namespace hilemu::dbc
