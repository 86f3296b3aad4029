#pragma once
// A scenario's verdict as JUnit XML (`hilemu run --junit FILE`, `hilemu scenario --junit FILE`), the
// report format CI servers read (Jenkins, GitLab: testsuites / testsuite / testcase / failure), so a
// pipeline shows which run of a series failed and why without parsing the summary. One test case per
// criterion the scenario judges (emulator::manoeuvres::Check: FMVSS 126's A determination and each
// sine-with-dwell run), one for the scenario itself when it judges none. Deterministic (no time stamps,
// no host name): the same run writes the same bytes. The exit status is not affected by it.

#include <string>
#include <string_view>

#include "emulator/manoeuvres/summary.hpp"

namespace hilemu::hil {

struct JunitDescription {
  std::string scenario;    // e.g. "fmvss126": the suite's name, the test cases' class name prefix
  std::string vehicle;     // preset name, a property of the suite
  std::string command;     // "hilemu run" or "hilemu scenario", a property of the suite
  std::string incomplete;  // empty, or why the scenario stopped before its end (a failed test case "complete")
};

// The XML document (UTF-8, with its declaration, final newline).
std::string junit_xml(const JunitDescription& description, const emulator::manoeuvres::Summary& summary);

// `text` with &, <, >, " and ' escaped, and characters XML 1.0 cannot carry replaced by '?'.
std::string xml_escaped(std::string_view text);

}  // namespace hilemu::hil
