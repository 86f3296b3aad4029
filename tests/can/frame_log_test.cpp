// The frame-log seam with its candump implementation: candump -l round-trips byte for byte through
// entries, the listing is read, the format is chosen by content then extension, every bad line is
// located, and memory stays bounded whatever the input (a 50 MB line included).

#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <sstream>

#include "can/candump_format.hpp"
#include "can/candump_log.hpp"
#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"
#include "tests/support/allocation_counter.hpp"

namespace hilemu::can {
namespace {

std::string file_text(const std::string& path) {
  std::ifstream input(path, std::ios::binary);
  std::ostringstream text;
  text << input.rdbuf();
  return std::move(text).str();
}

std::unique_ptr<FrameLogReader> reader_of(std::istream& input, FrameLogReadOptions options = {},
                                          std::string source = "test.log") {
  return open_frame_log_reader(input, std::move(source), std::move(options));
}

// Every record of the text through the reader, every frame through the writer: the written text.
std::string round_trip(const std::string& text, std::vector<FrameLogEntry>* entries = nullptr) {
  std::istringstream input(text);
  const auto reader = reader_of(input);
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "out.log");
  FrameLogRecord record;
  while (reader->next_frame(record)) {
    writer->write(record.entry);
    if (entries != nullptr) entries->push_back(record.entry);
  }
  writer->close();
  return std::move(output).str();
}

std::string error_of(const std::string& text, FrameLogReadOptions options = {}) {
  std::istringstream input(text);
  try {
    const auto reader = reader_of(input, std::move(options));
    FrameLogRecord record;
    while (reader->next(record)) {
    }
  } catch (const FrameLogError& error) {
    return error.what();
  }
  return "no error";
}

TEST(CandumpFrameLog, ShippedDriveRoundTripsByteForByte) {
  const std::string path = std::string(HILEMU_SOURCE_DIR) + "/tests/hilemu/data/drive_60s.log";
  const std::string text = file_text(path);
  ASSERT_FALSE(text.empty()) << path;
  const auto reader = open_frame_log_reader(std::filesystem::path(path));
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "copy.log");
  FrameLogRecord record;
  while (reader->next_frame(record)) writer->write(record.entry);
  writer->close();
  EXPECT_TRUE(output.str() == text) << "the written candump -l differs from the shipped drive";
  EXPECT_EQ(reader->statistics().frames, 18001U);
  EXPECT_EQ(reader->statistics().skipped, 0U);
  EXPECT_EQ(reader->channels().names(), std::vector<std::string>{"vcan0"});
  EXPECT_EQ(writer->entries_written(), 18001U);
}

TEST(CandumpFrameLog, FdRemoteErrorFramesDirectionsAndChannelsRoundTrip) {
  const std::string sample =
      "(1700000000.000001) vcan0 123#DEADBEEF\n"
      "(1700000000.000002) vcan1 18DAF110##3001122334455667788990011 R\n"
      "(1700000000.000003) vcan0 120##0 T\n"
      "(1700000000.000004) vcan0 110#R\n"
      "(1700000000.000005) vcan1 110#R4\n"
      "(1700000000.000006) vcan0 110#R9\n"
      "(1700000000.000007) vcan0 20000004#0004000000000000\n"
      "(1700000000.000008) vcan0 7FF#0011223344556677_B\n"
      "(1700000000.999999) vcan1 1FFFFFFF##1"
      "00112233445566778899AABBCCDDEEFF00112233445566778899AABBCCDDEEFF"
      "00112233445566778899AABBCCDDEEFF00112233445566778899AABBCCDDEEFF\n"
      "vcan0 001#00\n";
  std::vector<FrameLogEntry> entries;
  EXPECT_EQ(round_trip(sample, &entries), sample);
  ASSERT_EQ(entries.size(), 10U);
  EXPECT_EQ(entries[0].timed_frame.time, std::chrono::nanoseconds(1'700'000'000'000'001'000));
  EXPECT_EQ(entries[0].timed_frame.channel, 0U);
  EXPECT_EQ(entries[1].timed_frame.channel, 1U) << "channels in order of first appearance";
  EXPECT_EQ(entries[1].channel_name, "vcan1");
  EXPECT_TRUE(entries[1].timed_frame.frame.fd);
  EXPECT_TRUE(entries[1].timed_frame.error_state_indicator);
  EXPECT_EQ(entries[1].timed_frame.direction, Direction::receive);
  EXPECT_EQ(entries[2].timed_frame.direction, Direction::transmit);
  EXPECT_TRUE(entries[4].timed_frame.frame.remote);
  EXPECT_EQ(entries[5].classic_dlc, 9U);
  EXPECT_TRUE(entries[6].timed_frame.error_frame) << "an id with CAN_ERR_FLAG is an error frame, not dropped";
  EXPECT_EQ(entries[6].timed_frame.frame.id, 0x4U) << "the error classes, without the flag";
  EXPECT_EQ(entries[7].classic_dlc, 0xBU);
  EXPECT_EQ(entries[8].timed_frame.frame.length, 64U);
  EXPECT_FALSE(entries[9].time_known);

  std::istringstream input(sample);
  const auto reader = reader_of(input);
  FrameLogRecord record;
  while (reader->next(record)) {
  }
  EXPECT_EQ(reader->statistics().frames, 10U);
  EXPECT_EQ(reader->statistics().error_frames, 1U);
}

