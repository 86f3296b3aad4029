// The interpolation rule of the `inputs` manoeuvre (inputs_run.hpp): a sampled analogue signal is
// linear between its samples, a gear or a flag changes at a sample and never half-way.

#include "emulator/manoeuvres/inputs_run.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hilemu::emulator::manoeuvres
