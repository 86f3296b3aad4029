// The sbatch script of a sweep (sweep/slurm_job.hpp) and its submission (sweep/slurm_submit.hpp), the
// latter against stand-in sbatch programs (shell scripts): the real one runs in
// tests/sweep/slurm_sweep_test.py on a single-node cluster.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "sweep/slurm_job.hpp"
#include "sweep/slurm_submit.hpp"

namespace hilemu::sweep {
namespace {

SlurmJob twenty_cases() {
  SlurmJob job;
  job.program = "/opt/hilemu/bin/hilemu";
  job.sweep_file = "/shared/study/sensitivity.toml";
  job.out = "/shared/study/out";
  for (std::size_t i = 0; i < 20; ++i) job.indices.push_back(i);
  job.name = "hilemu-sweep-sensitivity";
  return job;
}

std::string thrown_message(const SlurmJob& job) {
  try {
    check_slurm_job(job);
  } catch (const UsageError& error) {
    return error.what();
  }
  return "";
}

TEST(SlurmArrayRanges, ConsecutiveIndicesBecomeRangesSoALongArrayStaysOneShortLine) {
  EXPECT_EQ(slurm_array_ranges({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(slurm_array_ranges({3, 7, 10, 11, 12}), "3,7,10-12");
  EXPECT_EQ(slurm_array_ranges({5}), "5");
  EXPECT_EQ(slurm_array_ranges({0, 2, 3, 99999}), "0,2-3,99999");
}

TEST(SlurmJobScript, EachArrayTaskRunsTheLocalCaseCommandWithItsTaskIdAsTheIndex) {
  const std::string script = slurm_job_script(twenty_cases());
  EXPECT_EQ(script.rfind("#!/bin/sh\n", 0), 0u);
  EXPECT_NE(script.find("\n#SBATCH --array=0-19\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\n#SBATCH --job-name=hilemu-sweep-sensitivity\n"), std::string::npos) << script;
  EXPECT_NE(script.find("\n#SBATCH --output=\"/shared/study/out/slurm/logs/%A_%a.out\"\n"), std::string::npos)
      << script;
  EXPECT_NE(script.find("\nexec /opt/hilemu/bin/hilemu sweep case /shared/study/sensitivity.toml --index "
                        "\"$SLURM_ARRAY_TASK_ID\" --out /shared/study/out\n"),
            std::string::npos)
      << script;
  // Without them the partition's defaults apply: no line that would override them.
  EXPECT_EQ(script.find("--partition"), std::string::npos);
  EXPECT_EQ(script.find("--time"), std::string::npos);
}

TEST(SlurmJobScript, SbatchReadsEveryDirectiveBecauseTheyAllComeBeforeTheCommand) {
  SlurmJob job = twenty_cases();
  job.partition = "short";
  job.time_limit = "00:10:00";
  job.sbatch_options = {"--mem=2G", "--account=vehicle-dynamics"};
  const std::string script = slurm_job_script(job);
  const auto command = script.find("\nexec ");
  for (const std::string line : {"#SBATCH --partition=short\n", "#SBATCH --time=00:10:00\n", "#SBATCH --mem=2G\n",
                                 "#SBATCH --account=vehicle-dynamics\n"}) {
    const auto at = script.find(line);
    ASSERT_NE(at, std::string::npos) << line << script;
    EXPECT_LT(at, command) << line;
  }
}

TEST(SlurmJobScript, PathsWithSpacesQuotesAndPercentSurviveTheShellAndSbatchsFileNamePattern) {
  SlurmJob job = twenty_cases();
  job.out = "/shared/it's 100% done";
  job.sweep_file = "/shared/my study.toml";
  const std::string script = slurm_job_script(job);
  EXPECT_NE(script.find("--out '/shared/it'\\''s 100% done'\n"), std::string::npos) << script;
  EXPECT_NE(script.find(" sweep case '/shared/my study.toml' "), std::string::npos) << script;
  // %% is a literal % in Slurm's file name patterns; %A_%a stay patterns.
  EXPECT_NE(script.find("#SBATCH --output=\"/shared/it's 100%% done/slurm/logs/%A_%a.out\"\n"), std::string::npos)
      << script;
}

TEST(SlurmJobCheck, ABackslashInTheDirectoryIsRefusedBecauseItWouldTurnOffTheTaskIdInTheLogNames) {
  SlurmJob job = twenty_cases();
  job.out = "/shared/a\\b";
  EXPECT_NE(thrown_message(job).find("holds a backslash"), std::string::npos);
}

TEST(SlurmJobCheck, ATaskOnAnotherNodeCannotResolveARelativePath) {
  SlurmJob job = twenty_cases();
  job.out = "out";
  EXPECT_NE(thrown_message(job).find("the sweep directory must be an absolute path: out"), std::string::npos);
  job = twenty_cases();
  job.sweep_file = "study.toml";
  EXPECT_NE(thrown_message(job).find("the sweep file must be an absolute path"), std::string::npos);
}

TEST(SlurmJobCheck, TimeLimitsInSlurmsFormsPassAndOthersAreRefusedBeforeSbatchSeesThem) {
  for (const std::string limit : {"30", "30:00", "01:30:00", "2-0", "2-12:00", "2-12:00:00", "UNLIMITED"}) {
    SlurmJob job = twenty_cases();
    job.time_limit = limit;
    EXPECT_EQ(thrown_message(job), "") << limit;
  }
  for (const std::string limit : {"1h", "01:30:00:00", "1:", "-5", "10 min", "1-2-3"}) {
    SlurmJob job = twenty_cases();
    job.time_limit = limit;
    EXPECT_NE(thrown_message(job).find("--time: '" + limit + "' is none of Slurm's forms"), std::string::npos) << limit;
  }
}

TEST(SlurmJobCheck, AnOptionTheScriptSetsItselfIsRefusedInsteadOfSilentlyConflicting) {
  for (const std::string option : {"--array=0-3", "--output=x.out", "-o x.out", "--wait", "-J name"}) {
    SlurmJob job = twenty_cases();
    job.sbatch_options = {option};
    EXPECT_NE(thrown_message(job).find("is set by hilemu sweep slurm itself"), std::string::npos) << option;
  }
  SlurmJob job = twenty_cases();
  job.sbatch_options = {"mem=2G"};
  EXPECT_NE(thrown_message(job).find("is not an sbatch option"), std::string::npos);
  job.sbatch_options = {"--mem=2G\nrm -rf /"};
  EXPECT_NE(thrown_message(job).find("spans lines"), std::string::npos);
  job = twenty_cases();
  job.partition = "short long";
  EXPECT_NE(thrown_message(job).find("--partition: 'short long' holds white space"), std::string::npos);
}

TEST(SlurmJobCheck, TheArrayMustNameCasesInOrderOnce) {
  SlurmJob job = twenty_cases();
  job.indices = {};
  EXPECT_NE(thrown_message(job).find("no case"), std::string::npos);
  job.indices = {3, 2};
  EXPECT_NE(thrown_message(job).find("ascending"), std::string::npos);
  job.indices = {2, 2};
  EXPECT_NE(thrown_message(job).find("ascending"), std::string::npos);
}

TEST(SlurmRerunCommand, ReSubmitsOnlyTheGivenCasesWithTheSameResourcesAsTheFirstJob) {
  SlurmJob job = twenty_cases();
  job.partition = "short";
  job.time_limit = "00:10:00";
  job.sbatch_options = {"--mem=2G", "--constraint=avx2 fast"};
  EXPECT_EQ(slurm_rerun_command(job, {3, 7, 8}),
            "/opt/hilemu/bin/hilemu sweep slurm /shared/study/sensitivity.toml --out /shared/study/out --submit "
            "--indices 3,7-8 --partition short --time 00:10:00 --sbatch-option=--mem=2G "
            "'--sbatch-option=--constraint=avx2 fast'");
}

TEST(ShellWord, APrintedReRunCommandPastesIntoAShellAsTheSameWords) {
  EXPECT_EQ(shell_word("/shared/out"), "/shared/out");
  EXPECT_EQ(shell_word("--indices=3,7"), "--indices=3,7");
  EXPECT_EQ(shell_word("my study.toml"), "'my study.toml'");
  EXPECT_EQ(shell_word("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_word("$HOME"), "'$HOME'");
  EXPECT_EQ(shell_word(""), "''");
}

// A stand-in for sbatch: a shell script in a fresh folder.
class FakeSbatch : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ =
        std::filesystem::temp_directory_path() / ("hilemu-slurm-submit-" + std::to_string(::getpid()) + "-" +
                                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(folder_);
    script_ = folder_ / "job.sh";
    std::ofstream(script_) << "#!/bin/sh\n";
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::string program(const std::string& body) {
    const std::filesystem::path path = folder_ / "sbatch";
    std::ofstream(path) << "#!/bin/sh\n" << body;
    ::chmod(path.c_str(), 0755);
    return path.string();
  }
  std::filesystem::path folder_;
  std::filesystem::path script_;
};

TEST_F(FakeSbatch, TheJobIdIsAnnouncedBeforeTheWaitEndsAndTheHighestTaskStatusIsReturned) {
  // Prints the id, then waits for a file the callback creates: the id must arrive before sbatch ends.
  const std::string gate = (folder_ / "announced").string();
  const std::string sbatch = program("echo \"$@\" > " + (folder_ / "argv").string() + "\necho 4242\nwhile [ ! -e " +
                                     gate + " ]; do sleep 0.01; done\necho 'task 3 failed' >&2\nexit 2\n");
  std::string announced;
  const SlurmSubmission submission = submit_and_wait(
      script_,
      [&](const std::string& id) {
        announced = id;
        std::ofstream{gate};
      },
      sbatch);
  EXPECT_EQ(announced, "4242");
  EXPECT_EQ(submission.job_id, "4242");
  EXPECT_EQ(submission.exit_status, 2);
  EXPECT_EQ(submission.messages, "task 3 failed");
  std::string argv;
  std::getline(std::ifstream(folder_ / "argv"), argv);
  EXPECT_EQ(argv, "--parsable --wait " + script_.string());
}

TEST_F(FakeSbatch, ARefusedScriptIsAnErrorQuotingWhatSbatchSaid) {
  const std::string sbatch = program(
      "echo 'sbatch: error: invalid partition specified: nosuch' >&2\n"
      "echo 'sbatch: error: Batch job submission failed: Invalid partition name specified' >&2\nexit 1\n");
  try {
    submit_and_wait(script_, nullptr, sbatch);
    FAIL() << "no error";
  } catch (const SlurmError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(sbatch + " refused " + script_.string() + " (exit status 1):\n"), std::string::npos)
        << message;
    EXPECT_NE(message.find("sbatch: error: Batch job submission failed: Invalid partition name specified"),
              std::string::npos)
        << message;
    EXPECT_EQ(error.exit_status(), 2);
  }
}

TEST_F(FakeSbatch, AMissingSbatchNamesThePackageThatHasIt) {
  try {
    submit_and_wait(script_, nullptr, "hilemu-no-such-sbatch");
    FAIL() << "no error";
  } catch (const SlurmError& error) {
    EXPECT_NE(std::string(error.what()).find("hilemu-no-such-sbatch not found on PATH"), std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find("slurm-client"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace hilemu::sweep