TEST(CandumpFrameLog, WriterIsFormatLogLineAndTruncatesToTheMicrosecond) {
  // The recorder's output.log: start + tick * step, truncated to the microsecond, as format_log_line.
  const std::int64_t start_ns = 1'700'000'000'123'456'000;
  const std::int64_t step_ns = 333'333;
  FrameLogEntry entry;
  entry.timed_frame.frame.id = 0x3F0;
  entry.timed_frame.frame.length = 2;
  entry.timed_frame.frame.data[0] = 0xAB;
  entry.channel_name = "vcan0";
  entry.time_known = true;
  for (std::int64_t tick : {0, 1, 2, 3, 299'999}) {
    const std::int64_t time = start_ns + tick * step_ns;
    entry.timed_frame.time = std::chrono::nanoseconds(time);
    CandumpRecord expected;
    expected.timestamp =
        CandumpTimestamp{time / 1'000'000'000, static_cast<std::uint32_t>(time % 1'000'000'000 / 1000)};
    expected.interface = "vcan0";
    expected.frame = entry.timed_frame.frame;
    EXPECT_EQ(format_candump_log_line(entry, "vcan0"), format_log_line(expected)) << tick;
  }
}

TEST(CandumpFrameLog, ListingIsRead) {
  const std::string listing =
      "  vcan0  123   [4]  DE AD BE EF\n"
      " (1700000000.009000)  vcan0  RX B E  12345678  [12]  00 01 02 03 04 05 06 07 08 09 0A 0B\n"
      "  vcan1  110   [4]  remote request\n"
      "  vcan0  7FF   [2]  01 02   '..'\n";
  EXPECT_EQ(round_trip(listing),
            "vcan0 123#DEADBEEF\n"
            "(1700000000.009000) vcan0 12345678##3000102030405060708090A0B R\n"
            "vcan1 110#R4\n"
            "vcan0 7FF#0102\n");
}

TEST(CandumpFrameLog, BlankLinesAndTheTextAsWrittenAreKept) {
  std::istringstream input("(1.000000) can0 123#00\r\n\n  \nnot a frame\n  can0  124   [1]  01");
  FrameLogReadOptions options;
  options.lenient = true;
  const auto reader = reader_of(input, std::move(options));
  FrameLogRecord record;
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::frame);
  EXPECT_EQ(record.text, "(1.000000) can0 123#00") << "line end removed";
  EXPECT_EQ(record.location.column, 12U) << "frames: the column of the channel name";
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::other);
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.text, "  ");
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::skipped);
  EXPECT_EQ(record.location.line, 4U);
  EXPECT_EQ(record.location.byte_offset, 28U);
  EXPECT_EQ(record.text, "not a frame");
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::frame);
  EXPECT_EQ(record.location.line, 5U);
  EXPECT_TRUE(record.unterminated) << "no final line end";
  EXPECT_FALSE(reader->next(record));
  EXPECT_EQ(reader->statistics().records, 5U);
  EXPECT_EQ(reader->statistics().other, 2U);
  ASSERT_EQ(reader->problems().size(), 1U);
  EXPECT_EQ(reader->problems()[0].location()->line, 4U);
}

