#include "emulator/manoeuvres/runner.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "emulator/manoeuvres/manoeuvre_driver.hpp"

namespace hilemu::emulator::manoeuvres {

namespace {

std::array<std::vector<double>*, 22> all_series(Recording& recording) {
  return {&recording.time,
          &recording.target_speed,
          &recording.accelerator_pedal,
          &recording.master_cylinder_pressure,
          &recording.crosswind_speed,
          &recording.path_lateral_offset,
          &recording.road_distance,
          &recording.speed,
          &recording.lateral_velocity,
          &recording.yaw_rate,
          &recording.longitudinal_acceleration,
          &recording.lateral_acceleration,
          &recording.sideslip_angle,
          &recording.roll_angle,
          &recording.pitch_angle,
          &recording.pitch_rate,
          &recording.position_x,
          &recording.position_y,
          &recording.heading,
          &recording.steering_wheel_angle,
          &recording.road_wheel_angle,
          &recording.column_torque};
}

// Every series of the recording at `samples` entries: resize() to make room before a run (the step
// path then writes by index, with no capacity check per value), and to cut to what was recorded after it.
void resize(Recording& recording, std::size_t samples) {
  for (auto* series : all_series(recording)) series->resize(samples);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    recording.slip_ratio[i].resize(samples);
    recording.vertical_force[i].resize(samples);
    recording.longitudinal_force[i].resize(samples);
    recording.friction_coefficient[i].resize(samples);
  }
  recording.phase.resize(samples);
}

void grow_within_capacity(auto& series, std::size_t count) {
  if (series.size() < series.capacity()) series.resize(std::min(series.capacity(), series.size() + count));
}

void store(Recording& recording, std::size_t at, const DriverCommand& command, const VehicleOutputs& outputs) {
  recording.time[at] = outputs.time;
  recording.target_speed[at] = command.target_speed;
  recording.accelerator_pedal[at] = command.accelerator_pedal;
  recording.master_cylinder_pressure[at] = command.master_cylinder_pressure;
  recording.crosswind_speed[at] = command.crosswind_speed;
  recording.path_lateral_offset[at] = command.path_lateral_offset;
  recording.road_distance[at] = command.road_distance;
  recording.phase[at] = command.phase;
  recording.speed[at] = outputs.vehicle_speed;
  recording.lateral_velocity[at] = outputs.lateral_velocity;
  recording.yaw_rate[at] = outputs.yaw_rate;
  recording.longitudinal_acceleration[at] = outputs.longitudinal_acceleration;
  recording.lateral_acceleration[at] = outputs.lateral_acceleration;
  recording.sideslip_angle[at] = outputs.sideslip_angle;
  recording.roll_angle[at] = outputs.roll_angle;
  recording.pitch_angle[at] = outputs.pitch_angle;
  recording.pitch_rate[at] = outputs.pitch_rate;
  recording.position_x[at] = outputs.position_x;
  recording.position_y[at] = outputs.position_y;
  recording.heading[at] = outputs.heading;
  recording.steering_wheel_angle[at] = outputs.steering_wheel_angle;
  recording.road_wheel_angle[at] =
      0.5 * (outputs.road_wheel_angle[wheel::front_left] + outputs.road_wheel_angle[wheel::front_right]);
  recording.column_torque[at] = outputs.column_torque;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    recording.slip_ratio[i][at] = outputs.slip_ratio[i];
    recording.vertical_force[i][at] = outputs.tire_vertical_force[i];
    recording.longitudinal_force[i][at] = outputs.tire_longitudinal_force[i];
    recording.friction_coefficient[i][at] = command.road.friction_coefficient[i];
  }
}

}  // namespace

const PhaseSpan* Recording::find_phase(const std::string& name) const {
  for (const PhaseSpan& span : phases) {
    if (span.name == name) return &span;
  }
  return nullptr;
}

void RunRecorder::begin(const Manoeuvre& manoeuvre, double dt, std::size_t max_recorded_samples) {
  manoeuvre_ = &manoeuvre;
  const auto longest = static_cast<std::size_t>(std::ceil(manoeuvre.longest_duration() / dt)) + 2;
  const std::size_t limit = std::max<std::size_t>(max_recorded_samples, 1000);
  every_ = static_cast<long long>((longest + limit - 1) / limit);
  recording_.phases.clear();
  recording_.step_size = dt * static_cast<double>(every_);
  samples_ = 0;
  until_next_ = 0;
  resize(recording_, longest / static_cast<std::size_t>(every_) + 2);
  recording_.unkept_minimum = Recording{}.unkept_minimum;
  recording_.unkept_maximum = Recording{}.unkept_maximum;
  if (every_ > 1) resize(unkept_, 1);
  // Every phase's span exists from the start (names copied now, not on the step path); each is
  // filled in when the run enters and leaves the phase.
  for (const Phase& phase : manoeuvre.phases) recording_.phases.push_back({phase.name, 0, 0, 0.0, 0.0});
  phase_ = -1;
}

