// `hilemu scenario` as a user runs it: the real executable, real files in a scratch directory.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "emulator/vehicle_outputs.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

class ScenarioCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "hilemu-scenario-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    directory_ = pattern;
  }
  void TearDown() override { fs::remove_all(directory_); }

  Result hilemu(const std::string& arguments) const {
    const std::string command = "cd '" + directory_.string() + "' && '" HILEMU_EXECUTABLE "' " + arguments + " 2>&1";
    Result result;
    std::FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return result;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), buffer.size(), pipe)) result.output += buffer.data();
    const int status = pclose(pipe);
    result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
  }

  std::string read(const std::string& name) const {
    std::ifstream file{directory_ / name, std::ios::binary};
    std::stringstream text;
    text << file.rdbuf();
    return text.str();
  }

  fs::path directory_;
};

TEST_F(ScenarioCommand, WritesACsvWithUnitsForEveryOutputSignalAndAJsonSummary) {
  const Result result = hilemu("scenario sudden_braking --vehicle semar_t --out run.csv --every 50");
  ASSERT_EQ(result.status, 0) << result.output;
  const std::string csv = read("run.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("time[s],target_speed[m/s],input_steering_wheel_angle[rad],input_accelerator_pedal[-],"
                         "input_master_cylinder_pressure[Pa]",
                         0),
            0u)
      << header;
  for (const auto& signal : hilemu::emulator::output_signals()) {
    if (signal.name == "time") continue;
    const std::string column = std::string{signal.name} + "[" + std::string{signal.unit} + "]";
    EXPECT_NE(header.find("," + column), std::string::npos) << column;
  }
  EXPECT_NE(header.find(",yaw_rate[rad/s]"), std::string::npos);
  EXPECT_NE(header.find(",road_distance[m],road_friction_front_left[-],road_friction_front_right[-],"
                        "road_friction_rear_left[-],road_friction_rear_right[-],road_grade[rad],road_bank[rad]"),
            std::string::npos)
      << header;

  const auto summary = nlohmann::json::parse(read("run.json"));  // next to the CSV by default
  EXPECT_EQ(summary["scenario"], "sudden_braking");
  EXPECT_EQ(summary["vehicle"], "semar_t");
  EXPECT_EQ(summary["csv"], "run.csv");
  EXPECT_TRUE(summary["options"]["speed"]["value"].is_number());
  EXPECT_EQ(summary["options"]["speed"]["unit"], "km/h");
  EXPECT_TRUE(summary["metrics"]["stopping_distance"]["value"].is_number());
  EXPECT_EQ(summary["metrics"]["stopping_distance"]["unit"], "m");
  EXPECT_TRUE(summary["peaks"]["pitch_rate_max"]["value"].is_number());
  EXPECT_TRUE(summary["notes"].is_array());
  // Rows: every 50th step and the last sample.
  const std::size_t rows = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) - 1;
  const std::size_t samples = summary["samples"];
  EXPECT_EQ(rows, (samples - 1) / 50 + 1 + ((samples - 1) % 50 != 0 ? 1 : 0));
}

TEST_F(ScenarioCommand, IdenticalRunsWriteIdenticalBytes) {
  ASSERT_EQ(hilemu("scenario slalom --vehicle b_segment --out a.csv --summary a.json").status, 0);
  ASSERT_EQ(hilemu("scenario slalom --vehicle b_segment --out b.csv --summary b.json").status, 0);
  EXPECT_EQ(read("a.csv"), read("b.csv"));
  std::string b = read("b.json");
  b.replace(b.find("\"b.csv\""), 7, "\"a.csv\"");
  EXPECT_EQ(read("a.json"), b);
}

TEST_F(ScenarioCommand, TheStepCountPrintedIsTheRunsWhenItsRecordingIsDecimated) {
  // 41 s at 0.1 ms are 410 000 steps, beyond the 400 000 samples a run records at full rate: the
  // recording keeps every second step, and the message counted its samples (205 000) as steps.
  const Result run =
      hilemu("scenario constant_steer_ramp --vehicle bicycle_carsim --duration 36 --step 0.0001 --out ramp.csv");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find(": 41 s simulated (410000 steps)"), std::string::npos) << run.output;
}

