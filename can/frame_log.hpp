#pragma once
// The frame-log seam: a file of CAN frames (candump today, Vector ASC and BLF next) read as a stream
// of records and written from entries, so that decode, record, replay and convert handle every format
// through one interface. A format is a FrameLogReader and a FrameLogWriter plus its line in
// frame_log_formats.cpp, which also chooses the format of an input (by content, then by extension).
//
// Why the base classes are not pure interfaces: the policies every format shares live here once.
// The base reader maps channel names to can::Channel (ChannelNames), counts, and decides what a bad
// record becomes: a located FrameLogError (`file:line:column` for text, `file: byte offset N` for
// binary formats), or, when lenient, a record of kind `skipped` that is counted and listed. A format
// only reads its records.
//
// Memory stays bounded whatever the input: a text line longer than max_line_length is rejected
// without being read whole, at most max_listed_problems problems are kept (all are counted), and at
// most ChannelNames::max_channels channel names are learnt.

#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "can/timed_frame.hpp"

namespace hilemu::can {

// Where a record is. Text formats: the line (1-based) and, for a problem, the 1-based byte column
// (0: the whole line). Binary formats: line 0 and the byte offset of the record.
struct FrameLogLocation {
  std::uint64_t line = 0;
  std::uint64_t column = 0;
  std::uint64_t byte_offset = 0;
};

// "drive.log:12:5", "drive.log:12" (no column), "drive.blf: byte offset 1234" (binary formats).
std::string format_location(std::string_view source, const FrameLogLocation& location);

// A bad input or a failed output: what() is "<source>[:<line>[:<column>]]: error: <reason>".
class FrameLogError : public std::runtime_error {
 public:
  FrameLogError(std::string source, std::optional<FrameLogLocation> location, std::string reason);
  const std::string& source() const { return source_; }
  const std::optional<FrameLogLocation>& location() const { return location_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_;
  std::optional<FrameLogLocation> location_;
  std::string reason_;
};

// Channel names (vcan0, can1, an ASC log's "1") and the can::Channel indices frames carry. Either
// given by the caller (the run's buses, in order), or learnt from a log in order of first appearance.
class ChannelNames {
 public:
  static constexpr std::size_t max_channels = 256;
  enum class Unknown : std::uint8_t { add, reject };

  ChannelNames() = default;  // no names yet; new names are added
  explicit ChannelNames(std::vector<std::string> names, Unknown unknown = Unknown::reject);

  std::optional<Channel> find(std::string_view name) const;
  // The channel of `name`; a new name is added at the end if allowed and there is room, else nullopt.
  std::optional<Channel> resolve(std::string_view name);
  const std::string* name(Channel channel) const;  // nullptr for an index without a name
  const std::vector<std::string>& names() const { return names_; }
  bool accepts_new_names() const { return unknown_ == Unknown::add; }
  // Why `name` has no channel (after resolve() gave nullopt), for an error message.
  std::string why_rejected(std::string_view name) const;

 private:
  std::vector<std::string> names_;
  Unknown unknown_ = Unknown::add;
};

// One frame as a log holds it.
struct FrameLogEntry {
  TimedFrame timed_frame;        // channel: the index of channel_name in the ChannelNames in use
  std::string channel_name;      // as written in the log
  bool time_known = false;       // timed_frame.time is the log's time stamp, exact (never via a double)
  std::uint8_t classic_dlc = 0;  // a classic 8-byte frame sent with DLC 9..15 (len8_dlc), else 0
};

enum class FrameLogRecordKind : std::uint8_t {
  frame,    // entry holds a frame; error frames too (entry.timed_frame.error_frame), never dropped
  other,    // no frame: a blank line, a comment, a header; a binary object type not read (counted)
  skipped,  // lenient only: a bad record left out; problem says why
};

// What a reader reads: one line of a text log, one object of a binary one.
struct FrameLogRecord {
  FrameLogRecordKind kind = FrameLogRecordKind::other;
  FrameLogEntry entry;  // kind frame
  // The record's start; skipped: the column of the problem; frame (text): the column of the channel name.
  FrameLogLocation location;
  // Text formats: the line as written, without its line end, valid until the next read; empty for
  // binary formats and for a line over the length limit (it was not kept).
  std::string_view text;
  std::string problem;        // kind skipped: what is wrong
  bool unterminated = false;  // text formats: the last line has no line end (a truncated file?)
};

struct FrameLogStatistics {
  std::uint64_t records = 0;       // lines or objects read
  std::uint64_t frames = 0;        // records of kind frame, error frames included
  std::uint64_t error_frames = 0;  // of which error frames
  std::uint64_t other = 0;         // records without a frame
  std::uint64_t skipped = 0;       // lenient: bad records left out
};

struct FrameLogReadOptions {
  bool lenient = false;                    // skip bad records (counted, listed) instead of throwing at the first
  std::size_t max_line_length = 1024;      // text formats: longer lines are errors (a candump line is < 400)
  std::size_t max_listed_problems = 1000;  // lenient: problems() keeps the first ones; all are counted
  ChannelNames channels;                   // known names (channel 0, 1, ...) and whether others are added
};

class FrameLogReader {
 public:
  virtual ~FrameLogReader() = default;
  FrameLogReader(const FrameLogReader&) = delete;
  FrameLogReader& operator=(const FrameLogReader&) = delete;

