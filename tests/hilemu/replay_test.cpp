// `hilemu replay` (label unit): byte-identical output run after run and on a loaded machine, the
// pinned SHA-256 of the shipped drive's output, and the command line as a user meets it (refusals
// of changed files, overrides, --check's report, --lenient).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "can/frame_log_formats.hpp"

#include "tests/hilemu/replay_support.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/sha256.hpp"

namespace hilemu::hil {
namespace {

// A 2 GB address-space limit for the child process: a replay that allocated per simulated tick would
// fail under it. AddressSanitizer reserves terabytes of shadow address space at start, so its builds
// run the same command without the limit (the exit status and message are still checked).
std::string address_space_limit() {
#if defined(__SANITIZE_ADDRESS__)
  return "";
#else
  return "ulimit -v 2000000;";
#endif
}

using namespace std::chrono_literals;
using testing::run_hilemu;
using testing::ScratchDirectory;

// The SHA-256 of `hilemu replay tests/hilemu/data/drive_60s.log --out OUT` (semar_t, two-track,
// 1 ms, 0 km/h, the shipped DBC and mapping). It changes whenever the model's numerics, the
// mapping, the DBC or the output scheduling change anything in the bytes sent. That may be right:
// then update it deliberately, in the commit that changes the numbers, and say why there:
//   build/release/tools/hilemu/hilemu replay tests/hilemu/data/drive_60s.log --out - | sha256sum
constexpr const char* pinned_drive_output_sha256 = "d585938cbbb682ae7aef8a766442704d4e8cf42f064e3411d3dd0e5f2101abe2";
constexpr const char* how_to_update =
    "the replay output of tests/hilemu/data/drive_60s.log changed. If the change of the model numerics (or mapping, "
    "DBC, scheduling) is intended, update pinned_drive_output_sha256 in tests/hilemu/replay_test.cpp to the value "
    "of `build/release/tools/hilemu/hilemu replay tests/hilemu/data/drive_60s.log --out - | sha256sum` and say in "
    "that commit why the output changed";

TEST(Replay, TheShippedDriveGivesByteIdenticalOutputThreeTimesInARow) {
  const std::string first = testing::replay_plain_log(testing::shipped_drive_log());
  ASSERT_GT(first.size(), 1'000'000U) << "60 s of output frames";
  for (int run = 2; run <= 3; ++run) {
    EXPECT_TRUE(testing::replay_plain_log(testing::shipped_drive_log()) == first) << "run " << run << " differs";
  }
}

TEST(Replay, ALoadedMachineChangesNothing) {
  const std::string quiet = testing::replay_plain_log(testing::shipped_drive_log());
  // Busy threads on every core (and then some) while the replay runs: preemption, cache and
  // frequency effects must not reach the bytes (nothing reads a clock, nothing races).
  std::atomic<bool> stop{false};
  std::vector<std::thread> burners;
  const unsigned count = std::max(2U, std::thread::hardware_concurrency()) + 1;
  for (unsigned index = 0; index < count; ++index) {
    burners.emplace_back([&stop] {
      volatile double sink = 1.0;
      while (!stop.load(std::memory_order_relaxed)) sink = sink * 1.0000001 + 1e-9;
    });
  }
  const std::string loaded = testing::replay_plain_log(testing::shipped_drive_log());
  std::string concurrent;
  std::thread other([&concurrent] { concurrent = testing::replay_plain_log(testing::shipped_drive_log()); });
  other.join();
  stop = true;
  for (std::thread& burner : burners) burner.join();
  EXPECT_TRUE(loaded == quiet) << "the replay under load differs";
  EXPECT_TRUE(concurrent == quiet) << "the replay on another thread under load differs";
}

TEST(Replay, TheShippedDrivesOutputHasThePinnedSha256) {
  EXPECT_EQ(sha256_hex(testing::replay_plain_log(testing::shipped_drive_log())), pinned_drive_output_sha256)
      << how_to_update;
}

TEST(Replay, ASinkGetsEveryOutputAsItIsSentAndNothingIsKept) {
  const hil::Setup setup = load_setup({});
  auto kept_session = setup.make_session();
  const ReplayInput input =
      read_plain_log(testing::shipped_drive_log(), *setup.database, kept_session->step().count(), {});
  const ReplayRun kept = run_replay(*kept_session, input);
  auto streamed_session = setup.make_session();
  std::vector<OutputRecord> seen;
  const ReplayRun streamed =
      run_replay(*streamed_session, input, [&seen](const OutputRecord& output) { seen.push_back(output); });
  EXPECT_TRUE(streamed.outputs.empty()) << "a sink's outputs are not kept (memory follows the input)";
  EXPECT_EQ(streamed.frames_sent, kept.outputs.size());
  EXPECT_EQ(kept.frames_sent, kept.outputs.size());
  EXPECT_EQ(streamed.ticks_run, kept.ticks_run);
  EXPECT_EQ(sha256_hex(format_output_log(seen, input.start, input.step_ns, input.interfaces)),
            pinned_drive_output_sha256)
      << how_to_update;
}

// --- the command line ------------------------------------------------------------------------------

class ReplayCommand : public ::testing::Test {
 protected:
  // A small recording made on the in-process bus (0.5 s of the shipped drive).
  void SetUp() override {
    const auto run =
        testing::record_in_process(recording_.path(), testing::load_schedule(testing::shipped_drive_log(), 500ms), 500);
    ASSERT_EQ(run.recorded.dropped_ticks, 0U);
  }
  // Appended, not "'" + path + "'": GCC 12 -O3 reports a false -Wrestrict on that concatenation here.
  std::string dir() const {
    std::string quoted = "'";
    quoted += recording_.path().string();
    quoted += '\'';
    return quoted;
  }

