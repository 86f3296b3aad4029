// libFuzzer target: any bytes as a frame log, to the format detection and to every registered reader
// (lenient, so that it reads to the end), each frame written back and read again
// (frame_log_round_trip.hpp). asc_log_fuzzer and blf_log_fuzzer fuzz one reader each.

#include <cstddef>
#include <cstdint>
#include <string>

#include "can/frame_log_formats.hpp"
#include "tests/fuzz/frame_log_round_trip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hilemu::fuzz::read_all(bytes, {}, true);
  for (const hilemu::can::FrameLogFormat* format : hilemu::can::frame_log_formats()) {
    hilemu::fuzz::read_and_write_back(*format, bytes);
  }
  return 0;
}