TEST(CandumpFrameLog, EveryBadLineIsAnErrorAtItsLineAndColumn) {
  struct Case {
    std::string line;
    std::string where;  // line:column
    const char* says;
  };
  const std::vector<Case> cases = {
      {"(1.000000 vcan0 123#00", "3:1", "not closed"},
      {"(1.0x0000) vcan0 123#00", "3:1", "seconds.microseconds"},
      {"(1.000000)", "3:11", "missing interface"},
      {"vcan0", "3:6", "missing frame"},
      {"(1.000000) vcan0 123", "3:18", "length in brackets"},
      {"(1.000000) vcan0 1234#00", "3:18", "3 hex digits"},
      {"(1.000000) vcan0 8FF#00", "3:18", "above 7FF"},
      {"(1.000000) vcan0 3FFFFFFG#00", "3:18", "hex digits"},
      {"(1.000000) vcan0 E0000000#00", "3:18", "bits above 29"},
      {"(1.000000) vcan0 123#0", "3:22", "pairs of hex digits"},
      {"(1.000000) vcan0 123#001122334455667788", "3:38", "more than 8"},
      {"(1.000000) vcan0 123##", "3:23", "flags nibble"},
      {"(1.000000) vcan0 123##1001122334455667788", "3:24", "CAN FD payload length"},
      {"(1.000000) vcan0 123#RX", "3:23", "one hex digit"},
      {"(1.000000) vcan0 123#00_9", "3:24", "classic frame of 8 bytes"},
      {"(1.000000) vcan0 123#00 X", "3:25", "unexpected 'X'"},
      {"(1.000000) vcan0 20000080##1EE", "3:18", "error frame"},
      {"  vcan0  RX B", "3:10", "incomplete -x"},
      {"  vcan0  RX X E 123 [1] 00", "3:13", "'B' or '-'"},
      {"  vcan0  123   4  00", "3:16", "length in brackets"},
      {"  vcan0  123   [99]  00", "3:16", "not 0..64"},
      {"  vcan0  123   [9]  00", "3:16", "above 8"},
      {"  vcan0  123   [13]  00", "3:16", "not a CAN FD payload length"},
      {"  vcan0  RX B - 123   [4]  00 00 00 00", "3:10", "classic CAN frame"},
      {"  vcan0  123   [4]  {9}  00 00 00 00", "3:21", "raw DLC"},
      {"  vcan0  123   [4]  DE AD BE", "3:29", "byte 4 is missing"},
      {"  vcan0  123   [1]  00 extra", "3:24", "unexpected 'extra'"},
      {"  vcan0  123   [12]  remote request", "3:16", "remote request on a CAN FD"},
      {"(9223372036.000000) vcan0 123#00", "3:1", "past 2262"},
      {std::string(2000, 'x'), "3:1025", "longer than 1024 bytes"},
  };
  for (const Case& test_case : cases) {
    const std::string text = "(1.000000) vcan0 100#00\n\n" + test_case.line + "\n(2.000000) vcan0 100#00\n";
    const std::string error = error_of(text);
    EXPECT_EQ(error.rfind("test.log:" + test_case.where + ": error: ", 0), 0U) << test_case.line << " -> " << error;
    EXPECT_NE(error.find(test_case.says), std::string::npos) << test_case.line << " -> " << error;
  }
  EXPECT_EQ(error_of("(1.000000) vcan0 100#00\n(1.000000) vcan0 100#0"),
            "test.log:2:22: error: truncated last line (no line end): data must be pairs of hex digits");
}

TEST(CandumpFrameLog, ChannelsGivenByTheCallerAndTheirLimit) {
  FrameLogReadOptions options;
  options.channels = ChannelNames({"vcan1", "vcan0"});
  std::istringstream input("(1.000000) vcan0 100#00\n(1.000000) vcan1 100#00\n");
  const auto reader = reader_of(input, options);
  FrameLogRecord record;
  ASSERT_TRUE(reader->next_frame(record));
  EXPECT_EQ(record.entry.timed_frame.channel, 1U);
  ASSERT_TRUE(reader->next_frame(record));
  EXPECT_EQ(record.entry.timed_frame.channel, 0U);

  EXPECT_EQ(error_of("(1.000000) vcan0 100#00\n (2.000000) can9 100#00\n", options),
            "test.log:2:13: error: channel 'can9' is not one of the channels given (vcan1, vcan0)");

  std::string many;
  for (std::size_t index = 0; index <= ChannelNames::max_channels; ++index) {
    many += "(1.000000) bus" + std::to_string(index) + " 100#00\n";
  }
  EXPECT_NE(error_of(many).find("test.log:257:12: error: channel 'bus256' is one too many"), std::string::npos);
}

TEST(CandumpFrameLog, LenientListsTheFirstProblemsAndCountsThemAll) {
  std::string text;
  for (int index = 0; index < 50; ++index) text += "garbage\n(1.000000) vcan0 100#00\n";
  std::istringstream input(text);
  FrameLogReadOptions options;
  options.lenient = true;
  options.max_listed_problems = 10;
  const auto reader = reader_of(input, std::move(options));
  FrameLogRecord record;
  std::size_t frames = 0;
  while (reader->next_frame(record)) ++frames;
  EXPECT_EQ(frames, 50U);
  EXPECT_EQ(reader->statistics().skipped, 50U);
  ASSERT_EQ(reader->problems().size(), 10U);
  EXPECT_EQ(std::string(reader->problems()[9].what()).rfind("test.log:19:8: error: missing frame", 0), 0U)
      << reader->problems()[9].what();
}

