#pragma once
// A CAN error frame: the report a SocketCAN driver sends up (CAN_ERR_FLAG in the id) when the
// controller sees bus errors, loses arbitration, changes error state or goes bus-off. The layout is
// the kernel's (linux/can/error.h): the error classes in the id, the details in the 8 data bytes.
// Decoding is pure so that it is tested without a kernel; describe() is for logs and events.

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace hilemu::can_io {

// The controller's fault-confinement state as far as the error frame tells it.
enum class ControllerState : std::uint8_t { unknown, error_active, error_warning, error_passive, bus_off };

const char* to_string(ControllerState state);

struct ErrorFrame {
  std::uint32_t classes = 0;           // CAN_ERR_* class bits (the id without flags)
  std::array<std::uint8_t, 8> data{};  // the detail bytes, as the driver sent them

  bool transmit_timeout() const;
  bool lost_arbitration() const;
  bool controller_problem() const;
  bool protocol_violation() const;
  bool transceiver_problem() const;
  bool no_acknowledgement() const;
  bool bus_off() const;
  bool bus_error() const;
  bool restarted() const;
  bool has_error_counters() const;

  std::uint8_t lost_arbitration_bit() const { return data[0]; }  // 0: unspecified
  std::uint8_t transmit_error_counter() const { return data[6]; }
  std::uint8_t receive_error_counter() const { return data[7]; }
  ControllerState state() const;
};

// `identifier` is the kernel can_id (flags may be present; they are masked off); `payload` the data
// bytes (fewer than 8 are zero-padded).
ErrorFrame decode_error_frame(std::uint32_t identifier, std::span<const std::uint8_t> payload);

// One line, e.g. "bus-off; controller: tx error passive; error counters tx 255 rx 0".
std::string describe(const ErrorFrame& error);

}  // namespace hilemu::can_io
