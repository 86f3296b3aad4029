// hilemu sweep slurm: a sweep as a Slurm job array (docs/sweeps.md, "Slurm").
//
//   hilemu sweep slurm FILE --out DIR [--submit] [--indices 3,7,10-12] [--partition P] [--time HH:MM:SS]
//                      [--sbatch-option=TEXT ...]
//
// Writes DIR/slurm/job.sh; with --submit runs `sbatch --wait` on it, then the report (as `hilemu sweep
// report DIR`), and prints the command that re-runs only the cases that failed or are missing.
// Exit status: 0 written (or submitted and every case passed), 1 a case failed or is missing, 2 could
// not do it (bad file or option, sbatch missing or refusing the script).

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "common/regular_file.hpp"
#include "sweep/case_runner.hpp"
#include "sweep/plan.hpp"
#include "sweep/report.hpp"
#include "sweep/slurm_job.hpp"
#include "sweep/slurm_submit.hpp"
#include "tools/hilemu/commands.hpp"
#include "tools/hilemu/sweep_slurm_command.hpp"

namespace hilemu::hil {
namespace {

struct SlurmArguments {
  std::string file;
  std::string out;
  std::string indices;
  std::string partition;
  std::string time_limit;
  std::vector<std::string> sbatch_options;
  bool submit = false;
};

// "hilemu-sweep-NAME": what squeue shows, from the sweep's name (or the file's), letters, digits, . _ -.
std::string job_name(const sweep::Plan& plan, const std::filesystem::path& file) {
  std::string name = plan.name().empty() ? file.stem().string() : plan.name();
  std::replace_if(
      name.begin(), name.end(),
      [](unsigned char c) { return std::isalnum(c) == 0 && c != '.' && c != '_' && c != '-'; }, '_');
  return "hilemu-sweep-" + name;
}

// Written to a temporary name beside it and renamed: a task never starts from half a script.
void write_script(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream script(temporary, std::ios::binary | std::ios::trunc);
    script << text;
    script.flush();
    if (!script) throw Error("cannot write " + temporary.string());
  }
  ::chmod(temporary.c_str(), 0755);
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw Error("cannot write " + path.string() + ": " + error.message());
}

// The cases the report found not passed: failed, could not run, missing (DIR/report.json).
std::vector<std::size_t> cases_to_rerun(const std::filesystem::path& out) {
  const std::filesystem::path file = out / "report.json";
  const nlohmann::json report = nlohmann::json::parse(read_regular_file(file, 1ull << 30), nullptr, false);
  if (report.is_discarded()) throw Error(file.string() + ": not JSON");
  std::vector<std::size_t> indices;
  for (const char* key : {"failed", "errors", "missing"}) {
    if (!report.contains(key)) throw Error(file.string() + ": no \"" + key + "\" list of indices");
    for (const auto& index : report.at(key)) indices.push_back(index.get<std::size_t>());
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

int slurm_command(const SlurmArguments& arguments) {
  const sweep::SweepFile file = sweep::load_sweep_file(arguments.file);
  const sweep::Plan plan = sweep::Plan::expand(file);

  sweep::SlurmJob job;
  // Every node runs this very program and opens these paths: absolute, and DIR on a shared filesystem.
  job.program = std::filesystem::read_symlink("/proc/self/exe");
  job.sweep_file = std::filesystem::absolute(arguments.file).lexically_normal();
  job.out = std::filesystem::absolute(arguments.out).lexically_normal();
  if (!job.out.has_filename()) job.out = job.out.parent_path();  // "out/" -> "out"
  if (arguments.indices.empty()) {
    for (std::size_t i = 0; i < plan.size(); ++i) job.indices.push_back(i);
  } else {
    job.indices = sweep::parse_index_list(arguments.indices, plan.size());
  }
  job.name = job_name(plan, arguments.file);
  job.partition = arguments.partition;
  job.time_limit = arguments.time_limit;
  job.sbatch_options = arguments.sbatch_options;
  const std::string script = sweep::slurm_job_script(job);

  // Refuses a DIR of another sweep now, rather than in every task.
  sweep::prepare_directory(file, plan, job.out);
  std::filesystem::create_directories(sweep::slurm_log_directory(job.out));
  const std::filesystem::path script_path = sweep::slurm_script_path(job.out);
  write_script(script_path, script);
  const std::string tasks = std::to_string(job.indices.size()) + (job.indices.size() == 1 ? " task" : " tasks");
  std::cout << "wrote " << script_path.string() << ": " << tasks
            << " (--array=" << sweep::slurm_array_ranges(job.indices) << ")\n";
  if (!arguments.submit) {
    std::cout << "submit it with: sbatch --wait " << sweep::shell_word(script_path.string())
              << "; then: hilemu sweep report " << sweep::shell_word(job.out.string()) << "\n"
              << "(or run this command again with --submit)\n";
    return 0;
  }

  const sweep::SlurmSubmission submission = sweep::submit_and_wait(script_path, [&](const std::string& id) {
    std::cout << "submitted job array " << id << " (" << tasks << "), waiting for it to end (squeue -j " << id << ")\n"
              << std::flush;
  });
  if (!submission.messages.empty()) std::cerr << submission.messages << "\n";
  std::cout << "job array " << submission.job_id << " ended (highest task exit status " << submission.exit_status
            << ")\n";

  const sweep::ReportOutcome report = sweep::write_report(job.out);
  std::cout << report.text;
  const std::vector<std::size_t> rerun = cases_to_rerun(job.out);
  if (!rerun.empty()) {
    std::cout << "re-run only the "
              << (rerun.size() == 1 ? "case that failed or is missing"
                                    : std::to_string(rerun.size()) + " cases that failed or are missing")
              << " (task logs: " << sweep::slurm_log_directory(job.out).string() << "/" << submission.job_id
              << "_INDEX.out):\n  " << sweep::slurm_rerun_command(job, rerun) << "\n";
  }
  return std::max(report.exit_status, rerun.empty() ? 0 : 1);
}

}  // namespace

void add_sweep_slurm_command(CLI::App& sweep_command) {
  auto arguments = std::make_shared<SlurmArguments>();
  auto* command = sweep_command.add_subcommand(
      "slurm", "write DIR/slurm/job.sh, a Slurm job array of the cases; --submit: sbatch --wait it, then report");
  command->add_option("file", arguments->file, "sweep file (TOML)")->required();
  command->add_option("--out", arguments->out, "the sweep directory, on a filesystem every node shares")->required();
  command->add_flag("--submit", arguments->submit, "submit with sbatch --wait, then write the report");
  command->add_option("--indices", arguments->indices, "only these cases, e.g. 3,7,10-12");
  command->add_option("--partition", arguments->partition, "the Slurm partition (default: the cluster's)");
  command->add_option("--time", arguments->time_limit, "time limit per case, HH:MM:SS (default: the partition's)");
  command
      ->add_option("--sbatch-option", arguments->sbatch_options,
                   "one more #SBATCH line, e.g. --sbatch-option=--mem=2G (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  command->callback([arguments] { command_exit_status() = slurm_command(*arguments); });
}

}  // namespace hilemu::hil
