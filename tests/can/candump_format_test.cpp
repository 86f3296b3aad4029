// candump / cansend text forms: every form can-utils writes is read back into the same frame,
// timestamps stay exact integers, and bad lines say what is wrong and where.

#include <gtest/gtest.h>

#include <sstream>

#include "can/candump_format.hpp"

namespace hilemu::can {
namespace {

CandumpRecord parsed(std::string_view line) {
  const CandumpParseResult result = parse_candump_line(line);
  EXPECT_TRUE(result) << line << ": " << result.error << " (column " << result.column << ")";
  return result.record.value_or(CandumpRecord{});
}

std::vector<std::uint8_t> payload(const Frame& frame) {
  return {frame.data.begin(), frame.data.begin() + frame.length};
}

TEST(CandumpLog, ClassicFrameWithTimestampAndInterface) {
  const CandumpRecord record = parsed("(1700000000.123456) vcan0 123#DEADBEEF\n");
  EXPECT_EQ(record.style, CandumpStyle::log);
  ASSERT_TRUE(record.timestamp.has_value());
  EXPECT_EQ(record.timestamp->seconds, 1700000000);
  EXPECT_EQ(record.timestamp->microseconds, 123456U);
  EXPECT_EQ(record.interface, "vcan0");
  EXPECT_EQ(record.frame.id, 0x123U);
  EXPECT_FALSE(record.frame.extended);
  EXPECT_EQ(payload(record.frame), (std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(record.direction, CandumpDirection::unknown);
}

TEST(CandumpLog, TimestampsAreExactIntegersEvenWhereADoubleWouldRound) {
  // 1700000000.000001 is not representable as a double; the record keeps it exactly.
  const CandumpRecord record = parsed("(1700000000.000001) can0 7FF#");
  EXPECT_EQ(record.timestamp->microseconds, 1U);
  EXPECT_EQ(format_log_line(record), "(1700000000.000001) can0 7FF#");
  EXPECT_EQ(parsed("(12.5) can0 001#00").timestamp->microseconds, 500000U) << "fewer digits are scaled exactly";
  EXPECT_FALSE(parse_candump_line("(1.1234567) can0 001#00")) << "beyond microseconds would be lost";
}

TEST(CandumpLog, ExtendedFdRemoteAndDirectionForms) {
  const CandumpRecord extended = parsed("(1.000000) can1 18DAF110#11.2233.44");
  EXPECT_TRUE(extended.frame.extended);
  EXPECT_EQ(extended.frame.id, 0x18DAF110U);
  EXPECT_EQ(payload(extended.frame), (std::vector<std::uint8_t>{0x11, 0x22, 0x33, 0x44}));

  const CandumpRecord fd = parsed("(1.000000) can0 120##3001122334455667788990011");
  EXPECT_TRUE(fd.frame.fd);
  EXPECT_TRUE(fd.frame.bitrate_switch);
  EXPECT_TRUE(fd.error_state_indicator);
  EXPECT_EQ(fd.frame.length, 12U);

  const CandumpRecord remote = parsed("(1.000000) can0 110#R4");
  EXPECT_TRUE(remote.frame.remote);
  EXPECT_EQ(remote.frame.length, 4U);

  const CandumpRecord transmitted = parsed("(1.000000) can0 110#00 T");
  EXPECT_EQ(transmitted.direction, CandumpDirection::transmit);
  EXPECT_EQ(parsed("(1.000000) can0 110#00 R").direction, CandumpDirection::receive);

  const CandumpRecord dlc = parsed("(1.000000) can0 110#0011223344556677_C");
  EXPECT_EQ(dlc.classic_dlc, 12U);
}

TEST(CandumpLog, ErrorFramesAreRecognisedByTheirFlag) {
  const CandumpRecord record = parsed("(1.000000) can0 20000080#0000000000000000");
  EXPECT_TRUE(record.error_frame);
  EXPECT_EQ(record.frame.id, 0x80U);
  EXPECT_EQ(format_log_line(record), "(1.000000) can0 20000080#0000000000000000");
}

TEST(CandumpLog, FormattingReproducesTheLineByteForByte) {
  for (const char* line : {"(1700000000.123456) vcan0 123#DEADBEEF", "(0.000000) can0 18DAF110#1122",
                           "(5.000100) can0 120##1AABB", "(5.000100) can0 120##0", "(1.000000) can0 110#R",
                           "(1.000000) can0 110#R4", "(1.000000) can0 110#00 T", "(1.000000) can0 5AA#"}) {
    EXPECT_EQ(format_log_line(parsed(line)), line);
  }
}

TEST(CandumpListing, DefaultCandumpOutput) {
  const CandumpRecord record = parsed("  vcan0  123   [4]  DE AD BE EF");
  EXPECT_EQ(record.style, CandumpStyle::listing);
  EXPECT_FALSE(record.timestamp.has_value());
  EXPECT_EQ(record.interface, "vcan0");
  EXPECT_EQ(record.frame.id, 0x123U);
  EXPECT_FALSE(record.frame.fd);
  EXPECT_EQ(payload(record.frame), (std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE, 0xEF}));
}

TEST(CandumpListing, TimestampsExtraInfoFdAsciiAndRemote) {
  const CandumpRecord absolute = parsed(" (1700000000.123456)  vcan0  12345678   [2]  01 02");
  EXPECT_EQ(absolute.timestamp->seconds, 1700000000);
  EXPECT_TRUE(absolute.frame.extended);
  const CandumpRecord delta = parsed(" (000.000250)  vcan0  123   [0] ");
  EXPECT_EQ(delta.timestamp->seconds, 0);
  EXPECT_EQ(delta.timestamp->microseconds, 250U);
  const CandumpRecord dated = parsed(" (2023-11-14 22:13:20.123456)  vcan0  123   [1]  01");
  EXPECT_FALSE(dated.timestamp.has_value()) << "no time zone: kept as text only";
  EXPECT_EQ(dated.timestamp_text, "2023-11-14 22:13:20.123456");
  const CandumpRecord extra = parsed("  vcan0  TX B E  123  [12]  00 01 02 03 04 05 06 07 08 09 0A 0B");
  EXPECT_EQ(extra.direction, CandumpDirection::transmit);
  EXPECT_TRUE(extra.frame.fd);
  EXPECT_TRUE(extra.frame.bitrate_switch);
  EXPECT_TRUE(extra.error_state_indicator);
  EXPECT_EQ(extra.frame.length, 12U);
  EXPECT_TRUE(parsed("  vcan0  123  [08]  00 01 02 03 04 05 06 07").frame.fd) << "two-digit length: CAN FD";
  EXPECT_EQ(parsed("  vcan0  123   [3]  31 32 33   '123'").frame.length, 3U);
  EXPECT_EQ(parsed("  vcan0  123   [3]  31 20 33   '1 3'").frame.data[1], 0x20);
  EXPECT_EQ(parsed("  vcan0  123   [8] {C}  00 01 02 03 04 05 06 07").classic_dlc, 12U) << "candump -8";
  const CandumpRecord remote = parsed("  vcan0  123   [4]  remote request");
  EXPECT_TRUE(remote.frame.remote);
  EXPECT_EQ(remote.frame.length, 4U);
  EXPECT_EQ(format_log_line(parsed(" (1700000000.123456)  vcan0  123   [2]  01 02")),
            "(1700000000.123456) vcan0 123#0102");
}

TEST(CandumpErrors, SayWhatIsWrongAndWhere) {
  struct Case {
    const char* line;
    std::size_t column;
    const char* says;
  };
  const Case cases[] = {
      {"(1.000000) vcan0 1234#00", 18, "3 hex digits"},
      {"(1.000000) vcan0 8FF#00", 18, "above 7FF"},
      {"(1.000000) vcan0 123#0", 22, "pairs of hex digits"},
      {"(1.000000) vcan0 123#001122334455667788", 38, "more than 8"},
      {"(1.000000) vcan0 123##1001122334455667788", 24, "CAN FD payload length"},
      {"(1.000000 vcan0 123#00", 1, "not closed"},
      {"(1.0x0000) vcan0 123#00", 1, "seconds.microseconds"},
      {"  vcan0  123   [4]  DE AD BE", 29, "byte 4 is missing"},
      {"  vcan0  123   [9]  00", 16, "above 8"},
      {"  vcan0  123   4  00", 16, "length in brackets"},
      {"  vcan0  123   [1]  00 extra", 24, "unexpected 'extra'"},
      {"(1.000000) vcan0 123#00 X", 25, "unexpected 'X'"},
      {"vcan0", 6, "missing frame"},
      {"(1.000000) vcan0 20000080##1EE", 18, "error frame"},
      {"(1.000000) vcan0 60000080#00", 18, "bits above 29"},
  };
  for (const Case& test_case : cases) {
    const CandumpParseResult result = parse_candump_line(test_case.line);
    EXPECT_FALSE(result) << test_case.line;
    EXPECT_EQ(result.column, test_case.column) << test_case.line << ": " << result.error;
    EXPECT_NE(result.error.find(test_case.says), std::string::npos) << test_case.line << ": " << result.error;
  }
}

TEST(CansendFormat, IdsPayloadsAndFlagsAsCansendExpects) {
  Frame frame;
  frame.id = 0x100;
  frame.length = 2;
  frame.data[0] = 0xAB;
  frame.data[1] = 0x01;
  EXPECT_EQ(format_cansend_frame(frame), "100#AB01");
  frame.extended = true;
  EXPECT_EQ(format_cansend_frame(frame), "00000100#AB01") << "29-bit ids always have 8 digits";
  frame.fd = true;
  EXPECT_EQ(format_cansend_frame(frame), "00000100##0AB01");
  frame.bitrate_switch = true;
  EXPECT_EQ(format_cansend_frame(frame), "00000100##1AB01");
  const CandumpParseResult back = parse_cansend_frame("00000100##1AB01");
  ASSERT_TRUE(back);
  EXPECT_EQ(back.record->frame, frame);
}

}  // namespace
}  // namespace hilemu::can
