#pragma once
// The result of a scenario: named metrics with units (understeer gradient, response times, 0-100 km/h
// time ...), the standard peaks of every run, tables (e.g. a frequency response) and notes a reader
// must see (assumptions, calibrations, what did not apply). Ordered as added, so output is stable.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hilemu::emulator::manoeuvres {

struct Metric {
  std::string name;    // snake_case, e.g. "understeer_gradient"
  double value = 0.0;  // NaN when it could not be computed
  std::string unit;    // e.g. "deg/(m/s^2)"
  std::string description;
};

struct SummaryTable {
  std::string name;
  std::vector<std::string> columns;  // "frequency[Hz]" style, unit in brackets
  std::vector<std::vector<double>> rows;
  std::vector<std::string> labels;   // empty, or one name per row (shown first, e.g. the run's CSV name)
  std::vector<std::string> remarks;  // empty, or one text per row (shown last, e.g. why a run failed)
};

// One criterion a scenario judges (FMVSS 126: the A determination, each sine-with-dwell run): what
// `--junit` writes as one JUnit test case, a failure with `message` when not passed. `values` are the
// figures it was judged on (the yaw ratios, the displacement ...), for the reader of the report.
struct Check {
  std::string group;  // e.g. "sine_with_dwell": the test case's class name after the scenario's
  std::string name;   // e.g. "swd_ccw_03", the run's name
  bool passed = false;
  std::string message;  // why it failed (or a remark when it passed)
  std::vector<Metric> values;
};

struct Summary {
  std::vector<Metric> metrics;
  std::vector<Metric> peaks;
  std::vector<SummaryTable> tables;
  std::vector<std::string> notes;
  // Set by scenarios with a pass/fail criterion (FMVSS 126): `hilemu scenario` exits 1 when false.
  std::optional<bool> passed;
  std::string verdict;        // one line: why it passed or failed
  std::vector<Check> checks;  // in the order judged; empty for a scenario without criteria

  void add(std::string name, double value, std::string unit, std::string description = {}) {
    metrics.push_back({std::move(name), value, std::move(unit), std::move(description)});
  }
  const Metric* find(std::string_view name) const {
    for (const Metric& metric : metrics) {
      if (metric.name == name) return &metric;
    }
    for (const Metric& metric : peaks) {
      if (metric.name == name) return &metric;
    }
    return nullptr;
  }
};

}  // namespace hilemu::emulator::manoeuvres
