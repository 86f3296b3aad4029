#pragma once
// Model inputs as a CSV time series (`hilemu scenario inputs --file drive.csv`, docs/manoeuvres.md):
// a header of `name[unit]` columns, `time[...]` first, the others named as a mapping file names the
// model's inputs (hil/model_inputs.hpp: steering_wheel_angle, accelerator_pedal, direction,
// esc.brake_pressure_front_left, road.friction_coefficient_rear_right, ...), each in any unit of its
// dimension (deg for rad, bar for Pa, % for -; hil/unit_conversion.hpp). One row per sample; a column
// left out keeps its default for the whole drive. Lines starting with '#' and blank lines are skipped.
// Every problem is refused as `file:line:column: error: ...`, an unknown column or unit with the
// closest names. Zero is a value like any other (a pedal at rest, no pressure).

#include <filesystem>

#include "common/error.hpp"
#include "emulator/manoeuvres/inputs_run.hpp"
#include "emulator/vehicle_inputs.hpp"

namespace hilemu::hil {

// A CSV that cannot be read as inputs: exit status 2, the message starts with `file:line:column:`.
class InputCsvError : public Error {
 public:
  using Error::Error;
};

// The rows of `file` as a series, each row's inputs starting from `defaults` (the columns it has
// replace their fields); the series ends at the last row's time.
emulator::manoeuvres::InputSeries read_input_csv(const std::filesystem::path& file,
                                                 const emulator::VehicleInputs& defaults);

// Writes `series` in the format read_input_csv reads: every model input in its SI unit, numbers
// with 17 significant digits (read back bit-for-bit), choices by name, and a last row at end_time
// when it is after the last sample. Throws Error when the file cannot be written.
void write_input_csv(const std::filesystem::path& file, const emulator::manoeuvres::InputSeries& series);

}  // namespace hilemu::hil
