#pragma once
// The deterministic core of the emulator: one tick in, the frames to send out. It knows nothing of
// sockets, clocks or threads; its only notion of time is the tick index (simulated time =
// index * step). The same received frames in the same ticks (and the same timing figures) give the
// same output bytes, on any machine, live or replayed:
//
//   hilemu run     = Session + SocketCanBus + FixedStepLoop on the monotonic clock (live_runner.hpp)
//   hilemu replay  = Session + a log reader + the loop on a virtual clock
//
// Per tick: every received frame is checked and, if valid, decoded into the model inputs
// (input_monitor.hpp); inputs overdue as of this tick fall back to their fail-safe values; the model
// steps (once per tick, or once per tick index skipped since the previous call, with the same
// inputs); the output messages due at this tick (or during the skipped ticks before it) are
// encoded (output_scheduler.hpp). A frame
// received before tick n is applied in tick n, and the frames tick n returns already reflect it.
//
// Faults (hil/faults/, docs/faults.md) act inside the tick: received frames of an ignored input are
// dropped before the monitor, signal faults change values before encoding, message and bus faults
// act on the encoded frames; they enter with SessionOptions::faults or inject_fault().
//
// Nothing on the tick path allocates or formats text; notices go to a NoticeSink.
//
// Model fault: after the model steps, the session checks that the model's state is finite (one sum
// of the integrated states and accelerations, one std::isfinite: a few ns per tick). The first tick
// where it is NaN or infinite latches a model fault: the model is not stepped again (its state stays as it was),
// EmulatorState is Fault in every status frame from then on, finish()'s included, the status
// quantity model_fault_count is 1, and the vehicle-output messages follow the mapping's on_fault
// (stop, or send invalid values). It never recovers within the run: a NaN state cannot be repaired
// without inventing one (a reset would show the ECU a jump in speed and position that no vehicle
// makes), and every value after it would be a fiction the test verdict cannot rest on. An output
// that is non-finite while the state is finite (a formula's singularity, not a diverged model) is
// handled where it is encoded, as before: its start value is sent, counted and noticed.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dbc/database.hpp"
#include "emulator/manoeuvres/manoeuvre_driver.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/manoeuvres/series.hpp"
#include "emulator/road.hpp"
#include "emulator/vehicle.hpp"
#include "hil/background_task.hpp"
#include "hil/faults/fault_stage.hpp"
#include "hil/input_monitor.hpp"
#include "hil/notice.hpp"
#include "hil/output_scheduler.hpp"
#include "hil/signal_mapping.hpp"
#include "hil/status_frame.hpp"

namespace hilemu::hil {

// A scenario driven inside the session (`hilemu run --scenario`): its series of runs
// (emulator/manoeuvres/series.hpp: one run, or several like FMVSS 126) and the built-in driver of each
// (manoeuvre_driver.hpp), the code `hilemu scenario` runs, with what they need. Each session makes
// its own series from this.
struct ScenarioDrive {
  std::string name;  // the scenario's, for the log and the recording
  const emulator::manoeuvres::ScenarioDefinition* definition = nullptr;
  emulator::manoeuvres::OptionValues options;  // every option of the scenario, as used
  emulator::VehicleParameters parameters;
  emulator::manoeuvres::RunSettings settings;  // step, model, speed controller (road: the run's)
  emulator::manoeuvres::Manoeuvre first_run;   // for the log: what the first run drives
  bool series = false;                         // several runs, the vehicle reset between them
};

struct SessionOptions {
  double initial_speed = 0.0;                                // m/s, the vehicle's speed at tick 0
  std::optional<double> friction_coefficient;                // all wheels, unless the mapping feeds it
  std::optional<emulator::SteeringInputMode> steering_mode;  // overrides the mapping's
  // Set: the manoeuvre's driver produces the driver inputs each model step, after the mapping's
  // inputs are applied (they replace the bus's steering angle, pedals and master-cylinder pressure;
  // an active ESC request from the bus wins over the manoeuvre's ABS stand-in or example ESC); the
  // vehicle starts at the manoeuvre's speed on its road. When a run ends, the session records it
  // into its series (which analyses it) and, if the series has another run, resets the vehicle to
  // that run's start within the same tick (a series: position, speed and attitude jump, the counters
  // and E2E of the bus go on). Once the last run is over its last command is held.
  std::shared_ptr<const ScenarioDrive> scenario;
  // With a scenario, s: between two runs (and after the last) the car stands still this long (a short
  // FMVSS 126 cool-down, docs/manoeuvres.md "Live"), while the finished run is analysed on a thread
  // of its own instead of inside the tick; the next run begins when it is over. 0: no pause, the run
  // analysed inside the tick that ends it (a spike of milliseconds: recordings made before the pause).
  double between_runs = 0.0;
  // With a scenario: every input whose message is fresh (a valid frame within its timeout) overrides
  // what the built-in driver commands; when the message times out the driver takes over again.
  bool driver_override = false;
  // A road file (`hilemu run --road`, docs/road.md "Live"): with a scenario it replaces the
  // manoeuvre's road as offline; without one the session looks it up under the wheels before every
  // model step. Nothing else may set the road then (load_setup refuses --friction and a mapping
  // that feeds road.* inputs).
  std::shared_ptr<const emulator::Road> road;
  // A fault schedule (`hilemu run --faults`, docs/faults.md): its faults act from tick 0 on.
  std::shared_ptr<const faults::FaultSchedule> faults;
};

// The answer to a fault command: ok (error empty) with the fault's name, or why nothing changed.
struct FaultChange {
  std::string error;
  std::string name;
  bool ok() const noexcept { return error.empty(); }
};

class Session {
 public:
  // The database and mapping must outlive the session. Throws std::invalid_argument when the
  // vehicle's step is not a whole number of nanoseconds.
  Session(const dbc::Database& database, const SignalMapping& mapping, emulator::Vehicle vehicle,
          SessionOptions options = {}, NoticeSink* notices = nullptr);

