#include "can/candump_log.hpp"

#include <array>
#include <limits>

#include "can/candump_format.hpp"
#include "can/text_line_reader.hpp"

namespace hilemu::can {

namespace {

constexpr std::int64_t nanoseconds_per_second = 1'000'000'000;
// The last whole second whose every microsecond fits int64 nanoseconds (2262-04-11).
constexpr std::int64_t max_seconds = std::numeric_limits<std::int64_t>::max() / nanoseconds_per_second - 1;

bool is_blank(std::string_view text) { return text.find_first_not_of(" \t") == std::string_view::npos; }

Direction direction_of(CandumpDirection direction) {
  switch (direction) {
    case CandumpDirection::receive:
      return Direction::receive;
    case CandumpDirection::transmit:
      return Direction::transmit;
    case CandumpDirection::unknown:
      break;
  }
  return Direction::unknown;
}

CandumpDirection candump_direction_of(Direction direction) {
  switch (direction) {
    case Direction::receive:
      return CandumpDirection::receive;
    case Direction::transmit:
      return CandumpDirection::transmit;
    case Direction::unknown:
      break;
  }
  return CandumpDirection::unknown;
}

// The column of `field` in `line`, searched from `from` (0-based); 0 when not found.
std::uint64_t column_of(std::string_view line, std::string_view field, std::size_t from) {
  const std::size_t at = line.find(field, from);
  return at == std::string_view::npos ? 0 : at + 1;
}

class CandumpLogReader final : public FrameLogReader {
 public:
  CandumpLogReader(std::istream& input, std::string source, FrameLogReadOptions options)
      : FrameLogReader(std::move(source), std::move(options)), lines_(input, this->options().max_line_length) {}

 protected:
  bool read(FrameLogRecord& record) override {
    if (!lines_.next(line_)) return false;
    record.location.line = line_.number;
    record.location.byte_offset = line_.byte_offset;
    record.unterminated = !line_.terminated;
    record.text = line_.text;
    if (line_.too_long) {
      return skip(record, lines_.max_length() + 1,
                  "the line is longer than " + std::to_string(lines_.max_length()) +
                      " bytes (a candump line is under 400): not candump output?");
    }
    if (is_blank(line_.text)) {
      record.kind = FrameLogRecordKind::other;
      return true;
    }
    CandumpParseResult parsed = parse_candump_line(line_.text);
    if (!parsed) return skip(record, parsed.column, std::move(parsed.error));
    CandumpRecord& candump = *parsed.record;
    FrameLogEntry& entry = record.entry;
    const std::size_t opening = line_.text.find_first_not_of(" \t");
    const bool stamped = line_.text[opening] == '(';
    entry.time_known = candump.timestamp.has_value();
    entry.timed_frame = TimedFrame{};
    if (candump.timestamp) {
      if (candump.timestamp->seconds > max_seconds) {
        return skip(record, opening + 1,
                    "time stamp " + candump.timestamp_text +
                        " is past 2262-04-11, beyond 64-bit nanoseconds (not a real time stamp)");
      }
      entry.timed_frame.time = std::chrono::nanoseconds(candump.timestamp->seconds * nanoseconds_per_second +
                                                        std::int64_t{candump.timestamp->microseconds} * 1000);
    }
    entry.timed_frame.frame = candump.frame;
    entry.timed_frame.timestamp_source = TimestampSource::log;
    entry.timed_frame.direction = direction_of(candump.direction);
    entry.timed_frame.error_state_indicator = candump.error_state_indicator;
    entry.timed_frame.error_frame = candump.error_frame;
    entry.classic_dlc = candump.classic_dlc;
    const std::size_t after_stamp = stamped ? line_.text.find(')', opening) + 1 : opening;
    record.location.column = column_of(line_.text, candump.interface, after_stamp);
    entry.channel_name = std::move(candump.interface);
    record.kind = FrameLogRecordKind::frame;
    return true;
  }

 private:
  bool skip(FrameLogRecord& record, std::uint64_t column, std::string problem) {
    record.kind = FrameLogRecordKind::skipped;
    record.location.column = column;
    record.problem = record.unterminated ? "truncated last line (no line end): " + problem : std::move(problem);
    return true;
  }

  TextLineReader lines_;
  TextLineReader::Line line_;
};

class CandumpLogWriter final : public FrameLogWriter {
 public:
  CandumpLogWriter(std::ostream& output, std::string destination, FrameLogWriteOptions options)
      : FrameLogWriter(std::move(destination), std::move(options)), output_(output) {}
  ~CandumpLogWriter() override {
    if (!closed_) output_.flush();
  }

