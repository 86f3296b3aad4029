// The interpolation rule of the `inputs` manoeuvre (inputs_run.hpp): a sampled analogue signal is
// linear between its samples, a gear or a flag changes at a sample and never half-way.

#include "emulator/manoeuvres/inputs_run.hpp"

#include <algorithm>
#include <cstring>
#include <numbers>

#include <gtest/gtest.h>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::emulator::manoeuvres {
namespace {

InputSeries two_samples() {
  InputSeries series;
  VehicleInputs first, second;
  first.accelerator_pedal = 0.2;
  first.direction = DirectionRequest::neutral;
  first.road.friction_coefficient = {1.0, 1.0, 0.4, 0.4};
  second.accelerator_pedal = 0.6;
  second.direction = DirectionRequest::drive;
  second.esc.active = true;
  second.esc.brake_pressure[wheel::front_left] = 4e6;
  second.road.friction_coefficient = {0.2, 0.2, 0.2, 0.2};
  series.time = {1.0, 2.0};
  series.inputs = {first, second};
  series.end_time = 3.0;
  return series;
}

TEST(InputsRun, ContinuousSignalsAreLinearBetweenSamplesAndDiscreteOnesHoldThePreviousSample) {
  const InputSeries series = two_samples();
  SeriesInputSource source{series};
  InputCursor cursor{source};
  const VehicleInputs before = cursor.at(0.5);  // before the first sample: the first holds
  EXPECT_EQ(before.accelerator_pedal, 0.2);
  const VehicleInputs middle = cursor.at(1.25);
  EXPECT_DOUBLE_EQ(middle.accelerator_pedal, 0.3);
  EXPECT_DOUBLE_EQ(middle.esc.brake_pressure[wheel::front_left], 1e6);
  EXPECT_DOUBLE_EQ(middle.road.friction_coefficient[wheel::rear_left], 0.35);
  EXPECT_EQ(middle.direction, DirectionRequest::neutral) << "no gear half-way: the previous sample's";
  EXPECT_FALSE(middle.esc.active) << "a flag changes at its sample";
  const VehicleInputs at_second = cursor.at(2.0);
  EXPECT_EQ(at_second.direction, DirectionRequest::drive);
  EXPECT_TRUE(at_second.esc.active);
  EXPECT_EQ(cursor.at(2.7).accelerator_pedal, 0.6) << "after the last sample: the last holds";
}

// A step time a rounding residue away from a sample takes the sample's values exactly, so that a
// series sampled at every model step drives the model with its values bit-for-bit.
TEST(InputsRun, AStepTimeWithinANanosecondOfASampleTakesItExactly) {
  InputSeries series = two_samples();
  series.time = {0.0, 0.1};
  SeriesInputSource source{series};
  InputCursor cursor{source};
  EXPECT_EQ(cursor.at(0.1 - 1e-12).accelerator_pedal, 0.6);
  EXPECT_EQ(cursor.at(0.1 - 1e-12).direction, DirectionRequest::drive);
}

TEST(InputsRun, ASeriesWhoseTimesDoNotIncreaseIsRefused) {
  InputSeries series = two_samples();
  series.time = {1.0, 1.0};
  EXPECT_THROW(check_input_series(series), ScenarioError);
  series.time = {-1.0, 1.0};
  EXPECT_THROW(check_input_series(series), ScenarioError);
  EXPECT_THROW(check_input_series(InputSeries{}), ScenarioError);
}

// A run longer than the recorder's limit keeps every n-th step, but its peaks are the run's: a
// steering spike and the yaw, slip and load transients it causes fall mostly between kept samples
// (10 s at 1 ms, a limit of 1000 samples: every 11th step kept, the spike at step 5). Every standard
// peak equals the full-rate run's, bit for bit; without the extremes of the steps left out the spike
// itself (20 deg) would not be in the peaks at all.
TEST(InputsRun, ARecordingDecimatedForItsLengthKeepsThePeaksOfEveryStep) {
  InputSeries series;
  for (int step = 0; step <= 10000; ++step) {
    VehicleInputs inputs;
    inputs.accelerator_pedal = 0.3;
    inputs.steering_wheel_angle = step == 5 ? 20.0 * std::numbers::pi / 180.0 : 0.0;
    series.time.push_back(step * 0.001);
    series.inputs.push_back(inputs);
  }
  series.end_time = 10.0;
  const VehicleParameters parameters = load_preset("semar_t");
  RunSettings full;
  RunSettings decimated;
  decimated.max_recorded_samples = 1000;
  const ScenarioResult whole = run_inputs(series, 15.0, parameters, full);
  const ScenarioResult kept = run_inputs(series, 15.0, parameters, decimated);
  ASSERT_EQ(whole.recording.size(), 10001U);
  ASSERT_LT(kept.recording.size(), 1001U);
  ASSERT_EQ(whole.summary.peaks.size(), kept.summary.peaks.size());
  for (std::size_t i = 0; i < whole.summary.peaks.size(); ++i) {
    const double a = whole.summary.peaks[i].value, b = kept.summary.peaks[i].value;
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << whole.summary.peaks[i].name << ": " << a << " vs " << b;
  }
  const auto steering = std::find_if(kept.summary.peaks.begin(), kept.summary.peaks.end(),
                                     [](const Metric& peak) { return peak.name == "steering_wheel_angle_max"; });
  ASSERT_NE(steering, kept.summary.peaks.end());
  EXPECT_DOUBLE_EQ(steering->value, 20.0);
}

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
