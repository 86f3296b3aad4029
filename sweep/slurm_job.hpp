#pragma once
// A sweep as a Slurm job array (docs/sweeps.md, "Slurm"): the sbatch script whose array task I runs
// `hilemu sweep case FILE --index I --out DIR`, the very command a local `hilemu sweep run` child runs,
// so a cluster's results are the local ones by construction. Text only; submitting it is
// slurm_submit.hpp's.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hilemu::sweep {

struct SlurmJob {
  std::filesystem::path program;            // the hilemu the tasks run: absolute, the same path on every node
  std::filesystem::path sweep_file;         // absolute
  std::filesystem::path out;                // the sweep directory: absolute, on a filesystem every node shares
  std::vector<std::size_t> indices;         // the cases to run: ascending, no duplicates, at least one
  std::string name;                         // --job-name, as squeue shows it
  std::string partition;                    // empty: the cluster's default partition
  std::string time_limit;                   // per task; empty: the partition's default
  std::vector<std::string> sbatch_options;  // more `#SBATCH` lines as given ("--mem=2G", "--account=vd")
};

// Slurm's --array value, and hilemu's --indices one: runs of consecutive indices as ranges, "0-19",
// "3,7,10-12".
std::string slurm_array_ranges(const std::vector<std::size_t>& indices);

// Throws UsageError for what sbatch would refuse or misread, before anything is written: paths that
// are not absolute or hold a line break, indices not ascending or none, a time limit in none of
// Slurm's forms (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, UNLIMITED), a partition or name with
// white space, an option that does not start with '-', spans lines, or sets what the script sets
// itself (--array, --output, --error, --job-name, --partition, --time, --wait).
void check_slurm_job(const SlurmJob& job);

// The script (POSIX sh, `#SBATCH` lines first); checks the job first (check_slurm_job).
std::string slurm_job_script(const SlurmJob& job);

// The command that submits `indices` again as a job like `job` (same program, files, partition, time
// limit, options) and waits for them: what `hilemu sweep slurm --submit` prints for failed and missing
// cases. Words quoted for a POSIX shell.
std::string slurm_rerun_command(const SlurmJob& job, const std::vector<std::size_t>& indices);

// Where `hilemu sweep slurm` writes the script and where the tasks' Slurm logs go (JOB_TASK.out).
std::filesystem::path slurm_script_path(const std::filesystem::path& out);
std::filesystem::path slurm_log_directory(const std::filesystem::path& out);

// `text` as one word for a POSIX shell: unchanged when it holds only characters no shell treats
// specially, else in single quotes (for the re-run commands hilemu prints).
std::string shell_word(const std::string& text);

}  // namespace hilemu::sweep
