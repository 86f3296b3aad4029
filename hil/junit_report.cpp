#include "hil/junit_report.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

namespace hilemu::hil {
namespace {

struct TestCase {
  std::string class_name;
  std::string name;
  bool passed = true;
  std::string message;
  std::string output;  // the figures, one per line
};

std::string figure(const emulator::manoeuvres::Metric& metric) {
  const std::string value = std::isfinite(metric.value) ? fmt::format("{:.4g}", metric.value) : "n/a";
  const std::string unit = metric.unit.empty() || metric.unit == "-" ? "" : " " + metric.unit;
  return metric.name + " = " + value + unit + (metric.description.empty() ? "" : " (" + metric.description + ")");
}

std::vector<TestCase> test_cases(const JunitDescription& description, const emulator::manoeuvres::Summary& summary) {
  std::vector<TestCase> cases;
  for (const emulator::manoeuvres::Check& check : summary.checks) {
    TestCase test{description.scenario + "." + check.group, check.name, check.passed, check.message, {}};
    for (const emulator::manoeuvres::Metric& value : check.values) test.output += figure(value) + "\n";
    if (check.passed && !check.message.empty()) test.output += "remark: " + check.message + "\n";
    cases.push_back(std::move(test));
  }
  if (cases.empty()) {
    // A scenario without criteria: it passes when it ran to its end.
    TestCase test{description.scenario, description.scenario, summary.passed.value_or(true), "", {}};
    if (!test.passed) test.message = summary.verdict;
    for (const emulator::manoeuvres::Metric& metric : summary.metrics) test.output += figure(metric) + "\n";
    cases.push_back(std::move(test));
  }
  if (!description.incomplete.empty()) {
    cases.push_back({description.scenario, "complete", false, description.incomplete, {}});
  }
  bool any_failed = false;
  for (const TestCase& test : cases) any_failed = any_failed || !test.passed;
  if (summary.passed && !*summary.passed && !any_failed) {
    // The verdict is negative for a reason no test case carries: say it, so the report agrees with the exit status.
    cases.push_back({description.scenario, "verdict", false, summary.verdict, {}});
  }
  return cases;
}

}  // namespace

std::string xml_escaped(std::string_view text) {
  std::string escaped;
  escaped.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      case '\'':
        escaped += "&apos;";
        break;
      default:
        escaped += byte < 0x20 && c != '\n' && c != '\t' && c != '\r' ? '?' : c;
    }
  }
  return escaped;
}

std::string junit_xml(const JunitDescription& description, const emulator::manoeuvres::Summary& summary) {
  const std::vector<TestCase> cases = test_cases(description, summary);
  std::size_t failures = 0;
  for (const TestCase& test : cases) failures += test.passed ? 0 : 1;
  const std::string suite = xml_escaped(description.scenario);
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml += fmt::format("<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\">\n",
                     xml_escaped(description.command + " " + description.scenario), cases.size(), failures);
  xml += fmt::format("  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"0\" skipped=\"0\">\n", suite,
                     cases.size(), failures);
  xml += "    <properties>\n";
  const auto property = [&xml](std::string_view name, std::string_view value) {
    xml += fmt::format("      <property name=\"{}\" value=\"{}\"/>\n", xml_escaped(name), xml_escaped(value));
  };
  property("command", description.command);
  property("vehicle", description.vehicle);
  if (!summary.verdict.empty()) property("verdict", summary.verdict);
  for (const emulator::manoeuvres::Metric& metric : summary.metrics) {
    const std::string unit = metric.unit.empty() || metric.unit == "-" ? "" : " " + metric.unit;
    property(metric.name, std::isfinite(metric.value) ? fmt::format("{:.6g}{}", metric.value, unit) : "n/a");
  }
  xml += "    </properties>\n";
  for (const TestCase& test : cases) {
    xml +=
        fmt::format("    <testcase classname=\"{}\" name=\"{}\"", xml_escaped(test.class_name), xml_escaped(test.name));
    if (test.passed && test.output.empty()) {
      xml += "/>\n";
      continue;
    }
    xml += ">\n";
    if (!test.passed) {
      xml += fmt::format("      <failure type=\"criterion\" message=\"{}\">{}</failure>\n", xml_escaped(test.message),
                         xml_escaped(test.message));
    }
    if (!test.output.empty()) xml += "      <system-out>" + xml_escaped(test.output) + "</system-out>\n";
    xml += "    </testcase>\n";
  }
  xml += "  </testsuite>\n</testsuites>\n";
  return xml;
}

}  // namespace hilemu::hil
