#include "tools/hilemu/scenario_output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include <fmt/compile.h>
#include <fmt/format.h>

#include "emulator/tires/tire_registry.hpp"

namespace hilemu::hil {

namespace {
constexpr std::size_t flush_size = 1 << 20;

void append_number(std::string& buffer, double value) {
  fmt::format_to(std::back_inserter(buffer), FMT_COMPILE("{:.9g}"), value);
}

// Six significant digits, as a JSON number (null when not finite): readable and still deterministic.
nlohmann::ordered_json rounded(double value) {
  if (!std::isfinite(value)) return nullptr;
  const std::string text = fmt::format("{:.6g}", value);
  double parsed = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), parsed);
  return parsed;
}

const char* model_name(emulator::ModelKind kind) {
  return kind == emulator::ModelKind::bicycle ? "bicycle" : "two_track";
}

std::string_view tire_name(emulator::TireModelKind kind) { return emulator::tire_model_name(kind); }

nlohmann::ordered_json metric_list(const std::vector<emulator::manoeuvres::Metric>& metrics) {
  nlohmann::ordered_json json = nlohmann::ordered_json::object();
  for (const auto& metric : metrics) {
    nlohmann::ordered_json entry;
    entry["value"] = rounded(metric.value);
    entry["unit"] = metric.unit;
    if (!metric.description.empty()) entry["description"] = metric.description;
    json[metric.name] = std::move(entry);
  }
  return json;
}
}  // namespace

CsvRunWriter::CsvRunWriter(const std::filesystem::path& file, long long every, const std::vector<std::string>& signals)
    : path_(file), every_(every) {
  if (every_ < 1) throw std::invalid_argument("--every must be at least 1");
  for (const emulator::OutputSignal& signal : emulator::output_signals()) {
    if (signal.name == "time") continue;  // the first column
    if (signals.empty() || std::find(signals.begin(), signals.end(), signal.name) != signals.end()) {
      signals_.push_back(&signal);
    }
  }
  file_ = std::fopen(file.c_str(), "wb");
  if (!file_) throw std::runtime_error(file.string() + ": error: cannot open for writing: " + std::strerror(errno));
  buffer_.reserve(flush_size + 65536);
  buffer_ +=
      "time[s],target_speed[m/s],input_steering_wheel_angle[rad],input_accelerator_pedal[-],"
      "input_master_cylinder_pressure[Pa],crosswind_speed[m/s],path_lateral_offset[m],phase[-]";
  for (const emulator::OutputSignal* signal : signals_) {
    buffer_ += ',';
    buffer_ += signal->name;
    buffer_ += '[';
    buffer_ += signal->unit;
    buffer_ += ']';
  }
  // The road under the wheels (docs/road.md): last, so the columns before keep their places.
  buffer_ += ",road_distance[m]";
  for (std::string_view name : emulator::wheel::names) {
    buffer_ += ",road_friction_";
    buffer_ += name;
    buffer_ += "[-]";
  }
  buffer_ += ",road_grade[rad],road_bank[rad]\n";
}

CsvRunWriter::~CsvRunWriter() {
  if (!file_) return;
  try {
    close();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
  }
}

void CsvRunWriter::sample(long long index, const emulator::manoeuvres::DriverCommand& command,
                          const emulator::VehicleOutputs& outputs, bool last) {
  if (index % every_ != 0 && !last) return;
  append_number(buffer_, outputs.time);
  for (double value :
       {command.target_speed, command.steering_wheel_angle, command.accelerator_pedal, command.master_cylinder_pressure,
        command.crosswind_speed, command.path_lateral_offset, static_cast<double>(command.phase)}) {
    buffer_ += ',';
    append_number(buffer_, value);
  }
  for (const emulator::OutputSignal* signal : signals_) {
    buffer_ += ',';
    append_number(buffer_, signal->value(outputs));
  }
  for (double value : {command.road_distance, command.road.friction_coefficient[0],
                       command.road.friction_coefficient[1], command.road.friction_coefficient[2],
                       command.road.friction_coefficient[3], command.road.grade, command.road.bank}) {
    buffer_ += ',';
    append_number(buffer_, value);
  }
  buffer_ += '\n';
  ++rows_;
  if (buffer_.size() >= flush_size) flush();
}

void CsvRunWriter::flush() {
  if (!file_ || buffer_.empty()) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw std::runtime_error(path_.string() + ": error: write failed: " + std::strerror(errno));
  }
  buffer_.clear();
}

void CsvRunWriter::close() {
  if (!file_) return;
  flush();
  std::FILE* file = file_;
  file_ = nullptr;
  if (std::fclose(file) != 0)
    throw std::runtime_error(path_.string() + ": error: write failed: " + std::strerror(errno));
}

emulator::manoeuvres::RunObserver* CsvSeriesWriter::begin_run(const std::string& name) {
  const std::string file = name + ".csv";
  writer_ = std::make_unique<CsvRunWriter>(directory_ / file, every_, signals_);
  files_.push_back(file);
  return writer_.get();
}

void CsvSeriesWriter::end_run() {
  if (writer_) writer_->close();
  writer_.reset();
}

