#include "can/asc_log.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "can/candump_format.hpp"
#include "can/civil_time.hpp"
#include "can/text_line_reader.hpp"
#include "can/vector_channels.hpp"
#include "common/ascii_text.hpp"

namespace hilemu::can {

namespace {

constexpr std::int64_t nanoseconds_per_second = 1'000'000'000;
constexpr std::uint32_t bus_error_class = 0x80;  // CAN_ERR_BUSERROR: what a bare ErrorFrame is
constexpr unsigned max_channel_number = 65535;
constexpr std::string_view hilemu_prefix = "// hilemu: ";

bool is_space(char c) { return c == ' ' || c == '\t'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// The words of a line with their 1-based columns.
class Words {
 public:
  struct Word {
    std::string_view text;
    std::uint64_t column = 0;  // 0: past the end of the line
  };
  explicit Words(std::string_view line) : line_(line) {}
  Word next() {
    while (position_ < line_.size() && is_space(line_[position_])) ++position_;
    const std::size_t start = position_;
    while (position_ < line_.size() && !is_space(line_[position_])) ++position_;
    if (start == position_) return {{}, line_.size() + 1};
    return {line_.substr(start, position_ - start), start + 1};
  }
  Word peek() const {
    Words copy = *this;
    return copy.next();
  }
  std::string_view rest() const {
    std::size_t start = position_;
    while (start < line_.size() && is_space(line_[start])) ++start;
    return line_.substr(start);
  }
  std::uint64_t rest_column() const {
    std::size_t start = position_;
    while (start < line_.size() && is_space(line_[start])) ++start;
    return start + 1;
  }

 private:
  std::string_view line_;
  std::size_t position_ = 0;
};

std::optional<std::uint64_t> parse_number(std::string_view text, int base, std::uint64_t max) {
  if (text.empty()) return std::nullopt;
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value, base);
  if (error != std::errc() || end != text.data() + text.size() || value > max) return std::nullopt;
  return value;
}

// `12.345678`: seconds and up to 9 decimals, exact.
std::optional<std::int64_t> parse_seconds(std::string_view text) {
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction = dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  if (whole.empty() || whole.size() > 9 || fraction.size() > 9) return std::nullopt;  // 31 years at most
  for (const char c : whole) {
    if (!is_digit(c)) return std::nullopt;
  }
  std::int64_t nanoseconds = 0;
  for (const char c : whole) nanoseconds = nanoseconds * 10 + (c - '0');
  nanoseconds *= nanoseconds_per_second;
  std::int64_t scale = nanoseconds_per_second / 10;
  for (const char c : fraction) {
    if (!is_digit(c)) return std::nullopt;
    nanoseconds += (c - '0') * scale;
    scale /= 10;
  }
  return nanoseconds;
}

constexpr std::array<std::string_view, 12> month_names = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                                          "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
constexpr std::array<std::string_view, 12> german_month_names = {"Jan", "Feb", "M\xc3\xa4r", "Apr", "Mai", "Jun",
                                                                 "Jul", "Aug", "Sep",        "Okt", "Nov", "Dez"};
constexpr std::array<std::string_view, 7> weekday_names = {"Sun", "Mon", "Tue", "Wed", "Thu", "Fri", "Sat"};

std::optional<std::uint32_t> month_of(std::string_view word) {
  for (std::size_t i = 0; i < month_names.size(); ++i) {
    if (starts_with_ignoring_case(word, month_names[i]) || starts_with_ignoring_case(word, german_month_names[i])) {
      return static_cast<std::uint32_t>(i + 1);
    }
  }
  // CANoe on a German Windows writes the file in its ANSI code page (Windows-1252): März is "M\xe4r".
  if (starts_with_ignoring_case(word, "M\xe4r")) return 3;
  return std::nullopt;
}

// `[Weekday] Month Day HH:MM:SS[.mmm] [am|pm] Year` (CANoe's English and German forms), as UTC.
std::optional<std::int64_t> parse_date(std::string_view text) {
  Words words(text);
  Words::Word word = words.next();
  std::optional<std::uint32_t> month = month_of(word.text);
  if (!month || words.peek().text.empty() || !is_digit(words.peek().text.front())) {
    word = words.next();  // the weekday
    month = month_of(word.text);
  }
  if (!month) return std::nullopt;
  CivilTime time;
  time.month = *month;
  const auto day = parse_number(words.next().text, 10, 31);
  if (!day) return std::nullopt;
  time.day = static_cast<std::uint32_t>(*day);
  const std::string_view clock = words.next().text;
  if (clock.size() < 8 || clock[2] != ':' || clock[5] != ':') return std::nullopt;
  const auto hour = parse_number(clock.substr(0, 2), 10, 23);
  const auto minute = parse_number(clock.substr(3, 2), 10, 59);
  const auto second = parse_number(clock.substr(6, 2), 10, 60);
  if (!hour || !minute || !second) return std::nullopt;
  time.hour = static_cast<std::uint32_t>(*hour);
  time.minute = static_cast<std::uint32_t>(*minute);
  time.second = static_cast<std::uint32_t>(*second);
  if (clock.size() > 8) {
    if (clock[8] != '.' || clock.size() > 12) return std::nullopt;
    std::string_view digits = clock.substr(9);
    const auto milliseconds = parse_number(digits, 10, 999);
    if (!milliseconds) return std::nullopt;
    std::uint32_t value = static_cast<std::uint32_t>(*milliseconds);
    for (std::size_t i = digits.size(); i < 3; ++i) value *= 10;
    time.millisecond = value;
  }
  std::string_view next = words.next().text;
  if (equal_ignoring_case(next, "am") || equal_ignoring_case(next, "pm")) {
    if (time.hour < 1 || time.hour > 12) return std::nullopt;
    const bool afternoon = equal_ignoring_case(next, "pm");
    time.hour = time.hour % 12 + (afternoon ? 12 : 0);
    next = words.next().text;
  }
  const auto year = parse_number(next, 10, 9999);
  if (!year || !words.next().text.empty()) return std::nullopt;
  time.year = static_cast<std::int32_t>(*year);
  return nanoseconds_from_civil(time);
}

std::string format_date(std::int64_t nanoseconds) {
  const CivilTime time = civil_from_nanoseconds(nanoseconds);
  std::int64_t days = nanoseconds / (86'400LL * nanoseconds_per_second);
  if (nanoseconds % (86'400LL * nanoseconds_per_second) < 0) --days;
  char text[64];
  std::snprintf(text, sizeof text, "%s %s %02u %02u:%02u:%02u.%03u %d", weekday_names[weekday_of(days)].data(),
                month_names[time.month - 1].data(), time.day, time.hour, time.minute, time.second, time.millisecond,
                time.year);
  return text;
}

// The byte count of a DLC.
std::size_t length_of_dlc(unsigned dlc, bool fd) {
  static constexpr std::array<std::uint8_t, 16> lengths = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  if (!fd) return dlc > 8 ? 8 : dlc;
  return lengths[dlc & 15];
}

unsigned dlc_of_length(std::size_t length) {
  static constexpr std::array<std::uint8_t, 7> lengths = {12, 16, 20, 24, 32, 48, 64};
  if (length <= 8) return static_cast<unsigned>(length);
  for (unsigned i = 0; i < lengths.size(); ++i) {
    if (lengths[i] == length) return 9 + i;
  }
  return 15;
}

class AscLogReader final : public FrameLogReader {
 public:
  AscLogReader(std::istream& input, std::string source, FrameLogReadOptions options)
      : FrameLogReader(std::move(source), std::move(options)), lines_(input, this->options().max_line_length) {}

 protected:
  bool read(FrameLogRecord& record) override {
    if (!lines_.next(line_)) return false;
    record.location.line = line_.number;
    record.location.byte_offset = line_.byte_offset;
    record.unterminated = !line_.terminated;
    record.text = line_.text;
    record.kind = FrameLogRecordKind::other;
    if (line_.too_long) {
      // Events of other buses (an Ethernet packet, a J1939 transport message) can be long and are
      // passed over as other events; a CAN frame's line cannot be.
      if (!could_be_can_event(line_.start)) return true;
      return skip(record, lines_.max_length() + 1,
                  "the line is longer than " + std::to_string(lines_.max_length()) + " bytes: not an ASC trace?");
    }
    Words words(line_.text);
    const Words::Word first = words.peek();
    if (first.text.empty()) return true;
    if (first.text.starts_with("//")) return comment(record);
    if (is_digit(first.text.front())) return event(record, words);
    return header(record, words);
  }

 private:
  // Whether a line beginning so is a CAN event: `<time> CANFD ...`, `<time> <channel> ErrorFrame`,
  // `<time> <channel> <id> Rx|Tx ...`.
  static bool could_be_can_event(std::string_view start) {
    Words words(start);
    const std::string_view time = words.next().text;
    if (time.empty() || !is_digit(time.front())) return false;
    const std::string_view second = words.next().text;
    if (equal_ignoring_case(second, "CANFD")) return true;
    if (second.empty() || !is_digit(second.front())) return false;
    const std::string_view third = words.next().text;
    if (equal_ignoring_case(third, "ErrorFrame")) return true;
    const std::string_view direction = words.next().text;
    return direction == "Rx" || direction == "Tx";
  }

  bool skip(FrameLogRecord& record, std::uint64_t column, std::string problem) {
    record.kind = FrameLogRecordKind::skipped;
    record.location.column = column;
    record.problem = record.unterminated ? "truncated last line (no line end): " + problem : std::move(problem);
    return true;
  }

  bool comment(FrameLogRecord& record) {
    std::string_view text = line_.text.substr(line_.text.find('/'));
    if (!text.starts_with(hilemu_prefix)) return true;
    text.remove_prefix(hilemu_prefix.size());
    if (text == "direction unknown") {
      direction_unknown_ = true;
    } else if (text == "direction known") {
      direction_unknown_ = false;
    } else if (text.starts_with("channel ")) {
      Words words(text.substr(8));
      const Words::Word number = words.next();
      const auto channel = parse_number(number.text, 10, max_channel_number);
      const bool is = words.next().text == "is";
      const Words::Word name = words.next();
      const std::uint64_t column = line_.text.size() - text.size() + 9;
      if (!channel || !is || name.text.empty() || !words.next().text.empty()) {
        return skip(record, column, "expected '// hilemu: channel N is NAME' (N 0..65535, NAME one word)");
      }
      if (channel_names_.size() >= ChannelNames::max_channels &&
          !channel_names_.contains(static_cast<unsigned>(*channel))) {
        return skip(record, column, "more than " + std::to_string(ChannelNames::max_channels) + " channel names");
      }
      channel_names_[static_cast<unsigned>(*channel)] = std::string(name.text);
    }
    return true;
  }

  bool header(FrameLogRecord& record, Words& words) {
    const Words::Word keyword = words.next();
    if (equal_ignoring_case(keyword.text, "date")) {
      const std::optional<std::int64_t> date = parse_date(words.rest());
      if (!date) return skip(record, words.rest_column(), "expected a date like 'Tue Nov 14 10:13:20.000 pm 2023'");
      if (!trigger_date_) previous_ = date_ = *date;
    } else if (equal_ignoring_case(keyword.text, "base")) {
      const Words::Word base = words.next();
      if (equal_ignoring_case(base.text, "hex")) {
        base_ = 16;
      } else if (equal_ignoring_case(base.text, "dec")) {
        base_ = 10;
      } else {
        return skip(record, base.column, "expected 'base hex' or 'base dec'");
      }
      const Words::Word timestamps = words.next();
      if (!timestamps.text.empty()) {
        const Words::Word kind = words.next();
        if (!equal_ignoring_case(timestamps.text, "timestamps") ||
            !(equal_ignoring_case(kind.text, "absolute") || equal_ignoring_case(kind.text, "relative"))) {
          return skip(record, timestamps.column, "expected 'timestamps absolute' or 'timestamps relative'");
        }
        relative_ = equal_ignoring_case(kind.text, "relative");
      }
    } else if (equal_ignoring_case(keyword.text, "begin")) {
      const Words::Word block = words.next();
      if (!equal_ignoring_case(block.text, "triggerblock")) return true;
      if (!words.rest().empty()) {
        const std::optional<std::int64_t> date = parse_date(words.rest());
        if (!date) {
          return skip(record, words.rest_column(), "expected a date like 'Tue Nov 14 10:13:20.000 pm 2023'");
        }
        date_ = *date;
        trigger_date_ = true;
      }
      previous_ = date_;
    }
    return true;  // `internal events logged`, `End TriggerBlock` and words this reader does not know
  }

  bool event(FrameLogRecord& record, Words& words) {
    const Words::Word time_word = words.next();
    const std::optional<std::int64_t> offset = parse_seconds(time_word.text);
    if (!offset) return skip(record, time_word.column, "expected a time in seconds like 12.345678");
    const Words::Word second = words.next();
    FrameLogEntry& entry = record.entry;
    entry = FrameLogEntry{};
    entry.timed_frame.timestamp_source = TimestampSource::log;
    const std::int64_t base_time = relative_ ? previous_ : date_;
    std::int64_t time = 0;
    if (__builtin_add_overflow(base_time, *offset, &time)) {
      return skip(record, time_word.column, "time stamp past 2262-04-11, beyond 64-bit nanoseconds");
    }
    entry.timed_frame.time = std::chrono::nanoseconds(time);
    previous_ = time;
    entry.time_known = true;
    if (equal_ignoring_case(second.text, "CANFD")) return fd_frame(record, words);
    if (second.text.empty() || !is_digit(second.text.front())) return true;  // `Start of measurement`, ...
    const auto channel = parse_number(second.text, 10, max_channel_number);
    if (!channel) return true;  // not a CAN event (a J1939 or other bus's channel word)
    set_channel(record, static_cast<unsigned>(*channel), second.column);
    const Words::Word third = words.peek();
    if (equal_ignoring_case(third.text, "ErrorFrame")) {
      words.next();
      return error_frame(record, words);
    }
    // `<id>[x] Rx|Tx`: a frame; any other event of the channel (statistics, chip status) is other.
    Words probe = words;
    probe.next();
    const std::string_view direction = probe.next().text;
    if (direction != "Rx" && direction != "Tx") return true;
    return classic_frame(record, words);
  }

  void set_channel(FrameLogRecord& record, unsigned channel, std::uint64_t column) {
    const auto named = channel_names_.find(channel);
    record.entry.channel_name = named != channel_names_.end() ? named->second : std::to_string(channel);
    record.location.column = column;
  }

  // `base`: the header's for a classic line; a CANFD line's id and bytes are hex whatever the header
  // says (CANoe writes them so under `base dec`, and asc2log reads them so).
  bool id(FrameLogRecord& record, const Words::Word& word, int base) {
    Frame& frame = record.entry.timed_frame.frame;
    std::string_view text = word.text;
    frame.extended = !text.empty() && (text.back() == 'x' || text.back() == 'X');
    if (frame.extended) text.remove_suffix(1);
    const auto value = parse_number(text, base, frame.extended ? 0x1FFFFFFFU : 0x7FFU);
    if (!value) {
      skip(record, word.column,
           "expected an identifier (" + std::string(base == 16 ? "hex" : "decimal") + ", 'x' after a 29-bit one), " +
               (frame.extended ? "up to 1FFFFFFF" : "up to 7FF"));
      return false;
    }
    frame.id = static_cast<std::uint32_t>(*value);
    return true;
  }

  bool direction(FrameLogRecord& record, const Words::Word& word) {
    if (word.text != "Rx" && word.text != "Tx") {
      skip(record, word.column, "expected the direction Rx or Tx");
      return false;
    }
    record.entry.timed_frame.direction =
        direction_unknown_ ? Direction::unknown : (word.text == "Tx" ? Direction::transmit : Direction::receive);
    return true;
  }

  bool data_bytes(FrameLogRecord& record, Words& words, std::size_t count, int base) {
    Frame& frame = record.entry.timed_frame.frame;
    for (std::size_t i = 0; i < count; ++i) {
      const Words::Word byte = words.next();
      const auto value = parse_number(byte.text, base, 255);
      if (!value) {
        skip(record, byte.column,
             "expected data byte " + std::to_string(i + 1) + " of " + std::to_string(count) + " (" +
                 (base == 16 ? "hex" : "decimal") + ")");
        return false;
      }
      frame.data[i] = static_cast<std::uint8_t>(*value);
    }
    return true;
  }

  bool classic_frame(FrameLogRecord& record, Words& words) {
    FrameLogEntry& entry = record.entry;
    Frame& frame = entry.timed_frame.frame;
    if (!id(record, words.next(), base_) || !direction(record, words.next())) return true;
    const Words::Word kind = words.next();
    const bool remote = kind.text == "r" || kind.text == "R";
    if (!remote && kind.text != "d" && kind.text != "D") {
      return skip(record, kind.column, "expected 'd' (data frame) or 'r' (remote request)");
    }
    const Words::Word dlc_word = words.next();
    std::optional<std::uint64_t> dlc;
    if (remote && (dlc_word.text.empty() || dlc_word.text == "Length")) {
      dlc = 0;  // a remote request without its DLC (CANoe: `Tx r Length = ...`)
    } else {
      dlc = parse_number(dlc_word.text, base_, 15);
      if (!dlc) return skip(record, dlc_word.column, "expected a DLC 0..15");
    }
    frame.remote = remote;
    frame.length = static_cast<std::uint8_t>(length_of_dlc(static_cast<unsigned>(*dlc), false));
    if (*dlc > 8) entry.classic_dlc = static_cast<std::uint8_t>(*dlc);
    if (!remote && !data_bytes(record, words, frame.length, base_)) return true;
    record.kind = FrameLogRecordKind::frame;
    return true;
  }

  bool error_frame(FrameLogRecord& record, Words& words) {
    FrameLogEntry& entry = record.entry;
    entry.timed_frame.error_frame = true;
    Frame& frame = entry.timed_frame.frame;
    frame.id = bus_error_class;
    frame.extended = true;  // as candump's reader gives an error frame (an 8-digit id)
    frame.length = 8;
    // A classic ErrorFrame line has no direction: received, unless hilemu's detail says Tx.
    if (entry.timed_frame.direction == Direction::unknown && !direction_unknown_) {
      entry.timed_frame.direction = Direction::receive;
    }
    if (words.peek().text == "SocketCAN") {
      words.next();
      const Words::Word detail = words.next();
      const CandumpParseResult parsed = parse_cansend_frame(detail.text);
      if (!parsed || !parsed.record->error_frame) {
        return skip(record, detail.column, "expected the SocketCAN error frame after 'SocketCAN' (20000004#00...)");
      }
      frame = parsed.record->frame;
      if (words.peek().text == "Tx") entry.timed_frame.direction = Direction::transmit;
    }
    record.kind = FrameLogRecordKind::frame;
    return true;
  }

  // `CANFD <channel> Rx|Tx <id>[x] [<name>] <brs> <esi> <dlc> <length> <bytes> [<duration> <bits>
  // <flags> <crc> ...]`, or `CANFD <channel> Rx|Tx ErrorFrame ...`.
  bool fd_frame(FrameLogRecord& record, Words& words) {
    FrameLogEntry& entry = record.entry;
    Frame& frame = entry.timed_frame.frame;
    const Words::Word channel_word = words.next();
    const auto channel = parse_number(channel_word.text, 10, max_channel_number);
    if (!channel) return skip(record, channel_word.column, "expected the channel number after CANFD");
    set_channel(record, static_cast<unsigned>(*channel), channel_word.column);
    if (!direction(record, words.next())) return true;
    if (equal_ignoring_case(words.peek().text, "ErrorFrame")) {
      words.next();
      return error_frame(record, words);
    }
    if (!id(record, words.next(), 16)) return true;
    Words::Word brs = words.next();
    if (brs.text != "0" && brs.text != "1") brs = words.next();  // the symbolic name came first
    const Words::Word esi = words.next();
    if (brs.text != "0" && brs.text != "1") return skip(record, brs.column, "expected the BRS flag 0 or 1");
    if (esi.text != "0" && esi.text != "1") return skip(record, esi.column, "expected the ESI flag 0 or 1");
    const Words::Word dlc_word = words.next();
    const auto dlc = parse_number(dlc_word.text, 16, 15);
    if (!dlc) return skip(record, dlc_word.column, "expected a DLC 0..F");
    const Words::Word length_word = words.next();
    const auto length = parse_number(length_word.text, 10, 64);
    if (!length || !is_valid_fd_length(*length)) {
      return skip(record, length_word.column, "expected a CAN FD data length (0..8, 12, 16, 20, 24, 32, 48, 64)");
    }
    frame.length = static_cast<std::uint8_t>(*length);
    if (!data_bytes(record, words, frame.length, 16)) return true;
    const bool bitrate_switch = brs.text == "1";
    const bool error_state_indicator = esi.text == "1";
    words.next();  // message duration
    words.next();  // message length in bits
    const Words::Word flags_word = words.next();
    std::optional<std::uint64_t> flags;
    if (!flags_word.text.empty()) {
      flags = parse_number(flags_word.text, 16, 0xFFFFFFFFU);
      if (!flags) return skip(record, flags_word.column, "expected the flags word (hex)");
    }
    // EDL (flags bit 12) clear: a classic frame on a CAN FD channel, its DLC a classic one (9..15 are 8
    // bytes) and, for a remote request (bit 4), the length it asks for with no bytes on the line; the
    // BRS and ESI columns mean nothing for it (CANoe writes ESI 1 on such remote requests; asc2log
    // passes over them too). A length over 8 is an FD frame whatever the flags (python-can writes
    // 64-byte frames with flags 0).
    if (flags && (*flags & 0x1000U) == 0 && *length <= 8) {
      const std::size_t classic_length = length_of_dlc(static_cast<unsigned>(*dlc), false);
      frame.remote = (*flags & 0x10U) != 0;
      if (frame.remote && *length != 0) {
        return skip(record, length_word.column, "a remote request (RTR flag) with data bytes");
      }
      if (!frame.remote && classic_length != *length) {
        return skip(record, dlc_word.column,
                    "DLC " + std::string(dlc_word.text) + " does not give " + std::to_string(*length) + " bytes");
      }
      frame.length = static_cast<std::uint8_t>(classic_length);
      if (*dlc > 8) entry.classic_dlc = static_cast<std::uint8_t>(*dlc);
      frame.fd = false;
    } else {
      if (length_of_dlc(static_cast<unsigned>(*dlc), true) != *length) {
        return skip(record, dlc_word.column,
                    "DLC " + std::string(dlc_word.text) + " does not give " + std::to_string(*length) + " bytes");
      }
      frame.fd = true;
      frame.bitrate_switch = bitrate_switch;
      entry.timed_frame.error_state_indicator = error_state_indicator;
    }
    record.kind = FrameLogRecordKind::frame;
    return true;
  }

  TextLineReader lines_;
  TextLineReader::Line line_;
  int base_ = 16;
  bool relative_ = false;
  bool trigger_date_ = false;
  bool direction_unknown_ = false;
  std::int64_t date_ = 0;
  std::int64_t previous_ = 0;
  std::map<unsigned, std::string> channel_names_;
};

class AscLogWriter final : public FrameLogWriter {
 public:
  AscLogWriter(std::ostream& output, std::string destination, FrameLogWriteOptions options)
      : FrameLogWriter(std::move(destination), std::move(options)), output_(output) {}
  ~AscLogWriter() override {
    if (!closed_) output_.flush();
  }

  void flush() override {
    output_.flush();
    check();
  }
  void close() override {
    if (closed_) return;
    if (!started_) start(0);
    text_ = "End TriggerBlock\n";
    put();
    closed_ = true;
    flush();
  }

 protected:
  void write_entry(const FrameLogEntry& entry, std::string_view channel_name) override {
    if (closed_) throw output_error("written to after close()");
    const TimedFrame& timed = entry.timed_frame;
    const Frame& frame = timed.frame;
    if (!entry.time_known) throw output_error("an ASC line needs a time stamp: this entry has none");
    if (const std::string invalid = invalid_frame(entry); !invalid.empty()) throw output_error(invalid);
    const std::int64_t time = timed.time.count();
    if (!started_) start(time - ((time % nanoseconds_per_second) + nanoseconds_per_second) % nanoseconds_per_second);
    std::int64_t offset = 0;
    if (time < date_ || __builtin_sub_overflow(time, date_, &offset)) {
      throw output_error("time stamp before the trace's start (the first entry's second), or too far after it");
    }
    text_.clear();
    const unsigned channel = channel_number(channel_name, timed.channel);
    const bool unknown = timed.direction == Direction::unknown;
    if (unknown != direction_unknown_) {
      direction_unknown_ = unknown;
      text_ += unknown ? "// hilemu: direction unknown\n" : "// hilemu: direction known\n";
    }
    char buffer[96];
    if (offset % 1000 == 0) {
      std::snprintf(buffer, sizeof buffer, "%4lld.%06lld ", static_cast<long long>(offset / nanoseconds_per_second),
                    static_cast<long long>(offset % nanoseconds_per_second / 1000));
    } else {
      std::snprintf(buffer, sizeof buffer, "%4lld.%09lld ", static_cast<long long>(offset / nanoseconds_per_second),
                    static_cast<long long>(offset % nanoseconds_per_second));
    }
    text_ += buffer;
    const char* direction = timed.direction == Direction::transmit ? "Tx" : "Rx";
    if (timed.error_frame) {
      std::snprintf(buffer, sizeof buffer, "%u  ErrorFrame", channel);
      text_ += buffer;
      const bool bare = frame.id == bus_error_class && frame.length == 8 &&
                        std::all_of(frame.data.begin(), frame.data.begin() + 8, [](std::uint8_t b) { return b == 0; });
      const bool transmit = timed.direction == Direction::transmit;
      if (!bare || transmit) {
        std::snprintf(buffer, sizeof buffer, "  SocketCAN %08X#", frame.id | 0x20000000U);
        text_ += buffer;
        append_bytes(frame, false);
        if (transmit) text_ += " Tx";
      }
    } else if (frame.fd) {
      std::snprintf(buffer, sizeof buffer, "CANFD %3u %-4s %8X%s %32s %d %d %x %2u", channel, direction, frame.id,
                    frame.extended ? "x" : "", "", frame.bitrate_switch ? 1 : 0, timed.error_state_indicator ? 1 : 0,
                    dlc_of_length(frame.length), unsigned{frame.length});
      text_ += buffer;
      append_bytes(frame);
      const unsigned flags =
          0x1000U | (frame.bitrate_switch ? 0x2000U : 0) | (timed.error_state_indicator ? 0x4000U : 0);
      std::snprintf(buffer, sizeof buffer, " %8d %4d %8X %8d %8d %8d %8d %8d", 0, 0, flags, 0, 0, 0, 0, 0);
      text_ += buffer;
    } else {
      char id[16];
      std::snprintf(id, sizeof id, "%X%s", frame.id, frame.extended ? "x" : "");
      const unsigned dlc = entry.classic_dlc != 0 ? entry.classic_dlc : frame.length;
      std::snprintf(buffer, sizeof buffer, "%u  %-15s %-4s %c %x", channel, id, direction, frame.remote ? 'r' : 'd',
                    dlc);
      text_ += buffer;
      if (!frame.remote) append_bytes(frame);
    }
    text_ += '\n';
    put();
  }

 private:
  static std::string invalid_frame(const FrameLogEntry& entry) {
    const Frame& frame = entry.timed_frame.frame;
    if (frame.extended ? frame.id > 0x1FFFFFFFU : frame.id > 0x7FFU) return "the id is beyond its 11 or 29 bits";
    if (frame.fd && frame.remote) return "a CAN FD frame cannot be a remote request";
    if (frame.fd ? !is_valid_fd_length(frame.length) : frame.length > Frame::max_classic_length) {
      return std::to_string(frame.length) + " bytes is not a payload length";
    }
    if (entry.timed_frame.error_frame && (frame.fd || frame.remote || frame.length != 8)) {
      return "an error frame is a classic frame of 8 bytes";
    }
    if (entry.classic_dlc != 0 && (entry.classic_dlc < 9 || entry.classic_dlc > 15 || frame.fd || frame.length != 8)) {
      return "a DLC of 9..15 needs a classic frame of 8 bytes";
    }
    return {};
  }

  void append_bytes(const Frame& frame, bool spaced = true) {
    static constexpr char digits[] = "0123456789ABCDEF";
    for (std::size_t i = 0; i < frame.length; ++i) {
      if (spaced) text_ += ' ';
      text_ += digits[frame.data[i] >> 4];
      text_ += digits[frame.data[i] & 15];
    }
  }

  // The number of a channel name (can/vector_channels.hpp), declared in a comment the first time.
  unsigned channel_number(std::string_view name, Channel index) {
    if (name.find_first_of(" \t\r\n") != std::string_view::npos) {
      throw output_error("channel name '" + std::string(name) + "' holds a space: an ASC comment cannot carry it");
    }
    const auto assigned = numbers_.assign(name, index);
    if (!assigned) throw output_error("more than " + std::to_string(ChannelNames::max_channels) + " channels");
    if (assigned->declare) {
      text_ += "// hilemu: channel " + std::to_string(assigned->number) + " is " + std::string(name) + "\n";
    }
    return assigned->number;
  }

  void start(std::int64_t date) {
    started_ = true;
    date_ = date;
    const std::string text = format_date(date);
    text_ = "date " + text + "\nbase hex  timestamps absolute\ninternal events logged\n// version 13.0.0\n";
    text_ += "// written by hilemu\nBegin Triggerblock " + text + "\n   0.000000 Start of measurement\n";
    put();
  }

  void put() {
    output_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
    check();
  }
  void check() const {
    if (!output_) throw output_error("cannot write (disk full, or the file or pipe was closed?)");
  }

  std::ostream& output_;
  std::string text_;
  VectorChannelNumbers numbers_{max_channel_number};
  std::int64_t date_ = 0;
  bool started_ = false;
  bool closed_ = false;
  bool direction_unknown_ = false;
};

FrameLogMatch sniff_asc(std::string_view head) {
  Words words(head);
  const std::string_view first = words.next().text;
  if (equal_ignoring_case(first, "date") || equal_ignoring_case(first, "base")) return FrameLogMatch::certain;
  if (equal_ignoring_case(first, "begin") && equal_ignoring_case(words.next().text, "triggerblock")) {
    return FrameLogMatch::certain;
  }
  return FrameLogMatch::no;
}

}  // namespace

const FrameLogFormat& asc_frame_log_format() {
  static constexpr std::array<std::string_view, 1> extensions = {".asc"};
  static const FrameLogFormat format = make_frame_log_format<AscLogReader, AscLogWriter>(
      "asc", "Vector ASC text trace (CANoe, CANalyzer): classic, CAN FD, remote and error frames", extensions,
      sniff_asc);
  return format;
}

}  // namespace hilemu::can