  // Runs tick `index` (strictly increasing from call to call; gaps are skipped ticks) with the
  // frames received since the previous tick, in reception order, each tagged with the bus it came
  // from. Returns the frames to send, each tagged with its bus (the output message's) and stamped
  // with the tick's simulated time; the span stays valid until the next call.
  std::span<const can::TimedFrame> tick(std::uint64_t index, std::span<const can::TimedFrame> received);
  // The frames to send when the emulator stops: each status message once more, with
  // EmulatorState = stopping (fault, after a model fault). The tick index is the last one run.
  std::span<const can::TimedFrame> finish();

  // Timing of the loop that drives this session, shown in the status frame from the next tick on.
  // An input like the frames: a recording must store it to reproduce the status frames.
  void set_timing(const TimingFigures& timing) noexcept { status_.timing = timing; }

  // Faults entering or leaving between ticks (a live command, or its replay): they take effect at
  // the next tick (last tick + 1; 0 before the first). A spec without start starts then. A bad one
  // (a name in use, a window already over, more than faults::max_faults) changes nothing. These
  // may allocate (they are not on the tick path); the ticks after do not.
  FaultChange inject_fault(faults::FaultSpec spec);
  FaultChange clear_fault(std::string_view name);
  std::size_t clear_all_faults();
  const faults::FaultStage& faults() const noexcept { return faults_; }
  // What faults::fault_from_json() and build_fault() need to check a fault against this session.
  faults::FaultContext fault_context() const noexcept { return {mapping_, database_, step_}; }
  // Live control (hil/control/, docs/control.md): inputs of the session like the frames, applied
  // between two ticks and recorded, so a replay applies them before the same tick. The friction of
  // the wheels given (FL, FR, RL, RR; nullopt: not overridden) and the wind replace what the road,
  // the mapping or the scenario says, before every model step from the next tick on; nullopt clears.
  void set_friction_override(const emulator::PerWheel<std::optional<double>>& friction) noexcept;
  void set_wind_override(const std::optional<emulator::Wind>& wind) noexcept;
  const emulator::PerWheel<std::optional<double>>& friction_override() const noexcept { return friction_override_; }
  const std::optional<emulator::Wind>& wind_override() const noexcept { return wind_override_; }
  // Starts `drive`'s series from its first run at the next tick (the vehicle reset to its start, as
  // at set-up); the drive it replaces is swapped into `drive`, so the caller releases it (off the
  // loop thread). Allocates (the series, its recording buffers): a rare operator action.
  void start_scenario(std::shared_ptr<const ScenarioDrive>& drive);
  // Ends the scenario's driver now (the vehicle keeps its state; the road of the set-up again);
  // false when no scenario is driving.
  bool stop_scenario();
  // Starts the current (or last) scenario again from its first run; false when there never was one.
  bool reset_scenario();
  // With a scenario: a run is over and being analysed, its last commands held, until the next begins.
  bool between_runs() const noexcept { return between_runs_; }
  // Whether the scenario's driver is driving (a run not yet over).
  bool scenario_running() const noexcept { return driver_.has_value() && !driver_finished_; }
  const std::shared_ptr<const ScenarioDrive>& scenario_drive() const noexcept { return options_.scenario; }

