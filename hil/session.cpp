#include "hil/session.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hilemu::hil {
namespace {

std::chrono::nanoseconds step_of(const emulator::Vehicle& vehicle) {
  const double nanoseconds = vehicle.step_size() * 1e9;
  const double rounded = std::round(nanoseconds);
  if (rounded < 1.0 || std::fabs(nanoseconds - rounded) > 1e-3) {
    throw std::invalid_argument("the model step must be a whole number of nanoseconds");
  }
  return std::chrono::nanoseconds(static_cast<std::int64_t>(rounded));
}

// Whether the model's state is finite, read straight from its outputs: the integrated states (body
// velocities and rates, attitude, wheel speeds, steering, pose) and the accelerations, which carry
// the state derivatives. A NaN or infinity anywhere in the state reaches these within the step
// (every derivative depends on the velocities and wheel speeds). 18 inline checks, one branch:
// tests/bench/session_bench BM_SessionTick measures the same with 2 of them as with 18.
bool state_is_finite(const emulator::VehicleOutputs& outputs) noexcept {
  const auto finite = [](double value) { return static_cast<unsigned>(std::isfinite(value)); };
  const unsigned body = finite(outputs.vehicle_speed) & finite(outputs.lateral_velocity) & finite(outputs.yaw_rate) &
                        finite(outputs.roll_angle) & finite(outputs.roll_rate) & finite(outputs.pitch_angle) &
                        finite(outputs.pitch_rate) & finite(outputs.longitudinal_acceleration) &
                        finite(outputs.lateral_acceleration);
  const unsigned rest = finite(outputs.steering_wheel_angle) & finite(outputs.steering_wheel_rate) &
                        finite(outputs.position_x) & finite(outputs.position_y) & finite(outputs.heading) &
                        finite(outputs.wheel_angular_speed[0]) & finite(outputs.wheel_angular_speed[1]) &
                        finite(outputs.wheel_angular_speed[2]) & finite(outputs.wheel_angular_speed[3]);
  return (body & rest) != 0U;
}

}  // namespace

Session::Session(const dbc::Database& database, const SignalMapping& mapping, emulator::Vehicle vehicle,
                 SessionOptions options, NoticeSink* notices)
    : database_(database),
      mapping_(mapping),
      vehicle_(std::move(vehicle)),
      options_(options),
      notices_(notices),
      step_(step_of(vehicle_)),
      monitor_(database, mapping, step_),
      scheduler_(mapping, step_, warnings_),
      faults_(mapping, step_, options_.faults.get()) {
  scheduler_.set_signal_filter(&faults_, faults_.filtered_outputs());
  vehicle_.reset(options_.initial_speed);
  base_inputs_.steering_mode = options_.steering_mode.value_or(mapping.steering_mode);
  if (options_.friction_coefficient) {
    const double mu = *options_.friction_coefficient;
    base_inputs_.road.friction_coefficient = {mu, mu, mu, mu};
  }
  setup_road_ = base_inputs_.road;
  if (!(options_.between_runs >= 0.0) || !std::isfinite(options_.between_runs)) {
    throw std::invalid_argument("the pause between runs must be 0 s or more");
  }
  between_runs_ticks_ =
      static_cast<std::uint64_t>(std::llround(options_.between_runs * 1e9 / static_cast<double>(step_.count())));
  if (options_.scenario) {
    const ScenarioDrive& drive = *options_.scenario;
    series_ = emulator::manoeuvres::make_series(*drive.definition, drive.parameters, drive.settings, drive.options);
    base_inputs_.road = drive.first_run.road;
    begin_runs(0);
    grow_analysis_buffers();
  } else if (options_.road) {
    road_.emplace(options_.road, vehicle_.parameters());
    road_->reset(vehicle_.outputs());
    base_inputs_.road = road_->conditions();
  }
  inputs_ = base_inputs_;
  monitor_.apply(inputs_);
  status_.input_timed_out.assign(mapping.inputs.size(), 0);
  status_.input_in_fail_safe.assign(mapping.inputs.size(), 1);
  const std::size_t buses = std::max<std::size_t>(mapping.buses.size(), 1);
  status_.bus_frames_received.assign(buses, 0);
  status_.bus_frames_rejected.assign(buses, 0);
  status_.bus_frames_sent.assign(buses, 0);
  std::size_t pages = 0;
  for (const OutputMapping& output : mapping.outputs) pages += output.pages.size();
  base_frame_capacity_ = mapping.outputs.size() + pages;
  frames_.reserve(base_frame_capacity_ + faults_.extra_frame_capacity());
  update_status(0);
}

