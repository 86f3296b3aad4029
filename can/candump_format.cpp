#include "can/candump_format.hpp"

#include <array>
#include <charconv>
#include <vector>

namespace hilemu::can {

namespace {

constexpr std::uint32_t error_flag = 0x20000000U;  // CAN_ERR_FLAG in can-utils' id field
constexpr std::uint32_t extended_mask = 0x1FFFFFFFU;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

CandumpParseResult failure(std::string message, std::size_t column) {
  CandumpParseResult result;
  result.error = std::move(message);
  result.column = column;
  return result;
}

struct Token {
  std::string_view text;
  std::size_t column = 0;  // 1-based
};

// Splits at whitespace; a parenthesised timestamp stays one token even with a space inside (-tA).
std::vector<Token> tokenize(std::string_view line) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    if (line[i] == '(' && tokens.empty()) {
      while (i < line.size() && line[i] != ')') ++i;
      if (i < line.size()) ++i;
    } else if (line[i] == '\'') {
      // candump -a: the ASCII rendering runs to the closing quote (it may contain spaces).
      ++i;
      while (i < line.size() && line[i] != '\'') ++i;
      if (i < line.size()) ++i;
    } else {
      while (i < line.size() && !is_space(line[i])) ++i;
    }
    tokens.push_back({line.substr(start, i - start), start + 1});
  }
  return tokens;
}

// Identifier of 3 hex digits (11-bit) or 8 (29-bit, or an error frame).
std::optional<std::string> parse_id(std::string_view text, Frame& frame, bool& error_frame) {
  if (text.size() != 3 && text.size() != 8) {
    return "expected a CAN id (3 hex digits for 11 bits, 8 for 29 bits), found '" + std::string(text) + "'";
  }
  std::uint32_t value = 0;
  for (const char c : text) {
    const int digit = hex_value(c);
    if (digit < 0) return "expected a CAN id in hex digits, found '" + std::string(text) + "'";
    value = value * 16 + static_cast<std::uint32_t>(digit);
  }
  if (text.size() == 3) {
    if (value > 0x7FF) return "11-bit CAN id " + std::string(text) + " is above 7FF";
    frame.id = value;
    frame.extended = false;
    return std::nullopt;
  }
  frame.extended = true;
  if (value > (error_flag | extended_mask)) {
    return "CAN id " + std::string(text) +
           " has bits above 29 set (only 20000000, CAN_ERR_FLAG, may be: an error frame)";
  }
  if (value & error_flag) {
    error_frame = true;
    frame.id = value & extended_mask;
    return std::nullopt;
  }
  if (value > extended_mask) {
    return "29-bit CAN id " + std::string(text) + " is above 1FFFFFFF";
  }
  frame.id = value;
  return std::nullopt;
}

// "1700000000.123456" (also "000.000123" from candump -td): integer seconds and microseconds.
std::optional<CandumpTimestamp> parse_numeric_timestamp(std::string_view text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos || dot == 0) return std::nullopt;
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction = text.substr(dot + 1);
  if (fraction.empty() || fraction.size() > 6) return std::nullopt;
  CandumpTimestamp timestamp;
  for (const char c : whole) {
    if (c < '0' || c > '9') return std::nullopt;
  }
  const auto [end, error] = std::from_chars(whole.data(), whole.data() + whole.size(), timestamp.seconds);
  if (error != std::errc{} || end != whole.data() + whole.size()) return std::nullopt;
  std::uint32_t micro = 0;
  for (const char c : fraction) {
    if (c < '0' || c > '9') return std::nullopt;
    micro = micro * 10 + static_cast<std::uint32_t>(c - '0');
  }
  for (std::size_t i = fraction.size(); i < 6; ++i) micro *= 10;
  timestamp.microseconds = micro;
  return timestamp;
}

std::string hex_byte(std::uint8_t byte) {
  static constexpr char digits[] = "0123456789ABCDEF";
  return {digits[byte >> 4], digits[byte & 0xF]};
}

std::string format_id(const Frame& frame, bool error_frame) {
  static constexpr char digits[] = "0123456789ABCDEF";
  std::string text;
  if (frame.extended || error_frame) {
    const std::uint32_t value = frame.id | (error_frame ? error_flag : 0U);
    for (int shift = 28; shift >= 0; shift -= 4) text.push_back(digits[(value >> shift) & 0xF]);
  } else {
    for (int shift = 8; shift >= 0; shift -= 4) text.push_back(digits[(frame.id >> shift) & 0xF]);
  }
  return text;
}

