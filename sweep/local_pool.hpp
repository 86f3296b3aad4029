#pragma once
// `hilemu sweep run`: a pool of child processes on this machine, each running `hilemu sweep case FILE
// --index I --out DIR` (this very program, /proc/self/exe), the command a cluster task runs, so a
// local result and a cluster result are the same by construction. A case whose result.json is there
// (status ok or failed) is skipped: a rerun resumes. SIGINT/SIGTERM stop the pool: the running
// children get SIGTERM, finished results stay, nothing new starts.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace hilemu::sweep {

struct PoolOptions {
  std::filesystem::path sweep_file;
  std::filesystem::path out;
  unsigned jobs = 0;      // 0: the number of online cores
  bool progress = false;  // a progress bar with ETA on the stream (a terminal)
};

struct PoolOutcome {
  std::size_t skipped = 0;   // already finished before this run
  std::size_t finished = 0;  // run this time (whatever their status)
  std::size_t failed = 0;    // of those, exit status 1
  std::size_t errors = 0;    // of those, exit status 2 (or killed)
  bool interrupted = false;
};

// Throws SweepError when a child cannot be started.
PoolOutcome run_pool(const PoolOptions& options, const std::vector<std::size_t>& indices, std::ostream& progress);

// Whether DIR/cases/NNNNNN/result.json holds a finished case (status ok or failed; an error is run again).
bool case_finished(const std::filesystem::path& out, std::size_t index);

}  // namespace hilemu::sweep
