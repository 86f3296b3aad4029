// `hilemu scenario inputs` (docs/manoeuvres.md, inputs): a CAN log decoded into model inputs and run
// offline must give what `hilemu replay` of the same log gives, the CSV of those inputs must give the
// same run again, and a car given nothing (every input exactly zero) must not move at all.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/stat.h>

#include "emulator/manoeuvres/inputs_run.hpp"
#include "emulator/vehicle_outputs.hpp"
#include "hil/output_source.hpp"
#include "hil/replay/input_csv.hpp"
#include "hil/replay/input_log.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/replay/tick_walk.hpp"
#include "hil/session_setup.hpp"
#include "tests/hilemu/replay_support.hpp"

namespace hilemu::hil {
namespace {

using emulator::VehicleOutputs;
using emulator::manoeuvres::DriverCommand;
using emulator::manoeuvres::InputSeries;
using testing::run_hilemu;
using testing::ScratchDirectory;
namespace fs = std::filesystem;

// Every step's outputs (index k: after k steps).
class Outputs final : public emulator::manoeuvres::RunObserver {
 public:
  void sample(long long, const DriverCommand&, const VehicleOutputs& outputs, bool) override {
    kept.push_back(outputs);
  }
  std::vector<VehicleOutputs> kept;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_inputs(const emulator::VehicleInputs& a, const emulator::VehicleInputs& b) {
  bool same = a.steering_mode == b.steering_mode && a.direction == b.direction && a.esc.active == b.esc.active &&
              a.eps.active == b.eps.active && same_bits(a.steering_wheel_angle, b.steering_wheel_angle) &&
              same_bits(a.driver_steering_torque, b.driver_steering_torque) &&
              same_bits(a.accelerator_pedal, b.accelerator_pedal) &&
              same_bits(a.master_cylinder_pressure, b.master_cylinder_pressure) &&
              same_bits(a.eps.assist_torque, b.eps.assist_torque) && same_bits(a.road.grade, b.road.grade) &&
              same_bits(a.road.bank, b.road.bank);
  for (std::size_t i = 0; i < emulator::wheel::count; ++i) {
    same = same && same_bits(a.esc.brake_pressure[i], b.esc.brake_pressure[i]) &&
           same_bits(a.road.friction_coefficient[i], b.road.friction_coefficient[i]);
  }
  return same;
}

// The shipped 60 s drive (semar_t, the shipped DBC and mapping: what `hilemu replay` uses by default)
// three ways: replayed through a session tick by tick, its frames decoded into inputs and run offline,
// and those inputs written as CSV, read back and run offline.
//   * the CSV holds the decoded inputs with 17 digits: it reads back bit-for-bit, and its run is the
//     log's run exactly;
//   * the offline run steps the model with exactly the inputs the session computed in each tick, so
//     the model state is the same bit-for-bit (session tick n = offline sample n + 1: the session
//     steps once per tick, its frames of tick n carry the state after that step);
//   * what is left between the replay's output frames and the offline outputs is the CAN
//     quantisation of the outputs: each decoded signal lies within half its DBC factor (the raw value
//     is the nearest integer) of the offline value converted into the DBC unit, saturated to the
//     signal's range (wrapped signals compared on their circle, without the range). The inputs need no tolerance of
//     their own: both runs take the same quantised values from the same frames.
TEST(ScenarioInputs, AShippedDriveDecodedFromCanRunsOfflineExactlyAsItsReplayWithinTheOutputQuantisation) {
  const hil::Setup setup = load_setup({});
  const auto step_ns = setup.make_session()->step().count();
  const ReplayInput input = read_plain_log(testing::shipped_drive_log(), *setup.database, step_ns, {});
  LogInputSource source{setup, input};
  const InputSeries series = emulator::manoeuvres::read_input_series(source);
  ASSERT_EQ(series.time.size(), input.last_tick + 1);

  ScratchDirectory scratch{"scenario-inputs"};
  write_input_csv(scratch / "drive.csv", series);
  const InputSeries from_csv = read_input_csv(scratch / "drive.csv", emulator::VehicleInputs{});
  ASSERT_EQ(from_csv.time.size(), series.time.size() + 1) << "a last row at the end time";
  for (std::size_t i = 0; i < series.time.size(); ++i) {
    ASSERT_TRUE(same_bits(from_csv.time[i], series.time[i])) << "row " << i;
    ASSERT_TRUE(same_inputs(from_csv.inputs[i], series.inputs[i])) << "row " << i;
  }

  emulator::manoeuvres::RunSettings settings;
  settings.step_size = setup.options.step;
  settings.model = setup.model;
  Outputs offline, offline_csv;
  emulator::manoeuvres::run_inputs(series, 0.0, setup.parameters, settings, &offline);
  emulator::manoeuvres::run_inputs(from_csv, 0.0, setup.parameters, settings, &offline_csv);
  ASSERT_EQ(offline.kept.size(), input.last_tick + 2);
  ASSERT_EQ(offline_csv.kept.size(), offline.kept.size());
  for (std::size_t k = 0; k < offline.kept.size(); ++k) {
    for (const auto& signal : emulator::output_signals()) {
      ASSERT_TRUE(same_bits(signal.value(offline.kept[k]), signal.value(offline_csv.kept[k])))
          << signal.name << " at sample " << k;
    }
  }

  const auto session = setup.make_session();
  std::vector<double> values(setup.database->max_signal_count());
  std::vector<dbc::SignalState> states(setup.database->max_signal_count());
  std::size_t frames_compared = 0, signals_compared = 0;
  double worst_in_lsb = 0.0;
  TickWalk walk(input);
  while (const std::optional<TickWalk::Step> step = walk.next()) {
    const std::uint64_t tick = step->tick;
    const auto sent = session->tick(tick, step->frames);
    const VehicleOutputs& mine = offline.kept[tick + 1];
    ASSERT_TRUE(same_bits(session->vehicle_outputs().vehicle_speed, mine.vehicle_speed)) << "tick " << tick;
    ASSERT_TRUE(same_bits(session->vehicle_outputs().yaw_rate, mine.yaw_rate)) << "tick " << tick;
    ASSERT_TRUE(same_bits(session->vehicle_outputs().position_x, mine.position_x)) << "tick " << tick;
    const SourceContext context{mine, session->status(), setup.mapping->standstill_speed};
    for (const can::TimedFrame& frame : sent) {
      const dbc::DecodeResult decoded = setup.database->decode(frame.frame, values, states);
      ASSERT_TRUE(decoded.message != nullptr);
      for (const OutputMapping& output : setup.mapping->outputs) {
        if (output.message != decoded.message) continue;
        ++frames_compared;
        for (const OutputPage& page : output.pages) {
          for (const OutputSignalMapping& signal : page.signals) {
            if (signal.source.kind == SourceKind::status || !signal.choice_raw.empty()) continue;
            if (states[signal.signal_index] != dbc::SignalState::valid) continue;
            double expected = signal.conversion.apply(read_source(signal.source, context));
            if (signal.magnitude) expected = std::abs(expected);
            if (signal.wrap <= 0.0) expected = std::clamp(expected, signal.lower, signal.upper);
            double difference = std::abs(values[signal.signal_index] - expected);
            if (signal.wrap > 0.0) {
              difference = std::fmod(difference, signal.wrap);
              difference = std::min(difference, signal.wrap - difference);
            }
            const double lsb = signal.signal->factor();
            EXPECT_LE(difference, 0.5 * lsb * (1.0 + 1e-9) + 1e-12 * std::abs(expected))
                << signal.source_name << " in " << output.name << " at tick " << tick;
            worst_in_lsb = std::max(worst_in_lsb, difference / lsb);
            ++signals_compared;
          }
        }
      }
    }
  }
  EXPECT_GT(frames_compared, 10000u);
  EXPECT_GT(signals_compared, 50000u);
  std::cout << "compared " << signals_compared << " output signals in " << frames_compared << " frames: at most "
            << worst_in_lsb << " LSB apart\n";
}

// `hilemu scenario inputs` on the command line: the CAN log and the CSV it writes (--write-inputs)
// give byte-identical output CSVs.
TEST(ScenarioInputs, TheCommandRunsTheLogAndTheCsvItWroteIdentically) {
  ScratchDirectory scratch{"scenario-inputs-cli"};
  const auto log_run =
      run_hilemu("scenario inputs --file " + testing::shipped_drive_log().string() + " --vehicle semar_t --out " +
                 (scratch / "log.csv").string() + " --write-inputs " + (scratch / "drive.csv").string());
  ASSERT_EQ(log_run.status, 0) << log_run.output;
  const auto csv_run = run_hilemu("scenario inputs --file " + (scratch / "drive.csv").string() +
                                  " --vehicle semar_t --out " + (scratch / "csv.csv").string());
  ASSERT_EQ(csv_run.status, 0) << csv_run.output;
  const std::string log_csv = testing::read_file(scratch / "log.csv");
  EXPECT_GT(log_csv.size(), 1000000u);
  EXPECT_TRUE(log_csv == testing::read_file(scratch / "csv.csv"));
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::istringstream fields(line);
    std::string cell;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    rows.push_back(std::move(cells));
  }
  return rows;
}

// Nothing asked of a car at rest (steering, pedal, brake pressure, ESC and EPS requests all exactly
// zero, selector in drive, 10 s): no force acts, so no output may move, not by one bit, on any preset
// and either model. Only the powertrain's state settles in the first step (the selector engages its
// gear, a combustion engine idles): constant from then on. Zero is a value, not "missing".
TEST(ScenarioInputs, AllZeroInputsLeaveACarAtRestBitForBit) {
  ScratchDirectory scratch{"scenario-inputs-zero"};
  testing::write_file(scratch / "zero.csv",
                      "# a car at rest, given nothing\n"
                      "time[s],steering_wheel_angle[rad],accelerator_pedal[-],master_cylinder_pressure[Pa],direction,"
                      "esc.active,esc.brake_pressure_front_left[Pa],eps.active,eps.assist_torque[N*m]\n"
                      "0,0,0,0,drive,0,0,0,0\n"
                      "10,0,0,0,drive,0,0,0,0\n");
  for (const char* preset : {"semar_t", "b_segment", "volvo_s90", "bicycle_carsim"}) {
    for (const char* model : {"two_track", "bicycle"}) {
      const std::string name = std::string{preset} + "_" + model;
      const auto run = run_hilemu("scenario inputs --file " + (scratch / "zero.csv").string() + " --vehicle " + preset +
                                  " --model " + model + " --every 1 --out " + (scratch / (name + ".csv")).string());
      ASSERT_EQ(run.status, 0) << run.output;
      const auto rows = csv_rows(testing::read_file(scratch / (name + ".csv")));
      ASSERT_EQ(rows.size(), 10002u) << name;  // header, reset state, 10000 steps
      const std::vector<std::string>& header = rows[0];
      for (std::size_t column = 1; column < header.size(); ++column) {
        const bool powertrain = header[column] == "gear[-]" || header[column] == "engine_speed[rad/s]";
        const std::string& reference = rows[powertrain ? 2 : 1][column];
        for (std::size_t row = 2; row < rows.size(); ++row) {
          ASSERT_EQ(rows[row][column], reference) << name << ": " << header[column] << " at row " << row;
        }
      }
    }
  }
}

// The header is checked before anything runs: a column or unit that is not known is refused where it
// stands, with the closest names; units are converted (deg, %, bar give the same run as rad, -, Pa).
TEST(ScenarioInputs, ACsvHeaderIsCheckedWithItsLocationAndUnitsAreConverted) {
  ScratchDirectory scratch{"scenario-inputs-header"};
  const auto refused = [&](const std::string& text) {
    testing::write_file(scratch / "bad.csv", text);
    const auto run = run_hilemu("scenario inputs --file " + (scratch / "bad.csv").string() +
                                " --vehicle semar_t --out " + (scratch / "out.csv").string());
    EXPECT_EQ(run.status, 2) << run.output;
    return run.output;
  };
  EXPECT_NE(refused("time[s],steering_wheel_angel[deg]\n0,0\n")
                .find("bad.csv:1:9: error: unknown column steering_wheel_angel (did you mean steering_wheel_angle?)"),
            std::string::npos);
  EXPECT_NE(refused("time[s],steering_wheel_angle[dgr]\n0,0\n")
                .find("bad.csv:1:30: error: column steering_wheel_angle: "
                      "[dgr]: unknown unit (did you mean deg"),
            std::string::npos);
  EXPECT_NE(refused("time[s],master_cylinder_pressure[deg]\n0,0\n").find("not a unit of Pa"), std::string::npos);
  EXPECT_NE(refused("time[s],accelerator_pedal\n0,0\n").find("needs its unit in the header"), std::string::npos);
  EXPECT_NE(refused("time[s],accelerator_pedal[-]\n0,0\n1,x\n").find("bad.csv:3:3: error: accelerator_pedal: 'x'"),
            std::string::npos);
  EXPECT_NE(refused("time[s],accelerator_pedal[-]\n1,0\n1,0\n").find("bad.csv:3:1: error: time 1 s is not after"),
            std::string::npos);
  // Finite as written, infinite in SI: it would reach the model as inf and be written back by
  // --write-inputs as a CSV that does not read.
  EXPECT_NE(refused("time[s],master_cylinder_pressure[bar]\n0,1e308\n")
                .find("bad.csv:2:3: error: master_cylinder_pressure: 1e308 is not a finite number in Pa"),
            std::string::npos);
  EXPECT_NE(refused("time[s],direction\n0,drvie\n")
                .find("bad.csv:2:3: error: direction: 'drvie' is not one of park, "
                      "reverse, neutral, drive (did you mean drive"),
            std::string::npos);

  testing::write_file(scratch / "si.csv",
                      "time[s],steering_wheel_angle[rad],accelerator_pedal[-],master_cylinder_pressure[Pa],direction\n"
                      "0,0,0,0,drive\n2,0.5,0.25,0,drive\n4,0,0,3000000,drive\n");
  testing::write_file(
      scratch / "units.csv",
      "time[ms],steering_wheel_angle[mrad],accelerator_pedal[%],master_cylinder_pressure[bar],direction\n"
      "0,0,0,0,D\n2000,500,25,0,D\n4000,0,0,30,D\n");
  for (const char* name : {"si", "units"}) {
    const auto run =
        run_hilemu("scenario inputs --file " + (scratch / (std::string{name} + ".csv")).string() +
                   " --vehicle semar_t --speed 30 --out " + (scratch / (std::string{name} + "_out.csv")).string());
    ASSERT_EQ(run.status, 0) << run.output;
  }
  const auto si = csv_rows(testing::read_file(scratch / "si_out.csv"));
  const auto units = csv_rows(testing::read_file(scratch / "units_out.csv"));
  ASSERT_EQ(si.size(), units.size());
  for (std::size_t row = 1; row < si.size(); ++row) {
    for (std::size_t column = 1; column < si[row].size(); ++column) {
      const double a = std::stod(si[row][column]), b = std::stod(units[row][column]);
      if (std::isnan(a)) continue;
      EXPECT_NEAR(a, b, 1e-6 * std::max(1.0, std::abs(a))) << si[0][column] << " at row " << row;
    }
  }
  // Linear between rows: half-way through the first ramp the pedal is half of its 0.25.
  const auto column_of = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(si[0].begin(), si[0].end(), name) - si[0].begin());
  };
  EXPECT_DOUBLE_EQ(std::stod(si[101][column_of("input_accelerator_pedal[-]")]), 0.125);  // t = 1 s, every 10th step
  EXPECT_DOUBLE_EQ(std::stod(si[101][0]), 1.0);
}