  // The next record, false at the end of the input. A bad record throws FrameLogError, or, when
  // lenient, comes back as kind skipped (and is counted and listed). An input that cannot be read
  // any further (a broken binary structure) throws even when lenient.
  bool next(FrameLogRecord& record);
  // The next record of kind frame; the others are passed over (still counted and listed).
  bool next_frame(FrameLogRecord& record);

  const std::string& source() const { return source_; }
  const FrameLogReadOptions& options() const { return options_; }
  const ChannelNames& channels() const { return options_.channels; }
  const FrameLogStatistics& statistics() const { return statistics_; }
  const std::vector<FrameLogError>& problems() const { return problems_; }

  // Keeps the stream this reader reads alive as long as the reader (the registry's opened files).
  void own_input(std::unique_ptr<std::istream> input) { owned_input_ = std::move(input); }
  // The format's name (FrameLogFormat::name) when opened through the registry, which sets it; else empty.
  std::string_view format_name() const { return format_name_; }
  void set_format_name(std::string_view name) { format_name_ = name; }

 protected:
  FrameLogReader(std::string source, FrameLogReadOptions options)
      : source_(std::move(source)), options_(std::move(options)) {}
  // One record: kind, entry (all but the channel index), location, text, problem. False at the end.
  virtual bool read(FrameLogRecord& record) = 0;

 private:
  std::unique_ptr<std::istream> owned_input_;  // first member: destroyed after the derived reader
  std::string source_;
  FrameLogReadOptions options_;
  FrameLogStatistics statistics_;
  std::vector<FrameLogError> problems_;
  std::string_view format_name_;  // a FrameLogFormat's static name
};

struct FrameLogWriteOptions {
  ChannelNames channels;  // the names of entries written with an empty channel_name, by channel index
};

class FrameLogWriter {
 public:
  virtual ~FrameLogWriter() = default;
  FrameLogWriter(const FrameLogWriter&) = delete;
  FrameLogWriter& operator=(const FrameLogWriter&) = delete;

  // Throws FrameLogError when the entry cannot be expressed in the format or the output fails.
  void write(const FrameLogEntry& entry);
  virtual void flush() = 0;
  // Writes what the format needs at the end, flushes, and reports a failed output; idempotent.
  virtual void close() = 0;

  const std::string& destination() const { return destination_; }
  std::uint64_t entries_written() const { return entries_written_; }

  // Keeps the stream this writer writes alive as long as the writer (the registry's opened files).
  void own_output(std::unique_ptr<std::ostream> output) { owned_output_ = std::move(output); }

 protected:
  FrameLogWriter(std::string destination, FrameLogWriteOptions options)
      : destination_(std::move(destination)), options_(std::move(options)) {}
  // `channel_name`: the entry's, or the options' name of its channel (never empty).
  virtual void write_entry(const FrameLogEntry& entry, std::string_view channel_name) = 0;
  FrameLogError output_error(std::string reason) const { return FrameLogError(destination_, {}, std::move(reason)); }

 private:
  std::unique_ptr<std::ostream> owned_output_;  // first member: destroyed after the derived writer
  std::string destination_;
  FrameLogWriteOptions options_;
  std::uint64_t entries_written_ = 0;
};

}  // namespace hilemu::can
