// The parts around the session: rate-limited logging of notices, the status frame's latency
// window, the status frame's timing page, and the example ECU's frames as the core sees them.

#include <array>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ostream_sink.h>

#include "can/candump_format.hpp"
#include "realtime/histogram.hpp"
#include "tests/hilemu/core_support.hpp"
#include "hil/live/notice_log.hpp"
#include "hil/live/timing_window.hpp"

namespace hilemu::hil {
namespace {

using namespace testing;
using ::testing::HasSubstr;

std::size_t count_lines(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++count;
  return count;
}

TEST(NoticeLog, AFloodOfBadFramesCostsAFewLinesAndASummaryNotOneLineEach) {
  std::ostringstream text;
  auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(text));
  NoticeLog log(vehicle_mapping(), logger, 4096, std::chrono::seconds(60), 3);
  Notice notice;
  notice.kind = NoticeKind::bad_crc;
  notice.input = 0;
  notice.frame = input_frame("DRIVER_STEERING", {}, 0);
  for (int index = 0; index < 1000; ++index) log.publish(notice);
  notice.kind = NoticeKind::input_timed_out;
  log.publish(notice);
  log.stop();
  const std::string output = text.str();
  EXPECT_EQ(count_lines(output, "bad CRC 0x"), 3U) << output;
  EXPECT_EQ(count_lines(output, "... and 997 more 'bad CRC' for DRIVER_STEERING"), 1U) << output;
  EXPECT_EQ(count_lines(output, "no valid frame for 100 ms"), 1U) << "another kind has its own budget";
}

TEST(NoticeLog, AFullQueueDropsAndSaysSo) {
  std::ostringstream text;
  auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(text));
  NoticeLog log(vehicle_mapping(), logger, 8);
  Notice notice;
  notice.kind = NoticeKind::unknown_id;
  for (int index = 0; index < 20; ++index) log.publish(notice);
  EXPECT_GE(log.dropped(), 10U);
  log.stop();
  EXPECT_NE(text.str().find("notices were not logged (the log queue was full)"), std::string::npos) << text.str();
}

TEST(NoticeLog, AWrongLengthNoticeSaysWhatIsWrongWithTheFrame) {
  Notice notice;
  notice.kind = NoticeKind::wrong_length;
  notice.input = 0;
  notice.expected = 8;
  notice.frame = input_frame("DRIVER_STEERING", {}, 0);
  ASSERT_EQ(vehicle_mapping().inputs.at(0).name, "DRIVER_STEERING");
  ASSERT_FALSE(vehicle_mapping().inputs.at(0).message->is_fd());

  notice.frame.fd = true;
  notice.actual = 8;
  EXPECT_THAT(
      describe(notice, vehicle_mapping()),
      HasSubstr("DRIVER_STEERING (0x100): a CAN FD frame, the database says a classic frame of 8 bytes: frame "))
      << "not '8 bytes, expected 8'";
  notice.frame.fd = false;
  notice.frame.remote = true;
  EXPECT_THAT(describe(notice, vehicle_mapping()), HasSubstr("DRIVER_STEERING (0x100): a remote frame: frame "));
  notice.frame.remote = false;
  notice.frame.length = 4;
  notice.actual = 4;
  EXPECT_THAT(describe(notice, vehicle_mapping()), HasSubstr("DRIVER_STEERING (0x100): 4 bytes, expected 8: frame "));
  EXPECT_THAT(describe(notice, vehicle_mapping()), HasSubstr(" not applied"));
}

TEST(TimingWindow, FiguresOfTheLastWindowOnlyNotSinceStart) {
  static realtime::LogLinearHistogram histogram;
  for (int index = 0; index < 1000; ++index) histogram.record(900'000);  // a bad first second: 900 us
  const auto earlier = std::make_unique<realtime::HistogramSnapshot>(histogram.snapshot());
  for (int index = 0; index < 990; ++index) histogram.record(40'000);  // then 40 us ...
  for (int index = 0; index < 10; ++index) histogram.record(120'000);  // ... with 1 % at 120 us
  const auto later = std::make_unique<realtime::HistogramSnapshot>(histogram.snapshot());
  const WindowFigures window = window_figures(*earlier, *later);
  EXPECT_EQ(window.samples, 1000U);
  EXPECT_NEAR(static_cast<double>(window.p99), 40'000.0, 40'000.0 / 200.0) << "rank 990 of 1000 is still 40 us";
  EXPECT_NEAR(static_cast<double>(window.max), 120'000.0, 120'000.0 / 128.0) << "not the 900 us of the first window";
}

TEST(StatusFrame, TheTimingPageShowsTheFiguresInMicroseconds) {
  auto session = make_session();
  session->set_timing({42e-6, 80e-6, 3, 1});
  for (std::uint64_t tick = 0; tick < 7; ++tick) session->tick(tick, {});
  const auto sent = testing::frames_of(session->tick(7, {}));
  const auto status = frames_with_id({sent.begin(), sent.end()}, 0x3F0);
  ASSERT_EQ(status.size(), 1U);
  EXPECT_EQ(decoded(status[0], "EMULATOR_STATUS", "StatusPage"), 0.0);
  EXPECT_EQ(decoded(status[0], "EMULATOR_STATUS", "WakeupLatencyP99"), 42.0);
  EXPECT_EQ(decoded(status[0], "EMULATOR_STATUS", "WakeupLatencyMax"), 80.0);
  EXPECT_EQ(decoded(status[0], "EMULATOR_STATUS", "OverrunCount"), 3.0);
}

TEST(ExampleEcu, ItsFramesPassTheCoresCrcAndCounterChecks) {
  // tools/example_ecu.py computes CRC8H2F with python3-crcmod, independently of Boost.CRC.
  const std::string command =
      std::string("/usr/bin/python3 -c \"import sys; sys.path.insert(0, '") + HILEMU_SOURCE_DIR +
      "/tools'); import example_ecu as e\n"
      "for i in range(20): m = e.encode('DRIVER_STEERING', i, SteeringWheelAngleCommand=12.5); "
      "print('%03X#%s' % (m.arbitration_id, bytes(m.data).hex().upper()))\n"
      "m = e.encode('ESC_BRAKE_REQUEST', 0, BrakeRequestActive=1, BrakePressureRequestRL=12.3); "
      "print('%03X#%s' % (m.arbitration_id, bytes(m.data).hex().upper()))\" 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::vector<can::TimedFrame> frames;
  std::array<char, 256> line{};
  std::string output;
  while (std::fgets(line.data(), line.size(), pipe)) {
    output += line.data();
    std::string text(line.data());
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    const auto parsed = can::parse_cansend_frame(text);
    if (parsed) frames.push_back({parsed.record->frame, {}});
  }
  if (pclose(pipe) != 0 && frames.empty())
    GTEST_SKIP() << "python3-can or python3-crcmod missing (tools/setup): " << output;
  ASSERT_EQ(frames.size(), 21U) << output;
  auto session = make_session();
  session->tick(0, frames);
  EXPECT_EQ(session->inputs().statistics().applied, 21U);
  EXPECT_EQ(session->inputs().statistics().bad_crc, 0U);
  EXPECT_EQ(session->inputs().statistics().bad_counter, 0U);
  EXPECT_NEAR(session->vehicle_inputs().steering_wheel_angle, 12.5 * 3.141592653589793 / 180.0, 1e-9);
  EXPECT_TRUE(session->vehicle_inputs().esc.active);
  EXPECT_NEAR(session->vehicle_inputs().esc.brake_pressure[2], 12.3e5, 1e-6);
}

}  // namespace
}  // namespace hilemu::hil