  ScratchDirectory recording_{"replay-command"};
  ScratchDirectory scratch_{"replay-scratch"};
};

TEST_F(ReplayCommand, CheckOfAnUntouchedRecordingFindsNoDifferenceAndExitsZero) {
  const auto result = run_hilemu("replay " + dir() + " --check");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find(" 0 differing, 0 missing, 0 extra: identical to the recording"), std::string::npos)
      << result.output;
}

TEST_F(ReplayCommand, OutWritesTheSameBytesAsTheRecordedOutputLog) {
  const auto out = scratch_ / "out.log";
  const auto result = run_hilemu("replay " + dir() + " --out '" + out.string() + "'");
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_TRUE(testing::read_file(out) == testing::read_file(recording_.path() / "output.log"));
}

TEST_F(ReplayCommand, CheckPrintsTheFirstDifferenceWithDecodedSignalsAndExitsOne) {
  // Change one recorded yaw-rate frame (bytes 2..3: YawRate) as a different model version would.
  const auto output = recording_.path() / "output.log";
  std::string text = testing::read_file(output);
  const std::size_t at = text.find(" 210#", text.find(" 210#") + 1);
  ASSERT_NE(at, std::string::npos);
  text[at + 9] = text[at + 9] == '7' ? '8' : '7';
  testing::write_file(output, text);
  const auto result = run_hilemu("replay " + dir() + " --check");
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_NE(result.output.find("first difference: tick "), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("YAW_ACCEL (0x210)"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("output.log:"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("<- differs"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("YawRate"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("1 differing, 0 missing, 0 extra: DIFFERENT"), std::string::npos) << result.output;
  std::printf("%s", result.output.c_str());
}

TEST_F(ReplayCommand, RefusesAChangedMappingUnlessGivenExplicitlyThenWarns) {
  // The recording points at the shipped mapping: record one with a copy, then change the copy.
  ScratchDirectory copied("replay-copied");
  const auto mapping = copied / "vehicle.mapping.toml";
  testing::write_file(mapping,
                      testing::read_file(std::filesystem::path(HILEMU_SOURCE_DIR) / "dbc/hilemu_vehicle.mapping.toml"));
  SetupOptions options;
  options.mapping = mapping.string();
  const auto recording = copied / "recording";
  testing::record_in_process(recording, testing::load_schedule(testing::shipped_drive_log(), 300ms), 300, 100ms,
                             options);
  testing::write_file(mapping, testing::read_file(mapping) + "\n# edited\n");
  const auto refused = run_hilemu("replay '" + recording.string() + "' --check");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(
      refused.output.find("config.toml: error: the mapping " + mapping.string() + " has changed since the recording"),
      std::string::npos)
      << refused.output;
  const auto overridden =
      run_hilemu("replay '" + recording.string() + "' --check --mapping '" + mapping.string() + "'");
  EXPECT_NE(overridden.output.find("warning: replaying with mapping"), std::string::npos) << overridden.output;
  EXPECT_EQ(overridden.status, 0) << "a comment changes no output: " << overridden.output;
}

// The preset's digest does not cover the .tir file it names: a tire file edited after the recording
// would change the replay's physics under an unchanged preset, so the recording keeps the file's own
// digest ([tire_file]) and the replay refuses a changed file as it refuses a changed preset.
TEST_F(ReplayCommand, RefusesAChangedTireFileUnderAnUnchangedPresetUnlessTheVehicleIsGivenThenWarns) {
  ScratchDirectory copied("replay-tire-file");
  const std::filesystem::path source = HILEMU_SOURCE_DIR;
  const auto tir = copied / "s90.tir";
  testing::write_file(tir, testing::read_file(source / "emulator/tires/data/volvo_s90_245_45r18.tir"));
  std::string preset = testing::read_file(source / "emulator/presets/volvo_s90.toml");
  const std::size_t key = preset.find("tir_file = ");
  ASSERT_NE(key, std::string::npos);
  preset.replace(key, preset.find('\n', key) - key, "tir_file = \"s90.tir\"");
  const auto vehicle = copied / "s90.toml";
  testing::write_file(vehicle, preset);
  SetupOptions options;
  options.vehicle = vehicle.string();
  const auto recording = copied / "recording";
  testing::record_in_process(recording, testing::load_schedule(testing::shipped_drive_log(), 300ms), 300, 100ms,
                             options);
  const std::string config = testing::read_file(recording / "config.toml");
  EXPECT_NE(config.find("[tire_file]"), std::string::npos) << config;
  EXPECT_NE(config.find(sha256_hex(testing::read_file(tir))), std::string::npos) << config;
  const auto unchanged = run_hilemu("replay '" + recording.string() + "' --check");
  EXPECT_EQ(unchanged.status, 0) << unchanged.output;

  testing::write_file(tir, testing::read_file(tir) + "$ edited\n");
  const auto refused = run_hilemu("replay '" + recording.string() + "' --check");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("config.toml: error: the tire file " + tir.string() +
                                " (the preset's tires.tir_file) has changed since the recording"),
            std::string::npos)
      << refused.output;
  const auto overridden =
      run_hilemu("replay '" + recording.string() + "' --check --vehicle '" + vehicle.string() + "'");
  EXPECT_NE(overridden.output.find("warning: replaying with the tire file"), std::string::npos) << overridden.output;
  EXPECT_EQ(overridden.status, 0) << "a comment changes no output: " << overridden.output;
}

TEST_F(ReplayCommand, AGarbageLineInTheInputLogStopsTheReplayWithItsPositionOrIsSkippedWhenLenient) {
  const auto input = recording_.path() / "input.log";
  std::string text = testing::read_file(input);
  const std::size_t second_line = text.find('\n') + 1;
  text.insert(second_line, "this is no frame\n");
  text.erase(text.find('\n', second_line + 17) + 1,
             text.find('\n', text.find('\n', second_line + 17) + 1) - text.find('\n', second_line + 17));
  testing::write_file(input, text);
  const auto strict = run_hilemu("replay " + dir() + " --check");
  EXPECT_EQ(strict.status, 2) << strict.output;
  EXPECT_NE(strict.output.find("input.log:2:"), std::string::npos) << strict.output;
  const auto lenient = run_hilemu("replay " + dir() + " --check --lenient");
  EXPECT_NE(lenient.output.find("1 line left out (--lenient)"), std::string::npos) << lenient.output;
  EXPECT_NE(lenient.output.find("input.log:2:"), std::string::npos) << lenient.output;
}

TEST_F(ReplayCommand, AnEndTickBeyondTheSpanLimitIsALocatedErrorWithExitTwo) {
  const auto ticks = recording_.path() / "ticks.log";
  std::string text = testing::read_file(ticks);
  const std::size_t end = text.rfind("END ");
  ASSERT_NE(end, std::string::npos);
  const auto line_number = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n') + 1;
  text.replace(end, std::string::npos, "END 100000000000000 0\n");
  testing::write_file(ticks, text);
  const auto result = run_hilemu("replay " + dir() + " --check", address_space_limit());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("ticks.log:" + std::to_string(line_number) +
                               ":5: error: tick 100000000000000 spans 100000000000 s of simulated time"),
            std::string::npos)
      << result.output;
}

TEST_F(ReplayCommand, ARecordingOptionIsNotOverriddenByPlainLogOptions) {
  const auto result = run_hilemu("replay " + dir() + " --check --speed 50");
  EXPECT_EQ(result.status, 2);
  EXPECT_NE(result.output.find("--speed applies to plain logs"), std::string::npos) << result.output;
}

// --out onto a file of the recording would destroy it (issue 10.2: --check --out DIR/output.log
// overwrote the reference and reported it identical): refused, directly, through `..` or a link.
TEST_F(ReplayCommand, RefusesAnOutThatIsOrResolvesToAFileOfTheRecording) {
  const auto& directory = recording_.path();
  const std::string reference = testing::read_file(directory / "output.log");
  const std::string input = testing::read_file(directory / "input.log");
  const std::string ticks = testing::read_file(directory / "ticks.log");
  const std::string config = testing::read_file(directory / "config.toml");
  ScratchDirectory elsewhere("replay-out-link");
  std::filesystem::create_symlink(directory / "output.log", elsewhere / "link.log");
  const std::vector<std::string> outs{
      (directory / "output.log").string(), (directory / ".." / directory.filename() / "output.log").string(),
      (elsewhere / "link.log").string(),   (directory / "input.log").string(),
      (directory / "ticks.log").string(),  (directory / "config.toml").string()};
  for (const std::string& out : outs) {
    for (const std::string check : {" --check", ""}) {
      SCOPED_TRACE(out + check);
      const auto result = run_hilemu("replay " + dir() + check + " --out '" + out + "'");
      EXPECT_EQ(result.status, 2) << result.output;
      EXPECT_NE(result.output.find("of the recording being replayed: it would be overwritten"), std::string::npos)
          << result.output;
    }
  }
  EXPECT_TRUE(testing::read_file(directory / "output.log") == reference) << "the reference was overwritten";
  EXPECT_TRUE(testing::read_file(directory / "input.log") == input);
  EXPECT_TRUE(testing::read_file(directory / "ticks.log") == ticks);
  EXPECT_TRUE(testing::read_file(directory / "config.toml") == config);
}

TEST(ReplayPlainLogCommand, RefusesAnOutThatIsTheLogItself) {
  ScratchDirectory directory("replay-out-self");
  const auto log = directory / "drive.log";
  std::filesystem::copy_file(testing::shipped_drive_log(), log);
  const std::string before = testing::read_file(log);
  const auto result = run_hilemu("replay '" + log.string() + "' --duration 0.01 --out '" + log.string() + "'");
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("the log being replayed"), std::string::npos) << result.output;
  EXPECT_TRUE(testing::read_file(log) == before);
}

// The drive as the ECU team's tools exchange it, Vector BLF and ASC written by hilemu, replays to
// the same pinned output: the formats carry every frame, time and channel name the replay uses.
TEST(ReplayPlainLogCommand, TheDriveAsVectorBlfAndAscGivesThePinnedOutput) {
  ScratchDirectory scratch("replay-vector");
  for (const std::string extension : {"blf", "asc"}) {
    const auto log = scratch / ("drive." + extension);
    {
      const auto reader = can::open_frame_log_reader(testing::shipped_drive_log());
      const auto writer = can::open_frame_log_writer(log);
      can::FrameLogRecord record;
      while (reader->next_frame(record)) writer->write(record.entry);
      writer->close();
    }
    const auto out = scratch / ("out-" + extension + ".log");
    const auto result = run_hilemu("replay '" + log.string() + "' --out '" + out.string() + "'");
    ASSERT_EQ(result.status, 0) << result.output;
    EXPECT_NE(result.output.find("18001 frames received"), std::string::npos) << result.output;
    EXPECT_EQ(sha256_file(out), pinned_drive_output_sha256) << extension << ": " << how_to_update;
  }
}

// A logger of several buses writes each frame when its bus's thread hands it over, so its file is a
// little out of time order (python-can's Logger: up to tens of milliseconds). The shipped drive written
// so, each frame up to 40 ms after its place in the file, replays as if it were in order: the pinned
// output. Frames of one time stamp move together, so that their own order is the drive's.
TEST(ReplayPlainLogCommand, TheDriveWrittenOutOfTimeOrderAsTwoBusLoggersDoGivesThePinnedOutput) {
  ScratchDirectory scratch("replay-disorder");
  struct Placed {
    std::int64_t place = 0;
    std::size_t index = 0;
    can::FrameLogEntry entry;
  };
  std::vector<Placed> frames;
  {
    const auto reader = can::open_frame_log_reader(testing::shipped_drive_log());
    can::FrameLogRecord record;
    std::mt19937_64 random(7);
    std::optional<std::int64_t> stamp;
    std::int64_t delay = 0;
    while (reader->next_frame(record)) {
      const std::int64_t time = record.entry.timed_frame.time.count();
      if (time != stamp) delay = static_cast<std::int64_t>(random() % 40'000'000);
      stamp = time;
      frames.push_back({time + delay, frames.size(), record.entry});
    }
  }
  std::stable_sort(frames.begin(), frames.end(), [](const Placed& a, const Placed& b) { return a.place < b.place; });
  std::size_t displaced = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) displaced += frames[i].index != i ? 1 : 0;
  ASSERT_GT(displaced, frames.size() / 2) << "the file is out of order";
  const auto log = scratch / "drive.blf";
  {
    const auto writer = can::open_frame_log_writer(log);
    for (const Placed& frame : frames) writer->write(frame.entry);
    writer->close();
  }
  const auto out = scratch / "out.log";
  const auto result = run_hilemu("replay '" + log.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("frames are stamped earlier than a frame before them (by at most 0.0"),
            std::string::npos)
      << result.output;
  EXPECT_EQ(sha256_file(out), pinned_drive_output_sha256) << how_to_update;
  const auto refused = run_hilemu("replay '" + log.string() + "' --reorder-window 0 --out '" + out.string() + "'");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("the log goes back in time further than the reorder window of 0 s"), std::string::npos)
      << refused.output;
}