// What spreadsheets, pandas, MATLAB and loggers write, read as the plain CSV it means (an audit of 107
// exports): a German Excel's ';' with decimal commas, tab separation, a UTF-8 byte order mark, quoted
// headers, a leading '+', a space before the unit's bracket, trailing separators and rows of them,
// flags as True/FALSE/1.0, choices in any case. Each gives the inputs of the plain file, bit for bit.
TEST(ScenarioInputs, ACsvAsSpreadsheetsAndPandasWriteItReadsAsThePlainOne) {
  ScratchDirectory scratch{"scenario-inputs-exports"};
  const auto series_of = [&](const std::string& name, const std::string& text) {
    testing::write_file(scratch / name, text);
    return read_input_csv(scratch / name, emulator::VehicleInputs{});
  };
  const emulator::manoeuvres::InputSeries plain =
      series_of("plain.csv",
                "time[s],steering_wheel_angle[deg],accelerator_pedal[%],esc.active,direction\n0,0,0,0,drive\n"
                "0.5,45.5,12.5,1,drive\n1.25,90,50,0,reverse\n");
  const std::vector<std::pair<std::string, std::string>> exports = {
      {"german_excel.csv",
       "time[s];steering_wheel_angle[deg];accelerator_pedal[%];esc.active;direction\n0;0;0;0;drive\n"
       "0,5;45,5;12,5;1;drive\n1,25;90;50;0;reverse\n"},
      {"tabs.csv",
       "time[s]\tsteering_wheel_angle[deg]\taccelerator_pedal[%]\tesc.active\tdirection\n0\t0\t0\t0\tdrive\n"
       "0.5\t45.5\t12.5\t1\tdrive\n1.25\t90\t50\t0\treverse\n"},
      {"bom_quoted.csv",
       "\xEF\xBB\xBF\"time[s]\",\"steering_wheel_angle [deg]\",\"accelerator_pedal[%]\",\"esc.active\",\"direction\",\n"
       "+0,0,0,False,Drive,\n0.5,+45.5,12.5,TRUE,drive,\n1.25,90,50,0.0,REVERSE,\n,,,,,\n,,,,,\n"},
  };
  for (const auto& [name, text] : exports) {
    const emulator::manoeuvres::InputSeries read = series_of(name, text);
    ASSERT_EQ(read.time, plain.time) << name;
    for (std::size_t row = 0; row < plain.time.size(); ++row) {
      EXPECT_TRUE(same_inputs(read.inputs[row], plain.inputs[row])) << name << " row " << row;
    }
  }
}

