#pragma once
// The `inputs` manoeuvre: a vehicle driven by a time series of model inputs (a measured drive, from a
// CSV or a CAN log decoded elsewhere) instead of the built-in drivers. No CAN here: whoever reads the
// file hands over VehicleInputs with their times (docs/manoeuvres.md, "inputs").
//
// Interpolation between two samples at t0 <= t < t1 (the rule of the CSV format):
//   continuous signals (steering angle and torque, pedal, pressures, assist torque, friction, grade,
//   bank, wind) are linear in t: a sampled analogue signal between its samples;
//   discrete ones (gear selector, steering mode, esc.active, eps.active) keep the value of t0 (the
//   previous sample): a gear or a flag changes at a sample, never half-way.
// A step time within 1 ns of a sample takes that sample exactly (no rounding residue of the linear
// weight), so a series sampled at every model step drives the model with exactly its values. Before
// the first sample the first one holds, after the last the last one.

#include <cstddef>
#include <vector>

#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/vehicle_inputs.hpp"

namespace hilemu::emulator::manoeuvres {

struct InputSeries {
  std::vector<double> time;           // s, strictly increasing, from >= 0
  std::vector<VehicleInputs> inputs;  // one per time
  double end_time = 0.0;              // s, the run lasts until then (>= the last time)
};

// Tells an impossible series (empty, times not increasing): a ScenarioError.
void check_input_series(const InputSeries& series);

// Where an inputs run takes its samples from, one at a time in time order: a series in memory (a CAN
// log's, decoded) or a file read as the run goes (hil/replay/input_csv.hpp), so that a drive of
// hours takes no more memory than one of seconds.
class InputSource {
 public:
  virtual ~InputSource() = default;
  // The next sample, times strictly increasing from >= 0; false after the last. Throws for a sample
  // that cannot be read.
  virtual bool next(double& time, VehicleInputs& inputs) = 0;
  // Known before the first sample: the run lasts until end_time (s, >= the last sample's time), and
  // next() gives `samples` samples (at least one).
  virtual double end_time() const = 0;
  virtual std::size_t samples() const = 0;
};

// A series as a source; checks it first (check_input_series). The series must outlive the source.
class SeriesInputSource final : public InputSource {
 public:
  explicit SeriesInputSource(const InputSeries& series);
  bool next(double& time, VehicleInputs& inputs) override;
  double end_time() const override { return series_.end_time; }
  std::size_t samples() const override { return series_.time.size(); }

 private:
  const InputSeries& series_;
  std::size_t next_ = 0;
};

// Every sample of a source in memory (tests, small inputs; a run takes the source itself).
InputSeries read_input_series(InputSource& source);

// Looks inputs up by time, for step times that only grow: it holds the sample at or before the
// current time and the one after it, and takes the next from the source when the time passes it.
class InputCursor {
 public:
  // Takes the first sample (ScenarioError when there is none).
  explicit InputCursor(InputSource& source);
  VehicleInputs at(double time);

 private:
  void advance();  // the upcoming sample becomes the previous one

  InputSource& source_;
  bool has_previous_ = false;
  double previous_time_ = 0.0;
  VehicleInputs previous_;
  bool has_upcoming_ = false;
  double upcoming_time_ = 0.0;
  VehicleInputs upcoming_;
};

// The inputs run's driver command as the recording and the CSV writer show it: the input's steering
// angle, pedal and pressure, the road, no target speed.
DriverCommand command_of(const VehicleInputs& inputs);

// Runs the model from rest at `initial_speed` (m/s) through the source's samples to its end_time, one
// step every settings.step_size, the inputs of step k looked up at k * step. A road (settings.road)
// replaces the inputs' road conditions (friction, grade, bank) by the road under the wheels. The
// summary holds the standard peaks. Throws ScenarioError for a bad series, and what the source throws.
ScenarioResult run_inputs(InputSource& source, double initial_speed, const VehicleParameters& parameters,
                          const RunSettings& settings, RunObserver* observer = nullptr);
ScenarioResult run_inputs(const InputSeries& series, double initial_speed, const VehicleParameters& parameters,
                          const RunSettings& settings, RunObserver* observer = nullptr);

}  // namespace hilemu::emulator::manoeuvres
