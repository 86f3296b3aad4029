// libFuzzer target: any bytes as a DBC file. The parser must never crash, hang or read out of
// bounds; whatever it accepts must be usable: every message decodes a frame, encodes its start
// values, and every diagnostic and name can be printed.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "dbc/name_suggestion.hpp"
#include "dbc/parser.hpp"
#include "dbc/text_encoding.hpp"

using namespace hilemu;
using namespace hilemu::dbc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  LoadOptions options;
  options.max_errors = 20;
  const LoadResult result = parse(text, "fuzz.dbc", options);
  for (const Diagnostic& diagnostic : result.diagnostics) {
    if (to_utf8(to_string(diagnostic)).empty()) __builtin_trap();
  }
  if (!result.ok()) return 0;
  const Database& database = *result.database;
  std::vector<double> values(database.max_signal_count());
  std::vector<SignalState> states(database.max_signal_count());
  for (const Message& message : database.messages()) {
    Frame frame = message.empty_frame();
    frame.length = static_cast<std::uint8_t>(std::min<std::size_t>(size, Frame::max_fd_length));
    std::copy(data, data + frame.length, frame.data.begin());
    message.decode(frame, values, states);
    if (database.find_message(frame) == nullptr && message.has_frame_id() &&
        database.find_message(message.id(), message.is_extended()) == nullptr) {
      __builtin_trap();  // a message with a frame id must be found by it (possibly as a duplicate)
    }
    Frame encoded;
    const std::vector<std::optional<double>> nothing;
    message.encode(nothing, encoded);
    (void)to_utf8(message.name());
    (void)to_utf8(message.comment());
    for (const Signal& signal : message.signals()) (void)to_utf8(signal.unit());
    (void)suggest_signal_names(message, "x");
  }
  return 0;
}