TEST_F(ScenarioCommand, ListNamesEveryScenarioAndOneScenariosOptions) {
  const Result all = hilemu("scenario --list");
  ASSERT_EQ(all.status, 0) << all.output;
  for (const char* name :
       {"step_steer", "double_lane_change", "slalom", "sudden_braking", "sudden_acceleration", "steady_state_circular",
        "sine_sweep", "acceleration_0_100", "braking_100_0", "campaign_180s"}) {
    EXPECT_NE(all.output.find(name), std::string::npos) << name;
  }
  const Result one = hilemu("scenario steady_state_circular --list");
  ASSERT_EQ(one.status, 0);
  EXPECT_NE(one.output.find("--radius"), std::string::npos);
  EXPECT_NE(one.output.find("45.5"), std::string::npos);
}

TEST_F(ScenarioCommand, MistakesGetAnErrorWithASuggestionAndExitStatusTwo) {
  const Result scenario = hilemu("scenario step_stear --vehicle semar_t --out x.csv");
  EXPECT_EQ(scenario.status, 2);
  EXPECT_NE(scenario.output.find("did you mean step_steer"), std::string::npos) << scenario.output;

  const Result preset = hilemu("scenario step_steer --vehicle semar --out x.csv");
  EXPECT_EQ(preset.status, 2);
  EXPECT_NE(preset.output.find("semar_t"), std::string::npos) << preset.output;

  const Result option = hilemu("scenario steady_state_circular --vehicle semar_t --radus 12 --out x.csv");
  EXPECT_EQ(option.status, 2);
  EXPECT_NE(option.output.find("--radius"), std::string::npos) << option.output;

  const Result foreign = hilemu("scenario sudden_braking --vehicle semar_t --radius 12 --out x.csv");
  EXPECT_EQ(foreign.status, 2);
  EXPECT_NE(foreign.output.find("has no option --radius"), std::string::npos) << foreign.output;

  const Result value = hilemu("scenario steady_state_circular --vehicle semar_t --radius 0 --out x.csv");
  EXPECT_EQ(value.status, 2);
  EXPECT_NE(value.output.find("--radius"), std::string::npos) << value.output;

  const Result step = hilemu("scenario step_steer --vehicle semar_t --step 0.5 --out x.csv");
  EXPECT_EQ(step.status, 2);
  EXPECT_NE(step.output.find("--step"), std::string::npos) << step.output;
  EXPECT_FALSE(fs::exists(directory_ / "x.csv")) << "no output file after a refused run";

  const Result tire = hilemu("scenario step_steer --vehicle volvo_s90 --tire dugoff --out x.csv");
  EXPECT_EQ(tire.status, 2) << "the Volvo preset has Magic Formula data only";
  EXPECT_NE(tire.output.find("volvo_s90.toml:46:1: error: tires: the dugoff tire model needs "
                             "tires.cornering_stiffness_front_n_per_rad"),
            std::string::npos)
      << tire.output;
  EXPECT_NE(tire.output.find("chosen by --tire dugoff"), std::string::npos) << tire.output;

  const Result missing = hilemu("scenario step_steer --out x.csv");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("--vehicle"), std::string::npos);
}

