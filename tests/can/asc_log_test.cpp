// Vector ASC (can/asc_log.hpp): candump -> ASC -> candump is byte-identical on the shipped drive and
// on the CAN FD + error-frame sample; traces as CANoe writes them (dec base, relative times, 12-hour
// and German dates, symbolic names, events that are no frames) read with exact times; every bad
// line is located at line:column, or skipped and counted when lenient.

#include <gtest/gtest.h>

#include <sstream>

#include "can/asc_log.hpp"
#include "tests/can/vector_log_support.hpp"

namespace hilemu::can {
namespace {

using testing::convert;
using testing::read_error;
using testing::source_file;

std::vector<FrameLogEntry> entries_of(const std::string& text, FrameLogStatistics* statistics = nullptr) {
  std::istringstream input(text);
  const auto reader = open_frame_log_reader(input, "trace.asc", {}, "asc");
  std::vector<FrameLogEntry> entries;
  FrameLogRecord record;
  while (reader->next_frame(record)) entries.push_back(record.entry);
  if (statistics != nullptr) *statistics = reader->statistics();
  return entries;
}

TEST(AscFrameLog, ShippedDriveRoundTripsThroughAscByteForByte) {
  const std::string drive = source_file("tests/hilemu/data/drive_60s.log");
  const std::string asc = convert(drive, "asc");
  EXPECT_TRUE(asc.starts_with("date Tue Nov 14 22:13:20.000 2023\nbase hex  timestamps absolute\n"))
      << asc.substr(0, 200);
  EXPECT_TRUE(convert(asc, "candump") == drive) << "candump -> ASC -> candump differs";
}

TEST(AscFrameLog, FdRemoteErrorFramesDirectionsAndChannelNamesRoundTrip) {
  const std::string sample = source_file("tests/can/data/fd_and_errors.log");
  const std::string asc = convert(sample, "asc");
  EXPECT_EQ(convert(asc, "candump"), sample);
  EXPECT_NE(asc.find("// hilemu: channel 2 is can1\n"), std::string::npos) << asc;
  EXPECT_NE(asc.find(" 1  ErrorFrame  SocketCAN 20000004#0004000000000000\n"), std::string::npos) << asc;
  EXPECT_NE(asc.find(" 2  ErrorFrame\n"), std::string::npos) << "a plain bus error is Vector's bare ErrorFrame";
  EXPECT_NE(asc.find("CANFD   2 Tx        321                                  1 0 9 12 00 01"), std::string::npos);
}

TEST(AscFrameLog, ReadsACanoeTraceWithExactTimes) {
  const std::string trace =
      "date Tue Nov 14 10:13:20.250 pm 2023\n"
      "base dec  timestamps relative\n"
      "no internal events logged\n"
      "// version 9.0.0\n"
      "Begin Triggerblock Tue Nov 14 10:13:20.500 pm 2023\n"
      "   0.000000 Start of measurement\n"
      "   0.001000 1  291             Rx   d 4 222 173 190 239  Length = 240000 BitCount = 124 ID = 291\n"
      "   0.000001 2  Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%\n"
      "   0.000500 2  1234567x        Tx   r 8\n"
      "   0.000000 CANFD   1 Rx        321  EngineData                       1 1 9 12 0 1 2 3 4 5 6 7 8 9 a b"
      "   130000  130    3000 0 0 0 0 0\n"
      "   0.000002 1  ErrorFrame ECC: 10100010\n"
      "End TriggerBlock\n";
  FrameLogStatistics statistics;
  const std::vector<FrameLogEntry> entries = entries_of(trace, &statistics);
  ASSERT_EQ(entries.size(), 4U);
  const std::int64_t start = 1'700'000'000'500'000'000;  // the trigger block's date, UTC
  EXPECT_EQ(entries[0].timed_frame.time.count(), start + 1'000'000);
  EXPECT_EQ(entries[0].timed_frame.frame.id, 291U) << "base dec";
  EXPECT_EQ(entries[0].timed_frame.frame.data[3], 239U);
  EXPECT_EQ(entries[0].channel_name, "1");
  EXPECT_EQ(entries[1].timed_frame.time.count(), start + 1'501'000) << "relative: after the statistic line too";
  EXPECT_TRUE(entries[1].timed_frame.frame.remote);
  EXPECT_TRUE(entries[1].timed_frame.frame.extended);
  EXPECT_EQ(entries[1].timed_frame.frame.id, 1234567U);
  EXPECT_EQ(entries[1].timed_frame.direction, Direction::transmit);
  EXPECT_EQ(entries[1].channel_name, "2");
  EXPECT_TRUE(entries[2].timed_frame.frame.fd);
  EXPECT_EQ(entries[2].timed_frame.frame.id, 0x321U) << "a CANFD line is hex under base dec too";
  EXPECT_TRUE(entries[2].timed_frame.frame.bitrate_switch);
  EXPECT_TRUE(entries[2].timed_frame.error_state_indicator);
  EXPECT_EQ(entries[2].timed_frame.frame.length, 12U);
  EXPECT_EQ(entries[2].timed_frame.frame.data[11], 11U);
  EXPECT_TRUE(entries[3].timed_frame.error_frame);
  EXPECT_EQ(entries[3].timed_frame.frame.id, 0x80U) << "a bare ErrorFrame is a bus error, as asc2log reads it";
  EXPECT_EQ(statistics.other, 8U) << "header lines, the start, the statistic line, the end: counted as other";
}

// CANoe on a German Windows writes its ANSI code page: March is "M\xe4r" (Windows-1252), not UTF-8.
TEST(AscFrameLog, AGermanMarchInWindows1252IsMarch) {
  const std::vector<FrameLogEntry> entries = entries_of(
      "date Mi M\xe4r 06 07:05:09 2024\nbase hex  timestamps absolute\n"
      "   0.500000 1  123             Rx   d 1 00\n");
  ASSERT_EQ(entries.size(), 1U);
  EXPECT_EQ(entries[0].timed_frame.time.count(), 1'709'708'709'500'000'000);
}

TEST(AscFrameLog, GermanDatesAndAFdLineWithEdlClearAreRead) {
  const std::string trace =
      "date Di Okt 03 07:05:09 2023\n"
      "base hex  timestamps absolute\n"
      "   1.500000 CANFD   3 Rx        123                                  0 0 4  4 01 02 03 04 0 0 0 0 0 0 0 0\n";
  const std::vector<FrameLogEntry> entries = entries_of(trace);
  ASSERT_EQ(entries.size(), 1U);
  EXPECT_EQ(entries[0].timed_frame.time.count(), 1'696'316'709'000'000'000 + 1'500'000'000);
  EXPECT_FALSE(entries[0].timed_frame.frame.fd) << "flags 0: EDL clear, a classic frame on a CAN FD channel";
  EXPECT_EQ(entries[0].channel_name, "3");
}

// CANoe writes the id and the bytes of a CANFD line in hex whatever the header's base (a CANoe 11
// trace under `base dec`: decimal classic lines, hex CANFD lines), and asc2log reads them so; read in
// decimal, "fc" would be refused and "10 20" taken for 0x0A 0x14, silently.
TEST(AscFrameLog, ACanfdLineIsHexUnderBaseDecWhereTheClassicLinesAreDecimal) {
  const std::string trace =
      "date Mon Jun 4 12:04:42.117 pm 2018\n"
      "base dec  timestamps absolute\n"
      "   1.000000 5  469744131x      Rx   d 2 135 129  Length = 273726 BitCount = 141 ID = 469744131x\n"
      "   1.000100 CANFD   2 Rx         fc  ESC_51                           1 0 2  2 10 ce   299015  524   "
      "323000 c81a7d76 50a00150\n";
  const std::vector<FrameLogEntry> entries = entries_of(trace);
  ASSERT_EQ(entries.size(), 2U);
  EXPECT_EQ(entries[0].timed_frame.frame.id, 469744131U);
  EXPECT_EQ(entries[0].timed_frame.frame.data[0], 135U);
  EXPECT_EQ(entries[1].timed_frame.frame.id, 0xFCU);
  EXPECT_TRUE(entries[1].timed_frame.frame.fd) << "flags 0x323000: EDL set";
  EXPECT_EQ(entries[1].timed_frame.frame.data[0], 0x10U);
  EXPECT_EQ(entries[1].timed_frame.frame.data[1], 0xCEU);
}

// A CANFD line with EDL (flags bit 12) clear is a classic frame: its DLC is a classic one (d gives 8
// bytes, kept as the frame's DLC), a remote request (bit 4) has length 0 on the line and asks for its
// DLC's bytes, and the BRS/ESI columns mean nothing (CANoe writes ESI 1 on such a request). A length
// over 8 is FD whatever the flags. A classic remote line may lack its DLC before the trailer.
TEST(AscFrameLog, ClassicFramesInCanfdLinesAndARemoteRequestWithoutItsDlcAreRead) {
  const std::string trace =
      "date Sam Sep 30 15:06:13.191 2017\n"
      "base hex  timestamps absolute\n"
      "   1.000000 CANFD   1 Rx        123                                   0 0 d  8 01 02 03 04 05 06 07 08   "
      "104812  132   0 a800f6c9\n"
      "   1.100000 CANFD   3 Tx     50005x                                0 1 5 0 140000 73 200050 7a60\n"
      "   1.200000 CANFD   4 Rx        4EE                                   0 1 f 64" +
      [] {
        std::string bytes;
        for (int i = 0; i < 64; ++i) bytes += " 00";
        return bytes;
      }() +
      "  0 0 0\n"
      "   2.520002 3 200 Tx r Length = 1704000 BitCount = 145 ID = 512\n";
  const std::vector<FrameLogEntry> entries = entries_of(trace);
  ASSERT_EQ(entries.size(), 4U);
  EXPECT_FALSE(entries[0].timed_frame.frame.fd);
  EXPECT_EQ(entries[0].timed_frame.frame.length, 8U);
  EXPECT_EQ(entries[0].classic_dlc, 13U);
  EXPECT_EQ(entries[0].timed_frame.frame.data[7], 8U);
  EXPECT_FALSE(entries[1].timed_frame.frame.fd);
  EXPECT_TRUE(entries[1].timed_frame.frame.remote);
  EXPECT_EQ(entries[1].timed_frame.frame.length, 5U) << "the DLC a remote request asks for";
  EXPECT_FALSE(entries[1].timed_frame.error_state_indicator);
  EXPECT_TRUE(entries[2].timed_frame.frame.fd);
  EXPECT_EQ(entries[2].timed_frame.frame.length, 64U);
  EXPECT_TRUE(entries[3].timed_frame.frame.remote);
  EXPECT_EQ(entries[3].timed_frame.frame.id, 0x200U);
  EXPECT_EQ(entries[3].timed_frame.frame.length, 0U);
}

// Events of other buses can be long (an Ethernet packet, a J1939 transport message: thousands of
// bytes on one line): a line over the limit that is no CAN event is passed over as other, so the
// CAN frames around it are read; a CAN line that long is still an error.
TEST(AscFrameLog, ALongLineOfAnotherBusIsOtherAndALongCanLineAnError) {
  const std::string head = "date Tue Nov 14 22:13:20.000 2023\nbase hex  timestamps absolute\n";
  std::string packet;
  for (int i = 0; i < 1500; ++i) packet += " 5a";
  const std::string trace = head + "   1.000000 1  123             Rx   d 1 00\n   1.100000 ETH 1 Rx 5dc:" + packet +
                            "\n   1.200000 1  123             Rx   d 1 01\n";
  FrameLogStatistics statistics;
  const std::vector<FrameLogEntry> entries = entries_of(trace, &statistics);
  ASSERT_EQ(entries.size(), 2U);
  EXPECT_EQ(entries[1].timed_frame.frame.data[0], 1U);
  EXPECT_EQ(statistics.skipped, 0U);
  EXPECT_NE(read_error(head + "   1.000000 1  123             Rx   d 8" + packet + "\n")
                .find("test:3:1025: error: the line is longer than 1024 bytes"),
            std::string::npos)
      << read_error(head + "   1.000000 1  123             Rx   d 8" + packet + "\n");
}

// An error frame is 8 bytes on the bus (CAN_ERR_DLC): one whose detail gives fewer is read with the
// others zero, so that it is written back as it was read (the round-trip fuzzer found the difference).
TEST(AscFrameLog, AnErrorFrameDetailOfFewerThanEightBytesIsReadAsEight) {
  const std::vector<FrameLogEntry> entries = entries_of(
      "date Tue Nov 14 22:13:20.000 2023\nbase hex  timestamps absolute\n"
      "   0.003000 2  ErrorFrame  SocketCAN 20000100#85\n");
  ASSERT_EQ(entries.size(), 1U);
  EXPECT_EQ(entries[0].timed_frame.frame.length, 8U);
  EXPECT_EQ(entries[0].timed_frame.frame.data[0], 0x85U);
  EXPECT_EQ(entries[0].timed_frame.frame.data[1], 0U);
}

TEST(AscFrameLog, BadLinesAreLocatedAtLineAndColumn) {
  const std::string head = "date Tue Nov 14 22:13:20.000 2023\nbase hex  timestamps absolute\n";
  EXPECT_EQ(read_error(head + "   0.000100 1  123             Rx   d 4 DE AD BE\n"),
            "test:3:49: error: expected data byte 4 of 4 (hex)");
  EXPECT_EQ(read_error(head + "   0.000100 1  800             Rx   d 1 00\n"),
            "test:3:16: error: expected an identifier (hex, 'x' after a 29-bit one), up to 7FF");
  EXPECT_EQ(read_error(head + "   0.000100 CANFD   1 Rx  123 1 0 9 8 00 00 00 00 00 00 00 00\n"),
            "test:3:35: error: DLC 9 does not give 8 bytes");
  EXPECT_EQ(read_error(head + "   0.000100 CANFD   1 Rx  123 0 0 9 7 00 00 00 00 00 00 00 0 0 0\n"),
            "test:3:35: error: DLC 9 does not give 7 bytes")
      << "EDL clear: a classic DLC, and 7 bytes is none of 9's";
  EXPECT_EQ(read_error(head + "   0.000100 CANFD   1 Rx  123 0 0 2 2 00 00 0 0 10\n"),
            "test:3:37: error: a remote request (RTR flag) with data bytes");
  EXPECT_EQ(read_error("date Tue Nov 34 22:13:20.000 2023\n"),
            "test:1:6: error: expected a date like 'Tue Nov 14 10:13:20.000 pm 2023'");
}

TEST(AscFrameLog, LenientSkipsBadLinesAndCountsThem) {
  const std::string trace =
      "date Tue Nov 14 22:13:20.000 2023\nbase hex  timestamps absolute\n"
      "   0.000100 1  123             Rx   d 4 DE AD BE\n"
      "   0.000200 1  124             Rx   d 1 01\n"
      "   0.000300 1  125             Rx   q 1 01\n";
  std::istringstream input(trace);
  FrameLogReadOptions options;
  options.lenient = true;
  const auto reader = open_frame_log_reader(input, "trace.asc", std::move(options));
  FrameLogRecord record;
  std::size_t frames = 0;
  while (reader->next_frame(record)) ++frames;
  EXPECT_EQ(frames, 1U);
  EXPECT_EQ(reader->statistics().skipped, 2U);
  ASSERT_EQ(reader->problems().size(), 2U);
  EXPECT_EQ(std::string(reader->problems()[1].what()),
            "trace.asc:5:37: error: expected 'd' (data frame) or 'r' (remote request)");
}

TEST(AscFrameLog, TheFormatIsChosenByItsHeaderWhateverTheExtension) {
  std::istringstream input("date Tue Nov 14 22:13:20.000 2023\n   0.5 1  7  Rx d 1 05\n");
  const auto reader = open_frame_log_reader(input, "trace.log");
  FrameLogRecord record;
  ASSERT_TRUE(reader->next_frame(record));
  EXPECT_EQ(record.entry.timed_frame.time.count(), 1'700'000'000'500'000'000);
}

TEST(AscFrameLog, WriterRefusesWhatAscCannotCarry) {
  FrameLogEntry entry;
  entry.channel_name = "vcan0";
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "out.asc");
  EXPECT_THROW(writer->write(entry), FrameLogError) << "no time stamp";
  entry.time_known = true;
  entry.timed_frame.time = std::chrono::seconds(100);
  writer->write(entry);
  entry.timed_frame.time = std::chrono::seconds(99);
  EXPECT_THROW(writer->write(entry), FrameLogError) << "before the trace's start";
  entry.timed_frame.time = std::chrono::seconds(101);
  entry.channel_name = "a b";
  EXPECT_THROW(writer->write(entry), FrameLogError) << "a name with a space";
}

}  // namespace
}  // namespace hilemu::can
