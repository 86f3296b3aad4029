#include "hil/replay/input_csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "can/text_line_reader.hpp"
#include "common/ascii_text.hpp"
#include "common/fnv1a_hash.hpp"
#include "common/regular_file.hpp"
#include "hil/model_inputs.hpp"
#include "hil/name_suggestions.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/unit_conversion.hpp"

namespace hilemu::hil {
namespace {

using emulator::VehicleInputs;
namespace wheel = emulator::wheel;

struct Cell {
  std::string_view text;
  std::size_t column = 1;  // 1-based
};

// The cells of a line, each without the spaces around it and the double quotes a spreadsheet or
// pandas may put around a header (`"time[s]"`).
std::vector<Cell> split(std::string_view line, char separator) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(separator, start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::string_view text = line.substr(start, end - start);
    std::size_t column = start + 1;
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
      text.remove_prefix(1);
      ++column;
    }
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) text.remove_suffix(1);
    if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
      text = text.substr(1, text.size() - 2);
      ++column;
    }
    cells.push_back({text, column});
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

// Reads the fields the CSV writes back (the model inputs that have a field of their own).
struct Field {
  std::string_view name;
  double (*read)(const VehicleInputs&);
};

template <std::size_t index>
double esc_pressure(const VehicleInputs& in) {
  return in.esc.brake_pressure[index];
}
template <std::size_t index>
double friction(const VehicleInputs& in) {
  return in.road.friction_coefficient[index];
}

const Field written_fields[] = {
    {"steering_mode",
     [](const VehicleInputs& in) { return in.steering_mode == emulator::SteeringInputMode::wheel_angle ? 0.0 : 1.0; }},
    {"steering_wheel_angle", [](const VehicleInputs& in) { return in.steering_wheel_angle; }},
    {"driver_steering_torque", [](const VehicleInputs& in) { return in.driver_steering_torque; }},
    {"accelerator_pedal", [](const VehicleInputs& in) { return in.accelerator_pedal; }},
    {"master_cylinder_pressure", [](const VehicleInputs& in) { return in.master_cylinder_pressure; }},
    {"direction", [](const VehicleInputs& in) { return static_cast<double>(static_cast<int>(in.direction)); }},
    {"esc.active", [](const VehicleInputs& in) { return in.esc.active ? 1.0 : 0.0; }},
    {"esc.brake_pressure_front_left", &esc_pressure<wheel::front_left>},
    {"esc.brake_pressure_front_right", &esc_pressure<wheel::front_right>},
    {"esc.brake_pressure_rear_left", &esc_pressure<wheel::rear_left>},
    {"esc.brake_pressure_rear_right", &esc_pressure<wheel::rear_right>},
    {"eps.active", [](const VehicleInputs& in) { return in.eps.active ? 1.0 : 0.0; }},
    {"eps.assist_torque", [](const VehicleInputs& in) { return in.eps.assist_torque; }},
    {"road.friction_coefficient_front_left", &friction<wheel::front_left>},
    {"road.friction_coefficient_front_right", &friction<wheel::front_right>},
    {"road.friction_coefficient_rear_left", &friction<wheel::rear_left>},
    {"road.friction_coefficient_rear_right", &friction<wheel::rear_right>},
    {"road.grade", [](const VehicleInputs& in) { return in.road.grade; }},
    {"road.bank", [](const VehicleInputs& in) { return in.road.bank; }},
};

// Text of the file as a message may show it: control bytes (a carriage return, a NUL) as \xNN, so
// that they do not garble the terminal or cut the message.
std::string printable(std::string_view text) {
  std::string shown;
  for (const char c : text.substr(0, 200)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7F) {
      shown += fmt::format("\\x{:02X}", byte);
    } else {
      shown += c;
    }
  }
  return text.size() > 200 ? shown + "..." : shown;
}

