#pragma once
// Model inputs as a CSV time series (`hilemu scenario inputs --file drive.csv`, docs/manoeuvres.md):
// a header of `name[unit]` columns, `time[...]` first, the others named as a mapping file names the
// model's inputs (hil/model_inputs.hpp: steering_wheel_angle, accelerator_pedal, direction,
// esc.brake_pressure_front_left, road.friction_coefficient_rear_right, ...), each in any unit of its
// dimension (deg for rad, bar for Pa, % for -; hil/unit_conversion.hpp). One row per sample; a column
// left out keeps its default for the whole drive. Lines starting with '#' and blank lines are skipped.
// Every problem is refused as `file:line:column: error: ...`, an unknown column or unit with the
// closest names. Zero is a value like any other (a pedal at rest, no pressure).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "common/error.hpp"
#include "emulator/manoeuvres/inputs_run.hpp"
#include "emulator/vehicle_inputs.hpp"

namespace hilemu::hil {

// A CSV that cannot be read as inputs: exit status 2, the message starts with `file:line:column:`.
class InputCsvError : public Error {
 public:
  using Error::Error;
};

// The longest drive a CSV may describe by default (s): a replay's span limit
// (replay_input.hpp's default_max_replay_seconds), moved by --max-duration as there.
inline constexpr double default_max_input_seconds = 3600.0;

// The rows of a CSV as an inputs run's source, read as the run takes them, so that memory does not
// grow with the rows (a drive of hours at 1 kHz is millions). The constructor reads the whole file
// once and checks every row, so that each problem is refused before a run begins; next() then reads
// the rows again one by one, each starting from `defaults` (the columns it has replace their fields).
// The series ends at the last row's time, at most `max_time` s (a time in ms under a [s] header would
// otherwise run for days). The file must be a regular file (a FIFO or a device cannot be read twice,
// /dev/zero never ends) with lines of at most 64 KiB. One that changes between the two passes is
// refused before a changed row reaches the run: the second pass reads a block of rows_per_block rows
// ahead and compares the hash of their text with the first pass's (8 bytes a block are kept).
class InputCsvSource final : public emulator::manoeuvres::InputSource {
 public:
  InputCsvSource(const std::filesystem::path& file, const emulator::VehicleInputs& defaults,
                 double max_time = default_max_input_seconds);
  ~InputCsvSource() override;
  bool next(double& time, emulator::VehicleInputs& inputs) override;
  double end_time() const override { return end_time_; }
  std::size_t samples() const override { return samples_; }
  // What the first pass noticed that the model will ignore: a column that is not 0 in rows where
  // what it needs is off (ESC pressures while esc.active is 0, a torque in wheel_angle mode, ...).
  // Measured drives have such rows (an ESC that requests with its flag clear), so it is said, not
  // refused. `file:line: warning: ...`, one per column.
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }

  static constexpr std::size_t rows_per_block = 256;

 private:
  struct Pass;
  struct Sample {
    double time = 0.0;
    emulator::VehicleInputs inputs;
  };
  bool read_block();  // the next block of the second pass, checked; false at the end of the file

  emulator::VehicleInputs defaults_;  // what each row starts from (the passes refer to it)
  std::unique_ptr<Pass> pass_;
  double end_time_ = 0.0;
  std::size_t samples_ = 0;
  std::size_t given_ = 0;                    // rows handed to the run
  std::vector<std::uint64_t> block_hashes_;  // the first pass's, a block of rows_per_block rows each
  std::vector<std::string> warnings_;
  std::vector<Sample> block_;    // the second pass's block being handed out
  std::size_t block_next_ = 0;   // into block_
  std::size_t blocks_read_ = 0;  // by the second pass
};

// The whole CSV as a series in memory (tests, small files).
emulator::manoeuvres::InputSeries read_input_csv(const std::filesystem::path& file,
                                                 const emulator::VehicleInputs& defaults,
                                                 double max_time = default_max_input_seconds);

// Writes the samples of `source` in the format InputCsvSource reads: every model input in its SI unit,
// numbers with 17 significant digits (read back bit-for-bit), choices by name, and a last row at
// end_time when it is after the last sample; a block at a time. Throws Error when the file cannot be
// written.
void write_input_csv(const std::filesystem::path& file, emulator::manoeuvres::InputSource& source);
void write_input_csv(const std::filesystem::path& file, const emulator::manoeuvres::InputSeries& series);

}  // namespace hilemu::hil