// The listing style after the interface: [RX|TX B|- E|-] ID [LEN] DATA... ['ascii'] [ERRORFRAME]
CandumpParseResult parse_listing(const std::vector<Token>& tokens, std::size_t first, CandumpRecord record) {
  record.style = CandumpStyle::listing;
  std::size_t i = first;
  const auto at = [&](std::size_t index) { return index < tokens.size() ? tokens[index].text : std::string_view{}; };
  if (at(i) == "RX" || at(i) == "TX") {
    record.direction = at(i) == "RX" ? CandumpDirection::receive : CandumpDirection::transmit;
    if (i + 2 >= tokens.size()) return failure("incomplete -x fields after " + std::string(at(i)), tokens[i].column);
    const std::string_view brs = at(i + 1);
    const std::string_view esi = at(i + 2);
    if ((brs != "B" && brs != "-") || (esi != "E" && esi != "-")) {
      return failure("expected 'B' or '-' and 'E' or '-' after " + std::string(at(i)), tokens[i + 1].column);
    }
    record.frame.bitrate_switch = brs == "B";
    record.error_state_indicator = esi == "E";
    i += 3;
  }
  if (i >= tokens.size()) return failure("missing CAN id", tokens.back().column + tokens.back().text.size());
  if (auto error = parse_id(at(i), record.frame, record.error_frame)) return failure(*error, tokens[i].column);
  ++i;
  const std::string_view length_text = at(i);
  if (length_text.size() < 3 || length_text.front() != '[' || length_text.back() != ']') {
    return failure("expected the length in brackets ([4] or [12]) after the id",
                   i < tokens.size() ? tokens[i].column : tokens.back().column);
  }
  const std::string_view digits = length_text.substr(1, length_text.size() - 2);
  unsigned length = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), length);
  if (error != std::errc{} || end != digits.data() + digits.size() || length > Frame::max_fd_length) {
    return failure("length " + std::string(length_text) + " is not 0..64", tokens[i].column);
  }
  // candump prints CAN FD lengths with two digits ([08], [12]) and classic ones with one.
  record.frame.fd = digits.size() == 2;
  if (!record.frame.fd && length > Frame::max_classic_length) {
    return failure("classic CAN length " + std::string(length_text) + " is above 8", tokens[i].column);
  }
  if (record.frame.fd && !is_valid_fd_length(length)) {
    return failure("CAN FD length " + std::string(length_text) + " is not a CAN FD payload length", tokens[i].column);
  }
  if (!record.frame.fd && (record.frame.bitrate_switch || record.error_state_indicator)) {
    return failure("BRS/ESI flags on a classic CAN frame", tokens[first].column);
  }
  record.frame.length = static_cast<std::uint8_t>(length);
  const std::size_t length_index = i;
  ++i;
  // candump -8: the raw DLC of a classic 8-byte frame, `{9}` .. `{F}`.
  const std::string_view raw_dlc = at(i);
  if (raw_dlc.size() == 3 && raw_dlc.front() == '{' && raw_dlc.back() == '}') {
    const int dlc = hex_value(raw_dlc[1]);
    if (record.frame.fd || length != 8 || dlc < 9) {
      return failure("raw DLC " + std::string(raw_dlc) + " needs a classic 8-byte frame and 9..F", tokens[i].column);
    }
    record.classic_dlc = static_cast<std::uint8_t>(dlc);
    ++i;
  }
  if (at(i) == "remote" && at(i + 1) == "request") {
    record.frame.remote = true;
    i += 2;
  } else {
    for (unsigned byte = 0; byte < length; ++byte, ++i) {
      const std::string_view text = at(i);
      if (text.size() != 2 || hex_value(text[0]) < 0 || hex_value(text[1]) < 0) {
        return failure("expected " + std::to_string(length) + " data bytes after " + std::string(length_text) +
                           ", byte " + std::to_string(byte + 1) + " is " +
                           (text.empty() ? "missing" : "'" + std::string(text) + "'"),
                       i < tokens.size() ? tokens[i].column : tokens.back().column + tokens.back().text.size());
      }
      record.frame.data[byte] = static_cast<std::uint8_t>(hex_value(text[0]) * 16 + hex_value(text[1]));
    }
  }
  while (i < tokens.size()) {
    const std::string_view text = at(i);
    if (text.front() == '\'' || text == "ERRORFRAME") {
      ++i;
      continue;
    }
    return failure("unexpected '" + std::string(text) + "' after the data", tokens[i].column);
  }
  if (record.frame.remote && record.frame.fd)
    return failure("remote request on a CAN FD frame", tokens[length_index].column);
  if (record.error_frame && (record.frame.fd || record.frame.remote)) {
    return failure("an error frame (id with CAN_ERR_FLAG) is a classic data frame", tokens[length_index].column);
  }
  CandumpParseResult result;
  result.record = std::move(record);
  return result;
}

}  // namespace

