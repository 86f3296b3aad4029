// libFuzzer target: any bytes as CAN frames for fixed databases (the shipped vehicle database and
// one with multiplexing, CAN FD, IEEE floats, 64-bit and nine-byte signals). Decoding must never
// crash or read out of bounds, and encoding the decoded physical values must give back the same raw
// bits (integer raw values up to 2^52 survive the trip through a double exactly; larger ones are
// written with insert_raw, as an application must do).
//
// Input: per frame, a selector byte (message, or a raw id), a flags byte, a length byte, payload.

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "dbc/parser.hpp"

using namespace hilemu;
using namespace hilemu::dbc;

namespace {

constexpr std::string_view extra_database = R"DBC(
BO_ 2147484000 Mux: 8 A
 SG_ Page M : 0|4@1+ (1,0) [0|0] "" B
 SG_ P0 m0 : 8|16@1- (0.5,-3) [0|0] "" B
 SG_ P1 m1 : 8|12@0+ (1,0) [0|0] "" B
 SG_ Sub m2M : 8|8@1+ (1,0) [0|0] "" B
 SG_ Deep m3 : 16|40@0- (0.001,0) [0|0] "" B
 SG_ Tail : 63|4@0+ (1,0) [0|0] "" B
SG_MUL_VAL_ 2147484000 Deep Sub 3-5, 9-9;
BO_ 700 Fd: 64 A
 SG_ Nine : 3|64@1+ (1,0) [0|0] "" B
 SG_ NineBig : 100|64@0- (1,0) [0|0] "" B
 SG_ Float : 200|32@1- (1,0) [0|0] "" B
 SG_ Double : 264|64@1- (1,0) [0|0] "" B
 SG_ Last : 511|1@0+ (1,0) [0|0] "" B
SIG_VALTYPE_ 700 Float : 1;
SIG_VALTYPE_ 700 Double : 2;
)DBC";

struct Databases {
  std::vector<Database> all;
  std::size_t max_signals = 0;
};

const Databases& databases() {
  static const Databases loaded = [] {
    Databases result;
    LoadResult vehicle = load_file(std::filesystem::path(HILEMU_SOURCE_DIR) / "dbc" / "hilemu_vehicle.dbc");
    LoadResult extra = parse(extra_database, "extra.dbc");
    if (!vehicle.ok() || !extra.ok()) __builtin_trap();
    result.all.push_back(std::move(*vehicle.database));
    result.all.push_back(std::move(*extra.database));
    for (const Database& database : result.all)
      result.max_signals = std::max<std::size_t>(result.max_signals, database.max_signal_count());
    return result;
  }();
  return loaded;
}

bool same_raw(const Signal& signal, std::uint64_t a, std::uint64_t b) {
  if (a == b) return true;
  if (signal.value_type() == ValueType::ieee_float) {
    return std::isnan(std::bit_cast<float>(static_cast<std::uint32_t>(a))) &&
           std::isnan(std::bit_cast<float>(static_cast<std::uint32_t>(b)));
  }
  if (signal.value_type() == ValueType::ieee_double) {
    return std::isnan(std::bit_cast<double>(a)) && std::isnan(std::bit_cast<double>(b));
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Databases& all = databases();
  std::vector<double> values(all.max_signals), again(all.max_signals);
  std::vector<SignalState> states(all.max_signals), again_states(all.max_signals);
  std::size_t at = 0;
  while (at + 3 <= size) {
    const std::uint8_t selector = data[at];
    const std::uint8_t flags = data[at + 1];
    const std::uint8_t length = static_cast<std::uint8_t>(data[at + 2] % (Frame::max_fd_length + 1));
    at += 3;
    const Database& database = all.all[selector >> 7];
    Frame frame;
    if ((selector & 0x40) && at + 4 <= size) {
      std::uint32_t id = 0;
      std::memcpy(&id, data + at, sizeof id);
      at += 4;
      frame.id = id & 0x1FFFFFFF;
      frame.extended = flags & 1;
    } else if (!database.messages().empty()) {
      const Message& message = database.messages()[(selector & 0x3F) % database.messages().size()];
      frame.id = message.id();
      frame.extended = message.is_extended();
    }
    frame.fd = flags & 2;
    frame.remote = flags & 4;
    frame.length = length;
    const std::size_t available = std::min<std::size_t>(length, size - at);
    std::memcpy(frame.data.data(), data + at, available);
    at += available;

    const DecodeResult result = database.decode(frame, values, states);
    if (result.message == nullptr || result.status != DecodeStatus::ok) continue;
    // Encode what was decoded (range check off: random payloads leave the DBC ranges) and compare.
    const Message& message = *result.message;
    std::vector<std::optional<double>> given(message.signals().size());
    for (std::size_t i = 0; i < message.signals().size(); ++i) {
      const Signal& signal = message.signals()[i];
      if (states[i] != SignalState::valid) continue;
      const std::int64_t raw = signal.raw_to_integer(signal.extract_raw(frame));
      const bool exact = signal.value_type() != ValueType::integer ||
                         (signal.is_signed() ? (raw >= -(std::int64_t{1} << 52) && raw <= (std::int64_t{1} << 52))
                                             : static_cast<std::uint64_t>(raw) <= (std::uint64_t{1} << 52));
      if (exact) given[i] = values[i];
    }
    EncodeOptions options;
    options.check_range = false;
    Frame encoded;
    if (!message.encode(given, encoded, options)) __builtin_trap();
    for (std::size_t i = 0; i < message.signals().size(); ++i) {
      if (states[i] == SignalState::valid && !given[i])
        message.signals()[i].insert_raw(message.signals()[i].extract_raw(frame), encoded);
    }
    encoded.length = frame.length;
    if (message.decode(encoded, again, again_states).status != DecodeStatus::ok) __builtin_trap();
    for (std::size_t i = 0; i < message.signals().size(); ++i) {
      if (states[i] != again_states[i]) __builtin_trap();
      const Signal& signal = message.signals()[i];
      if (states[i] == SignalState::valid &&
          !same_raw(signal, signal.extract_raw(frame), signal.extract_raw(encoded))) {
        __builtin_trap();
      }
    }
  }
  return 0;
}