// --road works for any scenario; the summary names the road and pins its content by SHA-256, so a
// result can be traced to the exact road it ran on.
// `--road "$ROAD"` with ROAD unset in a CI script would run on the preset's own road and pass: an empty
// value of a file option is a usage error, as `run`'s and `replay`'s are.
TEST_F(ScenarioCommand, AnEmptyFileOptionIsAUsageErrorNotTheOptionLeftOut) {
  for (const char* option : {"--road", "--vehicle", "--out", "--summary", "--file"}) {
    const Result empty = hilemu(std::string("scenario step_steer --vehicle semar_t --out x.csv ") + option + " ''");
    EXPECT_EQ(empty.status, 2) << option;
    EXPECT_NE(empty.output.find(std::string(option) + ": an empty value (an unset shell variable?)"), std::string::npos)
        << empty.output;
  }
  const Result replay = hilemu("replay '" HILEMU_SOURCE_DIR "/tests/hilemu/data/drive_60s.log' --out - --faults ''");
  EXPECT_EQ(replay.status, 2);
  EXPECT_NE(replay.output.find("--faults: an empty value"), std::string::npos) << replay.output;
  const Result run = hilemu("run --check --control ''");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--control: an empty value"), std::string::npos) << run.output;
}

TEST_F(ScenarioCommand, RoadFileOfARunIsRecordedInTheSummaryWithItsSha256) {
  {
    std::ofstream road{directory_ / "ice.toml"};
    road << "description = \"ice on the left\"\n[[segment]]\nfrom_m = 0\nleft_friction = 0.1\nright_friction = 0.9\n";
  }
  const Result result = hilemu("scenario braking_100_0 --vehicle volvo_s90 --road ice.toml --out run.csv --every 100");
  ASSERT_EQ(result.status, 0) << result.output;
  const auto summary = nlohmann::json::parse(read("run.json"));
  EXPECT_EQ(summary["road"]["file"], "ice.toml");
  EXPECT_EQ(summary["road"]["description"], "ice on the left");
  EXPECT_EQ(summary["road"]["segments"], 1);
  std::string digest;  // coreutils' independent computation
  if (std::FILE* pipe = popen(("sha256sum '" + (directory_ / "ice.toml").string() + "'").c_str(), "r")) {
    std::array<char, 256> buffer{};
    while (std::fgets(buffer.data(), buffer.size(), pipe)) digest += buffer.data();
    pclose(pipe);
  }
  ASSERT_GE(digest.size(), 64u) << digest;
  EXPECT_EQ(summary["road"]["sha256"], digest.substr(0, 64));
  EXPECT_NE(result.output.find("replaced the scenario's own road"), std::string::npos) << result.output;

  const Result shipped = hilemu("scenario split_mu_braking --vehicle b_segment --road checkerboard --out c.csv");
  ASSERT_EQ(shipped.status, 0) << shipped.output;
  EXPECT_EQ(nlohmann::json::parse(read("c.json"))["road"]["file"], "checkerboard.toml");

  const Result without = hilemu("scenario split_mu_braking --vehicle b_segment --out d.csv");
  ASSERT_EQ(without.status, 0) << without.output;
  EXPECT_TRUE(nlohmann::json::parse(read("d.json"))["road"].is_null());
}

TEST_F(ScenarioCommand, ABadRoadFileIsRefusedAtItsLineAndColumnWithExitStatusTwo) {
  {
    std::ofstream road{directory_ / "bad.toml"};
    road << "[[segment]]\nfrom_m = 0\nfriction = 0.9\n[[segment]]\nfrom_m = 0\nfriction = 0.2\n";
  }
  const Result order = hilemu("scenario braking_100_0 --vehicle volvo_s90 --road bad.toml --out run.csv");
  EXPECT_EQ(order.status, 2);
  EXPECT_NE(order.output.find("bad.toml:5:10: error: segment[2].from_m: 0 m is not greater than"), std::string::npos)
      << order.output;
  EXPECT_FALSE(fs::exists(directory_ / "run.csv"));
  const Result name = hilemu("scenario braking_100_0 --vehicle volvo_s90 --road split_my --out run.csv");
  EXPECT_EQ(name.status, 2);
  EXPECT_NE(name.output.find("did you mean 'split_mu'?"), std::string::npos) << name.output;
}