std::span<const can::TimedFrame> Session::tick(std::uint64_t index, std::span<const can::TimedFrame> received) {
  frames_.clear();
  if (last_tick_ && index <= *last_tick_) return {};
  const std::uint64_t steps = last_tick_ ? index - *last_tick_ : 1;
  const std::uint64_t first = last_tick_ ? *last_tick_ + 1 : index;
  last_tick_ = index;

  faults_.begin_tick(index);
  for (const can::TimedFrame& frame : received) {
    if (!faults_.ignores(frame)) monitor_.receive(frame, index, notices_);
  }
  monitor_.update_health(index, notices_);
  inputs_ = base_inputs_;
  monitor_.apply(inputs_);
  apply_overrides(inputs_);
  if (!model_fault_tick_) {
    if (driver_) {
      for (std::uint64_t step = 0; step < steps; ++step) drive_one_step(first + step);
    } else if (road_) {
      // As the offline runner: the conditions under the wheels before the step, the distance after.
      for (std::uint64_t step = 0; step < steps; ++step) {
        inputs_.road = road_->conditions();
        apply_overrides(inputs_);
        vehicle_.step(inputs_);
        road_->advance(vehicle_.outputs(), vehicle_.step_size());
      }
    } else {
      for (std::uint64_t step = 0; step < steps; ++step) vehicle_.step(inputs_);
    }
    model_steps_ += steps;
    if (!state_is_finite(vehicle_.outputs())) [[unlikely]] {
      latch_model_fault(index);
    }
  }
  update_status(index);

  const SourceContext context{vehicle_.outputs(), status_, mapping_.standstill_speed};
  faults_.sample(index, context);
  if (scheduler_.any_due(first, index)) scheduler_.emit_due(first, index, context, frames_, notices_);
  faults_.process_outputs(index, frames_);
  if (!frames_.empty()) {
    for (can::TimedFrame& frame : frames_) {
      frame.time = step_ * static_cast<std::int64_t>(index);
      if (frame.channel < status_.bus_frames_sent.size()) ++status_.bus_frames_sent[frame.channel];
    }
  }
  status_.saturated_values = scheduler_.saturated_values();
  return frames_;
}

std::span<const can::TimedFrame> Session::finish() {
  settle_analysis();  // the series complete for the report
  frames_.clear();
  const std::uint64_t index = last_tick_.value_or(0);
  update_status(index);
  if (!model_fault_tick_) status_.state = EmulatorState::stopping;
  const SourceContext context{vehicle_.outputs(), status_, mapping_.standstill_speed};
  scheduler_.emit_final_status(index, context, frames_, notices_);
  return frames_;
}

FaultChange Session::inject_fault(faults::FaultSpec spec) {
  const std::uint64_t now = last_tick_ ? *last_tick_ + 1 : 0;
  FaultChange change;
  change.error = faults_.add(std::move(spec), now, change.name);
  if (!change.ok()) return change;
  const std::size_t capacity = base_frame_capacity_ + faults_.extra_frame_capacity();
  if (frames_.capacity() < capacity) frames_.reserve(capacity);
  return change;
}

FaultChange Session::clear_fault(std::string_view name) {
  FaultChange change;
  change.error = faults_.clear(name, last_tick_ ? *last_tick_ + 1 : 0);
  if (change.ok()) change.name = std::string(name);
  return change;
}

