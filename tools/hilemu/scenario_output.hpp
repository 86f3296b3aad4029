#pragma once
// Files written by `hilemu scenario`: the CSV time series (one row per recorded sample: time, the
// driver's commands, every VehicleOutputs signal from output_signals(), the road under the wheels,
// units in the header) and the summary JSON. Both are byte-identical for identical runs: fixed
// number formatting (fmt "%.9g", no locale), keys in a fixed order.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/scenarios.hpp"

namespace hilemu::hil {

class CsvRunWriter final : public emulator::manoeuvres::RunObserver {
 public:
  // Writes every `every`-th sample and the last one; of the output signals only `signals` (names of
  // emulator::output_signals(), in its order) when not empty. Throws std::runtime_error if the file
  // cannot be opened or written.
  CsvRunWriter(const std::filesystem::path& file, long long every, const std::vector<std::string>& signals = {});
  ~CsvRunWriter() override;
  CsvRunWriter(const CsvRunWriter&) = delete;
  CsvRunWriter& operator=(const CsvRunWriter&) = delete;

  void sample(long long index, const emulator::manoeuvres::DriverCommand& command,
              const emulator::VehicleOutputs& outputs, bool last) override;
  // Flushes and closes; throws on a write error. Called by the destructor too (which then only logs).
  void close();
  long long rows() const { return rows_; }

 private:
  void flush();
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  long long every_;
  long long rows_ = 0;
  std::string buffer_;
  std::vector<const emulator::OutputSignal*> signals_;  // the output columns, in order
};

// The road file of a run (--road), as the summary records it: its name and content hash.
struct RoadDescription {
  bool given = false;
  std::string file_name;  // the file's name, without its directory
  std::string sha256;
  std::string description;
  std::size_t segments = 0;
  std::size_t patches = 0;
};

// The runs of a series scenario (fmvss126), one CSV each: DIRECTORY/NAME.csv, every `every`-th sample.
class CsvSeriesWriter final : public emulator::manoeuvres::SeriesObserver {
 public:
  // `signals`: the output columns of every run's CSV, as CsvRunWriter's ("" = every signal).
  CsvSeriesWriter(std::filesystem::path directory, long long every, std::vector<std::string> signals)
      : directory_(std::move(directory)), every_(every), signals_(std::move(signals)) {}
  emulator::manoeuvres::RunObserver* begin_run(const std::string& name) override;
  void end_run() override;
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::filesystem::path directory_;
  long long every_;
  std::vector<std::string> signals_;
  std::unique_ptr<CsvRunWriter> writer_;
  std::vector<std::string> files_;
};

// A summary table as CSV: the label column ("run") first when the table has labels, the columns, the
// remark column last when it has remarks (quoted). Throws std::runtime_error on failure.
void write_table_csv(const std::filesystem::path& file, const emulator::manoeuvres::SummaryTable& table);

// Everything the JSON summary records about the run (deterministic: no wall-clock time, no absolute
// paths).
struct RunDescription {
  const emulator::manoeuvres::ScenarioDefinition* definition = nullptr;
  const emulator::VehicleParameters* parameters = nullptr;
  const emulator::manoeuvres::RunSettings* settings = nullptr;
  std::string driver_name;             // "seed001" / "seed002"
  std::string csv_name;                // as given on the command line
  std::vector<std::string> csv_files;  // a series: one CSV per run (csv_name unused)
  long long csv_every = 1;
  RoadDescription road;
};

nlohmann::ordered_json summary_json(const RunDescription& description,
                                    const emulator::manoeuvres::ScenarioResult& result);

// Writes `json` with two-space indentation and a final newline. Throws std::runtime_error on failure.
void write_json(const std::filesystem::path& file, const nlohmann::ordered_json& json);

}  // namespace hilemu::hil
