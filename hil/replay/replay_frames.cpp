#include "hil/replay/replay_frames.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>

namespace hilemu::hil {

namespace {

enum FrameFlag : std::uint8_t {
  flag_extended = 1,
  flag_fd = 2,
  flag_bitrate_switch = 4,
  flag_remote = 8,
  flag_error_state_indicator = 16,
  flag_error_frame = 32,
};

}  // namespace

void ReplayFrames::push_back(const can::TimedFrame& frame) {
  if (frame.monotonic_time.count() != 0 || frame.hardware_time.count() != 0) {
    throw std::invalid_argument("ReplayFrames: a frame with a live-only clock (monotonic or hardware time)");
  }
  Record record;
  record.time_ns = frame.time.count();
  record.payload_offset = payload_.size();
  record.id = frame.frame.id;
  record.channel = frame.channel;
  record.length = frame.frame.length;
  record.flags = static_cast<std::uint8_t>(
      (frame.frame.extended ? flag_extended : 0) | (frame.frame.fd ? flag_fd : 0) |
      (frame.frame.bitrate_switch ? flag_bitrate_switch : 0) | (frame.frame.remote ? flag_remote : 0) |
      (frame.error_state_indicator ? flag_error_state_indicator : 0) | (frame.error_frame ? flag_error_frame : 0));
  record.timestamp_source = static_cast<std::uint8_t>(frame.timestamp_source);
  record.origin = static_cast<std::uint8_t>(frame.origin);
  record.direction = static_cast<std::uint8_t>(frame.direction);
  const std::span<const std::uint8_t> payload = frame.frame.payload();
  payload_.insert(payload_.end(), payload.begin(), payload.end());
  records_.push_back(record);
}

can::TimedFrame ReplayFrames::operator[](std::size_t index) const {
  const Record& record = records_[index];
  can::TimedFrame frame;
  frame.time = std::chrono::nanoseconds(record.time_ns);
  frame.frame.id = record.id;
  frame.channel = record.channel;
  frame.frame.length = record.length;
  frame.frame.extended = (record.flags & flag_extended) != 0;
  frame.frame.fd = (record.flags & flag_fd) != 0;
  frame.frame.bitrate_switch = (record.flags & flag_bitrate_switch) != 0;
  frame.frame.remote = (record.flags & flag_remote) != 0;
  frame.error_state_indicator = (record.flags & flag_error_state_indicator) != 0;
  frame.error_frame = (record.flags & flag_error_frame) != 0;
  frame.timestamp_source = static_cast<can::TimestampSource>(record.timestamp_source);
  frame.origin = static_cast<can::FrameOrigin>(record.origin);
  frame.direction = static_cast<can::Direction>(record.direction);
  std::copy_n(payload_.begin() + static_cast<std::ptrdiff_t>(record.payload_offset), record.length,
              frame.frame.data.begin());
  return frame;
}

void ReplayFrames::append_to(std::vector<can::TimedFrame>& out, std::size_t first, std::size_t count) const {
  for (std::size_t index = first; index < first + count; ++index) out.push_back((*this)[index]);
}

}  // namespace hilemu::hil
