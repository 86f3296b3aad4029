#pragma once
// One message (BO_): identity, payload length, senders, signals, and the frame codec. The codec works
// on caller-owned storage and never allocates: size the value/state arrays once at setup from
// signals().size() (or Database::max_signal_count()) and reuse them for every frame.

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dbc/attribute.hpp"
#include "dbc/codec.hpp"
#include "can/frame.hpp"
#include "dbc/signal.hpp"

namespace hilemu::dbc {

namespace detail {
class BuildContext;

}  // namespace detail

// SIG_GROUP_
struct SignalGroup {
  std::string name;
  std::uint32_t repetitions = 1;
  std::vector<std::string> signal_names;
  SourceLocation location;
};

class Message {
 public:
  // The name: the long name of CANdb++'s SystemMessageLongSymbol attribute when it has one (BO_
  // holds at most 32 characters), else the BO_ name.
  const std::string& name() const noexcept { return name_; }
  // The name as written after BO_ (differs from name() only for a long name); lookups accept it too.
  const std::string& short_name() const noexcept { return short_name_; }
  // The identifier on the bus, without flag bits (11 or 29 bits).
  std::uint32_t id() const noexcept { return id_; }
  bool is_extended() const noexcept { return extended_; }
  // The id as written after BO_ (bit 31 marks extended ids).
  std::uint32_t dbc_id() const noexcept { return dbc_id_; }
  // False for ids no CAN frame can carry (e.g. Vector's VECTOR__INDEPENDENT_SIG_MSG pseudo message);
  // such messages are not found by id and cannot be encoded into frames.
  bool has_frame_id() const noexcept { return has_frame_id_; }
  // Payload length in bytes as declared (the DBC "DLC" field holds bytes, also for CAN FD).
  std::uint32_t length() const noexcept { return length_; }
  // CAN FD: VFrameFormat says so, or the payload is longer than 8 bytes.
  bool is_fd() const noexcept { return fd_; }
  // CAN FD bit rate switch (attribute CANFD_BRS = 1).
  bool bitrate_switch() const noexcept { return bitrate_switch_; }
  // The BO_ sender, then any further senders from BO_TX_BU_ (duplicates removed).
  const std::vector<std::string>& senders() const noexcept { return senders_; }
  const std::string& comment() const noexcept { return comment_; }
  std::span<const Signal> signals() const noexcept { return signals_; }
  const std::vector<SignalGroup>& signal_groups() const noexcept { return signal_groups_; }
  // Explicit BA_ values; Database::attribute() also resolves BA_DEF_DEF_ defaults.
  const std::vector<Attribute>& attributes() const noexcept { return attributes_; }
  SourceLocation location() const noexcept { return location_; }
  bool is_multiplexed() const noexcept { return multiplexed_; }

  // GenMsgCycleTime (explicit or default); nullopt when absent or 0.
  std::optional<std::chrono::milliseconds> cycle_time() const noexcept;
  // GenMsgSendType label ("Cyclic", "Event", ...; explicit or default); empty when absent.
  const std::string& send_type() const noexcept { return send_type_; }

  // By-name lookup, for setup code (linear in the number of signals): name(), else short_name().
  const Signal* find_signal(std::string_view name) const noexcept;
  std::optional<std::uint32_t> signal_index(std::string_view name) const noexcept;

  // A frame with this message's id, flags and length (CAN FD: the next length a DLC gives, 12 for a
  // 10-byte message) and all payload bytes set to `fill_byte`.
  Frame empty_frame(std::uint8_t fill_byte = 0x00) const noexcept;

  // Decodes every signal: values[i] and states[i] belong to signals()[i]. Both spans need at least
  // signals().size() elements; entries of signals that are not `valid` are left unchanged.
  DecodeResult decode(const Frame& frame, std::span<double> values, std::span<SignalState> states) const noexcept;

  // Encodes one frame from physical values, one per signal (values[i] for signals()[i]). Values of
  // signals that the chosen multiplexer values do not select are ignored. On failure `frame` holds
  // a partial payload and the result names the signal.
  EncodeResult encode(std::span<const double> values, Frame& frame, const EncodeOptions& options = {}) const noexcept;
  // As above, but signals without a value take their start value (Signal::start_raw(), not range
  // checked); a value for a signal the multiplexer does not select is an error (inactive_signal).
  EncodeResult encode(std::span<const std::optional<double>> values, Frame& frame,
                      const EncodeOptions& options = {}) const noexcept;

 private:
  friend class detail::BuildContext;

  enum class Selection : std::uint8_t { selected, not_selected, unknown };
  // Whether the multiplexers above a signal select it in this payload (unknown: a multiplexer is
  // beyond the payload's end).
  Selection selection(const detail::FieldCodec& codec, const std::uint8_t* data, std::uint32_t length) const noexcept;
  template <class ValueSource>
  EncodeResult encode_with(const ValueSource& source, Frame& frame, const EncodeOptions& options) const noexcept;

  std::string name_;
  std::string short_name_;
  std::uint32_t id_ = 0;
  std::uint32_t dbc_id_ = 0;
  bool extended_ = false;
  bool has_frame_id_ = true;
  bool fd_ = false;
  bool bitrate_switch_ = false;
  bool multiplexed_ = false;
  std::uint32_t length_ = 0;
  std::vector<std::string> senders_;
  std::string comment_;
  std::vector<Signal> signals_;
  std::vector<SignalGroup> signal_groups_;
  std::vector<Attribute> attributes_;
  SourceLocation location_;
  std::uint32_t cycle_time_ms_ = 0;
  std::string send_type_;

  std::vector<detail::FieldCodec> codecs_;  // copies of the signals' plans, contiguous for the frame loop
  std::vector<detail::FieldLimits> limits_;
  std::vector<MultiplexRange> multiplex_ranges_;
  std::vector<std::uint32_t> encode_order_;  // multiplexers before the signals they select
};

}  // namespace hilemu::dbc