  void flush() override {
    output_.flush();
    check();
  }
  void close() override {
    if (closed_) return;
    closed_ = true;
    flush();
  }

 protected:
  void write_entry(const FrameLogEntry& entry, std::string_view channel_name) override {
    if (closed_) throw output_error("written to after close()");
    line_ = format_candump_log_line(entry, channel_name, destination());
    line_ += '\n';
    output_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
    check();
  }

 private:
  void check() const {
    if (!output_) throw output_error("cannot write (disk full, or the file or pipe was closed?)");
  }

  std::ostream& output_;
  std::string line_;
  bool closed_ = false;
};

FrameLogMatch sniff_candump(std::string_view head) {
  for (const char c : head) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 && c != '\t' && c != '\n' && c != '\r') return FrameLogMatch::no;  // binary, not text
  }
  std::size_t start = 0;
  while (start < head.size()) {
    const std::size_t end = head.find('\n', start);
    if (end == std::string_view::npos) break;  // an incomplete line proves nothing
    const std::string_view line = head.substr(start, end - start);
    if (!is_blank(line)) return parse_candump_line(line) ? FrameLogMatch::certain : FrameLogMatch::plausible;
    start = end + 1;
  }
  const std::string_view rest = head.substr(start);
  if (!is_blank(rest) && head.size() < sniff_limit && parse_candump_line(rest)) return FrameLogMatch::certain;
  return FrameLogMatch::plausible;
}

// Why CAN cannot carry the frame of `entry`, or empty.
std::string invalid_frame(const FrameLogEntry& entry) {
  const Frame& frame = entry.timed_frame.frame;
  if (frame.extended ? frame.id > 0x1FFFFFFFU : frame.id > 0x7FFU) return "the id is beyond its 11 or 29 bits";
  if (frame.fd && frame.remote) return "a CAN FD frame cannot be a remote request";
  if (frame.fd ? !is_valid_fd_length(frame.length) : frame.length > Frame::max_classic_length) {
    return std::to_string(frame.length) + " bytes is not a " + (frame.fd ? "CAN FD" : "classic CAN") +
           " payload length";
  }
  if (entry.timed_frame.error_frame && (frame.fd || frame.remote)) return "an error frame is a classic data frame";
  if (entry.classic_dlc != 0 && (entry.classic_dlc < 9 || entry.classic_dlc > 15 || frame.fd || frame.length != 8)) {
    return "a DLC of 9..15 needs a classic frame of 8 bytes";
  }
  return {};
}

}  // namespace

std::string format_candump_log_line(const FrameLogEntry& entry, std::string_view channel_name,
                                    std::string_view destination) {
  const auto refuse = [&](std::string reason) {
    return FrameLogError(std::string(destination), {}, std::move(reason));
  };
  if (channel_name.empty() || channel_name.front() == '(' ||
      channel_name.find_first_of(" \t\r\n#") != std::string_view::npos) {
    throw refuse("channel name '" + std::string(channel_name) + "' cannot be a candump interface field");
  }
  if (const std::string invalid = invalid_frame(entry); !invalid.empty()) throw refuse(invalid);
  CandumpRecord record;
  if (entry.time_known) {
    const std::int64_t time = entry.timed_frame.time.count();
    if (time < 0) throw refuse("time stamp before 1970 (negative): candump cannot write it");
    record.timestamp = CandumpTimestamp{time / nanoseconds_per_second,
                                        static_cast<std::uint32_t>(time % nanoseconds_per_second / 1000)};
  }
  record.interface = channel_name;
  record.direction = candump_direction_of(entry.timed_frame.direction);
  record.frame = entry.timed_frame.frame;
  record.error_state_indicator = entry.timed_frame.error_state_indicator;
  record.error_frame = entry.timed_frame.error_frame;
  record.classic_dlc = entry.classic_dlc;
  return format_log_line(record);
}

const FrameLogFormat& candump_frame_log_format() {
  static constexpr std::array<std::string_view, 2> extensions = {".log", ".candump"};
  static const FrameLogFormat format = make_frame_log_format<CandumpLogReader, CandumpLogWriter>(
      "candump", "can-utils candump text: -l/-L log lines (written) and the listing (read)", extensions, sniff_candump);
  return format;
}

}  // namespace hilemu::can
