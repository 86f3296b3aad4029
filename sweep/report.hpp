#pragma once
// `hilemu sweep report DIR`: every DIR/cases/NNNNNN/result.json merged, by index, into DIR/report.csv,
// DIR/report.json, DIR/summary.md and DIR/plots/*.svg (each metric against each parameter; a tornado
// chart per metric for a one_at_a_time study). Made only from DIR/plan.json and the results, with
// numbers as number_text: byte-identical whatever ran the cases, where, and in what order.

#include <filesystem>
#include <string>

namespace hilemu::sweep {

struct ReportOutcome {
  std::string text;     // a few lines for the terminal: counts, what is missing or failed
  int exit_status = 0;  // 1 when a case failed, could not run or is missing
};

// Throws SweepError when DIR is no sweep directory or a result does not parse.
ReportOutcome write_report(const std::filesystem::path& out);

}  // namespace hilemu::sweep