CandumpParseResult parse_cansend_frame(std::string_view text) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) return failure("expected ID#DATA (cansend syntax)", 1);
  CandumpRecord record;
  Frame& frame = record.frame;
  if (auto error = parse_id(text.substr(0, hash), frame, record.error_frame)) return failure(*error, 1);
  std::size_t i = hash + 1;
  std::size_t limit = Frame::max_classic_length;
  if (i < text.size() && text[i] == '#') {
    frame.fd = true;
    limit = Frame::max_fd_length;
    ++i;
    if (i >= text.size() || hex_value(text[i]) < 0)
      return failure("expected the CAN FD flags nibble after '##'", i + 1);
    const int flags = hex_value(text[i]);
    frame.bitrate_switch = (flags & 0x1) != 0;
    record.error_state_indicator = (flags & 0x2) != 0;
    ++i;
  } else if (i < text.size() && (text[i] == 'R' || text[i] == 'r')) {
    frame.remote = true;
    ++i;
    if (i < text.size() && text[i] != '_') {
      const int length = hex_value(text[i]);
      if (length < 0 || length > 15) return failure("remote frame length must be one hex digit", i + 1);
      if (length > 8) {
        frame.length = 8;
        record.classic_dlc = static_cast<std::uint8_t>(length);
      } else {
        frame.length = static_cast<std::uint8_t>(length);
      }
      ++i;
    }
  }
  if (!frame.remote) {
    std::size_t count = 0;
    while (i < text.size() && text[i] != '_') {
      if (text[i] == '.') {
        ++i;
        continue;
      }
      if (i + 1 >= text.size() || hex_value(text[i]) < 0 || hex_value(text[i + 1]) < 0) {
        return failure("data must be pairs of hex digits", i + 1);
      }
      if (count == limit) {
        return failure(std::string("more than ") + std::to_string(limit) + " data bytes for a " +
                           (frame.fd ? "CAN FD" : "classic CAN") + " frame",
                       i + 1);
      }
      frame.data[count++] = static_cast<std::uint8_t>(hex_value(text[i]) * 16 + hex_value(text[i + 1]));
      i += 2;
    }
    frame.length = static_cast<std::uint8_t>(count);
    if (frame.fd && !is_valid_fd_length(count)) {
      return failure(std::to_string(count) + " bytes is not a CAN FD payload length (0..8, 12, 16, 20, 24, 32, 48, 64)",
                     hash + 4);  // the first data byte
    }
  }
  if (i < text.size() && text[i] == '_') {
    // len8_dlc: a classic 8-byte frame sent with DLC 9..15.
    if (frame.fd || frame.length != 8 || i + 2 != text.size() || hex_value(text[i + 1]) < 9) {
      return failure("'_<dlc>' needs a classic frame of 8 bytes and one hex digit 9..F", i + 1);
    }
    record.classic_dlc = static_cast<std::uint8_t>(hex_value(text[i + 1]));
    i += 2;
  }
  if (i != text.size()) return failure("unexpected '" + std::string(text.substr(i)) + "' after the frame", i + 1);
  if (record.error_frame && (frame.fd || frame.remote)) {
    return failure("an error frame (id with CAN_ERR_FLAG) is a classic data frame", 1);
  }
  CandumpParseResult result;
  result.record = std::move(record);
  return result;
}