std::size_t Session::clear_all_faults() { return faults_.clear_all(last_tick_ ? *last_tick_ + 1 : 0); }

void Session::hold_one_step() {
  // keep_active_esc: an ECU's active brake request from the bus acts as without a scenario.
  driver_inputs_ = inputs_;
  driver_->hold(driver_inputs_, true);
  if (options_.driver_override) monitor_.apply_fresh(driver_inputs_);
  apply_overrides(driver_inputs_);
  vehicle_.step(driver_inputs_);
}

void Session::pause_one_step(std::uint64_t index) {
  hold_one_step();
  // The next run's buffers sized a slice per pause tick (39 series x 256 entries: 80 kB), not all at
  // its first tick.
  constexpr std::size_t presize_per_tick = 256;
  recorder_.presize(presize_per_tick);
  if (index + 1 < next_run_tick_) return;
  // As a run ends: at the end of the tick before the next one's first (or the series' end).
  settle_analysis();
  begin_runs(index + 1);
}

void Session::grow_analysis_buffers() {
  // The first run's recording buffers copied: the first swap after it then finds buffers as large, not
  // empty ones to allocate and fault in within a tick (1.9 ms measured, session_bench tick-cpu).
  if (between_runs_ticks_ > 0) analysed_run_ = recorder_.recording();
}

void Session::settle_analysis() {
  if (!between_runs_) return;
  between_runs_ = false;
  analysis_.wait();
}

void Session::drive_one_step(std::uint64_t index) {
  if (between_runs_) {
    pause_one_step(index);
    return;
  }
  if (driver_finished_) {
    hold_one_step();
    return;
  }
  // keep_active_esc: an ECU's active brake request from the bus acts as without a scenario.
  driver_inputs_ = inputs_;
  recorder_.sample(driver_->command(vehicle_.outputs(), driver_inputs_, true), vehicle_.outputs());
  if (options_.driver_override) monitor_.apply_fresh(driver_inputs_);
  apply_overrides(driver_inputs_);
  vehicle_.step(driver_inputs_);
  driver_->stepped(vehicle_.outputs());
  if (!driver_->next_step(vehicle_.outputs())) end_run(index + 1);
}

void Session::end_run(std::uint64_t index) {
  recorder_.finish(driver_->final_command(), vehicle_.outputs());
  if (between_runs_ticks_ == 0) {
    series_->finished(recorder_.recording());
    begin_runs(index);
    return;
  }
  // The analysis on its own thread, reading the run's buffers (the recorder takes the other pair);
  // this thread touches neither them nor the series until the pause is over.
  recorder_.swap_recording(analysed_run_);
  between_runs_ = true;
  next_run_tick_ = index + between_runs_ticks_;
  analysis_.start([this] { series_->finished(analysed_run_); });
}

void Session::begin_runs(std::uint64_t index) {
  // The series' analysis of a finished run and this reset happen between two model steps: the run's
  // recording buffers are reused (no allocation once the longest run has been seen).
  const ScenarioDrive& drive = *options_.scenario;
  while (const emulator::manoeuvres::SeriesRun* run = series_->next()) {
    run_ticks_.push_back(index);
    vehicle_.reset(run->manoeuvre.initial_speed);
    // The run's road (--road) replaces each run's own, from distance 0 at every reset.
    driver_.emplace(run->manoeuvre, drive.parameters, drive.settings.speed_controller, options_.road,
                    vehicle_.step_size());
    driver_->reset(vehicle_.outputs());
    recorder_.begin(run->manoeuvre, vehicle_.step_size(), drive.settings.max_recorded_samples);
    if (driver_->next_step(vehicle_.outputs())) {
      driver_finished_ = false;
      return;
    }
    recorder_.finish(driver_->final_command(), vehicle_.outputs());
    series_->finished(recorder_.recording());
  }
  driver_finished_ = true;
}