// Every registered tire model is a --tire choice (the names come from the tire registry): the Magic
// Formula 6.1 runs where the preset has a .tir file and is refused, located, where it has none.
TEST_F(ScenarioCommand, TireMagicFormula6IsAcceptedWhereThePresetHasATirFile) {
  const Result volvo = hilemu("scenario sudden_braking --vehicle volvo_s90 --tire magic_formula_6 --out a.csv");
  EXPECT_EQ(volvo.status, 0) << volvo.output;
  EXPECT_EQ(nlohmann::json::parse(read("a.json"))["tire"], "magic_formula_6");
  const Result seed = hilemu("scenario sudden_braking --vehicle volvo_s90 --tire magic_formula --out b.csv");
  EXPECT_EQ(seed.status, 0) << seed.output;
  EXPECT_EQ(nlohmann::json::parse(read("b.json"))["tire"], "magic_formula");
  const Result semar = hilemu("scenario sudden_braking --vehicle semar_t --tire magic_formula_6 --out c.csv");
  EXPECT_EQ(semar.status, 2);
  EXPECT_NE(semar.output.find("the magic_formula_6 tire model needs tires.tir_file"), std::string::npos)
      << semar.output;
  EXPECT_NE(semar.output.find("chosen by --tire magic_formula_6"), std::string::npos) << semar.output;
}

// A .tir file with a key the reader does not know: the run goes ahead and says so once, at the line.
TEST_F(ScenarioCommand, AnUnknownKeyInThePresetsTirFileIsWarnedOnceWithItsLine) {
  const fs::path source{HILEMU_SOURCE_DIR};
  std::string preset;
  {
    std::ifstream file{source / "emulator/presets/volvo_s90.toml"};
    std::stringstream text;
    text << file.rdbuf();
    preset = text.str();
  }
  const std::string shipped = "\"volvo_s90_245_45r18.tir\"";
  ASSERT_NE(preset.find(shipped), std::string::npos);
  preset.replace(preset.find(shipped), shipped.size(), "\"extra.tir\"");
  std::ofstream{directory_ / "s90.toml"} << preset;
  std::ifstream tir{source / "emulator/tires/data/volvo_s90_245_45r18.tir"};
  std::ofstream extra{directory_ / "extra.tir"};
  int line = 0, inserted_at = 0;
  for (std::string text; std::getline(tir, text);) {
    extra << text << '\n';
    ++line;
    if (text.rfind("[LATERAL_COEFFICIENTS]", 0) == 0) {
      extra << "PKY99 = 1.0\n";
      inserted_at = ++line;
    }
  }
  extra.close();
  ASSERT_GT(inserted_at, 0);
  const Result result = hilemu("scenario sudden_braking --vehicle s90.toml --out run.csv");
  ASSERT_EQ(result.status, 0) << result.output;
  const std::string warning =
      "extra.tir:" + std::to_string(inserted_at) + ": warning: unknown key 'PKY99' in [LATERAL_COEFFICIENTS]; ignored";
  const std::size_t first = result.output.find(warning);
  ASSERT_NE(first, std::string::npos) << result.output;
  EXPECT_EQ(result.output.find(warning, first + 1), std::string::npos) << "once: " << result.output;
}

TEST_F(ScenarioCommand, UnwritableOutputIsAnInputErrorWithExitStatusTwo) {
  const Result result = hilemu("scenario sudden_braking --vehicle semar_t --out no/such/dir/run.csv");
  EXPECT_EQ(result.status, 2);
  EXPECT_NE(result.output.find("no/such/dir/run.csv"), std::string::npos) << result.output;
}

}  // namespace