// The inputs the model uses only while another input says so, and when a row's value is ignored (not
// 0 where that is off): measured drives have such rows, which the first pass counts and says.
struct Gate {
  std::string_view input;
  const char* why;  // what is off
  bool (*ignored)(const VehicleInputs&);
};
bool torque_mode(const VehicleInputs& in) { return in.steering_mode == emulator::SteeringInputMode::driver_torque; }
template <std::size_t wheel>
bool esc_pressure_ignored(const VehicleInputs& in) {
  return !in.esc.active && in.esc.brake_pressure[wheel] != 0.0;
}
constexpr Gate gates[] = {
    {"steering_wheel_angle", "steering_mode is driver_torque",
     [](const VehicleInputs& in) { return torque_mode(in) && in.steering_wheel_angle != 0.0; }},
    {"driver_steering_torque", "steering_mode is wheel_angle",
     [](const VehicleInputs& in) { return !torque_mode(in) && in.driver_steering_torque != 0.0; }},
    {"eps.assist_torque", "eps.active is 0",
     [](const VehicleInputs& in) { return !in.eps.active && in.eps.assist_torque != 0.0; }},
    {"esc.brake_pressure_front_left", "esc.active is 0", &esc_pressure_ignored<wheel::front_left>},
    {"esc.brake_pressure_front_right", "esc.active is 0", &esc_pressure_ignored<wheel::front_right>},
    {"esc.brake_pressure_rear_left", "esc.active is 0", &esc_pressure_ignored<wheel::rear_left>},
    {"esc.brake_pressure_rear_right", "esc.active is 0", &esc_pressure_ignored<wheel::rear_right>},
};

struct Column {
  const ModelInput* input = nullptr;  // nullptr: the time column
  LinearConversion conversion;
};

std::vector<std::string> input_names() {
  std::vector<std::string> names{"time"};
  for (const ModelInput& input : model_inputs()) names.emplace_back(input.name);
  return names;
}

// The fingerprint of a row's text; a block's is that of its rows' in order: a change of the file
// between the two passes shows as another hash of its block.
std::uint64_t text_hash(std::string_view text) {
  Fnv1aHash hash;
  hash.add(text);
  return hash.value();
}

// A row of model inputs is a few hundred bytes; a longer line is no row (and is not kept in memory).
constexpr std::size_t max_csv_line_bytes = 64 * 1024;

// A number as spreadsheets write it: a leading '+' allowed, and (decimal_comma: a ';'-separated
// file of a German Excel) ',' as the decimal point.
std::optional<double> parse_number(std::string_view text, bool decimal_comma = false) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  std::string with_point;
  if (decimal_comma && text.find(',') != std::string_view::npos) {
    with_point = std::string(text);
    std::replace(with_point.begin(), with_point.end(), ',', '.');
    text = with_point;
  }
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The rows of one pass over the file, line by line: the header first, then a sample per row.
class Reader {
 public:
  Reader(std::string path, const VehicleInputs& defaults, double max_time)
      : path_(std::move(path)), defaults_(defaults), max_time_(max_time) {}