// A line of `"(1.000000) vcan0 " + " x" * pairs` and a good line after it, made as it is read.
class LongLineBuffer : public std::streambuf {
 public:
  explicit LongLineBuffer(std::size_t pairs) : pairs_(pairs) {}

 protected:
  int_type underflow() override {
    std::size_t count = 0;
    while (count < chunk_.size() && stage_ < 3) {
      if (stage_ == 0 || stage_ == 2) {
        const std::string_view text = stage_ == 0 ? "(1.000000) vcan0" : "\n(2.000000) vcan0 123#00\n";
        const std::size_t take = std::min(text.size() - position_, chunk_.size() - count);
        text.copy(chunk_.data() + count, take, position_);
        count += take;
        position_ += take;
        if (position_ == text.size()) {
          ++stage_;
          position_ = 0;
        }
      } else {
        chunk_[count++] = position_ % 2 == 0 ? ' ' : 'x';
        if (++position_ == 2 * pairs_) {
          ++stage_;
          position_ = 0;
        }
      }
    }
    if (count == 0) return traits_type::eof();
    setg(chunk_.data(), chunk_.data(), chunk_.data() + count);
    return traits_type::to_int_type(chunk_[0]);
  }

 private:
  std::size_t pairs_;
  int stage_ = 0;
  std::size_t position_ = 0;
  std::array<char, 4096> chunk_{};
};

TEST(CandumpFrameLog, AFiftyMegabyteLineIsRejectedInBoundedMemory) {
  constexpr std::size_t pairs = 25 * 1024 * 1024;  // 50 MB of ' x'
  {
    LongLineBuffer buffer(pairs);
    std::istream input(&buffer);
    const test_support::AllocationCounter counter;
    std::string error;
    try {
      const auto reader = reader_of(input);
      FrameLogRecord record;
      while (reader->next(record)) {
      }
    } catch (const FrameLogError& caught) {
      error = caught.what();
    }
    EXPECT_EQ(error.rfind("test.log:1:1025: error: the line is longer than 1024 bytes", 0), 0U) << error;
    EXPECT_LT(counter.bytes(), 256U * 1024) << "bytes allocated to read a 50 MB line";
  }
  LongLineBuffer buffer(pairs);
  std::istream input(&buffer);
  FrameLogReadOptions options;
  options.lenient = true;
  const test_support::AllocationCounter counter;
  const auto reader = reader_of(input, std::move(options));
  FrameLogRecord record;
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::skipped);
  EXPECT_TRUE(record.text.empty()) << "an over-long line is not kept";
  ASSERT_TRUE(reader->next(record));
  EXPECT_EQ(record.kind, FrameLogRecordKind::frame);
  EXPECT_EQ(record.location.line, 2U);
  EXPECT_EQ(record.location.byte_offset, 16U + 2 * pairs + 1);
  EXPECT_FALSE(reader->next(record));
  EXPECT_LT(counter.largest_allocation(), 128U * 1024);
  EXPECT_LT(counter.bytes(), 256U * 1024);
}

TEST(FrameLogFormats, ChosenByContentThenByExtension) {
  EXPECT_EQ(detect_frame_log_format("(1.000000) vcan0 123#00\n", "drive.bin").name, "candump") << "by content";
  EXPECT_EQ(detect_frame_log_format("\n\n  vcan0  123   [1]  00\n", "-").name, "candump") << "after blank lines";
  EXPECT_EQ(detect_frame_log_format("", "<stdin>").name, "candump") << "an empty input is an empty log";
  EXPECT_EQ(detect_frame_log_format(std::string_view("\x00\x01\x02", 3), "drive.LOG").name, "candump")
      << "by extension (any case) when the content says nothing";
  EXPECT_EQ(detect_frame_log_format(std::string_view("LOGG\x90\x00", 6), "drive.dat").name, "blf") << "signature";
  EXPECT_EQ(detect_frame_log_format("date Tue Nov 14 22:13:20.000 2023\n", "drive.log").name, "asc")
      << "an ASC header wins over the extension";
  try {
    detect_frame_log_format(std::string_view("\x7f"
                                             "ELF\x00\x01",
                                             6),
                            "drive.dat");
    ADD_FAILURE() << "binary content without a known extension was taken";
  } catch (const FrameLogError& error) {
    EXPECT_EQ(std::string(error.what()),
              "drive.dat: error: not a frame log this build reads, by its content nor by its extension (formats: "
              "candump, asc, blf)");
  }
  std::istringstream input("(1.000000) vcan0 123#00\n");
  EXPECT_THROW(open_frame_log_reader(input, "x.log", {}, "mdf4"), FrameLogError) << "unknown format by name";
  std::ostringstream output;
  EXPECT_THROW(open_frame_log_writer(output, "drive.dat"), FrameLogError) << "no format for the extension";
  EXPECT_NO_THROW(open_frame_log_writer(output, "drive.dat", "candump"));
  EXPECT_EQ(frame_log_format_names(), "candump, asc, blf");
}