void Session::set_friction_override(const emulator::PerWheel<std::optional<double>>& friction) noexcept {
  friction_override_ = friction;
  any_override_ = wind_override_.has_value() ||
                  std::any_of(friction.begin(), friction.end(), [](const auto& mu) { return mu.has_value(); });
}

void Session::set_wind_override(const std::optional<emulator::Wind>& wind) noexcept {
  wind_override_ = wind;
  any_override_ = wind.has_value() || std::any_of(friction_override_.begin(), friction_override_.end(),
                                                  [](const auto& mu) { return mu.has_value(); });
}

void Session::start_scenario(std::shared_ptr<const ScenarioDrive>& drive) {
  settle_analysis();
  options_.scenario.swap(drive);
  scenario_controlled_ = true;
  reset_scenario();
}

bool Session::stop_scenario() {
  if (!scenario_running()) return false;
  settle_analysis();
  scenario_controlled_ = true;
  driver_.reset();
  driver_finished_ = true;
  base_inputs_.road = setup_road_;
  return true;
}

bool Session::reset_scenario() {
  if (!options_.scenario) return false;
  settle_analysis();
  scenario_controlled_ = true;
  const ScenarioDrive& drive = *options_.scenario;
  series_ = emulator::manoeuvres::make_series(*drive.definition, drive.parameters, drive.settings, drive.options);
  base_inputs_.road = drive.first_run.road;
  // The next tick is the first of the new run (a command is applied between two ticks).
  begin_runs(last_tick_ ? *last_tick_ + 1 : 0);
  grow_analysis_buffers();
  return true;
}

void Session::update_status(std::uint64_t index) noexcept {
  const ReceiveStatistics& received = monitor_.statistics();
  status_.tick = index;
  status_.bad_crc = received.bad_crc;
  status_.bad_counter = received.bad_counter;
  status_.wrong_length = received.wrong_length;
  status_.unknown_id = received.unknown_id;
  status_.saturated_values = scheduler_.saturated_values();
  for (std::size_t bus = 0; bus < status_.bus_frames_received.size(); ++bus) {
    const ReceiveStatistics& on_bus = monitor_.bus_statistics(static_cast<can::Channel>(bus));
    status_.bus_frames_received[bus] = on_bus.frames;
    status_.bus_frames_rejected[bus] = on_bus.rejected();
  }
  std::uint32_t in_fail_safe = 0;
  bool waiting_for_required = false;
  bool timed_out = false;
  for (std::size_t input = 0; input < mapping_.inputs.size(); ++input) {
    const InputHealth health = monitor_.health(input);
    status_.input_timed_out[input] = health == InputHealth::timed_out ? 1 : 0;
    status_.input_in_fail_safe[input] = health != InputHealth::fresh ? 1 : 0;
    in_fail_safe += status_.input_in_fail_safe[input];
    timed_out = timed_out || health == InputHealth::timed_out;
    waiting_for_required = waiting_for_required || (health == InputHealth::waiting && mapping_.inputs[input].required);
  }
  status_.inputs_in_fail_safe = in_fail_safe;
  status_.state = model_fault_tick_      ? EmulatorState::fault
                  : timed_out            ? EmulatorState::degraded
                  : waiting_for_required ? EmulatorState::starting
                                         : EmulatorState::running;
}

void Session::latch_model_fault(std::uint64_t index) noexcept {
  model_fault_tick_ = index;
  status_.model_faults = 1;
  if (notices_ == nullptr) return;
  // The first model output that is not finite, to name in the notice.
  const auto signals = emulator::output_signals();
  std::uint32_t output = 0;
  while (output + 1 < signals.size() && std::isfinite(signals[output].value(vehicle_.outputs()))) ++output;
  notices_->publish({.kind = NoticeKind::model_fault,
                     .tick = index,
                     .signal_index = output,
                     .value = signals[output].value(vehicle_.outputs())});
}

}  // namespace hilemu::hil
