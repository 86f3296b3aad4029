#include "sweep/slurm_job.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <sstream>
#include <string_view>

#include "common/error.hpp"

namespace hilemu::sweep {
namespace {

bool has_line_break(std::string_view text) { return text.find_first_of("\n\r") != std::string_view::npos; }

bool has_space(std::string_view text) {
  return std::any_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

bool all_digits(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Slurm's time forms (sbatch(1), --time): MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
bool is_slurm_time(std::string_view text) {
  if (text == "UNLIMITED" || text == "INFINITE") return true;
  std::size_t most_fields = 3;
  if (const auto dash = text.find('-'); dash != std::string_view::npos) {
    if (!all_digits(text.substr(0, dash))) return false;
    text.remove_prefix(dash + 1);
  }
  std::size_t fields = 0;
  while (true) {
    const auto colon = text.find(':');
    if (!all_digits(text.substr(0, colon))) return false;
    ++fields;
    if (colon == std::string_view::npos) break;
    text.remove_prefix(colon + 1);
  }
  return fields <= most_fields;
}

// The option's name, "--mem" of "--mem=2G" or "--mem 2G", "-p" of "-p debug".
std::string option_name(const std::string& option) {
  const auto end = option.find_first_of("= \t");
  return option.substr(0, end);
}

void check_path(const std::filesystem::path& path, const char* what) {
  if (!path.is_absolute()) throw UsageError(std::string(what) + " must be an absolute path: " + path.string());
  if (has_line_break(path.string())) throw UsageError(std::string(what) + " holds a line break: " + path.string());
}

// A value of an `#SBATCH` line: sbatch reads it like a shell word (quotes, backslash escapes); in a
// file name Slurm also replaces %A, %a, ... and `%%` stands for `%` (a backslash cannot be written:
// check_slurm_job refuses it).
std::string sbatch_file_name(const std::string& pattern_prefix, const std::string& pattern) {
  std::string quoted = "\"";
  for (const char c : pattern_prefix) {
    if (c == '"') quoted += '\\';
    quoted += c;
    if (c == '%') quoted += '%';
  }
  return quoted + pattern + "\"";
}

}  // namespace

std::string slurm_array_ranges(const std::vector<std::size_t>& indices) {
  std::string text;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t last = i;
    while (last + 1 < indices.size() && indices[last + 1] == indices[last] + 1) ++last;
    if (!text.empty()) text += ',';
    text += std::to_string(indices[i]);
    if (last > i) text += '-' + std::to_string(indices[last]);
    i = last + 1;
  }
  return text;
}

void check_slurm_job(const SlurmJob& job) {
  check_path(job.program, "the hilemu program");
  check_path(job.sweep_file, "the sweep file");
  check_path(job.out, "the sweep directory");
  if (job.out.string().find('\\') != std::string::npos) {
    // In a Slurm file name pattern a backslash turns off %A and %a: every task would write one file.
    throw UsageError("the sweep directory holds a backslash, which Slurm's --output cannot take: " + job.out.string());
  }
  if (job.indices.empty()) throw UsageError("the job array has no case to run");
  if (!std::is_sorted(job.indices.begin(), job.indices.end()) ||
      std::adjacent_find(job.indices.begin(), job.indices.end()) != job.indices.end()) {
    throw UsageError("the job array's indices must be ascending without repeats");
  }
  // sbatch ends an `#SBATCH` value at white space and a '#' starts a comment there.
  if (job.name.empty() || has_space(job.name) || job.name.find('#') != std::string::npos) {
    throw UsageError("the job name '" + job.name + "' is empty or holds white space or '#'");
  }
  if (has_space(job.partition) || job.partition.find('#') != std::string::npos) {
    throw UsageError("--partition: '" + job.partition + "' holds white space or '#'");
  }
  if (!job.time_limit.empty() && !is_slurm_time(job.time_limit)) {
    throw UsageError("--time: '" + job.time_limit +
                     "' is none of Slurm's forms MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, UNLIMITED");
  }
  static constexpr std::array<std::string_view, 13> set_by_the_script = {
      "--array", "-a",          "--output", "-o",     "--error", "-e",    "--job-name",
      "-J",      "--partition", "-p",       "--time", "-t",      "--wait"};
  for (const std::string& option : job.sbatch_options) {
    if (has_line_break(option)) throw UsageError("--sbatch-option: '" + option + "' spans lines");
    if (option.size() < 2 || option[0] != '-') {
      throw UsageError("--sbatch-option: '" + option + "' is not an sbatch option (they start with '-': --mem=2G)");
    }
    const std::string name = option_name(option);
    if (std::find(set_by_the_script.begin(), set_by_the_script.end(), name) != set_by_the_script.end()) {
      throw UsageError("--sbatch-option: " + name +
                       " is set by hilemu sweep slurm itself (use --indices, --partition, --time)");
    }
  }
}

std::string slurm_job_script(const SlurmJob& job) {
  check_slurm_job(job);
  const std::string logs = slurm_log_directory(job.out).string() + "/";
  std::ostringstream script;
  script << "#!/bin/sh\n"
         << "# A hilemu sweep as a Slurm job array, written by `hilemu sweep slurm` (docs/sweeps.md, \"Slurm\").\n"
         << "# Task I runs case I alone: DIR/cases/NNNNNN/result.json; its Slurm log is DIR/slurm/logs/JOB_I.out.\n"
         << "# Submit: sbatch --wait THIS_FILE; then: hilemu sweep report DIR\n"
         << "#SBATCH --job-name=" << job.name << "\n"
         << "#SBATCH --array=" << slurm_array_ranges(job.indices) << "\n"
         << "#SBATCH --ntasks=1\n"
         << "#SBATCH --cpus-per-task=1\n"
         << "#SBATCH --output=" << sbatch_file_name(logs, "%A_%a.out") << "\n";
  if (!job.partition.empty()) script << "#SBATCH --partition=" << job.partition << "\n";
  if (!job.time_limit.empty()) script << "#SBATCH --time=" << job.time_limit << "\n";
  for (const std::string& option : job.sbatch_options) script << "#SBATCH " << option << "\n";
  script << "exec " << shell_word(job.program.string()) << " sweep case " << shell_word(job.sweep_file.string())
         << " --index \"$SLURM_ARRAY_TASK_ID\" --out " << shell_word(job.out.string()) << "\n";
  return script.str();
}

std::string slurm_rerun_command(const SlurmJob& job, const std::vector<std::size_t>& indices) {
  std::string command = shell_word(job.program.string()) + " sweep slurm " + shell_word(job.sweep_file.string()) +
                        " --out " + shell_word(job.out.string()) + " --submit --indices " + slurm_array_ranges(indices);
  if (!job.partition.empty()) command += " --partition " + shell_word(job.partition);
  if (!job.time_limit.empty()) command += " --time " + shell_word(job.time_limit);
  // With '=': a value that starts with '-' would otherwise be read as an option of hilemu's own.
  for (const std::string& option : job.sbatch_options) command += " " + shell_word("--sbatch-option=" + option);
  return command;
}

std::filesystem::path slurm_script_path(const std::filesystem::path& out) { return out / "slurm" / "job.sh"; }

std::filesystem::path slurm_log_directory(const std::filesystem::path& out) { return out / "slurm" / "logs"; }

std::string shell_word(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) {
    return std::isalnum(c) != 0 || std::string_view("/._-+=:,@%").find(static_cast<char>(c)) != std::string_view::npos;
  });
  if (plain) return text;
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace hilemu::sweep