void RunRecorder::presize(std::size_t count) {
  for (auto* series : all_series(recording_)) grow_within_capacity(*series, count);
  for (std::size_t i = 0; i < wheel::count; ++i) {
    grow_within_capacity(recording_.slip_ratio[i], count);
    grow_within_capacity(recording_.vertical_force[i], count);
    grow_within_capacity(recording_.longitudinal_force[i], count);
    grow_within_capacity(recording_.friction_coefficient[i], count);
  }
  grow_within_capacity(recording_.phase, count);
}

void RunRecorder::enter_phases_up_to(int phase, double time) {
  while (phase_ < phase) {
    if (phase_ >= 0) close_phase(time);
    PhaseSpan& span = recording_.phases[static_cast<std::size_t>(++phase_)];
    span.first = span.last = samples_;
    span.start_time = span.end_time = time;
  }
}

void RunRecorder::close_phase(double time) {
  PhaseSpan& span = recording_.phases[static_cast<std::size_t>(phase_)];
  span.last = samples_;
  span.end_time = time;
}

void RunRecorder::sample(const DriverCommand& command, const VehicleOutputs& outputs) {
  enter_phases_up_to(command.phase, outputs.time);
  if (until_next_ == 0) {
    append(command, outputs);
    until_next_ = every_;
  } else {
    keep_extremes(command, outputs);
  }
  --until_next_;
}

void RunRecorder::keep_extremes(const DriverCommand& command, const VehicleOutputs& outputs) {
  store(unkept_, 0, command, outputs);
  const auto series = peak_series(unkept_);
  for (std::size_t i = 0; i < peak_series_count; ++i) {
    const double value = (*series[i])[0];
    recording_.unkept_minimum[i] = std::min(recording_.unkept_minimum[i], value);
    recording_.unkept_maximum[i] = std::max(recording_.unkept_maximum[i], value);
  }
}

void RunRecorder::append(const DriverCommand& command, const VehicleOutputs& outputs) {
  // A run longer than its manoeuvre's longest duration (it cannot be, but its end conditions are
  // floating point): more room, once.
  if (samples_ == recording_.time.size()) resize(recording_, 2 * samples_ + 2);
  store(recording_, samples_++, command, outputs);
}

void RunRecorder::finish(const DriverCommand& command, const VehicleOutputs& outputs) {
  // Every phase gets its span, those the manoeuvre ended before too (offline: one per phase).
  enter_phases_up_to(static_cast<int>(manoeuvre_->phases.size()) - 1, outputs.time);
  if (phase_ >= 0) close_phase(outputs.time);
  append(command, outputs);
  resize(recording_, samples_);
}

std::array<const std::vector<double>*, peak_series_count> peak_series(const Recording& recording) {
  std::array<const std::vector<double>*, peak_series_count> series{};
  series[peak_lateral_acceleration] = &recording.lateral_acceleration;
  series[peak_longitudinal_acceleration] = &recording.longitudinal_acceleration;
  series[peak_yaw_rate] = &recording.yaw_rate;
  series[peak_roll_angle] = &recording.roll_angle;
  series[peak_pitch_rate] = &recording.pitch_rate;
  series[peak_sideslip_angle] = &recording.sideslip_angle;
  series[peak_steering_wheel_angle] = &recording.steering_wheel_angle;
  series[peak_speed] = &recording.speed;
  for (std::size_t i = 0; i < wheel::count; ++i) {
    series[peak_vertical_force + i] = &recording.vertical_force[i];
    series[peak_slip_ratio + i] = &recording.slip_ratio[i];
  }
  return series;
}

Recording run_manoeuvre(const Manoeuvre& manoeuvre, const VehicleParameters& parameters, const RunSettings& settings,
                        RunObserver* observer) {
  Vehicle vehicle{parameters, settings.step_size, settings.model};
  vehicle.reset(manoeuvre.initial_speed);
  const double dt = vehicle.step_size();
  RunRecorder recorder;
  recorder.begin(manoeuvre, dt, settings.max_recorded_samples);

  ManoeuvreDriver driver(manoeuvre, parameters, settings.speed_controller, settings.road, dt);
  driver.reset(vehicle.outputs());
  VehicleInputs inputs;
  inputs.road = manoeuvre.road;
  long long index = 0;
  while (driver.next_step(vehicle.outputs())) {
    const VehicleOutputs& outputs = vehicle.outputs();
    const DriverCommand& command = driver.command(outputs, inputs);
    recorder.sample(command, outputs);
    if (observer) observer->sample(index, command, outputs, false);
    ++index;
    vehicle.step(inputs);
    driver.stepped(vehicle.outputs());
  }
  const VehicleOutputs& final_outputs = vehicle.outputs();
  const DriverCommand& command = driver.final_command();
  recorder.finish(command, final_outputs);
  if (observer) observer->sample(index, command, final_outputs, true);
  return recorder.take();
}

}  // namespace hilemu::emulator::manoeuvres
