#pragma once
// The commands of the live control API (docs/control.md) as the loop applies them: parsed and
// validated from one JSON line on the endpoint's thread (which may allocate), then applied to the
// Session between two ticks by the loop (which must not). A Command carries its arguments, the
// compact JSON the recording keeps (control.log), and room for the answer the loop fills in; the
// endpoint formats that answer as JSON afterwards. The session core never sees JSON.
//
// The same parser reads a recording's control.log for `hilemu replay`, so a replay applies exactly
// what the live run applied, at the same tick.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "emulator/vehicle_inputs.hpp"
#include "emulator/vehicle_outputs.hpp"
#include "hil/faults/fault_spec.hpp"
#include "hil/faults/fault_stage.hpp"
#include "hil/session.hpp"
#include "hil/status_frame.hpp"

namespace hilemu::hil {
struct Setup;
}

namespace hilemu::hil::control {

// The longest request line (bytes, without its newline). Longer lines get an error answer and are
// discarded up to the next newline (control_endpoint.hpp).
inline constexpr std::size_t max_line_bytes = 64 * 1024;
// The longest marker text (bytes).
inline constexpr std::size_t max_marker_bytes = 4096;
// The fastest wind a command may set (m/s): beyond a hurricane's 60 m/s the aerodynamics of the
// model are no longer those of a car on a road.
inline constexpr double max_wind_speed = 60.0;

enum class CommandKind : std::uint8_t {
  status,
  state,
  set_friction,
  set_wind,
  scenario_start,
  scenario_stop,
  scenario_reset,
  fault_inject,
  fault_clear,
  marker,
  stop,
};

std::string_view to_string(CommandKind kind);  // the protocol's name: "set_friction", "scenario.start", ...
// Reads answer after the tick (the state its output frames carry) and are not recorded; every
// other command changes the run: applied before the tick, answered with it, recorded.
constexpr bool changes_run(CommandKind kind) noexcept {
  return kind != CommandKind::status && kind != CommandKind::state;
}

// What `status` reports (copied by the loop, formatted by the endpoint).
struct StatusSnapshot {
  EmulatorState state = EmulatorState::starting;
  double simulated_time = 0.0;                    // s, at the end of the tick
  std::shared_ptr<const ScenarioDrive> scenario;  // null: none (a copy of the session's: no allocation)
  bool scenario_running = false;
  bool scenario_between_runs = false;  // a run over and analysed, the next not begun (Session::between_runs)
  std::uint64_t scenario_runs = 0;     // runs begun
  std::uint64_t model_steps = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_rejected = 0;
  std::uint64_t frames_sent = 0;
  std::uint32_t inputs_in_fail_safe = 0;
  emulator::PerWheel<std::optional<double>> friction_override{};
  std::optional<emulator::Wind> wind_override;
  std::uint64_t commands_applied = 0;
  std::uint64_t markers = 0;
  // The faults entered so far (active, waiting, over or cleared). Copied only when there are faults:
  // a status read with faults allocates their names on the loop thread (a rare operator read).
  std::vector<faults::FaultStatus> faults;
  faults::UnlistedFaults unlisted_faults;  // finished before those listed (max_listed_finished_faults)
};

struct Command {
  CommandKind kind = CommandKind::status;
  std::string id = "null";       // the request's id as compact JSON, echoed in the answer
  std::uint64_t connection = 0;  // the endpoint's, to route the answer

  // Arguments
  emulator::PerWheel<std::optional<double>> friction{};  // set_friction (all nullopt: clear)
  std::optional<emulator::Wind> wind;                    // set_wind (nullopt: clear)
  std::shared_ptr<const ScenarioDrive> scenario;         // scenario.start; after it, the drive it replaced
  std::string text;  // marker: its text; fault.inject: the fault's name once entered; fault.clear: the name
  bool all = false;  // fault.clear {all: true}
  // fault.inject: the fault, checked against the run's DBC, mapping and step when parsed; the session
  // allocates its buffers when it enters (Session::inject_fault), then its ticks do not.
  std::optional<faults::FaultSpec> fault;
  // The request as control.log keeps it (compact JSON without the id); null for reads. The loop
  // hands it to the recorder (TickObserver::on_command), which frees it on its writer thread.
  std::unique_ptr<std::string> record;

  // Answer, filled by the loop: no allocation (the error texts are literals).
  bool ok = false;
  const char* error = nullptr;
  std::string error_text;  // an error the session gave in words (fault.inject, fault.clear); `error` points here
  std::size_t faults_cleared = 0;  // fault.clear
  std::uint64_t tick = 0;
  StatusSnapshot status;               // status
  emulator::VehicleOutputs outputs{};  // state
};

// A request line that is not a valid command: the text of the error answer.
class CommandError : public std::exception {
 public:
  explicit CommandError(std::string message) : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

// One request line: a JSON object {"id": any, "command": NAME, ...arguments}. `setup` builds the
// drive of scenario.start (the run's vehicle, step and road). Throws CommandError naming the key at
// fault; on success the command is ready to apply. `id` (out) is the request's id whenever it could
// be read, so that an error answer echoes it too.
std::unique_ptr<Command> parse_command(std::string_view line, const Setup& setup, std::string& id);

// What the loop does with a command that changes the run, just before tick `tick` runs (the
// session's last tick is tick - 1). Sets ok/error/tick; a refused command changes nothing. Marker
// and stop change nothing in the session (the caller counts the marker, ends the loop).
void apply_command(Session& session, Command& command, std::uint64_t tick);
// The reads, just after tick `tick` ran.
void answer_read(const Session& session, Command& command, std::uint64_t tick);

// The answer line (no newline) for a command the loop has answered, and for a request refused
// before it reached the loop.
std::string format_answer(const Command& command);
std::string format_error(std::string_view id, std::string_view error);

}  // namespace hilemu::hil::control
