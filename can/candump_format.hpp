#pragma once
// The text forms of CAN frames that can-utils reads and writes, so that hilemu interoperates with
// candump, cansend and canplayer:
//   cansend frame      123#DEADBEEF   12345678#11.22   123##1AABB (CAN FD, flags nibble)   123#R4
//   candump -l / -L    (1700000000.123456) vcan0 123#DEADBEEF [R|T]
//   candump (listing)  [(timestamp)]  vcan0  [RX|TX B|- E|-]  123   [4]  DE AD BE EF   ['....']
// Replay depends on this being exact: timestamps stay integers (seconds, microseconds) and never
// pass through a double; the interface and direction fields are kept. An 8-digit id with bit 29 set
// (CAN_ERR_FLAG) is an error frame (error_frame, id = the error classes); higher bits are an error.
// Reading a whole log, line by line in bounded memory: can/candump_log.hpp (the frame-log reader).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "can/frame.hpp"

namespace hilemu::can {

struct CandumpTimestamp {
  std::int64_t seconds = 0;
  std::uint32_t microseconds = 0;  // 0..999999
  friend bool operator==(const CandumpTimestamp&, const CandumpTimestamp&) = default;
  friend auto operator<=>(const CandumpTimestamp&, const CandumpTimestamp&) = default;
};

enum class CandumpDirection : std::uint8_t { unknown, receive, transmit };

enum class CandumpStyle : std::uint8_t {
  log,      // candump -l / -L, canplayer input
  listing,  // candump's default human-readable output
};

struct CandumpRecord {
  CandumpStyle style = CandumpStyle::log;
  std::optional<CandumpTimestamp> timestamp;  // numeric timestamps ((sec.usec), also -td/-tz deltas)
  std::string timestamp_text;                 // the text inside the parentheses, as written; empty if none
  std::string interface;
  CandumpDirection direction = CandumpDirection::unknown;
  Frame frame;
  bool error_state_indicator = false;  // CAN FD ESI flag
  bool error_frame = false;            // CAN_ERR_FLAG set: frame.id holds the error class bits
  std::uint8_t classic_dlc = 0;        // classic frames with 8 bytes and a DLC code 9..15 (`_9`), else 0
};

struct CandumpParseResult {
  std::optional<CandumpRecord> record;  // empty on error
  std::string error;                    // what is wrong
  std::size_t column = 0;               // 1-based byte column where it went wrong
  explicit operator bool() const noexcept { return record.has_value(); }
};

// One line in either candump style (the trailing '\n' / "\r\n" may be present).
CandumpParseResult parse_candump_line(std::string_view line);

// A frame in cansend syntax (the third field of a log line).
CandumpParseResult parse_cansend_frame(std::string_view text);

// `123#DEADBEEF`: 3 hex digits for 11-bit ids, 8 for 29-bit ids, `##<flags>` for CAN FD, `#R<len>`
// for remote frames, upper-case hex as can-utils writes it.
std::string format_cansend_frame(const Frame& frame, bool error_state_indicator = false);
std::string format_timestamp(const CandumpTimestamp& timestamp);  // 1700000000.123456
// `(1700000000.123456) vcan0 123#DEADBEEF` (+ ` R`/` T` when the direction is known).
std::string format_log_line(const CandumpRecord& record);

}  // namespace hilemu::can