CandumpParseResult parse_candump_line(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  const std::vector<Token> tokens = tokenize(line);
  if (tokens.empty()) return failure("empty line", 1);
  CandumpRecord record;
  std::size_t i = 0;
  if (tokens[0].text.front() == '(') {
    const std::string_view text = tokens[0].text;
    if (text.size() < 2 || text.back() != ')') return failure("timestamp is not closed by ')'", tokens[0].column);
    record.timestamp_text = std::string(text.substr(1, text.size() - 2));
    record.timestamp = parse_numeric_timestamp(record.timestamp_text);
    const bool date_form = record.timestamp_text.size() > 19 && record.timestamp_text[4] == '-' &&
                           record.timestamp_text[10] == ' ';  // candump -tA: (2023-11-14 22:13:20.123456)
    if (!record.timestamp && !date_form) {
      return failure("timestamp '" + record.timestamp_text + "' is not seconds.microseconds (at most 6 decimals)",
                     tokens[0].column);
    }
    ++i;
  }
  if (i >= tokens.size()) return failure("missing interface name after the timestamp", line.size() + 1);
  record.interface = std::string(tokens[i].text);
  ++i;
  if (i >= tokens.size()) return failure("missing frame after the interface name", line.size() + 1);
  if (tokens[i].text.find('#') != std::string_view::npos) {
    // candump -l / -L: (timestamp) interface ID#DATA [R|T]
    CandumpParseResult frame = parse_cansend_frame(tokens[i].text);
    if (!frame) return failure(frame.error, tokens[i].column + frame.column - 1);
    CandumpRecord result_record = std::move(*frame.record);
    result_record.style = CandumpStyle::log;
    result_record.timestamp = record.timestamp;
    result_record.timestamp_text = std::move(record.timestamp_text);
    result_record.interface = std::move(record.interface);
    ++i;
    if (i < tokens.size()) {
      if (tokens[i].text == "R" || tokens[i].text == "T") {
        result_record.direction = tokens[i].text == "R" ? CandumpDirection::receive : CandumpDirection::transmit;
        ++i;
      }
      if (i < tokens.size())
        return failure("unexpected '" + std::string(tokens[i].text) + "' after the frame", tokens[i].column);
    }
    CandumpParseResult result;
    result.record = std::move(result_record);
    return result;
  }
  return parse_listing(tokens, i, std::move(record));
}

std::string format_cansend_frame(const Frame& frame, bool error_state_indicator) {
  std::string text = format_id(frame, false);
  if (frame.fd) {
    const int flags = (frame.bitrate_switch ? 0x1 : 0) | (error_state_indicator ? 0x2 : 0);
    text += "##";
    text.push_back("0123456789ABCDEF"[flags]);
  } else {
    text += '#';
    if (frame.remote) {
      text += 'R';
      if (frame.length != 0) text.push_back(static_cast<char>('0' + frame.length));
      return text;
    }
  }
  const std::size_t length = std::min<std::size_t>(frame.length, Frame::max_fd_length);
  for (std::size_t i = 0; i < length; ++i) text += hex_byte(frame.data[i]);
  return text;
}

std::string format_timestamp(const CandumpTimestamp& timestamp) {
  std::array<char, 8> micro{};
  std::uint32_t value = timestamp.microseconds;
  for (int i = 5; i >= 0; --i) {
    micro[static_cast<std::size_t>(i)] = static_cast<char>('0' + value % 10);
    value /= 10;
  }
  return std::to_string(timestamp.seconds) + "." + std::string(micro.data(), 6);
}

std::string format_log_line(const CandumpRecord& record) {
  std::string text;
  if (record.timestamp || !record.timestamp_text.empty()) {
    text += '(';
    text += record.timestamp ? format_timestamp(*record.timestamp) : record.timestamp_text;
    text += ") ";
  }
  text += record.interface.empty() ? std::string("can0") : record.interface;
  text += ' ';
  if (record.error_frame) {
    text += format_id(record.frame, true) + "#";
    for (std::size_t i = 0; i < record.frame.length && i < Frame::max_classic_length; ++i)
      text += hex_byte(record.frame.data[i]);
  } else if (record.frame.remote && record.classic_dlc != 0) {
    text += format_id(record.frame, false) + "#R";
    text.push_back("0123456789ABCDEF"[record.classic_dlc & 0xF]);
  } else {
    text += format_cansend_frame(record.frame, record.error_state_indicator);
  }
  if (record.classic_dlc != 0 && !record.frame.fd && !record.frame.remote) {
    text += '_';
    text.push_back("0123456789ABCDEF"[record.classic_dlc & 0xF]);
  }
  if (record.direction != CandumpDirection::unknown)
    text += record.direction == CandumpDirection::receive ? " R" : " T";
  return text;
}

}  // namespace hilemu::can