void write_table_csv(const std::filesystem::path& file, const emulator::manoeuvres::SummaryTable& table) {
  std::string text;
  const bool labelled = table.labels.size() == table.rows.size() && !table.labels.empty();
  const bool remarked = table.remarks.size() == table.rows.size() && !table.remarks.empty();
  if (labelled) text += "run,";
  for (std::size_t c = 0; c < table.columns.size(); ++c) text += (c ? "," : "") + table.columns[c];
  if (remarked) text += ",remark";
  text += '\n';
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (labelled) text += table.labels[r] + ",";
    for (std::size_t c = 0; c < table.rows[r].size(); ++c) {
      if (c) text += ',';
      append_number(text, table.rows[r][c]);
    }
    if (remarked) {
      std::string quoted;
      for (char character : table.remarks[r]) quoted += character == '"' ? std::string{"\"\""} : std::string{character};
      text += ",\"" + quoted + "\"";
    }
    text += '\n';
  }
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (!out) throw std::runtime_error(file.string() + ": error: cannot open for writing: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) throw std::runtime_error(file.string() + ": error: write failed: " + std::strerror(errno));
}

nlohmann::ordered_json summary_json(const RunDescription& description,
                                    const emulator::manoeuvres::ScenarioResult& result) {
  using nlohmann::ordered_json;
  const auto& definition = *description.definition;
  const auto& parameters = *description.parameters;
  const auto& settings = *description.settings;
  ordered_json json;
  json["scenario"] = definition.name;
  json["title"] = definition.title;
  json["reference"] = definition.reference;
  json["vehicle"] = parameters.name;
  json["model"] = model_name(settings.model.value_or(parameters.model));
  json["tire"] = std::string{tire_name(parameters.tires.model)};
  json["step_size_s"] = rounded(settings.step_size);
  const auto& controller = settings.speed_controller;
  ordered_json driver;
  driver["speed_controller"] = description.driver_name;
  driver["units"] =
      controller.units == emulator::manoeuvres::SpeedControllerUnits::percent ? "percent" : "wheel_torque";
  driver["proportional_gain"] = rounded(controller.proportional_gain);
  driver["integral_gain"] = rounded(controller.integral_gain);
  driver["derivative_gain"] = rounded(controller.derivative_gain);
  driver["feedforward"] = controller.feedforward;
  driver["anti_windup"] = controller.anti_windup;
  json["driver"] = std::move(driver);

  ordered_json options = ordered_json::object();
  for (const auto& spec : definition.options) {
    ordered_json entry;
    entry["value"] = rounded(result.options.at(spec.name));
    entry["unit"] = spec.unit;
    options[spec.name] = std::move(entry);
  }
  json["options"] = std::move(options);

  const auto& recording = result.recording;
  const bool series = !description.csv_files.empty();
  // A series: the time and samples of all its runs; its phases are each run's, so none here.
  json["simulated_time_s"] = rounded(result.simulated_time);
  json["samples"] = result.samples;
  if (series) {
    json["runs"] = result.runs;
    json["csv"] = description.csv_files;
  } else {
    json["csv"] = description.csv_name;
  }
  json["csv_every"] = description.csv_every;
  if (description.road.given) {
    ordered_json road;
    road["file"] = description.road.file_name;
    road["sha256"] = description.road.sha256;
    road["description"] = description.road.description;
    road["segments"] = description.road.segments;
    road["patches"] = description.road.patches;
    json["road"] = std::move(road);
  } else {
    json["road"] = nullptr;  // the scenario's own road (its --mu options, or its built-in layout)
  }
  ordered_json phases = ordered_json::array();
  for (const auto& span : series ? std::vector<emulator::manoeuvres::PhaseSpan>{} : recording.phases) {
    ordered_json entry;
    entry["name"] = span.name;
    entry["start_s"] = rounded(span.start_time);
    entry["end_s"] = rounded(span.end_time);
    phases.push_back(std::move(entry));
  }
  json["phases"] = std::move(phases);
  json["metrics"] = metric_list(result.summary.metrics);
  json["peaks"] = metric_list(result.summary.peaks);
  ordered_json tables = ordered_json::object();
  for (const auto& table : result.summary.tables) {
    ordered_json entry;
    entry["columns"] = table.columns;
    ordered_json rows = ordered_json::array();
    for (const auto& row : table.rows) {
      ordered_json values = ordered_json::array();
      for (double value : row) values.push_back(rounded(value));
      rows.push_back(std::move(values));
    }
    entry["rows"] = std::move(rows);
    if (!table.labels.empty()) entry["labels"] = table.labels;
    if (!table.remarks.empty()) entry["remarks"] = table.remarks;
    tables[table.name] = std::move(entry);
  }
  json["tables"] = std::move(tables);
  json["notes"] = result.summary.notes;
  if (result.summary.passed) {
    json["passed"] = *result.summary.passed;
    json["verdict"] = result.summary.verdict;
  }
  return json;
}

void write_json(const std::filesystem::path& file, const nlohmann::ordered_json& json) {
  const std::string text = json.dump(2) + "\n";
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (!out) throw std::runtime_error(file.string() + ": error: cannot open for writing: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) throw std::runtime_error(file.string() + ": error: write failed: " + std::strerror(errno));
}

}  // namespace hilemu::hil