TEST(ReplayPlainLogCommand, WritesThePinnedOutputAndTheSummary) {
  ScratchDirectory scratch("replay-plain");
  const auto out = scratch / "out.log";
  const auto result = run_hilemu("replay '" + testing::shipped_drive_log().string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("18001 frames received"), std::string::npos) << result.output;
  EXPECT_EQ(sha256_file(out), pinned_drive_output_sha256) << how_to_update;
}

TEST(ReplayPlainLogCommand, ATimeJumpOf1_7e9SecondsIsALocatedErrorWithExitTwoFastAndInLittleMemory) {
  ScratchDirectory scratch("replay-jump");
  const auto log = scratch / "jump.log";
  testing::write_file(
      log, "(1000000000.000000) vcan0 100#8500000000000000\n(2700000000.000000) vcan0 100#8500000000000000\n");
  const auto started = std::chrono::steady_clock::now();
  const auto result = run_hilemu("replay '" + log.string() + "' --out /dev/null", address_space_limit());
  EXPECT_LT(std::chrono::steady_clock::now() - started, 5s);
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_NE(result.output.find("jump.log:2:2: error: this frame is at tick 1700000000000: the log (from line 1) "
                               "spans 1700000000 s of simulated time, more than the limit of 3600 s (--max-duration S "
                               "to allow more)"),
            std::string::npos)
      << result.output;
}

