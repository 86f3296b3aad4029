// hilemu sweep: many cases of one scenario (or many recordings replayed) from one sweep file
// (docs/sweeps.md).
//
//   hilemu sweep plan FILE [--json | --count]           the cases, one line each: INDEX<TAB>key=value ...
//   hilemu sweep case FILE --index I --out DIR          one case (what a cluster task runs)
//   hilemu sweep run FILE --jobs N --out DIR [--indices 3,7,10-12]    a local pool, resumable, then the report
//   hilemu sweep report DIR                             report.csv, report.json, summary.md, plots/
//
// Exit status: 0 every case passed, 1 a case failed (or is missing from the report), 2 could not run.

#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "common/error.hpp"
#include "sweep/case_runner.hpp"
#include "sweep/local_pool.hpp"
#include "sweep/plan.hpp"
#include "sweep/report.hpp"
#include "tools/hilemu/commands.hpp"
#include "tools/hilemu/sweep_slurm_command.hpp"

namespace hilemu::hil {

namespace {

struct SweepArguments {
  std::string file;
  std::string out;
  std::string indices;
  long long index = -1;
  unsigned jobs = 0;
  bool json = false;
  bool count = false;
};

int plan_command(const SweepArguments& arguments) {
  const sweep::SweepFile file = sweep::load_sweep_file(arguments.file);
  const sweep::Plan plan = sweep::Plan::expand(file);
  if (arguments.count) {
    std::cout << plan.size() << "\n";
  } else if (arguments.json) {
    std::cout << plan.json();
  } else {
    for (const sweep::Case& sweep_case : plan.cases()) {
      std::cout << sweep_case.index << '\t' << plan.describe(sweep_case) << '\n';
    }
  }
  return 0;
}

int case_command(const SweepArguments& arguments) {
  std::optional<sweep::SweepFile> loaded;
  std::optional<sweep::Plan> expanded;
  try {
    loaded.emplace(sweep::load_sweep_file(arguments.file));
    expanded.emplace(sweep::Plan::expand(*loaded));
  } catch (const Error& error) {
    if (arguments.index >= 0 && static_cast<unsigned long long>(arguments.index) < sweep::max_cases) {
      sweep::write_error_case(arguments.out, static_cast<std::size_t>(arguments.index), arguments.file, error.what());
    }
    throw;
  }
  const sweep::SweepFile& file = *loaded;
  const sweep::Plan& plan = *expanded;
  if (arguments.index < 0 || static_cast<unsigned long long>(arguments.index) >= plan.size()) {
    throw UsageError("--index " + std::to_string(arguments.index) + ": the sweep has " + std::to_string(plan.size()) +
                     " cases (0-" + std::to_string(plan.size() ? plan.size() - 1 : 0) + ")");
  }
  const auto index = static_cast<std::size_t>(arguments.index);
  sweep::prepare_directory(file, plan, arguments.out);
  const sweep::CaseOutcome outcome = sweep::run_case(file, plan, index);
  sweep::write_case(arguments.out, index, outcome);
  if (outcome.status == sweep::CaseStatus::error) {
    std::cerr << "hilemu sweep case " << index << ": error: see "
              << sweep::case_directory(arguments.out, index).string() << "/log.txt\n";
  }
  return sweep::exit_status_of(outcome.status);
}

int report_command(const SweepArguments& arguments) {
  const sweep::ReportOutcome outcome = sweep::write_report(arguments.out);
  std::cout << outcome.text;
  return outcome.exit_status;
}

int run_command(const SweepArguments& arguments) {
  const sweep::SweepFile file = sweep::load_sweep_file(arguments.file);
  const sweep::Plan plan = sweep::Plan::expand(file);
  sweep::prepare_directory(file, plan, arguments.out);
  std::vector<std::size_t> indices;
  if (arguments.indices.empty()) {
    for (std::size_t i = 0; i < plan.size(); ++i) indices.push_back(i);
  } else {
    indices = sweep::parse_index_list(arguments.indices, plan.size());
  }
  sweep::PoolOptions options;
  options.sweep_file = arguments.file;
  options.out = arguments.out;
  options.jobs = arguments.jobs;
  options.progress = ::isatty(STDERR_FILENO) == 1;
  const sweep::PoolOutcome pool = sweep::run_pool(options, indices, std::cerr);
  if (pool.skipped > 0) {
    std::cerr << "hilemu sweep run: " << pool.skipped << " of " << indices.size()
              << " cases had finished before (skipped; remove their cases/NNNNNN folders to run them again)\n";
  }
  if (pool.interrupted) {
    throw Error("interrupted: " + std::to_string(pool.finished) + " cases finished this time, kept in " +
                arguments.out + "; the same command resumes (finished cases are skipped)");
  }
  const sweep::ReportOutcome report = sweep::write_report(arguments.out);
  std::cout << report.text;
  return report.exit_status;
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto arguments = std::make_shared<SweepArguments>();
  auto* command = app.add_subcommand("sweep",
                                     "many cases from one sweep file: plan, case, run (local pool), report "
                                     "(docs/sweeps.md)");
  command->require_subcommand(1);

  auto* plan = command->add_subcommand("plan", "list the cases of a sweep file: INDEX<TAB>key=value ...");
  plan->add_option("file", arguments->file, "sweep file (TOML)")->required();
  plan->add_flag("--json", arguments->json, "the plan as JSON (as DIR/plan.json)");
  plan->add_flag("--count", arguments->count, "print the number of cases only");
  plan->callback([arguments] { command_exit_status() = plan_command(*arguments); });

  auto* one = command->add_subcommand("case", "run one case into DIR/cases/NNNNNN/ (what a cluster task runs)");
  one->add_option("file", arguments->file, "sweep file (TOML)")->required();
  one->add_option("--index", arguments->index, "the case, 0..N-1")->required();
  one->add_option("--out", arguments->out, "the sweep directory (created if missing)")->required();
  one->callback([arguments] { command_exit_status() = case_command(*arguments); });

  auto* run = command->add_subcommand("run", "run the cases in a local pool of processes, skip finished ones, report");
  run->add_option("file", arguments->file, "sweep file (TOML)")->required();
  run->add_option("--jobs", arguments->jobs, "processes at once (default: the number of cores)");
  run->add_option("--out", arguments->out, "the sweep directory (created if missing)")->required();
  run->add_option("--indices", arguments->indices, "only these cases, e.g. 3,7,10-12");
  run->callback([arguments] { command_exit_status() = run_command(*arguments); });

  auto* report = command->add_subcommand("report", "merge DIR's results: report.csv, report.json, summary.md, plots");
  report->add_option("dir", arguments->out, "the sweep directory")->required();
  report->callback([arguments] { command_exit_status() = report_command(*arguments); });

  add_sweep_slurm_command(*command);
}

}  // namespace hilemu::hil
