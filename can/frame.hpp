#pragma once
// One CAN or CAN FD frame as a plain value: what a DBC codec reads and writes and what the SocketCAN
// transport sends and receives. It lives in the dbc layer (which depends on nothing) so that can_io
// and dbc can share it without depending on each other. Receive timestamps are not part of a frame;
// the transport pairs them with it.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>

namespace hilemu {

struct Frame {
  static constexpr std::size_t max_classic_length = 8;
  static constexpr std::size_t max_fd_length = 64;

  std::uint32_t id = 0;         // 11-bit or 29-bit identifier, without any flag bits
  bool extended = false;        // 29-bit identifier (DBC: bit 31 of the id set)
  bool fd = false;              // CAN FD frame (up to 64 payload bytes)
  bool bitrate_switch = false;  // CAN FD BRS flag
  bool remote = false;          // classic remote transmission request
  std::uint8_t length = 0;      // payload bytes in use (0..8 classic, 0..64 FD)
  std::array<std::uint8_t, max_fd_length> data{};

  std::span<const std::uint8_t> payload() const { return {data.data(), length}; }
  std::span<std::uint8_t> payload() { return {data.data(), length}; }

  // Equal when the identity and the used payload bytes are equal; bytes beyond `length` are ignored.
  friend bool operator==(const Frame& a, const Frame& b) {
    return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.bitrate_switch == b.bitrate_switch &&
           a.remote == b.remote && a.length == b.length &&
           std::equal(a.data.begin(), a.data.begin() + a.length, b.data.begin());
  }
};

// The CAN FD payload lengths: a DLC above 8 selects one of these.
constexpr bool is_valid_fd_length(std::size_t length) {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 || length == 32 || length == 48 ||
         length == 64;
}

}  // namespace hilemu
