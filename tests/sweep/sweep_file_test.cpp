// Sweep files and their plans: every bad file gets its file:line:column and what to do; the designs
// expand to the cases docs/sweeps.md promises, each fixed by its index.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <algorithm>
#include <string>

#include <unistd.h>

#include "sweep/plan.hpp"
#include "sweep/sweep_file.hpp"

namespace hilemu::sweep {
namespace {

const std::string circle = "[base]\nscenario = \"steady_state_circular\"\nvehicle = \"b_segment\"\n";

std::string error_of(const std::string& text) {
  try {
    Plan::expand(parse_sweep_file(text, "study.toml"));
  } catch (const SweepError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(SweepFile, AnUnknownParameterIsLocatedAndTheClosestPresetKeySuggested) {
  const std::string message = error_of(circle + "[[parameter]]\nname = \"chassis.cg_heigth_m\"\nvalues = [0.5]\n");
  EXPECT_NE(message.find("study.toml:5:8: error: unknown parameter 'chassis.cg_heigth_m'"), std::string::npos)
      << message;
  EXPECT_NE(message.find("did you mean 'chassis.cg_height_m'?"), std::string::npos) << message;
}

TEST(SweepFile, ABareNameFindsItsPresetKeyOrScenarioOptionAndATypoOfItIsSuggested) {
  const Plan plan = Plan::expand(parse_sweep_file(
      circle + "[[parameter]]\nname = \"cg_height\"\nvalues = [0.5]\n[[parameter]]\nname = \"radius\"\nvalues = [40]\n",
      "study.toml"));
  ASSERT_EQ(plan.size(), 1U);
  EXPECT_EQ(plan.at(0).parameters[0].name, "chassis.cg_height_m");
  EXPECT_EQ(plan.at(0).parameters[1].name, "options.radius");
  const std::string message = error_of(circle + "[[parameter]]\nname = \"cg_hieght_m\"\nvalues = [0.5]\n");
  EXPECT_NE(message.find("study.toml:5:8:"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'chassis.cg_height_m'?"), std::string::npos) << message;
}

TEST(SweepFile, EmptyRangesAreLocatedAtTheKeyThatEmptiesThem) {
  EXPECT_NE(error_of(circle + "[[parameter]]\nname = \"options.speed\"\nstart = 60\nstop = 40\nstep = 5\n")
                .find("study.toml:8:8: error: parameter options.speed: empty range: from 60 to 40 in steps of 5"),
            std::string::npos);
  EXPECT_NE(error_of(circle + "[[parameter]]\nname = \"options.speed\"\nstart = 40\nstop = 60\nstep = 0\n")
                .find("study.toml:8:8: error: parameter options.speed: empty range: step = 0"),
            std::string::npos);
  EXPECT_NE(error_of(circle + "[[parameter]]\nname = \"options.speed\"\nstart = 40\nstop = 60\ncount = 0\n")
                .find("study.toml:8:9: error: parameter options.speed: empty range: count = 0"),
            std::string::npos);
  EXPECT_NE(error_of(circle + "[[parameter]]\nname = \"options.speed\"\nvalues = []\n")
                .find("study.toml:6:10: error: parameter options.speed: empty list of values"),
            std::string::npos);
  EXPECT_NE(error_of(circle + "[sweep]\ndesign = \"latin_hypercube\"\nsamples = 4\n[[parameter]]\nname = "
                              "\"options.speed\"\nmin = 50\nmax = 50\n")
                .find("study.toml:10:7: error: parameter options.speed: empty interval"),
            std::string::npos);
}

// An integer beyond 2^53 has no exact double, and toml++ then gives none: read, it was any bits (a
// plan printed speed=4.67e-310 one run and another value the next). Refused at the value instead.
TEST(SweepFile, AnIntegerBeyondTwoToThe53IsRefusedNotReadAsAnyBits) {
  const std::string text = circle + "[[parameter]]\nname = \"options.speed\"\nvalues = [9007199254740993, 80]\n";
  const std::string message = error_of(text);
  EXPECT_NE(message.find(":" + std::to_string(std::count(text.begin(), text.end(), '\n')) + ":11: error: "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("an integer beyond 2^53"), std::string::npos) << message;
  EXPECT_EQ(
      error_of(circle + "[[parameter]]\nname = \"options.speed\"\nvalues = [9007199254740992, 80]\n").find("2^53"),
      std::string::npos)
      << "2^53 itself is exact";
}

TEST(SweepFile, MoreCasesThanTheLimitAreRefusedAtTheParameterThatCrossesIt) {
  // 1000 x 101 = 101000 > 100000: the second parameter is where it goes over.
  const std::string message =
      error_of(circle + "[[parameter]]\nname = \"options.speed\"\nstart = 10\nstop = 50\ncount = 1000\n" +
               "[[parameter]]\nname = \"options.radius\"\nstart = 40\nstop = 50\ncount = 101\n");
  EXPECT_NE(message.find("study.toml:10:8: error: with parameter options.radius, the sweep expands to 101000 cases, "
                         "over the limit of 100000"),
            std::string::npos)
      << message;
  const std::string samples = error_of(circle + "[sweep]\ndesign = \"latin_hypercube\"\nsamples = 100001\n");
  EXPECT_NE(samples.find("study.toml:6:11: error: sweep.samples: 100001 cases is over the limit of 100000"),
            std::string::npos)
      << samples;
}

TEST(SweepFile, UnknownKeysScenariosAndOptionsGetTheClosestName) {
  EXPECT_NE(error_of(circle + "metric = [\"roll_gradient\"]\n")
                .find("study.toml:4:1: error: unknown key 'base.metric'; "
                      "did you mean 'base.metrics'?"),
            std::string::npos);
  EXPECT_NE(error_of("[base]\nscenario = \"steady_state_circuler\"\nvehicle = \"b_segment\"\n")
                .find("study.toml:2:12: error: base.scenario: unknown scenario 'steady_state_circuler'; did you mean "
                      "'steady_state_circular'?"),
            std::string::npos);
  EXPECT_NE(error_of(circle + "[base.options]\nradus = 40\n")
                .find("study.toml:5:9: error: base.options: scenario "
                      "steady_state_circular has no option 'radus'; did "
                      "you mean 'radius'?"),
            std::string::npos);
  EXPECT_NE(error_of("[base]\nvehicle = \"b_segment\"\n").find("study.toml:1:1: error: base: needs scenario"),
            std::string::npos);
}

TEST(SweepPlan, OneAtATimeIsTheBaseCaseThenEachParameterAloneAtEachPercentage) {
  const Plan plan = Plan::expand(
      parse_sweep_file("[sweep]\ndesign = \"one_at_a_time\"\n" + circle +
                           "[[parameter]]\nname = \"chassis.cg_height_m\"\npercent = [-10, 10]\n[[parameter]]\nname = "
                           "\"options.radius\"\nvalues = [40, 50, 60]\n",
                       "study.toml"));
  ASSERT_EQ(plan.size(), 1U + 2U + 3U);
  EXPECT_DOUBLE_EQ(plan.base()[0].value, 0.52);  // b_segment's CG height
  EXPECT_DOUBLE_EQ(plan.base()[1].value, 45.5);  // the scenario's default radius
  EXPECT_TRUE(plan.at(0).varied.empty());
  EXPECT_DOUBLE_EQ(plan.at(1).parameters[0].value, 0.52 * 0.9);
  EXPECT_DOUBLE_EQ(plan.at(1).parameters[1].value, 45.5);  // the other parameter stays at its base
  EXPECT_EQ(plan.at(1).varied, "chassis.cg_height_m");
  EXPECT_DOUBLE_EQ(plan.at(1).percent, -10.0);
  EXPECT_DOUBLE_EQ(plan.at(5).parameters[1].value, 60.0);
  EXPECT_DOUBLE_EQ(plan.at(5).parameters[0].value, 0.52);
}

TEST(SweepPlan, FactorialVariesTheLastParameterFastest) {
  const Plan plan = Plan::expand(
      parse_sweep_file(circle + "[[parameter]]\nname = \"options.radius\"\nvalues = [40, 50]\n[[parameter]]\nname = "
                                "\"options.speed\"\nstart = 10\nstop = 20\nstep = 5\n",
                       "study.toml"));
  ASSERT_EQ(plan.size(), 6U);
  EXPECT_EQ(plan.describe(plan.at(0)), "options.radius=40 options.speed=10");
  EXPECT_EQ(plan.describe(plan.at(2)), "options.radius=40 options.speed=20");
  EXPECT_EQ(plan.describe(plan.at(3)), "options.radius=50 options.speed=10");
}

std::string hypercube(int seed) {
  return "[sweep]\ndesign = \"latin_hypercube\"\nsamples = 10\nseed = " + std::to_string(seed) + "\n" + circle +
         "[[parameter]]\nname = \"options.radius\"\nmin = 40\nmax = 50\n[[parameter]]\nname = \"options.speed\"\nmin = "
         "10\nmax = 20\n";
}

TEST(SweepPlan, ALatinHypercubeHasOneSampleInEachStratumOfEachParameterAndItsSeedFixesIt) {
  const Plan plan = Plan::expand(parse_sweep_file(hypercube(7), "study.toml"));
  ASSERT_EQ(plan.size(), 10U);
  for (std::size_t d = 0; d < 2; ++d) {
    const double low = d == 0 ? 40.0 : 10.0;
    std::set<int> strata;  // the tenth of the interval each sample falls in: each exactly once
    for (const Case& sweep_case : plan.cases()) {
      const double value = sweep_case.parameters[d].value;
      ASSERT_GE(value, low);
      ASSERT_LT(value, low + 10.0);
      strata.insert(static_cast<int>(std::floor(value - low)));
    }
    EXPECT_EQ(strata.size(), 10U) << "parameter " << d;
  }
  EXPECT_EQ(Plan::expand(parse_sweep_file(hypercube(7), "study.toml")).json(), plan.json()) << "same seed, same plan";
  EXPECT_NE(Plan::expand(parse_sweep_file(hypercube(8), "study.toml")).json(), plan.json()) << "another seed, another";
}

TEST(SweepPlan, APercentageOfAValueThePresetDoesNotSetIsLocated) {
  // b_segment is front-wheel drive: it sets no front torque share.
  const std::string message =
      error_of(circle + "[[parameter]]\nname = \"powertrain.front_torque_share\"\npercent = [10]\n");
  EXPECT_NE(message.find("study.toml:5:8: error: parameter powertrain.front_torque_share: the base case has no value"),
            std::string::npos)
      << message;
}

TEST(SweepPlan, IndexListsTakeSinglesAndRangesAndRefuseIndicesBeyondTheSweep) {
  EXPECT_EQ(parse_index_list("3,7,10-12", 20), (std::vector<std::size_t>{3, 7, 10, 11, 12}));
  EXPECT_THROW(parse_index_list("3,20", 20), UsageError);
  EXPECT_THROW(parse_index_list("5-3", 20), UsageError);
  EXPECT_THROW(parse_index_list("3,,4", 20), UsageError);
}

// A sweep file is read only from a regular file of at most 4 MiB: /dev/zero named as one was read
// until memory ran out (2 GB address space: "out of memory"), a FIFO would block.
TEST(SweepFile, OnlyARegularFileOfAtMostFourMiBIsRead) {
  const auto directory = std::filesystem::temp_directory_path() / ("hilemu-sweep-file-" + std::to_string(::getpid()));
  std::filesystem::create_directories(directory);
  const auto error_of_file = [](const std::filesystem::path& file) {
    try {
      load_sweep_file(file);
    } catch (const SweepError& error) {
      return std::string{error.what()};
    }
    return std::string{"(no error)"};
  };
  std::filesystem::create_symlink("/dev/zero", directory / "zero.toml");
  EXPECT_NE(error_of_file(directory / "zero.toml")
                .find("zero.toml: error: is a character device, not a regular file (a sweep file: docs/sweeps.md)"),
            std::string::npos)
      << error_of_file(directory / "zero.toml");
  std::ofstream(directory / "large.toml") << circle << std::string(max_sweep_file_bytes, '#') << "\n";
  EXPECT_NE(error_of_file(directory / "large.toml").find("more than the limit of 4 MiB"), std::string::npos)
      << error_of_file(directory / "large.toml");
  std::ofstream(directory / "study.toml") << circle;
  EXPECT_EQ(load_sweep_file(directory / "study.toml").base.scenario, "steady_state_circular");
  std::filesystem::remove_all(directory);
}

}  // namespace
}  // namespace hilemu::sweep
