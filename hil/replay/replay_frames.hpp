#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "can/timed_frame.hpp"

namespace hilemu::hil {

// The frames of a ReplayInput, held compactly: a replay holds every input frame before its first tick,
// and a TimedFrame is 112 bytes (room for a 64-byte CAN FD payload and the live timestamps). Stored:
// everything but the two live-only clocks (monotonic_time and hardware_time, which must be zero, as
// they are for a frame read from a log) in 32 bytes, and the used payload bytes: 40 bytes a classic
// frame. A frame comes back as it went in.
class ReplayFrames {
 public:
  void push_back(const can::TimedFrame& frame);  // std::invalid_argument for a live-only clock set
  std::size_t size() const noexcept { return records_.size(); }
  bool empty() const noexcept { return records_.empty(); }
  can::TimedFrame operator[](std::size_t index) const;
  // Frames first .. first + count - 1 appended to `out`.
  void append_to(std::vector<can::TimedFrame>& out, std::size_t first, std::size_t count) const;

 private:
  struct Record {
    std::int64_t time_ns = 0;
    std::uint64_t payload_offset = 0;  // into payload_
    std::uint32_t id = 0;
    can::Channel channel = 0;
    std::uint8_t length = 0;
    std::uint8_t flags = 0;  // Frame and TimedFrame bits (replay_input.cpp)
    std::uint8_t timestamp_source = 0;
    std::uint8_t origin = 0;
    std::uint8_t direction = 0;
  };
  std::vector<Record> records_;
  std::vector<std::uint8_t> payload_;  // the used payload bytes of every frame, in order
};

}  // namespace hilemu::hil