// Values no car's input can have are a unit mistake, not a drive: a steering-wheel angle of 1e8 deg
// gave NaN states a fifth of a second in (and 3.8e93 m/s^2 in the summary), a pedal of 50 under [-]
// (meant as %) was full throttle. Refused at the cell with the input's range; and both friction
// columns at once, whose column order decided which one a wheel got, are refused at the second.
TEST(ScenarioInputs, AValueBeyondWhatTheInputCanBeAndAmbiguousOrUnreadableFilesAreRefusedWhereTheyAre) {
  ScratchDirectory scratch{"scenario-inputs-ranges"};
  const auto refusal = [&](const std::string& text) {
    testing::write_file(scratch / "bad.csv", text);
    try {
      read_input_csv(scratch / "bad.csv", emulator::VehicleInputs{});
    } catch (const InputCsvError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(refusal("time[s],steering_wheel_angle[deg]\n0,0\n1,1e8\n")
                .find("bad.csv:3:3: error: steering_wheel_angle: 1e8 is 1.74533e+06 rad, outside [-18.8496, "
                      "18.8496] rad"),
            std::string::npos)
      << refusal("time[s],steering_wheel_angle[deg]\n0,0\n1,1e8\n");
  EXPECT_NE(refusal("time[s],accelerator_pedal[]\n0,50\n")
                .find("bad.csv:2:3: error: accelerator_pedal: 50 is outside [0, 1], the input's range (a value in "
                      "%? the unit [%] says so)"),
            std::string::npos)
      << refusal("time[s],accelerator_pedal[]\n0,50\n");
  EXPECT_NE(refusal("time[s],road.friction_coefficient_front_left[-],road.friction_coefficient[-]\n0,0.1,1\n")
                .find("bad.csv:1:49: error: column road.friction_coefficient: road.friction_coefficient (all four "
                      "wheels) and road.friction_coefficient_<wheel> both set"),
            std::string::npos)
      << refusal("time[s],road.friction_coefficient_front_left[-],road.friction_coefficient[-]\n0,0.1,1\n");
  EXPECT_NE(refusal(",time[s],accelerator_pedal[-]\n0,0,0\n").find("pandas' index: write the CSV with index=False"),
            std::string::npos);
  EXPECT_NE(refusal("\xFF\xFEt\0i\0").find("bad.csv:1:1: error: the file is UTF-16 text"), std::string::npos);
  EXPECT_NE(refusal("time[s],accelerator_pedal[-]\r0,0\r1,0\r").find("lines end with CR alone"), std::string::npos);
  const std::string with_nul = std::string("time[s],accelerator_pedal[-]\n0,0\n") + '\0' + "1,0\n";
  EXPECT_NE(refusal(with_nul).find("bad.csv:3:1: error: time: '\\x001' is not a finite number"), std::string::npos)
      << "a NUL shown, not cutting the message: " << refusal(with_nul);
}

// A column the model uses only while another input says so (ESC pressures while esc.active, a torque
// in driver_torque mode) and that is not 0 where it is off is said, with its first row: a measured
// ESC may request with its flag clear, so it is not refused, but the run does not follow it there.
TEST(ScenarioInputs, AColumnTheModelIgnoresWhereItIsNotZeroIsAWarningAtItsFirstSuchRow) {
  ScratchDirectory scratch{"scenario-inputs-ignored"};
  testing::write_file(scratch / "esc.csv",
                      "time[s],esc.active,esc.brake_pressure_front_left[bar],driver_steering_torque[N*m]\n"
                      "0,0,0,0\n1,1,30,0\n2,0,30,2\n3,0,0,0\n");
  const InputCsvSource source{scratch / "esc.csv", emulator::VehicleInputs{}};
  ASSERT_EQ(source.warnings().size(), 2U);
  EXPECT_NE(source.warnings()[0].find("esc.csv:4: warning: esc.brake_pressure_front_left is not 0 in 1 row where "
                                      "esc.active is 0"),
            std::string::npos)
      << source.warnings()[0];
  EXPECT_NE(source.warnings()[1].find("driver_steering_torque is not 0 in 1 row where steering_mode is wheel_angle"),
            std::string::npos)
      << source.warnings()[1];
  testing::write_file(scratch / "fine.csv", "time[s],esc.active,esc.brake_pressure_front_left[bar]\n0,1,30\n1,0,0\n");
  EXPECT_TRUE(InputCsvSource(scratch / "fine.csv", emulator::VehicleInputs{}).warnings().empty());
}

// A 3 s drive logged in ms under a time[s] header runs 3000 s, within the span limit: a file of many
// rows whose times are all whole seconds at least 1 s apart says that ms need time[ms].
TEST(ScenarioInputs, TimesThatLookLikeMillisecondsUnderASecondsHeaderAreAWarning) {
  ScratchDirectory scratch{"scenario-inputs-ms"};
  std::string rows;
  for (int row = 0; row < 150; ++row) rows += std::to_string(row * 20) + ",0\n";
  testing::write_file(scratch / "ms.csv", "time[s],accelerator_pedal[-]\n" + rows);
  const InputCsvSource in_seconds{scratch / "ms.csv", emulator::VehicleInputs{}};
  ASSERT_EQ(in_seconds.warnings().size(), 1U);
  EXPECT_NE(in_seconds.warnings()[0].find("ms.csv:1: warning: all 150 times are whole seconds, at least 1 s apart: "
                                          "if they are milliseconds, the header is time[ms]"),
            std::string::npos)
      << in_seconds.warnings()[0];
  testing::write_file(scratch / "ms.csv", "time[ms],accelerator_pedal[-]\n" + rows);
  EXPECT_TRUE(InputCsvSource(scratch / "ms.csv", emulator::VehicleInputs{}).warnings().empty());
}

// Tire-level outputs on request: --signals names output signals, a per-wheel one without its wheel
// selecting all four; the CSV then has only those (after the inputs), and a typo is refused.
TEST(ScenarioInputs, SignalsSelectsTheTireLevelOutputsOfTheCsv) {
  ScratchDirectory scratch{"scenario-inputs-signals"};
  testing::write_file(scratch / "drive.csv",
                      "time[s],steering_wheel_angle[deg],accelerator_pedal[-]\n0,0,0.3\n2,30,0.3\n");
  const auto run = run_hilemu("scenario inputs --file " + (scratch / "drive.csv").string() +
                              " --vehicle semar_t --speed 40 --signals slip_angle,slip_ratio,tire_vertical_force,"
                              "tire_lateral_force_front_left --out " +
                              (scratch / "out.csv").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const auto rows = csv_rows(testing::read_file(scratch / "out.csv"));
  std::vector<std::string> outputs;
  for (const std::string& column : rows[0]) {
    if (column.rfind("slip_", 0) == 0 || column.rfind("tire_", 0) == 0) outputs.push_back(column);
  }
  EXPECT_EQ(outputs.size(), 13u);
  EXPECT_EQ(std::count(rows[0].begin(), rows[0].end(), "yaw_rate[rad/s]"), 0);
  EXPECT_EQ(std::count(rows[0].begin(), rows[0].end(), "slip_angle_rear_right[rad]"), 1);
  EXPECT_EQ(std::count(rows[0].begin(), rows[0].end(), "tire_lateral_force_front_left[N]"), 1);
  const auto typo = run_hilemu("scenario inputs --file " + (scratch / "drive.csv").string() +
                               " --vehicle semar_t --signals slip_angel --out " + (scratch / "typo.csv").string());
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.output.find("--signals: no output signal slip_angel (did you mean"), std::string::npos) << typo.output;
}

// Options an inputs run has no use for are refused (exit status 2, nothing written), not accepted and
// ignored: --junit (the run judges nothing, so a report could only ever say "passed") and the speed
// controller's (the pedal and the pressures come from the file, no controller acts on them).
TEST(ScenarioInputs, OptionsTheRunWouldIgnoreAreRefusedNotIgnored) {
  ScratchDirectory scratch{"scenario-inputs-ignored"};
  testing::write_file(scratch / "drive.csv", "time[s],accelerator_pedal[-]\n0,0.2\n1,0.2\n");
  const std::string command = "scenario inputs --file " + (scratch / "drive.csv").string() +
                              " --vehicle semar_t --out " + (scratch / "run.csv").string() + " ";
  const auto junit = run_hilemu(command + "--junit " + (scratch / "run.xml").string());
  EXPECT_EQ(junit.status, 2) << junit.output;
  EXPECT_NE(junit.output.find("--junit: scenario inputs judges nothing"), std::string::npos) << junit.output;
  EXPECT_FALSE(fs::exists(scratch / "run.xml"));
  EXPECT_FALSE(fs::exists(scratch / "run.csv"));
  for (const char* option : {"--driver seed002", "--no-feedforward", "--kp 100", "--ki 1", "--kd 0"}) {
    const auto run = run_hilemu(command + option);
    EXPECT_EQ(run.status, 2) << option << ": " << run.output;
    const std::string name = std::string{option}.substr(0, std::string{option}.find(' '));
    EXPECT_NE(run.output.find(name + ": scenario inputs has no speed controller"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(scratch / "run.csv")) << option;
  }
  const auto plain = run_hilemu(command);  // the same drive without them runs
  EXPECT_EQ(plain.status, 0) << plain.output;
}

// A recording directory (`hilemu run --record`) is read by its ticks.log, skipped ticks included: the
// offline run steps the model exactly as the replay's session does, tick by tick.
TEST(ScenarioInputs, ARecordingDecodesToTheInputsItsReplayStepsTheModelWith) {
  ScratchDirectory scratch{"scenario-inputs-recording"};
  const fs::path directory = scratch / "run";
  testing::record_in_process(directory, testing::load_schedule(testing::shipped_drive_log(), std::chrono::seconds(1)),
                             1000);
  const hil::Setup setup = load_setup({});
  std::vector<std::string> warnings;
  const InputSeries series = emulator::manoeuvres::read_input_series(*open_input_log(setup, directory, warnings));
  Outputs offline;
  emulator::manoeuvres::RunSettings settings;
  emulator::manoeuvres::run_inputs(series, 0.0, setup.parameters, settings, &offline);

  const ReplayInput input =
      read_recording_input(directory, read_config(directory / std::string{recording_config_file}), {});
  ASSERT_EQ(offline.kept.size(), input.last_tick + 2);
  const auto session = setup.make_session();
  TickWalk walk(input);
  while (const std::optional<TickWalk::Step> step = walk.next()) {
    const std::uint64_t tick = step->tick;
    session->tick(tick, step->frames);
    const VehicleOutputs& mine = offline.kept[tick + 1];
    for (const auto& signal : emulator::output_signals()) {
      ASSERT_TRUE(same_bits(signal.value(session->vehicle_outputs()), signal.value(mine)))
          << signal.name << " at tick " << tick;
    }
  }

  // The command takes the recording's DBC, mapping and options by itself: the same run.
  const auto run = run_hilemu("scenario inputs --file " + directory.string() + " --vehicle semar_t --every 1 --out " +
                              (scratch / "run.csv").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const auto rows = csv_rows(testing::read_file(scratch / "run.csv"));
  ASSERT_EQ(rows.size(), offline.kept.size() + 1);
  const auto speed =
      static_cast<std::size_t>(std::find(rows[0].begin(), rows[0].end(), "vehicle_speed[m/s]") - rows[0].begin());
  ASSERT_LT(speed, rows[0].size());
  EXPECT_EQ(rows.back()[speed], fmt::format("{:.9g}", offline.kept.back().vehicle_speed));

  // Its inputs are per tick of the recorded step: another --step is refused, not silently replaced.
  const auto stepped = run_hilemu("scenario inputs --file " + directory.string() +
                                  " --vehicle semar_t --step 0.002 --out " + (scratch / "stepped.csv").string());
  EXPECT_EQ(stepped.status, 2) << stepped.output;
  EXPECT_NE(stepped.output.find("--step 0.002 s: " + directory.string() + " recorded its inputs per tick of 0.001 s"),
            std::string::npos)
      << stepped.output;
  EXPECT_FALSE(fs::exists(scratch / "stepped.csv"));
}

// A measured drive is long: an hour at 1 kHz is 3.6 million rows. The CSV is read as the run takes
// its rows, so the memory the reader holds does not grow with them: 100 000 rows (17.6 MB as a series
// of VehicleInputs, 2.4 MB of text) cost the source and a cursor walking all of them less than 1 MiB.
TEST(ScenarioInputs, ACsvIsReadAsTheRunTakesItsRowsNotHeldWholeInMemory) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan's allocator does not report through mallinfo2";
#else
  ScratchDirectory scratch{"scenario-inputs-long"};
  {
    std::ofstream out(scratch / "long.csv");
    out << "time[s],steering_wheel_angle[deg],accelerator_pedal[-]\n";
    for (int i = 0; i < 100000; ++i) out << fmt::format("{:.3f},{:.2f},0.2\n", i * 0.001, (i % 1000) * 0.01);
  }
  const std::size_t before = mallinfo2().uordblks;
  std::size_t peak = before;
  InputCsvSource source{scratch / "long.csv", emulator::VehicleInputs{}};
  EXPECT_EQ(source.samples(), 100000U);
  EXPECT_DOUBLE_EQ(source.end_time(), 99.999);
  emulator::manoeuvres::InputCursor cursor{source};
  double last_angle = 0.0;
  for (int step = 0; step < 100000; ++step) {
    last_angle = cursor.at(step * 0.001).steering_wheel_angle;
    if (step % 1000 == 0) peak = std::max(peak, mallinfo2().uordblks);
  }
  EXPECT_NEAR(last_angle, 9.99 * std::numbers::pi / 180.0, 1e-12) << "the last row reached, in its unit";
  EXPECT_LT(peak - before, std::size_t{1} << 20);
#endif
}

// A CAN log is decoded tick by tick as the run takes its samples: what the source holds is the log's
// frames, not the inputs of every tick (176 bytes each, 630 MB for an hour at 1 kHz). The shipped 60 s
// drive (18 000 frames) as 59 992 samples through a cursor grows the heap by less than 1 MiB, where
// the series of them is 10.6 MB; the samples are those of the series, bit for bit.
TEST(ScenarioInputs, ACanLogIsDecodedAsTheRunTakesItsTicksNotHeldAsInputsPerTick) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan's allocator does not report through mallinfo2";
#else
  const hil::Setup setup = load_setup({});
  const auto step_ns = setup.make_session()->step().count();
  ReplayInput input = read_plain_log(testing::shipped_drive_log(), *setup.database, step_ns, {});
  LogInputSource whole{setup, input};
  const InputSeries series = emulator::manoeuvres::read_input_series(whole);
  ASSERT_EQ(series.time.size(), 59992U) << "ticks 0 .. 59 991, the last frame's";

  const std::size_t before = mallinfo2().uordblks;
  std::size_t peak = before;
  LogInputSource source{setup, std::move(input)};
  EXPECT_EQ(source.samples(), series.time.size());
  EXPECT_EQ(source.end_time(), series.end_time);
  emulator::manoeuvres::InputCursor cursor{source};
  for (std::size_t step = 0; step < series.time.size(); ++step) {
    ASSERT_TRUE(same_inputs(cursor.at(series.time[step]), series.inputs[step])) << "sample " << step;
    if (step % 1000 == 0) peak = std::max(peak, mallinfo2().uordblks);
  }
  EXPECT_LT(peak - before, std::size_t{1} << 20);
#endif
}

// The rows are checked when the source is made, before a run begins, and read again as it runs: a
// file that changes in between (fewer rows, or as many with another value) is refused where the change
// shows, before a changed row reaches the run, not run with other inputs.
TEST(ScenarioInputs, ACsvThatChangesBetweenTheCheckAndTheRunIsRefusedWhereItShows) {
  ScratchDirectory scratch{"scenario-inputs-changed"};
  const fs::path file = scratch / "drive.csv";
  // The refusal met while taking every row, and how many rows the run got before it.
  std::size_t taken = 0;
  const auto refusal_of = [&](InputCsvSource& source) {
    double time = 0.0;
    emulator::VehicleInputs inputs;
    taken = 0;
    try {
      while (source.next(time, inputs)) ++taken;
    } catch (const InputCsvError& error) {
      return std::string{error.what()};
    }
    return fmt::format("all {} rows read", taken);
  };
  testing::write_file(file, "time[s],accelerator_pedal[-]\n0,0.1\n1,0.2\n2,0.3\n");
  InputCsvSource shorter{file, emulator::VehicleInputs{}};
  testing::write_file(file, "time[s],accelerator_pedal[-]\n0,0.1\n1,0.2\n");
  const std::string lost_row = refusal_of(shorter);
  EXPECT_NE(lost_row.find("drive.csv:3:1: error: the file changed while it was read: 3 rows at first, 2 now"),
            std::string::npos)
      << lost_row;
  InputCsvSource same_count{file, emulator::VehicleInputs{}};
  testing::write_file(file, "time[s],accelerator_pedal[-]\n0,0.1\n1,0.7\n");
  const std::string other_value = refusal_of(same_count);
  EXPECT_NE(other_value.find(
                "drive.csv:2:1: error: the file changed while it was read: rows 1 to 2 are not those read first"),
            std::string::npos)
      << other_value;
  // A change is found before any row of its block reaches the run: 1000 rows, row 600 changed; the
  // run got the two blocks before it (512 rows), none of the block of rows 513 to 768.
  std::string rows = "time[s],accelerator_pedal[-]\n";
  for (int i = 0; i < 1000; ++i) rows += fmt::format("{},0.1\n", i);
  testing::write_file(file, rows);
  InputCsvSource long_file{file, emulator::VehicleInputs{}};
  const std::string row_600 = "\n599,0.1\n";
  rows.replace(rows.find(row_600), row_600.size(), "\n599,0.2\n");
  testing::write_file(file, rows);
  const std::string changed_row = refusal_of(long_file);
  EXPECT_NE(changed_row.find(
                "drive.csv:514:1: error: the file changed while it was read: rows 513 to 768 are not those read first"),
            std::string::npos)
      << changed_row;
  EXPECT_EQ(taken, 2 * InputCsvSource::rows_per_block);
  testing::write_file(file, "time[s],accelerator_pedal[-]\n0,0.1\n1,0.2\n");
  InputCsvSource broken{file, emulator::VehicleInputs{}};
  testing::write_file(file, "time[s],accelerator_pedal[-]\n0,0.1\n1,x\n");
  EXPECT_NE(refusal_of(broken).find(": error: "), std::string::npos) << "an InputCsvError";
  EXPECT_THROW(InputCsvSource(file, emulator::VehicleInputs{}), InputCsvError)
      << "the broken file is refused when the source is made";
}

// Only a regular file can be read twice; a FIFO would block the reader and a device never end
// (/dev/zero named drive.csv read 3 GB until out of memory before). A line longer than any row is
// refused with its line, without being kept.
TEST(ScenarioInputs, ACsvIsARegularFileWithLinesOfAtMost64KiB) {
  ScratchDirectory scratch{"scenario-inputs-files"};
  const auto refusal = [](const fs::path& file) {
    try {
      InputCsvSource source{file, emulator::VehicleInputs{}};
    } catch (const InputCsvError& error) {
      return std::string{error.what()};
    }
    return std::string{"read"};
  };
  const fs::path fifo = scratch / "fifo.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(refusal(fifo).find("fifo.csv: error: is a FIFO (named pipe), not a regular file"), std::string::npos)
      << refusal(fifo);
  fs::create_symlink("/dev/zero", scratch / "zero.csv");
  EXPECT_NE(refusal(scratch / "zero.csv").find("zero.csv: error: is a character device, not a regular file"),
            std::string::npos)
      << refusal(scratch / "zero.csv");
  testing::write_file(scratch / "long_line.csv",
                      "time[s],accelerator_pedal[-]\n0," + std::string(70000, '1') + "\n1,0.2\n");
  EXPECT_NE(refusal(scratch / "long_line.csv").find("long_line.csv:2:1: error: line longer than 64 KiB"),
            std::string::npos)
      << refusal(scratch / "long_line.csv");
}

}  // namespace
}  // namespace hilemu::hil

