// A regression set: recorded drives replayed with --check as one sweep. The report must name every
// recording that no longer replays identically, with the difference decoded as `hilemu replay
// --check` prints it, and the sweep's exit status must be 1 so that CI fails.

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class RegressionSet : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"drive_a", "drive_b"}) {
      const auto run = testing::record_in_process(root_ / "recordings" / name,
                                                  testing::load_schedule(testing::shipped_drive_log(), 200ms), 200);
      ASSERT_EQ(run.recorded.dropped_ticks, 0U);
    }
    testing::write_file(root_ / "regression.toml",
                        "[sweep]\nname = \"drives\"\n\n[base]\nreplay = [\"recordings/drive_*\"]\n");
  }
  // One recorded yaw-rate frame changed, as a different model version would send it.
  void change_a_recorded_frame(const std::string& recording) {
    const fs::path output = root_ / "recordings" / recording / "output.log";
    std::string text = testing::read_file(output);
    const std::size_t at = text.find(" 210#", text.find(" 210#") + 1);
    ASSERT_NE(at, std::string::npos);
    text[at + 9] = text[at + 9] == '7' ? '8' : '7';
    testing::write_file(output, text);
  }
  std::string sweep_run() {
    return "sweep run '" + (root_ / "regression.toml").string() + "' --jobs 2 --out '" + (root_ / "out").string() + "'";
  }
  testing::ScratchDirectory root_{"hilemu_regression_set"};
};

TEST_F(RegressionSet, IdenticalReplaysPassWithOneCasePerRecordingInNameOrder) {
  const auto plan = testing::run_hilemu("sweep plan '" + (root_ / "regression.toml").string() + "'");
  EXPECT_EQ(plan.output, "0\trecording=recordings/drive_a\n1\trecording=recordings/drive_b\n");
  const auto result = testing::run_hilemu(sweep_run());
  EXPECT_EQ(result.status, 0) << result.output;
  const std::string csv = testing::read_file(root_ / "out" / "report.csv");
  EXPECT_NE(csv.find("0,ok,recordings/drive_a,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("1,ok,recordings/drive_b,"), std::string::npos) << csv;
}

TEST_F(RegressionSet, ADifferingRecordingFailsTheSetWithItsDifferenceDecoded) {
  change_a_recorded_frame("drive_b");
  const auto result = testing::run_hilemu(sweep_run());
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_NE(result.output.find("failed: --indices 1"), std::string::npos) << result.output;
  const std::string summary = testing::read_file(root_ / "out" / "summary.md");
  EXPECT_NE(summary.find("### Case 1: recordings/drive_b (failed)"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("### Case 0"), std::string::npos) << "drive_a replays identically\n" << summary;
  for (const char* decoded : {"first difference: tick ", "YAW_ACCEL (0x210)", "<- differs", "YawRate"}) {
    EXPECT_NE(summary.find(decoded), std::string::npos) << decoded << "\n" << summary;
  }
  // Named as the plan names it, not where this machine keeps it: reports from two machines compare.
  EXPECT_NE(summary.find("recordings/drive_b/output.log:"), std::string::npos) << summary;
  EXPECT_EQ(summary.find(root_.path().string()), std::string::npos) << summary;
  const std::string json = testing::read_file(root_ / "out" / "report.json");
  EXPECT_NE(json.find("\"failed\": [1]"), std::string::npos) << json;
}

}  // namespace
}  // namespace hilemu::hil
