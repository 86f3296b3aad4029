#pragma once
// One case of a sweep, in this process: the scenario on the case's vehicle (emulator/manoeuvres, as
// `hilemu scenario` runs it) or the case's recording replayed with --check (hil/replay, as `hilemu
// replay --check` runs it). Its outcome is DIR/cases/NNNNNN/result.json and log.txt, each written to a
// temporary name in the same folder and renamed, so a result is there whole or not at all: a killed
// run leaves no half result, and "result.json exists" means "the case is done".

#include <cstddef>
#include <filesystem>
#include <string>

#include "sweep/plan.hpp"

namespace hilemu::sweep {

enum class CaseStatus { ok, failed, error };  // exit status 0, 1, 2
const char* status_name(CaseStatus status);
int exit_status_of(CaseStatus status);

struct CaseOutcome {
  CaseStatus status = CaseStatus::error;
  std::string result_json;  // the whole result.json text
  std::string log;          // the whole log.txt text
};

// Never throws for a problem of the case itself (a value out of its range, a scenario that refuses an
// option, a recording that does not replay): that is a result with status error and the message.
CaseOutcome run_case(const SweepFile& file, const Plan& plan, std::size_t index);

// DIR/cases/NNNNNN (six digits).
std::filesystem::path case_directory(const std::filesystem::path& out, std::size_t index);
std::filesystem::path result_file(const std::filesystem::path& out, std::size_t index);

// Creates DIR and gives it DIR/sweep.toml (the file's bytes) and DIR/plan.json (Plan::json) once; a
// later call with a different sweep file (or a plan that changed: presets, recordings) is refused with
// SweepError, so one directory never mixes two sweeps. Safe when many cases start at once.
void prepare_directory(const SweepFile& file, const Plan& plan, const std::filesystem::path& out);

// Writes the outcome into DIR/cases/NNNNNN/, result.json last (both by rename). Throws SweepError.
void write_case(const std::filesystem::path& out, std::size_t index, const CaseOutcome& outcome);

}  // namespace hilemu::sweep
