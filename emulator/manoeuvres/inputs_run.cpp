#include "emulator/manoeuvres/inputs_run.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "emulator/road.hpp"
#include "emulator/vehicle.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {

// A step time this close to a sample takes the sample itself (see the header).
constexpr double sample_snap = 1e-9;  // s

double blend(double from, double to, double weight) { return from + weight * (to - from); }

// The continuous fields linear between two samples, the discrete ones from the first.
VehicleInputs interpolate(const VehicleInputs& a, const VehicleInputs& b, double weight) {
  VehicleInputs out = a;
  out.steering_wheel_angle = blend(a.steering_wheel_angle, b.steering_wheel_angle, weight);
  out.driver_steering_torque = blend(a.driver_steering_torque, b.driver_steering_torque, weight);
  out.accelerator_pedal = blend(a.accelerator_pedal, b.accelerator_pedal, weight);
  out.master_cylinder_pressure = blend(a.master_cylinder_pressure, b.master_cylinder_pressure, weight);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    out.esc.brake_pressure[i] = blend(a.esc.brake_pressure[i], b.esc.brake_pressure[i], weight);
    out.road.friction_coefficient[i] = blend(a.road.friction_coefficient[i], b.road.friction_coefficient[i], weight);
  }
  out.eps.assist_torque = blend(a.eps.assist_torque, b.eps.assist_torque, weight);
  out.road.grade = blend(a.road.grade, b.road.grade, weight);
  out.road.bank = blend(a.road.bank, b.road.bank, weight);
  out.wind.velocity_x = blend(a.wind.velocity_x, b.wind.velocity_x, weight);
  out.wind.velocity_y = blend(a.wind.velocity_y, b.wind.velocity_y, weight);
  return out;
}

}  // namespace

void check_input_series(const InputSeries& series) {
  if (series.time.empty() || series.time.size() != series.inputs.size()) {
    throw ScenarioError("the input series has no samples");
  }
  if (!(series.time.front() >= 0.0) || !std::isfinite(series.time.front())) {
    throw ScenarioError("the input series starts at " + std::to_string(series.time.front()) + " s, before 0");
  }
  for (std::size_t i = 1; i < series.time.size(); ++i) {
    if (!(series.time[i] > series.time[i - 1]) || !std::isfinite(series.time[i])) {
      throw ScenarioError("the input series' times do not increase at sample " + std::to_string(i + 1));
    }
  }
  if (!(series.end_time >= series.time.back()) || !std::isfinite(series.end_time)) {
    throw ScenarioError("the input series ends before its last sample");
  }
}

SeriesInputSource::SeriesInputSource(const InputSeries& series) : series_(series) { check_input_series(series_); }

bool SeriesInputSource::next(double& time, VehicleInputs& inputs) {
  if (next_ == series_.time.size()) return false;
  time = series_.time[next_];
  inputs = series_.inputs[next_];
  ++next_;
  return true;
}

InputSeries read_input_series(InputSource& source) {
  InputSeries series;
  series.time.reserve(source.samples());
  series.inputs.reserve(source.samples());
  double time = 0.0;
  VehicleInputs inputs;
  while (source.next(time, inputs)) {
    series.time.push_back(time);
    series.inputs.push_back(inputs);
  }
  series.end_time = source.end_time();
  return series;
}

InputCursor::InputCursor(InputSource& source) : source_(source) {
  has_upcoming_ = source_.next(upcoming_time_, upcoming_);
  if (!has_upcoming_) throw ScenarioError("the input series has no samples");
}

void InputCursor::advance() {
  previous_time_ = upcoming_time_;
  previous_ = upcoming_;
  has_previous_ = true;
  has_upcoming_ = source_.next(upcoming_time_, upcoming_);
}

VehicleInputs InputCursor::at(double time) {
  while (has_upcoming_ && upcoming_time_ <= time + sample_snap) advance();
  if (!has_previous_) return upcoming_;  // before the first sample: the first holds
  if (!has_upcoming_ || std::abs(time - previous_time_) <= sample_snap) return previous_;
  const double weight = (time - previous_time_) / (upcoming_time_ - previous_time_);
  return interpolate(previous_, upcoming_, weight);
}

DriverCommand command_of(const VehicleInputs& inputs) {
  DriverCommand command;
  command.steering_wheel_angle = inputs.steering_wheel_angle;
  command.accelerator_pedal = inputs.accelerator_pedal;
  command.master_cylinder_pressure = inputs.master_cylinder_pressure;
  command.road = inputs.road;
  return command;
}

ScenarioResult run_inputs(const InputSeries& series, double initial_speed, const VehicleParameters& parameters,
                          const RunSettings& settings, RunObserver* observer) {
  SeriesInputSource source{series};
  return run_inputs(source, initial_speed, parameters, settings, observer);
}

ScenarioResult run_inputs(InputSource& source, double initial_speed, const VehicleParameters& parameters,
                          const RunSettings& settings, RunObserver* observer) {
  const double end_time = source.end_time();
  if (!(end_time >= 0.0) || !std::isfinite(end_time)) throw ScenarioError("the input series ends before 0 s");
  InputCursor cursor{source};
  Vehicle vehicle{parameters, settings.step_size, settings.model};
  vehicle.reset(initial_speed);
  const double dt = vehicle.step_size();
  const auto steps = static_cast<long long>(std::llround(end_time / dt));

  ScenarioResult result;
  result.options["speed"] = initial_speed * 3.6;
  Manoeuvre& manoeuvre = result.manoeuvre;
  manoeuvre.name = "inputs";
  manoeuvre.initial_speed = initial_speed;
  manoeuvre.phases.push_back(Phase{});
  manoeuvre.phases.back().name = "inputs";
  manoeuvre.phases.back().duration = static_cast<double>(steps) * dt;

  std::optional<RoadTracker> road;
  if (settings.road) {
    road.emplace(settings.road, parameters);
    road->reset(vehicle.outputs());
  }
  RunRecorder recorder;
  recorder.begin(manoeuvre, dt, settings.max_recorded_samples);
  for (long long index = 0; index < steps; ++index) {
    VehicleInputs inputs = cursor.at(static_cast<double>(index) * dt);
    if (road) inputs.road = road->conditions();
    DriverCommand command = command_of(inputs);
    if (road) command.road_distance = road->distance();
    recorder.sample(command, vehicle.outputs());
    if (observer) observer->sample(index, command, vehicle.outputs(), false);
    vehicle.step(inputs);
    if (road) road->advance(vehicle.outputs(), dt);
  }
  VehicleInputs final_inputs = cursor.at(static_cast<double>(steps) * dt);
  if (road) final_inputs.road = road->conditions();
  DriverCommand final_command = command_of(final_inputs);
  if (road) final_command.road_distance = road->distance();
  recorder.finish(final_command, vehicle.outputs());
  if (observer) observer->sample(steps, final_command, vehicle.outputs(), true);

  result.recording = recorder.take();
  result.runs = 1;
  result.samples = result.recording.size();
  result.simulated_time = result.recording.time.empty() ? 0.0 : result.recording.time.back();
  result.summary.peaks = standard_peaks(result.recording);
  result.summary.notes.push_back(
      "driven by a time series of model inputs: continuous signals linear between samples, gear, steering "
      "mode and the ESC/EPS flags held from the previous sample (docs/manoeuvres.md, inputs)");
  return result;
}

}  // namespace hilemu::emulator::manoeuvres
