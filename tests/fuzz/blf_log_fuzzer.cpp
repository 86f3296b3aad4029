// libFuzzer target: any bytes as a Vector BLF log (can/blf_log.hpp), read strict and lenient, each
// frame written back as BLF and read again (frame_log_round_trip.hpp).
//
// Raw bytes rarely get past the zlib containers, so the first byte chooses how the rest is used:
// bit 0 clear, a BLF file as it is; bit 0 set, the inflated objects of a file this target wraps
// around them (a 144-byte header, then two LOG_CONTAINERs split where bits 2..7 say, so that objects
// run on from one into the next), zlib-compressed when bit 1 is set, stored (method 0) otherwise.
// The objects' own layouts are then what the fuzzer mutates.

#include <zlib.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "can/blf_log.hpp"
#include "tests/fuzz/frame_log_round_trip.hpp"

namespace {

void put(std::string& out, std::uint64_t value, int bytes) {
  for (int index = 0; index < bytes; ++index) out.push_back(static_cast<char>(value >> (8 * index)));
}

void add_container(std::string& file, std::string_view objects, bool compress) {
  std::string data(objects);
  if (compress) {
    uLongf size = compressBound(static_cast<uLong>(objects.size()));
    data.resize(size);
    if (compress2(reinterpret_cast<Bytef*>(data.data()), &size, reinterpret_cast<const Bytef*>(objects.data()),
                  static_cast<uLong>(objects.size()), Z_BEST_SPEED) != Z_OK) {
      __builtin_trap();
    }
    data.resize(size);
  }
  const std::size_t object_size = 32 + data.size();
  file += "LOBJ";
  put(file, 16, 2);  // header size
  put(file, 1, 2);   // header version
  put(file, object_size, 4);
  put(file, 10, 4);  // LOG_CONTAINER
  put(file, compress ? 2 : 0, 2);
  file.append(6, '\0');
  put(file, objects.size(), 4);
  put(file, 0, 4);
  file += data;
  file.append(object_size % 4, '\0');
}

std::string wrapped(std::uint8_t mode, std::string_view objects) {
  std::string file = "LOGG";
  put(file, 144, 4);
  file.append(32, '\0');  // application, versions, sizes, object counts
  for (const unsigned field : {2023U, 11U, 2U, 14U, 22U, 13U, 20U, 250U}) put(file, field, 2);  // start date
  file.resize(144, '\0');
  const std::size_t split = objects.size() * (mode >> 2) / 63;
  add_container(file, objects.substr(0, split), (mode & 2) != 0);
  add_container(file, objects.substr(split), (mode & 2) != 0);
  return file;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string bytes = (data[0] & 1) != 0 ? wrapped(data[0], rest) : std::string(rest);
  hilemu::fuzz::read_all(bytes, "blf", false);
  hilemu::fuzz::read_all(bytes, "blf", true);
  hilemu::fuzz::read_and_write_back(hilemu::can::blf_frame_log_format(), bytes);
  return 0;
}
