// Vector BLF (can/blf_log.hpp): candump -> BLF -> candump is byte-identical on the shipped drive and
// on the CAN FD + error-frame sample; objects written by other tools' layouts (CAN_MESSAGE2,
// CAN_FD_MESSAGE, 10 us times, uncompressed containers, an object split between two containers,
// top-level objects) read; every broken structure is located by byte offset, and what can be
// skipped is skipped and counted when lenient; unknown object types are counted, never fatal.

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <sstream>

#include "can/blf_log.hpp"
#include "can/candump_log.hpp"
#include "tests/can/vector_log_support.hpp"

namespace hilemu::can {
namespace {

using testing::convert;
using testing::read_error;
using testing::source_file;

void put(std::string& bytes, std::uint64_t value, int size) {
  for (int i = 0; i < size; ++i) bytes.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

// A BLF built by hand: header (start 2023-11-14 22:13:20.000 UTC), then the given top-level bytes.
std::string file_header() {
  std::string bytes = "LOGG";
  put(bytes, 144, 4);
  bytes.append(8, '\0');
  put(bytes, 0, 8);
  put(bytes, 0, 8);
  put(bytes, 0, 8);
  for (const int field : {2023, 11, 2, 14, 22, 13, 20, 0}) put(bytes, static_cast<std::uint64_t>(field), 2);
  bytes.append(144 - bytes.size(), '\0');
  return bytes;
}

// One object with a version 1 header; time in `unit` (2: ns, 1: 10 us); padded by size % 4.
std::string object(std::uint32_t type, const std::string& body, std::uint64_t time, std::uint32_t unit = 2) {
  std::string bytes = "LOBJ";
  put(bytes, 32, 2);
  put(bytes, 1, 2);
  put(bytes, 32 + body.size(), 4);
  put(bytes, type, 4);
  put(bytes, unit, 4);
  put(bytes, 0, 4);
  put(bytes, time, 8);
  bytes += body;
  bytes.append((32 + body.size()) % 4, '\0');
  return bytes;
}

std::string can_message(std::uint16_t channel, std::uint32_t id, const std::string& data, std::uint8_t flags = 0) {
  std::string body;
  put(body, channel, 2);
  put(body, flags, 1);
  put(body, data.size(), 1);
  put(body, id, 4);
  body += data;
  body.append(16 - body.size(), '\0');
  return body;
}

std::string container(const std::string& objects, bool compress = true) {
  std::string data = objects;
  if (compress) {
    uLongf size = compressBound(static_cast<uLong>(objects.size()));
    data.resize(size);
    compress2(reinterpret_cast<Bytef*>(data.data()), &size, reinterpret_cast<const Bytef*>(objects.data()),
              static_cast<uLong>(objects.size()), 6);
    data.resize(size);
  }
  std::string bytes = "LOBJ";
  put(bytes, 16, 2);
  put(bytes, 1, 2);
  put(bytes, 32 + data.size(), 4);
  put(bytes, 10, 4);
  put(bytes, compress ? 2 : 0, 2);
  bytes.append(6, '\0');
  put(bytes, objects.size(), 4);
  bytes.append(4, '\0');
  bytes += data;
  bytes.append((32 + data.size()) % 4, '\0');
  return bytes;
}

std::vector<std::string> candump_lines(const std::string& blf, FrameLogReadOptions options = {},
                                       FrameLogStatistics* statistics = nullptr) {
  std::istringstream input(blf);
  const auto reader = open_frame_log_reader(input, "test.blf", std::move(options));
  std::vector<std::string> lines;
  FrameLogRecord record;
  while (reader->next_frame(record)) lines.push_back(format_candump_log_line(record.entry, record.entry.channel_name));
  if (statistics != nullptr) *statistics = reader->statistics();
  return lines;
}

TEST(BlfFrameLog, ShippedDriveRoundTripsThroughBlfByteForByte) {
  const std::string drive = source_file("tests/hilemu/data/drive_60s.log");
  const std::string blf = convert(drive, "blf");
  EXPECT_TRUE(blf.starts_with("LOGG"));
  EXPECT_LT(blf.size(), drive.size() / 4) << "zlib containers";
  EXPECT_TRUE(convert(blf, "candump") == drive) << "candump -> BLF -> candump differs";
}

TEST(BlfFrameLog, FdRemoteErrorFramesDirectionsAndChannelNamesRoundTrip) {
  const std::string sample = source_file("tests/can/data/fd_and_errors.log");
  EXPECT_EQ(convert(convert(sample, "blf"), "candump"), sample);
}

TEST(BlfFrameLog, ReadsOtherToolsLayouts) {
  // CAN_MESSAGE2 in 10 us units in an uncompressed container, CAN_FD_MESSAGE (python-can's), a
  // CAN_MESSAGE split over two compressed containers, and a top-level CAN_MESSAGE.
  std::string message2 = can_message(2, 0x80000000U | 0x1234567U, std::string("\x01\x02", 2), 0x01);
  message2.append(8, '\0');  // frame length, bit count, reserved
  std::string fd;
  put(fd, 1, 2);
  put(fd, 0, 1);
  put(fd, 9, 1);  // DLC 9: 12 bytes
  put(fd, 0x321, 4);
  put(fd, 0, 4);
  put(fd, 0, 1);
  put(fd, 0x03, 1);  // EDL, BRS
  put(fd, 12, 1);
  fd.append(5, '\0');
  fd += std::string("ABCDEFGHIJKL");
  fd.append(64 - 12, '\0');
  const std::string split = object(1, can_message(1, 0x7FF, "xyz"), 3'000'000);
  const std::string blf = file_header() + container(object(86, message2, 100, 1), false) +
                          container(object(100, fd, 2'000'000) + split.substr(0, 20)) + container(split.substr(20)) +
                          object(1, can_message(1, 0x10, ""), 4'000'000);
  FrameLogStatistics statistics;
  const std::vector<std::string> lines = candump_lines(blf, {}, &statistics);
  const std::vector<std::string> expected = {
      "(1700000000.001000) 2 01234567#0102 T",
      "(1700000000.002000) 1 321##14142434445464748494A4B4C R",
      "(1700000000.003000) 1 7FF#78797A R",
      "(1700000000.004000) 1 010# R",
  };
  EXPECT_EQ(lines, expected);
  EXPECT_EQ(statistics.skipped, 0U);
}

TEST(BlfFrameLog, UnknownObjectTypesAreCountedNotFatal) {
  const std::string blf = file_header() + container(object(999, "unknown", 0) + object(1, can_message(1, 1, "a"), 5) +
                                                    object(20, std::string(40, 'e'), 6));
  FrameLogStatistics statistics;
  EXPECT_EQ(candump_lines(blf, {}, &statistics).size(), 1U);
  EXPECT_EQ(statistics.other, 2U);
}

TEST(BlfFrameLog, BrokenStructuresAreErrorsAtTheirByteOffset) {
  const std::string good = file_header() + container(object(1, can_message(1, 1, "a"), 5));
  EXPECT_EQ(read_error("LOGX" + good.substr(4), {}, "blf"),
            "test: byte offset 0: error: wrong signature: a BLF file starts with 'LOGG'");
  EXPECT_EQ(read_error(good.substr(0, 50)), "test: byte offset 0: error: truncated file header: 50 of 72 bytes");
  std::string wrong_object = good;
  wrong_object[144] = 'X';
  EXPECT_EQ(read_error(wrong_object), "test: byte offset 144: error: wrong signature: an object starts with 'LOBJ'");
  EXPECT_EQ(read_error(good.substr(0, good.size() - 8)),
            "test: byte offset 144: error: object size past the end: a container of " +
                std::to_string(good.size() - 144 - (good.size() - 144) % 4 + 0) + " bytes declared, the file ends " +
                std::to_string(good.size() - 8 - 144) + " bytes into it");
  EXPECT_EQ(read_error(good.substr(0, 150)),
            "test: byte offset 144: error: truncated object: 6 bytes of its 16-byte header");
  std::string small = good;
  small[152] = 8;  // object size 8 < 16
  small[153] = small[154] = small[155] = 0;
  EXPECT_EQ(read_error(small), "test: byte offset 144: error: object size 8 is smaller than its header");
}

TEST(BlfFrameLog, BadZlibIsSkippedAndCountedWhenLenientAndTimesGoingBackAreReadInFileOrder) {
  std::string bad = container(object(1, can_message(1, 2, "b"), 10));
  bad[40] ^= 0x55;  // inside the deflate stream
  const std::string blf = file_header() + container(object(1, can_message(1, 1, "a"), 20)) + bad +
                          container(object(1, can_message(1, 3, "c"), 5) + object(1, can_message(1, 4, "d"), 30));
  EXPECT_NE(read_error(blf).find("test: byte offset "), std::string::npos);
  EXPECT_NE(read_error(blf).find(": error: bad zlib stream"), std::string::npos) << read_error(blf);
  FrameLogReadOptions lenient;
  lenient.lenient = true;
  FrameLogStatistics statistics;
  const std::vector<std::string> lines = candump_lines(blf, lenient, &statistics);
  const std::vector<std::string> expected = {"(1700000000.000000) 1 001#61 R", "(1700000000.000000) 1 003#63 R",
                                             "(1700000000.000000) 1 004#64 R"};
  EXPECT_EQ(lines, expected) << "the bad container is left out, the frame earlier than the one before is not";
  EXPECT_EQ(statistics.skipped, 1U);
  // python-can's writer puts several buses' frames in the order they came: a BLF from any tool is read
  // in file order, each frame at its own time.
  const std::string backwards = file_header() + container(object(1, can_message(1, 1, "a"), 2'000'000) +
                                                          object(1, can_message(2, 3, "c"), 500'000));
  const std::vector<std::string> in_file_order = {"(1700000000.002000) 1 001#61 R", "(1700000000.000500) 2 003#63 R"};
  EXPECT_EQ(candump_lines(backwards), in_file_order);
}

// A CAN_ERROR_EXT written by Vector's tools holds the id and data of the frame that failed, not
// SocketCAN error classes: read as a plain bus error (class 0x80, zero bytes), as asc2log reads an
// ErrorFrame. Only after hilemu's APP_TEXT "error frames as SocketCAN" (which its writer puts before
// its first error frame) are the fields classes and detail, so hilemu's own error frames round-trip.
TEST(BlfFrameLog, AVectorErrorFrameIsAPlainBusErrorAndHilemusOwnKeepItsClasses) {
  std::string error_ext;
  put(error_ext, 1, 2);                             // channel
  put(error_ext, 0, 2);                             // length
  put(error_ext, 0x0E, 4);                          // flags
  put(error_ext, 0xA2, 1);                          // ECC
  put(error_ext, 5, 1);                             // position
  put(error_ext, 8, 1);                             // DLC
  put(error_ext, 0, 1);                             // reserved
  put(error_ext, 273726, 4);                        // frame length, ns
  put(error_ext, 0x3BE, 4);                         // the id of the frame that failed
  put(error_ext, 0, 2);                             // flags ext
  put(error_ext, 0, 2);                             // reserved
  error_ext += "\x7D\x0F\xE7\x05\x42\x40\x0C\x80";  // its data
  const std::string vector_blf = file_header() + container(object(73, error_ext, 1'000'000));
  const std::vector<std::string> bus_error = {"(1700000000.001000) 1 20000080#0000000000000000 R"};
  EXPECT_EQ(candump_lines(vector_blf), bus_error);

  const std::string own = "(1700000000.001000) vcan0 20000004#0004000000000000\n";
  EXPECT_EQ(convert(convert(own, "blf"), "candump"), own) << "hilemu's declared classes come back";
}

// python-can's candump writer leaves out an error frame's zero bytes (`20000080#`); an error frame is
// 8 bytes on the bus (CAN_ERR_DLC), so every writer writes the ones not given as zeros.
TEST(BlfFrameLog, AnErrorFrameWithItsZeroBytesLeftOutIsWrittenInEveryFormat) {
  const std::string short_error = "(1700000000.001000) vcan0 20000080#\n";
  const std::string whole = "(1700000000.001000) vcan0 20000080#0000000000000000\n";
  EXPECT_EQ(convert(short_error, "candump"), whole);
  EXPECT_EQ(convert(convert(short_error, "blf"), "candump"), whole);
  EXPECT_NE(convert(short_error, "asc").find("1  ErrorFrame\n"), std::string::npos) << convert(short_error, "asc");
}

// A recording's input.log of two buses is in the order the loop took the frames, each bus drained in
// turn: vcan1's frame received before vcan0's comes after it. The replay needs that order, so the
// writer keeps it (after hilemu's APP_TEXT "times may go back") and hilemu's reader reads it as it is.
TEST(BlfFrameLog, AFrameEarlierThanTheOneBeforeIsWrittenInTheOrderGivenAndReadsBackSo) {
  const std::string log =
      "(1700000000.000800) vcan0 100#01\n"
      "(1700000000.000200) vcan1 200#02\n"  // earlier than the line before, and than the first line's millisecond
      "(1700000000.001100) vcan0 100#03\n"
      "(1700000000.000900) vcan1 200#04\n";  // goes back a second time: declared once
  const std::string blf = convert(log, "blf");
  EXPECT_EQ(read_error(blf), "no error") << "strict: the declaration allows times to go back";
  EXPECT_EQ(convert(blf, "candump"), log) << "candump -> BLF -> candump keeps the order and every time";
  std::istringstream input(blf);
  const auto reader = open_frame_log_reader(input, "test.blf");
  FrameLogRecord record;
  while (reader->next(record)) {
  }
  EXPECT_EQ(reader->statistics().frames, 4U);
  EXPECT_EQ(reader->statistics().other, 4U) << "two channel names, direction unknown, one times may go back";
}

// The header's start date is the earliest time of the first container (its millisecond), so an entry
// before the first one's millisecond still fits; once that container is written an earlier time cannot
// be an object's (unsigned) offset and is refused, naming the start.
TEST(BlfFrameLog, WriterRefusesOnlyATimeBeforeTheStartOfAContainerAlreadyWritten) {
  FrameLogEntry entry;
  entry.channel_name = "vcan0";
  entry.time_known = true;
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "out.blf");
  entry.timed_frame.time = std::chrono::seconds(100);
  writer->write(entry);
  entry.timed_frame.time = std::chrono::milliseconds(99'500);
  writer->write(entry);
  writer->flush();  // the first container: start 99.500 s
  entry.timed_frame.time = std::chrono::milliseconds(99'600);
  writer->write(entry);
  entry.timed_frame.time = std::chrono::milliseconds(99'400);
  try {
    writer->write(entry);
    ADD_FAILURE() << "a time before the written start was accepted";
  } catch (const FrameLogError& error) {
    EXPECT_NE(std::string(error.what()).find("is before the log's start 99500000000 ns"), std::string::npos)
        << error.what();
  }
  writer->close();
  EXPECT_EQ(convert(output.str(), "candump"),
            "(100.000000) vcan0 000#\n(99.500000) vcan0 000#\n(99.600000) vcan0 000#\n");
}

}  // namespace
}  // namespace hilemu::can