  // The next row's sample; false at the end of the file (after checking that it had a header and a
  // row).
  bool next(can::TextLineReader& lines, double& time, VehicleInputs& inputs) {
    can::TextLineReader::Line line;
    while (lines.next(line)) {
      last_line_ = line.number;
      if (line.too_long) {
        fail(line.number, 1,
             fmt::format("line longer than {} (a row of model inputs is a few hundred bytes)",
                         describe_size(lines.max_length())));
      }
      std::string_view text = line.text;
      if (!header_) {
        if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark (Excel, pandas)
        if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF")) {
          fail(line.number, 1, "the file is UTF-16 text (Excel's \"Unicode Text\"): save it as CSV UTF-8");
        }
      }
      if (is_blank_or_comment(text) || (header_ && is_empty_row(text))) continue;
      if (!header_) {
        read_header(line.number, text);
        header_ = true;
        continue;
      }
      read_row(line.number, text, time, inputs);
      note_ignored(line.number, inputs);
      whole_seconds_apart_ =
          whole_seconds_apart_ && time == std::floor(time) && (!previous_time_ || time - *previous_time_ >= 1.0);
      ++rows_;
      previous_time_ = time;
      row_hash_ = text_hash(line.text);
      return true;
    }
    if (!header_) fail(last_line_ == 0 ? 1 : last_line_, 1, "no header line (time[s],...)");
    if (!previous_time_) fail(header_line_, 1, "no rows after the header");
    return false;
  }

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& what) const {
    throw InputCsvError(fmt::format("{}:{}:{}: error: {}", path_, line, column, what));
  }
  std::uint64_t last_line() const { return last_line_; }

  // The columns that were not 0 where the model ignores them, each with its first such row; and
  // times that look like ms under a [s] header (a 3 s drive in ms would run 3000 s, within the span
  // limit): many rows, every time a whole number and at least 1 s after the one before.
  std::vector<std::string> ignored_columns() const {
    std::vector<std::string> said;
    if (whole_seconds_apart_ && rows_ >= 100 && columns_.front().conversion.apply(1.0) == 1.0) {
      said.push_back(
          fmt::format("{}:{}: warning: all {} times are whole seconds, at least 1 s apart: if they are "
                      "milliseconds, the header is time[ms]",
                      path_, header_line_, rows_));
    }
    for (const Ignored& ignored : ignored_) {
      if (ignored.rows == 0) continue;
      said.push_back(
          fmt::format("{}:{}: warning: {} is not 0 in {} row{} where {} (the first here): the model "
                      "ignores it there",
                      path_, ignored.first_line, ignored.gate->input, ignored.rows, ignored.rows == 1 ? "" : "s",
                      ignored.gate->why));
    }
    return said;
  }
  std::uint64_t last_row_hash() const { return row_hash_; }  // of the last row's text

 private:
  static bool is_blank_or_comment(std::string_view text) {
    const std::size_t first = text.find_first_not_of(" \t\r");
    return first == std::string_view::npos || text[first] == '#';
  }
  // A row of separators only (`,,,`: the rows a spreadsheet exports below the data).
  bool is_empty_row(std::string_view text) const {
    return std::all_of(text.begin(), text.end(),
                       [this](char c) { return c == separator_ || c == ' ' || c == '\t' || c == '\r'; });
  }

  void read_header(std::size_t line_number, std::string_view text) {
    header_line_ = line_number;
    if (const std::size_t cr = text.find('\r'); cr != std::string_view::npos && cr + 1 < text.size()) {
      fail(line_number, cr + 1,
           "a carriage return inside the line: its lines end with CR alone (old Mac line ends); "
           "save it with LF or CRLF line ends");
    }
    // ',' separates, '.' is the decimal point; a header without ',' but with ';' is a German Excel's
    // CSV (';' separates, ',' is the decimal point), one with tabs only a tab-separated export.
    if (text.find(',') == std::string_view::npos) {
      if (text.find(';') != std::string_view::npos) {
        separator_ = ';';
        decimal_comma_ = true;
      } else if (text.find('\t') != std::string_view::npos) {
        separator_ = '\t';
      }
    }
    std::vector<Cell> cells = split(text, separator_);
    // Spreadsheets end the header with an empty cell or more (a trailing separator): not columns.
    while (cells.size() > 1 && cells.back().text.empty()) cells.pop_back();
    std::vector<std::string> seen;
    bool all_wheels_friction = false;
    bool one_wheel_friction = false;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& cell = cells[i];
      const std::size_t open = cell.text.find('[');
      std::string name{cell.text.substr(0, open)};
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();  // `angle [deg]`
      if (name.empty() && i == 0 && cells.size() > 1) {
        fail(line_number, cell.column,
             "empty name of the first column (an unnamed first column is pandas' index: write the CSV with "
             "index=False); the first column is time[s]");
      }
      std::string unit;
      if (open != std::string_view::npos) {
        if (cell.text.back() != ']')
          fail(line_number, cell.column, "column '" + printable(cell.text) + "': the unit ends with ']'");
        unit = std::string{cell.text.substr(open + 1, cell.text.size() - open - 2)};
      }
      if (name.empty()) fail(line_number, cell.column, "empty column name");
      all_wheels_friction = all_wheels_friction || name == "road.friction_coefficient";
      one_wheel_friction = one_wheel_friction || name.starts_with("road.friction_coefficient_");
      if (all_wheels_friction && one_wheel_friction) {
        // Both set a wheel's friction: which one wins would be the order of the columns.
        fail(line_number, cell.column,
             "column " + name +
                 ": road.friction_coefficient (all four wheels) and road.friction_coefficient_<wheel> both set a "
                 "wheel's friction; give one or the other");
      }
      for (const std::string& other : seen) {
        if (other == name) fail(line_number, cell.column, "column " + name + " appears twice");
      }
      seen.push_back(name);
      Column column;
      std::string_view si = "s";
      if (i == 0) {
        if (name != "time") fail(line_number, cell.column, "the first column is time[s], not " + printable(cell.text));
      } else {
        if (name == "time") fail(line_number, cell.column, "time is the first column only");
        column.input = find_model_input(name);
        if (!column.input) {
          fail(line_number, cell.column,
               "unknown column " + printable(name) + did_you_mean(name, input_names()) +
                   "; the columns are the model inputs of docs/mapping.md (hilemu scenario inputs --list)");
        }
        si = column.input->unit;
      }
      const bool has_unit = open != std::string_view::npos;
      const bool discrete = column.input && column.input->kind != InputKind::number;
      if (discrete && (!has_unit || unit == "-")) {
        // a flag or choice: no unit
      } else if (!has_unit) {
        fail(line_number, cell.column,
             "column " + name + " needs its unit in the header, e.g. " + name + "[" + std::string{si} + "]");
      } else if (discrete) {
        fail(line_number, cell.column + open + 1,
             "column " + name + " is a " + (column.input->kind == InputKind::flag ? "flag" : "choice") +
                 " and has no unit: write " + name + " or " + name + "[-]");
      } else {
        const std::optional<LinearConversion> conversion = unit_conversion(unit, si);
        if (!conversion) {
          const std::string why = is_known_unit(unit) ? "not a unit of " + std::string{si}
                                                      : "unknown unit" + did_you_mean(unit, known_units());
          fail(line_number, cell.column + open + 1,
               "column " + name + ": [" + printable(unit) + "]: " + why + "; " + name + " is in " + std::string{si});
        }
        column.conversion = *conversion;
      }
      if (column.input != nullptr) {
        for (const Gate& gate : gates) {
          if (gate.input == column.input->name) ignored_.push_back({&gate});
        }
      }
      columns_.push_back(column);
    }
  }

  double parse_cell(const Cell& cell, const Column& column, std::size_t line) const {
    const std::string name = column.input ? std::string{column.input->name} : "time";
    if (cell.text.empty()) fail(line, cell.column, "no value for " + name);
    if (column.input && column.input->kind == InputKind::choice) {
      for (std::size_t i = 0; i < column.input->choices.size(); ++i) {
        if (equal_ignoring_case(column.input->choices[i], cell.text)) return static_cast<double>(i);
      }
      // One capital letter for the choice it begins (P, R, N, D for the gear selector), when only one does.
      if (cell.text.size() == 1 && std::isupper(static_cast<unsigned char>(cell.text[0]))) {
        std::optional<std::size_t> match;
        bool unique = true;
        for (std::size_t i = 0; i < column.input->choices.size(); ++i) {
          if (std::toupper(static_cast<unsigned char>(column.input->choices[i][0])) == cell.text[0]) {
            unique = unique && !match;
            match = i;
          }
        }
        if (match && unique) return static_cast<double>(*match);
      }
      if (const auto index = parse_number(cell.text, decimal_comma_);
          index && *index >= 0 && *index < static_cast<double>(column.input->choices.size()) &&
          *index == std::floor(*index)) {
        return *index;
      }
      std::vector<std::string> choices(column.input->choices.begin(), column.input->choices.end());
      std::string list;
      for (const std::string& choice : choices) list += (list.empty() ? "" : ", ") + choice;
      fail(line, cell.column,
           name + ": '" + printable(cell.text) + "' is not one of " + list +
               did_you_mean(std::string{cell.text}, choices));
    }
    if (column.input && column.input->kind == InputKind::flag) {
      // 0 and 1 as any tool writes them (1.0 from a float column), false and true in any case (pandas'
      // True, Excel's TRUE).
      if (equal_ignoring_case(cell.text, "false")) return 0.0;
      if (equal_ignoring_case(cell.text, "true")) return 1.0;
      if (const auto number = parse_number(cell.text, decimal_comma_); number && (*number == 0.0 || *number == 1.0)) {
        return *number;
      }
      fail(line, cell.column, name + ": '" + printable(cell.text) + "' is not 0, 1, false or true");
    }
    const std::optional<double> value = parse_number(cell.text, decimal_comma_);
    if (!value) fail(line, cell.column, name + ": '" + printable(cell.text) + "' is not a finite number");
    const double converted = column.conversion.apply(*value);
    if (!std::isfinite(converted)) {
      fail(line, cell.column,
           name + ": " + printable(cell.text) + " is not a finite number in " +
               std::string{column.input ? column.input->unit : "s"});
    }
    if (column.input && (converted < column.input->minimum || converted > column.input->maximum)) {
      const bool percent = column.input->maximum == 1.0 && converted > 1.0 && converted <= 100.0;
      const std::string unit = column.input->unit == "-" ? std::string() : fmt::format(" {}", column.input->unit);
      const std::string in_si = converted == *value ? " is" : fmt::format(" is {:g}{},", converted, unit);
      fail(line, cell.column,
           fmt::format("{}: {}{} outside [{:g}, {:g}]{}, the input's range{}", name, printable(cell.text), in_si,
                       column.input->minimum, column.input->maximum, unit,
                       percent ? " (a value in %? the unit [%] says so)" : " (a unit mistake?)"));
    }
    return converted;
  }

  void read_row(std::size_t line_number, std::string_view text, double& time, VehicleInputs& inputs) const {
    std::vector<Cell> cells = split(text, separator_);
    while (cells.size() > columns_.size() && cells.back().text.empty()) cells.pop_back();  // a trailing separator
    if (cells.size() != columns_.size()) {
      fail(line_number, cells.size() > columns_.size() ? cells[columns_.size()].column : text.size() + 1,
           fmt::format("{} values, the header has {} columns", cells.size(), columns_.size()));
    }
    inputs = defaults_;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const double value = parse_cell(cells[i], columns_[i], line_number);
      if (i == 0) {
        time = value;
        if (time < 0.0) fail(line_number, cells[i].column, "time is negative");
        if (time > max_time_) {
          fail(line_number, cells[i].column,
               fmt::format("time {:g} s is beyond the limit of {:g} s of a drive (--max-duration S to allow more; "
                           "a time in ms needs the header time[ms])",
                           time, max_time_));
        }
        if (previous_time_ && !(time > *previous_time_)) {
          fail(line_number, cells[i].column,
               fmt::format("time {:g} s is not after the previous row's {:g} s", time, *previous_time_));
        }
      } else {
        columns_[i].input->apply(inputs, value);
      }
    }
  }

  // A watched column (a gated input's) and the rows where the model ignored it.
  struct Ignored {
    const Gate* gate = nullptr;
    std::uint64_t rows = 0;
    std::uint64_t first_line = 0;
  };
  void note_ignored(std::uint64_t line, const VehicleInputs& inputs) {
    for (Ignored& ignored : ignored_) {
      if (ignored.gate->ignored(inputs) && ignored.rows++ == 0) ignored.first_line = line;
    }
  }

  std::string path_;
  const VehicleInputs& defaults_;
  double max_time_;
  std::vector<Column> columns_;
  std::vector<Ignored> ignored_;  // the file's columns of gated inputs, in header order
  std::uint64_t rows_ = 0;
  bool whole_seconds_apart_ = true;  // every time so far a whole number, each >= 1 s after the one before
  char separator_ = ',';
  bool decimal_comma_ = false;
  bool header_ = false;
  std::size_t header_line_ = 1;
  std::uint64_t last_line_ = 0;
  std::optional<double> previous_time_;
  std::uint64_t row_hash_ = 0;
};

