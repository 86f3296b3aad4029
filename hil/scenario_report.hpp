#pragma once
// How `hilemu run --scenario` and `hilemu replay` of such a recording report the scenario the session
// drove: one "scenario" section in the exit summary (its runs, its metrics, its tables one row per
// line, its verdict) and exit status 1 when the scenario has a criterion that is not met, or its series
// stopped before its end (FMVSS 126 cut short by --duration or a signal is not a pass). Shared by both
// commands so that a replay reports exactly what the run did.

#include <string>

#include "hil/session.hpp"
#include "hil/summary.hpp"

namespace hilemu::hil {

// Appends the section "scenario" when the session drove one; nothing otherwise.
void add_scenario_section(Summary& summary, const Session& session);

// `status`, or 1 (ExitStatus::check_failed) when `status` is 0 and the session's scenario has a
// negative or incomplete verdict.
int exit_status_after_scenario(int status, const Session& session);

// The scenario's verdict as JUnit XML (junit_report.hpp: one test case per criterion, a failed test
// case "complete" when the run stopped before the scenario's end); empty when the session drove none.
std::string scenario_junit_xml(const Session& session, const std::string& vehicle, const std::string& command);

}  // namespace hilemu::hil
