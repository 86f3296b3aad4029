// libFuzzer target: any bytes as candump/cansend text. Parsing must never crash; a line that parses
// must format back (log style) into a line that parses to the same record.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "can/candump_format.hpp"

using namespace hilemu::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const CandumpParseResult result = parse_candump_line(line);
  (void)parse_cansend_frame(line);
  if (!result) return 0;
  const CandumpRecord& record = *result.record;
  if (record.timestamp_text.find_first_of(" ") != std::string_view::npos) return 0;  // -tA dates do not round-trip
  if (record.interface.find_first_of("()#") != std::string::npos) return 0;
  const std::string formatted = format_log_line(record);
  const CandumpParseResult again = parse_candump_line(formatted);
  if (!again) __builtin_trap();
  if (!(again.record->frame == record.frame) || again.record->timestamp != record.timestamp ||
      again.record->error_frame != record.error_frame || again.record->direction != record.direction) {
    __builtin_trap();
  }
  return 0;
}
