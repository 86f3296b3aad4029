#pragma once
// Submitting a sweep's job array and waiting for it: `sbatch --parsable --wait SCRIPT` as a child
// process started from an argument vector (no shell between, so no path is ever re-split or
// expanded). What the tasks did is read afterwards from the sweep directory (the report), not from
// Slurm: a cluster without accounting says nothing of a finished array, and a task killed at its time
// limit leaves no result, which the report lists as missing.

#include <filesystem>
#include <functional>
#include <string>

#include "common/error.hpp"

namespace hilemu::sweep {

// sbatch could not be started or refused the script: exit status 2.
class SlurmError : public Error {
 public:
  using Error::Error;
};

struct SlurmSubmission {
  std::string job_id;    // as sbatch --parsable printed it ("123", or "123;cluster" on a federation)
  int exit_status = 0;   // sbatch --wait's: the highest exit status of the array's tasks
  std::string messages;  // what sbatch wrote to stderr while waiting (empty when all went well)
};

// Runs `sbatch --parsable --wait script` and returns when the whole array has ended; `submitted` is
// called with the job id as soon as sbatch prints it. `sbatch` is the program, looked up on PATH when
// it has no '/'. Throws SlurmError when it is not found (naming Debian's slurm-client), cannot be
// started, or ends without a job id (its stderr and exit status quoted).
SlurmSubmission submit_and_wait(const std::filesystem::path& script,
                                const std::function<void(const std::string& job_id)>& submitted,
                                const std::string& sbatch = "sbatch");

}  // namespace hilemu::sweep