void append_number(std::string& out, double value) { out += fmt::format("{:.17g}", value); }

}  // namespace

// One pass: the file opened again, read line by line (memory bounded by the longest line allowed).
struct InputCsvSource::Pass {
  Pass(const std::filesystem::path& file, const VehicleInputs& defaults, double max_time)
      : stream(file, std::ios::binary), lines(stream, max_csv_line_bytes), reader(file.string(), defaults, max_time) {
    if (!stream) throw InputCsvError(file.string() + ": error: cannot read the file");
  }
  bool next(double& time, VehicleInputs& inputs) {
    const bool row = reader.next(lines, time, inputs);
    if (stream.bad()) reader.fail(lines_read(), 1, "cannot read the file further");
    return row;
  }
  std::uint64_t lines_read() const { return reader.last_line(); }

  std::ifstream stream;
  can::TextLineReader lines;
  Reader reader;
};

InputCsvSource::InputCsvSource(const std::filesystem::path& file, const VehicleInputs& defaults, double max_time)
    : defaults_(defaults) {
  try {
    require_regular_file(file);
  } catch (const FileReadError& error) {
    throw InputCsvError(file.string() + ": error: " + error.reason());
  }
  // The first pass checks every row and finds the last time; the rows are read again as the run
  // takes them (both passes start from the copy of the defaults this source keeps).
  Pass check{file, defaults_, max_time};
  double time = 0.0;
  VehicleInputs inputs;
  Fnv1aHash hash;
  while (check.next(time, inputs)) {
    ++samples_;
    end_time_ = time;
    hash.add(check.reader.last_row_hash());
    if (samples_ % rows_per_block == 0) {
      block_hashes_.push_back(hash.value());
      hash = Fnv1aHash{};
    }
  }
  if (samples_ % rows_per_block != 0) block_hashes_.push_back(hash.value());
  warnings_ = check.reader.ignored_columns();
  pass_ = std::make_unique<Pass>(file, defaults_, max_time);
  block_.reserve(rows_per_block);
}