TEST(FrameLogFormats, TheSniffedHeadIsReadAgainByTheReader) {
  std::istringstream input("\n(1.000000) vcan0 123#00\n(2.000000) vcan0 124#01\n");
  const auto reader = reader_of(input);
  FrameLogRecord record;
  ASSERT_TRUE(reader->next_frame(record));
  EXPECT_EQ(record.location.line, 2U);
  EXPECT_EQ(record.entry.timed_frame.frame.id, 0x123U);
  ASSERT_TRUE(reader->next_frame(record));
  EXPECT_EQ(record.entry.timed_frame.frame.id, 0x124U);
}

TEST(FrameLogFormats, FilesThatCannotBeOpenedSayWhy) {
  try {
    open_frame_log_reader(std::filesystem::path("/nonexistent/drive.log"));
    ADD_FAILURE() << "no error";
  } catch (const FrameLogError& error) {
    EXPECT_EQ(std::string(error.what()), "/nonexistent/drive.log: error: cannot open: No such file or directory");
  }
  EXPECT_THROW(open_frame_log_reader(std::filesystem::path("/")), FrameLogError);
  EXPECT_THROW(open_frame_log_writer(std::filesystem::path("/nonexistent/out.log")), FrameLogError);
}

// An output that fails every write, as a full disk does.
class FullDisk : public std::streambuf {
 protected:
  int_type overflow(int_type) override { return traits_type::eof(); }
  std::streamsize xsputn(const char*, std::streamsize) override { return 0; }
};

TEST(CandumpFrameLog, WriterReportsWhatItCannotWrite) {
  FullDisk disk;
  std::ostream full(&disk);
  FrameLogEntry entry;
  entry.channel_name = "vcan0";
  const auto failing = open_frame_log_writer(full, "out.log");
  EXPECT_THROW(failing->write(entry), FrameLogError);

  std::ostringstream output;
  FrameLogWriteOptions options;
  options.channels = ChannelNames({"vcan0", "vcan1"});
  const auto writer = open_frame_log_writer(output, "out.log", {}, std::move(options));
  entry.channel_name.clear();
  entry.timed_frame.channel = 1;
  writer->write(entry);
  EXPECT_EQ(output.str(), "vcan1 000#\n") << "the writer's channel names name an entry without one";
  entry.timed_frame.channel = 2;
  EXPECT_THROW(writer->write(entry), FrameLogError) << "a channel without a name";
  entry.channel_name = "vcan 0";
  EXPECT_THROW(writer->write(entry), FrameLogError) << "a space would split the line";
  entry.channel_name = "vcan0";
  entry.time_known = true;
  entry.timed_frame.time = std::chrono::nanoseconds(-1);
  EXPECT_THROW(writer->write(entry), FrameLogError) << "candump has no negative stamps";
  entry.timed_frame.time = {};
  entry.timed_frame.frame.fd = true;
  entry.timed_frame.frame.remote = true;
  EXPECT_THROW(writer->write(entry), FrameLogError) << "no remote CAN FD frames";
  writer->close();
  entry.timed_frame.frame.fd = false;
  entry.timed_frame.frame.remote = false;
  EXPECT_THROW(writer->write(entry), FrameLogError) << "after close";
}

TEST(ChannelNames, LearntInOrderOfFirstAppearanceOrGiven) {
  ChannelNames learnt;
  EXPECT_EQ(learnt.resolve("can1"), 0U);
  EXPECT_EQ(learnt.resolve("can0"), 1U);
  EXPECT_EQ(learnt.resolve("can1"), 0U);
  EXPECT_EQ(*learnt.name(1), "can0");
  EXPECT_EQ(learnt.name(2), nullptr);
  ChannelNames given({"vehicle", "sensor"});
  EXPECT_EQ(given.find("sensor"), 1U);
  EXPECT_EQ(given.resolve("other"), std::nullopt);
  EXPECT_FALSE(given.accepts_new_names());
}

}  // namespace
}  // namespace hilemu::can