namespace {

// The FMVSS 126 ESC test as a user runs it: --out is a directory of one CSV per run plus the tables and
// summary.json; the verdict is the exit status (README "Exit status": 1 = done, the verdict is negative).
class Fmvss126Command : public ScenarioCommand {};

// --signals selects the output columns of every run's CSV of a series as it does for a single run's
// (it was accepted and ignored: 29 full CSVs for a user who asked for the yaw rate), and a typo is refused
// before anything runs.
TEST_F(Fmvss126Command, SignalsSelectTheOutputColumnsOfEveryRunsCsv) {
  const Result run =
      hilemu("scenario fmvss126 --vehicle semar_t --esc 1 --out selected --every 100 --signals yaw_rate");
  ASSERT_EQ(run.status, 0) << run.output;
  const auto summary = nlohmann::json::parse(read("selected/summary.json"));
  ASSERT_GT(summary["csv"].size(), 6u);
  for (const auto& name : summary["csv"]) {
    const std::string csv = read("selected/" + name.get<std::string>());
    const std::string header = csv.substr(0, csv.find('\n'));
    EXPECT_NE(header.find(",yaw_rate[rad/s]"), std::string::npos) << name << ": " << header;
    EXPECT_EQ(header.find("lateral_acceleration"), std::string::npos) << name << ": " << header;
    EXPECT_EQ(header.find("wheel_angular_speed"), std::string::npos) << name << ": " << header;
  }
  const Result typo = hilemu("scenario fmvss126 --vehicle semar_t --out typo --signals yaw_rat");
  EXPECT_EQ(typo.status, 2) << typo.output;
  EXPECT_NE(typo.output.find("--signals: no output signal yaw_rat (did you mean"), std::string::npos) << typo.output;
  EXPECT_FALSE(fs::exists(directory_ / "typo"));
}

TEST_F(Fmvss126Command, WritesEveryRunAndTheTableAndExitsOneWhenTheCarFails) {
  const Result without = hilemu("scenario fmvss126 --vehicle semar_t --out plain --every 100");
  ASSERT_EQ(without.status, 1) << without.output;  // semar_t without ESC spins (docs/validation.md)
  EXPECT_NE(without.output.find("FAIL: "), std::string::npos) << without.output;
  const auto summary = nlohmann::json::parse(read("plain/summary.json"));
  EXPECT_EQ(summary["passed"], false);
  EXPECT_EQ(summary["scenario"], "fmvss126");
  ASSERT_TRUE(summary["csv"].is_array());
  EXPECT_EQ(summary["csv"][0], "sis_ccw_1.csv");
  for (const auto& name : summary["csv"]) EXPECT_TRUE(fs::exists(directory_ / "plain" / name.get<std::string>()));
  const auto& swd = summary["tables"]["sine_with_dwell"];
  EXPECT_EQ(swd["rows"].size() + 6, summary["csv"].size()) << "six SIS runs and every SWD run have a CSV";
  EXPECT_EQ(swd["labels"].size(), swd["rows"].size());
  const std::string table = read("plain/sine_with_dwell.csv");
  EXPECT_EQ(table.rfind("run,series[-],direction[-],amplitude[deg],amplitude[A],", 0), 0u) << table.substr(0, 200);
  // The instants of the analysis, appended after the original columns: tools/plot marks them on each
  // run's figure instead of recomputing them (tests/tools/fmvss126_plot_test.py).
  EXPECT_NE(table.find(",passed[-],zeroing_end[s],beginning_of_steer[s],completion_of_steer[s],"
                       "yaw_rate_peak_time[s],remark\n"),
            std::string::npos)
      << table.substr(0, 400);
  EXPECT_NE(table.find(",\"FAIL: yaw rate at COS + 1.000 s"), std::string::npos);
  EXPECT_TRUE(fs::exists(directory_ / "plain" / "slowly_increasing_steer.csv"));

  const Result with = hilemu("scenario fmvss126 --vehicle semar_t --esc 1 --out esc --every 100");
  ASSERT_EQ(with.status, 0) << with.output;
  EXPECT_EQ(nlohmann::json::parse(read("esc/summary.json"))["passed"], true);
  EXPECT_NE(with.output.find("PASS: "), std::string::npos);

  const Result bad = hilemu("scenario fmvss126 --vehicle semar_t --esc 2 --out bad");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--esc"), std::string::npos) << bad.output;
  const Result missing = hilemu("scenario fmvss126 --vehicle semar_t");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("--out DIRECTORY"), std::string::npos) << missing.output;
}

}  // namespace