InputCsvSource::~InputCsvSource() = default;

bool InputCsvSource::read_block() {
  block_.clear();
  block_next_ = 0;
  Fnv1aHash hash;
  std::uint64_t first_line = 0;
  Sample sample;
  while (block_.size() < rows_per_block && pass_->next(sample.time, sample.inputs)) {
    if (block_.empty()) first_line = pass_->lines_read();
    block_.push_back(sample);
    hash.add(pass_->reader.last_row_hash());
  }
  const std::size_t rows_now = given_ + block_.size();
  const bool at_end = block_.size() < rows_per_block;
  if (rows_now > samples_ || (at_end && rows_now < samples_)) {
    pass_->reader.fail(pass_->lines_read(), 1,
                       fmt::format("the file changed while it was read: {} rows at first, {} now", samples_,
                                   rows_now > samples_ ? "more" : std::to_string(rows_now)));
  }
  if (block_.empty()) return false;
  if (hash.value() != block_hashes_[blocks_read_]) {
    pass_->reader.fail(first_line, 1,
                       fmt::format("the file changed while it was read: rows {} to {} are not those read first",
                                   given_ + 1, rows_now));
  }
  ++blocks_read_;
  return true;
}

bool InputCsvSource::next(double& time, VehicleInputs& inputs) {
  if (block_next_ == block_.size() && !read_block()) return false;
  time = block_[block_next_].time;
  inputs = block_[block_next_].inputs;
  ++block_next_;
  ++given_;
  return true;
}

