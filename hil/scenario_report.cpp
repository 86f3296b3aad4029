#include "hil/scenario_report.hpp"

#include <string>

#include "common/error.hpp"
#include "hil/junit_report.hpp"

namespace hilemu::hil {
namespace {

// A table column "yaw_ratio_1000ms[%]" as key "yaw_ratio_1000ms", label "yaw ratio 1000ms", unit "%".
struct Column {
  std::string key;
  std::string label;
  std::string unit;
};

Column split_column(const std::string& column) {
  const auto open = column.find('[');
  if (open == std::string::npos || column.back() != ']') return {column, column, ""};
  Column split{column.substr(0, open), column.substr(0, open), column.substr(open + 1, column.size() - open - 2)};
  for (char& c : split.label) c = c == '_' ? ' ' : c;
  return split;
}

}  // namespace

void add_scenario_section(Summary& summary, const Session& session) {
  const emulator::manoeuvres::Series* series = session.scenario_series();
  if (series == nullptr) return;
  emulator::manoeuvres::Summary result;
  series->summarise(result);
  SummarySection& section = summary.section("scenario", "scenario " + session.scenario_name());
  section.text("name", "name", session.scenario_name())
      .count("runs_begun", "runs begun", session.scenario_run_ticks().size())
      .count("runs_finished", "runs finished", series->runs_finished())
      .text("complete", "complete", session.manoeuvre_finished() && series->error().empty() ? "yes" : "no");
  if (!series->error().empty()) section.text("error", "stopped", series->error());
  SummarySection& metrics = section.section("metrics", "metrics");
  for (const emulator::manoeuvres::Metric& metric : result.metrics) {
    metrics.quantity(metric.name, metric.name, metric.value, metric.unit == "-" ? "" : metric.unit, 4);
  }
  if (!result.peaks.empty()) {
    SummarySection& peaks = section.section("peaks", "peaks");
    for (const emulator::manoeuvres::Metric& metric : result.peaks) {
      peaks.quantity(metric.name, metric.name, metric.value, metric.unit == "-" ? "" : metric.unit, 4);
    }
  }
  for (const emulator::manoeuvres::SummaryTable& table : result.tables) {
    SummarySection& rows = section.section(table.name, table.name);
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const std::string label = r < table.labels.size() ? table.labels[r] : std::to_string(r + 1);
      SummarySection& row = rows.section(label, label);
      for (std::size_t c = 0; c < table.columns.size() && c < table.rows[r].size(); ++c) {
        const Column column = split_column(table.columns[c]);
        row.quantity(column.key, column.label, table.rows[r][c], column.unit == "-" ? "" : column.unit, 4);
      }
      if (r < table.remarks.size()) row.text("remark", "", table.remarks[r]);
    }
  }
  if (result.passed) {
    section.text("passed", "passed", *result.passed ? "yes" : "no");
    section.verdict("verdict", result.verdict);
  }
}

int exit_status_after_scenario(int status, const Session& session) {
  const emulator::manoeuvres::Series* series = session.scenario_series();
  if (status != exit_code(ExitStatus::success) || series == nullptr) return status;
  emulator::manoeuvres::Summary result;
  series->summarise(result);
  const bool failed = (result.passed && !*result.passed) || !series->error().empty();
  return failed ? exit_code(ExitStatus::check_failed) : status;
}

std::string scenario_junit_xml(const Session& session, const std::string& vehicle, const std::string& command) {
  const emulator::manoeuvres::Series* series = session.scenario_series();
  if (series == nullptr) return {};
  emulator::manoeuvres::Summary result;
  series->summarise(result);
  JunitDescription description{session.scenario_name(), vehicle, command, {}};
  if (!series->error().empty()) {
    description.incomplete =
        "the series stopped after " + std::to_string(series->runs_finished()) + " runs: " + series->error();
  } else if (!session.manoeuvre_finished()) {
    description.incomplete =
        "the run ended before the scenario's end, after " + std::to_string(series->runs_finished()) + " finished runs";
  }
  return junit_xml(description, result);
}

}  // namespace hilemu::hil