  std::chrono::nanoseconds step() const noexcept { return step_; }
  std::optional<std::uint64_t> last_tick() const noexcept { return last_tick_; }
  // With a scenario: the last run of its series has run its last step (the run may end).
  // Never after a scenario command (start, stop, reset): a controlled run ends by its controller.
  bool manoeuvre_finished() const noexcept {
    return series_ && driver_finished_ && !between_runs_ && !scenario_controlled_;
  }
  // With a scenario: its name ("" without) and its series (runs finished, error, summarise()); null
  // without. The series is complete once manoeuvre_finished() or after finish() (not between runs,
  // while a run is analysed).
  const std::string& scenario_name() const noexcept {
    static const std::string none;
    return options_.scenario ? options_.scenario->name : none;
  }
  const emulator::manoeuvres::Series* scenario_series() const noexcept { return series_.get(); }
  // With a scenario: the runs begun so far and the tick at whose start each began (the first: 0).
  const std::vector<std::uint64_t>& scenario_run_ticks() const noexcept { return run_ticks_; }
  std::uint64_t model_steps() const noexcept { return model_steps_; }
  // The tick at which the model's state became non-finite, if it did (it latches).
  std::optional<std::uint64_t> model_fault_tick() const noexcept { return model_fault_tick_; }
  const emulator::VehicleOutputs& vehicle_outputs() const { return vehicle_.outputs(); }
  const emulator::VehicleInputs& vehicle_inputs() const noexcept { return inputs_; }
  const StatusValues& status() const noexcept { return status_; }
  const InputMonitor& inputs() const noexcept { return monitor_; }
  const OutputScheduler& outputs() const noexcept { return scheduler_; }
  const SignalMapping& mapping() const noexcept { return mapping_; }
  // Set-up remarks (rounded cycles, ...), for the log.
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }

 private:
  void update_status(std::uint64_t index) noexcept;
  void apply_overrides(emulator::VehicleInputs& inputs) const noexcept {
    if (!any_override_) return;
    for (std::size_t wheel = 0; wheel < friction_override_.size(); ++wheel) {
      if (friction_override_[wheel]) inputs.road.friction_coefficient[wheel] = *friction_override_[wheel];
    }
    if (wind_override_) inputs.wind = *wind_override_;
  }
  void drive_one_step(std::uint64_t index);
  // Ends the current run (its recording into the series) and begins the next with a step left, if any.
  void end_run(std::uint64_t index);
  void begin_runs(std::uint64_t index);
  // Between runs: the car standing still until the tick the next run begins; then the analysis is
  // waited for (it took milliseconds of the pause's hundreds) and the next run begun.
  void pause_one_step(std::uint64_t index);
  // After a run (between runs, or the last one over): its last command held, the car running on.
  void hold_one_step();
  // Waits for the analysis in hand and ends the pause (before the series is touched on this thread).
  void settle_analysis();
  // Out of line: the tick path stays as small as without the check.
  [[gnu::noinline, gnu::cold]] void latch_model_fault(std::uint64_t index) noexcept;

  const dbc::Database& database_;
  const SignalMapping& mapping_;
  emulator::Vehicle vehicle_;
  SessionOptions options_;
  NoticeSink* notices_;
  std::chrono::nanoseconds step_;
  std::vector<std::string> warnings_;
  InputMonitor monitor_;
  OutputScheduler scheduler_;
  faults::FaultStage faults_;
  std::size_t base_frame_capacity_ = 0;
  emulator::VehicleInputs base_inputs_;
  emulator::VehicleInputs inputs_;
  emulator::VehicleInputs driver_inputs_;  // inputs_ with the scenario driver's commands
  StatusValues status_;
  std::vector<can::TimedFrame> frames_;
  std::optional<std::uint64_t> last_tick_;
  std::uint64_t model_steps_ = 0;
  std::optional<std::uint64_t> model_fault_tick_;
  std::unique_ptr<emulator::manoeuvres::Series> series_;
  emulator::manoeuvres::RunRecorder recorder_;
  std::vector<std::uint64_t> run_ticks_;
  std::optional<emulator::manoeuvres::ManoeuvreDriver> driver_;
  bool driver_finished_ = false;
  std::optional<emulator::RoadTracker> road_;  // options_.road without a scenario
  emulator::RoadConditions setup_road_;        // the road before any scenario (restored by stop_scenario)
  emulator::PerWheel<std::optional<double>> friction_override_{};
  std::optional<emulator::Wind> wind_override_;
  bool any_override_ = false;
  bool scenario_controlled_ = false;
  std::uint64_t between_runs_ticks_ = 0;          // options_.between_runs in steps
  bool between_runs_ = false;                     // a run's analysis in hand, the car standing still
  std::uint64_t next_run_tick_ = 0;               // the tick the next run begins at, between runs
  emulator::manoeuvres::Recording analysed_run_;  // the finished run the analysis reads (its buffers kept)
  BackgroundTask analysis_;                       // last: waited for before the members it uses go
};

}  // namespace hilemu::hil