namespace hilemu::hil {
namespace {

// A drive's span is bounded as a replay's (3600 s unless --max-duration moves it): a CAN log's inputs
// are held per tick (176 bytes each), and a CSV whose times are in ms under a [s] header would run
// for days (1e9 s: 1e12 steps). The refusal names the row and the option.
TEST(ScenarioInputs, ADriveLongerThanMaxDurationIsRefusedAtItsLineAndTheLimitMoves) {
  ScratchDirectory scratch{"scenario-inputs-span"};
  std::string log;
  for (int i = 0; i <= 30; ++i) log += fmt::format("({:.6f}) vcan0 100#0000000000000000\n", 1700000000.0 + 0.1 * i);
  testing::write_file(scratch / "drive.log", log);
  const auto run = [&](const std::string& file, const std::string& options) {
    return run_hilemu("scenario inputs --file " + (scratch / file).string() + " --vehicle semar_t --out " +
                      (scratch / "out.csv").string() + options);
  };
  const auto refused = run("drive.log", " --max-duration 2");
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("drive.log:22:2: error: this frame is at tick 2100"), std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find("more than the limit of 2 s (--max-duration S to allow more)"), std::string::npos)
      << refused.output;
  EXPECT_EQ(run("drive.log", " --max-duration 4").status, 0);
  testing::write_file(scratch / "ms.csv", "time[s],accelerator_pedal[-]\n0,0.1\n1000,0.2\n1000000000,0.2\n");
  const auto csv = run("ms.csv", "");
  EXPECT_EQ(csv.status, 2) << csv.output;
  EXPECT_NE(csv.output.find("ms.csv:4:1: error: time 1e+09 s is beyond the limit of 3600 s of a drive "
                            "(--max-duration S to allow more; a time in ms needs the header time[ms])"),
            std::string::npos)
      << csv.output;
  testing::write_file(scratch / "short.csv", "time[s],accelerator_pedal[-]\n0,0.1\n2.5,0.1\n");
  const auto shorter = run("short.csv", " --max-duration 2");
  EXPECT_EQ(shorter.status, 2) << shorter.output;
  EXPECT_NE(shorter.output.find("short.csv:3:1: error: time 2.5 s is beyond the limit of 2 s"), std::string::npos)
      << shorter.output;
  const auto longer = run("short.csv", " --max-duration 3");
  EXPECT_EQ(longer.status, 0) << longer.output;
  EXPECT_NE(longer.output.find("2.5 s simulated (2500 steps)"), std::string::npos) << longer.output;
  EXPECT_EQ(run("short.csv", " --max-duration 0").status, 2);
}

}  // namespace
}  // namespace hilemu::hil