TEST(ReplayPlainLogCommand, MaxDurationRaisesTheSpanLimitAndLowersIt) {
  ScratchDirectory scratch("replay-max-duration");
  const auto log = scratch / "gap.log";
  const std::string frame = " vcan0 100#8500000000000000\n";
  // A gap of 1e4 s is refused by default (one hour), at once.
  testing::write_file(log, "(1000000000.000000)" + frame + "(1000010000.000000)" + frame);
  const auto refused = run_hilemu("replay '" + log.string() + "' --out /dev/null");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("gap.log:2:2: error: this frame is at tick 10000000: the log (from line 1) spans "
                                "10000 s of simulated time, more than the limit of 3600 s"),
            std::string::npos)
      << refused.output;
  // Both ways on a 2 s gap (accepting the 1e4 s gap with --max-duration 20000 takes seconds).
  testing::write_file(log, "(1000000000.000000)" + frame + "(1000000002.000000)" + frame);
  const auto below = run_hilemu("replay '" + log.string() + "' --out /dev/null --max-duration 1.5");
  EXPECT_EQ(below.status, 2) << below.output;
  EXPECT_NE(below.output.find("gap.log:2:2: error: this frame is at tick 2000: the log (from line 1) spans 2 s of "
                              "simulated time, more than the limit of 1.5 s (--max-duration S to allow more)"),
            std::string::npos)
      << below.output;
  const auto above = run_hilemu("replay '" + log.string() + "' --out /dev/null --max-duration 2");
  EXPECT_EQ(above.status, 0) << above.output;
  EXPECT_NE(above.output.find("2001 ticks"), std::string::npos) << above.output;
  const auto duration = run_hilemu("replay '" + log.string() + "' --out /dev/null --duration 5 --max-duration 2");
  EXPECT_EQ(duration.status, 2) << duration.output;
  EXPECT_NE(duration.output.find("--duration: 5 s of simulated time, more than the limit of 2 s"), std::string::npos)
      << duration.output;
  const auto bad = run_hilemu("replay '" + log.string() + "' --out /dev/null --max-duration -1");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--max-duration must be a positive number of seconds"), std::string::npos) << bad.output;
}

TEST(ReplayPlainLogCommand, TheOutputIsTheSameWithGlibcsNonFmaMathVariants) {
  // glibc picks sin/cos/atan/exp/... variants by CPU (ifunc): with FMA, or without on older CPUs.
  // They may differ in the last bit; here the whole output is the same either way (docs/replay.md).
  ScratchDirectory scratch("replay-nofma");
  const auto out = scratch / "out.log";
  const auto result = run_hilemu("replay '" + testing::shipped_drive_log().string() + "' --out '" + out.string() + "'",
                                 "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX");
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_EQ(sha256_file(out), pinned_drive_output_sha256) << how_to_update;
}

}  // namespace
}  // namespace hilemu::hil
