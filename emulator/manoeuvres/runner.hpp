#pragma once
// Runs a manoeuvre on a vehicle model in simulated time (no clock, no CAN): the drivers read the
// model's outputs at the start of each step, the model steps with their commands held. Everything the
// metrics need is kept at full rate in a Recording; a RunObserver sees every sample (the CSV writer).

#include <array>
#include <memory>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "emulator/manoeuvres/manoeuvre.hpp"
#include "emulator/manoeuvres/speed_controller.hpp"
#include "emulator/vehicle.hpp"

namespace hilemu::emulator::manoeuvres {

struct RunSettings {
  double step_size = default_step_size;  // s
  std::optional<ModelKind> model;        // overrides the preset's model
  SpeedControllerSettings speed_controller;
  // The Recording keeps at most this many samples (every k-th step for long runs), bounding memory
  // at about 30 MB per 100 000 samples; the observer still sees every step.
  std::size_t max_recorded_samples = 400000;
  // A road (hilemu scenario --road FILE) that replaces the manoeuvre's own road for the whole run.
  std::shared_ptr<const Road> road;
};

// What the drivers command for the step starting at a sample (NaN where not applicable).
struct DriverCommand {
  double target_speed = std::numeric_limits<double>::quiet_NaN();         // m/s, closed loop only
  double steering_wheel_angle = 0.0;                                      // rad
  double accelerator_pedal = 0.0;                                         // 0..1
  double master_cylinder_pressure = 0.0;                                  // Pa
  double crosswind_speed = std::numeric_limits<double>::quiet_NaN();      // m/s, earth-frame wind along Y
  double path_lateral_offset = std::numeric_limits<double>::quiet_NaN();  // m, path following only
  double road_distance = 0.0;  // m travelled by the CG along its path (0 without a road layout)
  RoadConditions road;         // what the model gets for the step: friction per wheel, grade, bank
  int phase = 0;               // index into Manoeuvre::phases
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Sample `index` (0 = the state after reset); the last call has `last` set.
  virtual void sample(long long index, const DriverCommand& command, const VehicleOutputs& outputs, bool last) = 0;
};

// A scenario of several runs (a series, e.g. FMVSS 126) announces each run by name; the observer
// returned sees that run's samples (nullptr: not observed), end_run() follows its last sample.
class SeriesObserver {
 public:
  virtual ~SeriesObserver() = default;
  virtual RunObserver* begin_run(const std::string& name) = 0;
  virtual void end_run() = 0;
};

struct PhaseSpan {
  std::string name;
  std::size_t first = 0;  // sample index of the phase's first step
  std::size_t last = 0;   // sample index after its last step
  double start_time = 0.0;
  double end_time = 0.0;
};

// The series the standard peaks (scenarios.hpp) are taken from, in this order (peak_series below).
enum PeakSeries : std::size_t {
  peak_lateral_acceleration,
  peak_longitudinal_acceleration,
  peak_yaw_rate,
  peak_roll_angle,
  peak_pitch_rate,
  peak_sideslip_angle,
  peak_steering_wheel_angle,
  peak_speed,
  peak_vertical_force,                        // 4 wheels from here, ISO order
  peak_slip_ratio = peak_vertical_force + 4,  // 4 wheels
  peak_series_count = peak_slip_ratio + 4
};

// Full-rate history of the signals the metrics use (SI units, ISO 8855 signs). A run longer than the
// recorder's limit (RunSettings::max_recorded_samples) keeps every n-th step; the extremes of the
// peak series over the steps it left out are kept beside, so that its peaks are the run's.
struct Recording {
  double step_size = 0.0;  // s between samples (a multiple of the model step for long runs)
  std::vector<double> time;
  // commands
  std::vector<double> target_speed, accelerator_pedal, master_cylinder_pressure, crosswind_speed, path_lateral_offset;
  std::vector<double> road_distance;
  std::vector<int> phase;
  // vehicle
  std::vector<double> speed, lateral_velocity, yaw_rate, longitudinal_acceleration, lateral_acceleration;
  std::vector<double> sideslip_angle, roll_angle, pitch_angle, pitch_rate, position_x, position_y, heading;
  std::vector<double> steering_wheel_angle, road_wheel_angle, column_torque;
  std::array<std::vector<double>, 4> slip_ratio, vertical_force, longitudinal_force, friction_coefficient;
  std::vector<PhaseSpan> phases;
  // Over the steps not kept: each peak series' least and greatest value (+inf and -inf: none).
  std::array<double, peak_series_count> unkept_minimum = filled(std::numeric_limits<double>::infinity());
  std::array<double, peak_series_count> unkept_maximum = filled(-std::numeric_limits<double>::infinity());

  std::size_t size() const { return time.size(); }
  const PhaseSpan* find_phase(const std::string& name) const;

 private:
  static constexpr std::array<double, peak_series_count> filled(double value) {
    std::array<double, peak_series_count> values{};
    values.fill(value);
    return values;
  }
};

// The series of `recording` by PeakSeries index.
std::array<const std::vector<double>*, peak_series_count> peak_series(const Recording& recording);

// Builds the Recording of one run sample by sample, for whoever steps the model: run_manoeuvre here,
// and the live session (hil/session.hpp) that drives a scenario tick by tick. One home so that the
// metrics of a live run are computed from exactly what an offline run would keep.
//   recorder.begin(manoeuvre, dt, limit);           // before the first step (sizes the buffers: no allocation after)
//   recorder.sample(command, outputs);              // each step, with the outputs at its start
//   recorder.finish(final_command, final_outputs);  // the state after the last step
// Phases are told by the commands' phase index; a phase the driver passed without a step gets an
// empty span, as offline.
class RunRecorder {
 public:
  void begin(const Manoeuvre& manoeuvre, double dt, std::size_t max_recorded_samples);
  void sample(const DriverCommand& command, const VehicleOutputs& outputs);
  void finish(const DriverCommand& command, const VehicleOutputs& outputs);
  // The run as recorded; begin() clears it, keeping its buffers.
  const Recording& recording() const noexcept { return recording_; }
  Recording take() { return std::move(recording_); }
  // Trades the run as recorded for `other`'s buffers (which begin() then reuses): the finished run
  // can be analysed elsewhere while the next one records, without an allocation once both are grown.
  void swap_recording(Recording& other) noexcept { std::swap(recording_, other); }
  // Between runs (the buffers idle): grows every buffer by at most `count` entries towards the capacity
  // it already has, without allocating, so that the next begin() finds them sized and the first tick
  // of the next run does not zero-fill megabytes (what the entries hold is overwritten as it records).
  void presize(std::size_t count);

 private:
  void enter_phases_up_to(int phase, double time);
  void close_phase(double time);
  void append(const DriverCommand& command, const VehicleOutputs& outputs);
  void keep_extremes(const DriverCommand& command, const VehicleOutputs& outputs);  // of a step not kept
  const Manoeuvre* manoeuvre_ = nullptr;
  Recording recording_;  // its series are sized ahead during a run; samples_ of them are recorded
  Recording unkept_;     // one sample: a step not kept, stored as a kept one is, for its extremes
  std::size_t samples_ = 0;
  long long every_ = 1;
  long long until_next_ = 0;  // steps until the next recorded one
  int phase_ = -1;            // whose span is open
};

// Runs `manoeuvre` to its end. Throws std::invalid_argument for a bad step size (see Vehicle).
Recording run_manoeuvre(const Manoeuvre& manoeuvre, const VehicleParameters& parameters, const RunSettings& settings,
                        RunObserver* observer = nullptr);

}  // namespace hilemu::emulator::manoeuvres
