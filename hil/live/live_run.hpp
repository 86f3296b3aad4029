#pragma once
// `hilemu run` without the command line: load the set-up, bind the mapping's buses to SocketCAN
// interfaces, optionally record, run the live loop until a signal or the duration, and build the
// exit summary. The CLI verb only parses options into a LiveRunRequest and renders the outcome, so
// the orchestration has one home that a test or another front end can call.

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hil/session_setup.hpp"
#include "hil/summary.hpp"
#include "realtime/tuning.hpp"

namespace spdlog {
class logger;
}

namespace hilemu::hil {

struct LiveRunRequest {
  SetupOptions setup;
  std::vector<std::string> interfaces;  // --iface [BUS=]IFACE (bus_interfaces.hpp)
  std::optional<double> duration;       // s; none: until SIGINT/SIGTERM
  realtime::TuningOptions tuning;
  bool wait_for_interface = false;  // start even if an interface is absent (attach when it appears)
  std::string record;               // recording directory; empty: no recording
  std::size_t record_buffer = 1 << 16;
  std::string record_format = "candump";  // the logs' format: candump (input.log, output.log) or blf
  // --lock-step [--lock-step-timeout MS]: a virtual clock that waits for the ECU (lock_step_gate.hpp)
  std::optional<std::chrono::milliseconds> lock_step_timeout;
  // --control PATH, --control-tcp HOST:PORT, --control-allow-remote: the live control API
  // (hil/control/, docs/control.md); both empty: none.
  std::string control;
  std::string control_tcp;
  bool control_allow_remote = false;
};

struct LiveRunOutcome {
  Summary summary{"", "hilemu run"};
  // 0, or 1 when the recording is incomplete or the model faulted (the summary says why)
  int exit_status = 0;
  std::string model_fault;  // for stderr: model_fault_report.hpp's line, empty when the model stayed finite
  std::string junit_xml;    // the scenario's verdict as JUnit XML (scenario_report.hpp); empty without a scenario
};

// The set-up as `hilemu run --check` prints it: database, mapping (buses, messages), the interface
// of each bus, vehicle, the output schedule; the set-up's warnings go to `logger`. Throws like
// load_setup, and like resolve_interfaces for a bad --iface (so --check refuses what the run would).
std::string describe_setup(const LiveRunRequest& request, const std::shared_ptr<spdlog::logger>& logger);

// Runs the emulator; throws hilemu::Error (exit status 2) for a set-up, interface or recording
// problem. `logger` gets the start line, warnings and notices.
LiveRunOutcome run_live(const LiveRunRequest& request, const std::shared_ptr<spdlog::logger>& logger);

}  // namespace hilemu::hil