emulator::manoeuvres::InputSeries read_input_csv(const std::filesystem::path& file, const VehicleInputs& defaults,
                                                 double max_time) {
  InputCsvSource source{file, defaults, max_time};
  return emulator::manoeuvres::read_input_series(source);
}

void write_input_csv(const std::filesystem::path& file, emulator::manoeuvres::InputSource& source) {
  std::ofstream out(file, std::ios::binary);
  std::string text = "time[s]";
  for (const Field& field : written_fields) {
    const ModelInput* input = find_model_input(field.name);
    text += ',';
    text += field.name;
    if (input->kind == InputKind::number) text += fmt::format("[{}]", input->unit);
  }
  text += '\n';
  const auto row = [&](double time, const VehicleInputs& inputs) {
    append_number(text, time);
    for (const Field& field : written_fields) {
      const ModelInput* input = find_model_input(field.name);
      text += ',';
      const double value = field.read(inputs);
      if (input->kind == InputKind::choice) {
        text += input->choices[static_cast<std::size_t>(value)];
      } else {
        append_number(text, value);
      }
    }
    text += '\n';
    // Written a block at a time: the text of a drive of hours is never whole in memory.
    if (text.size() >= 1 << 16) {
      out << text;
      text.clear();
    }
  };
  double time = 0.0, last_time = 0.0;
  VehicleInputs inputs, last;
  bool any = false;
  while (source.next(time, inputs)) {
    row(time, inputs);
    last_time = time;
    last = inputs;
    any = true;
  }
  if (any && source.end_time() > last_time) row(source.end_time(), last);
  out << text;
  if (!out.flush()) throw Error(file.string() + ": error: cannot write the inputs CSV");
}

void write_input_csv(const std::filesystem::path& file, const emulator::manoeuvres::InputSeries& series) {
  emulator::manoeuvres::SeriesInputSource source{series};
  write_input_csv(file, source);
}

}  // namespace hilemu::hil
