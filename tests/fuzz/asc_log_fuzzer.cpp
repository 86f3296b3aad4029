// libFuzzer target: any bytes as a Vector ASC log (can/asc_log.hpp), read strict and lenient, each
// frame written back as ASC and read again (frame_log_round_trip.hpp).

#include <cstddef>
#include <cstdint>
#include <string>

#include "can/asc_log.hpp"
#include "tests/fuzz/frame_log_round_trip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hilemu::fuzz::read_all(bytes, "asc", false);
  hilemu::fuzz::read_all(bytes, "asc", true);
  hilemu::fuzz::read_and_write_back(hilemu::can::asc_frame_log_format(), bytes);
  return 0;
}
