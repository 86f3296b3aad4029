// Preset files: all four seed presets load; every kind of bad file is refused with file:line and the key,
// every numeric key outside its documented physical range too.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include <unistd.h>
#include <sstream>

#include "emulator/parameter_loader.hpp"
#include "emulator/tires/tir_file.hpp"
#include "tests/emulator/test_support.hpp"

namespace hilemu::emulator {
namespace {

std::string preset_text(const std::string& name) {
  std::ifstream file{std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/" + name + ".toml"};
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text) {
  try {
    parse_vehicle_parameters(text, "bad.toml");
  } catch (const ParameterError& error) {
    return error.what();
  }
  return "no error";
}

TEST(ParameterLoader, EverySeedPresetLoadsWithSiUnits) {
  for (const char* name : testing::all_presets) {
    const VehicleParameters p = testing::preset(name);
    EXPECT_EQ(p.name, name);
    EXPECT_GT(p.total_mass(), 900.0) << name;
    EXPECT_GT(p.brakes.torque_per_pressure_front, 1e-5) << "bar converted to Pa for " << name;
  }
  const VehicleParameters s90 = testing::preset("volvo_s90");
  EXPECT_DOUBLE_EQ(s90.total_mass(), 1995.0);                                                      // seed 002 Table A.1
  EXPECT_NEAR(s90.powertrain.combustion.max_speed, 5000.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);  // rpm -> rad/s
  EXPECT_EQ(s90.powertrain.layout, DriveLayout::all_wheel_drive);
}

TEST(ParameterLoader, IntegerValuesAreAcceptedAsNumbers) {
  const std::string text = replace(preset_text("semar_t"), "sprung_mass_kg = 1400.0", "sprung_mass_kg = 1400");
  EXPECT_DOUBLE_EQ(parse_vehicle_parameters(text, "int.toml").chassis.sprung_mass, 1400.0);
}

TEST(ParameterLoader, MisspelledTableIsAnUnknownKeyWithSuggestion) {
  const std::string message = error_of(replace(preset_text("semar_t"), "[chassis]", "[chasis]"));
  EXPECT_NE(message.find("unknown key 'chasis'; did you mean 'chassis'?"), std::string::npos) << message;
}

TEST(ParameterLoader, UnknownKeyIsAnErrorWithLineAndClosestKey) {
  const std::string text = replace(preset_text("semar_t"), "sprung_mass_kg = 1400.0", "sprung_mas_kg = 1400.0");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("bad.toml:"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key 'chassis.sprung_mas_kg'"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'chassis.sprung_mass_kg'"), std::string::npos) << message;
}

TEST(ParameterLoader, NegativeMassIsRefusedWithItsLocation) {
  const std::string text = replace(preset_text("semar_t"), "sprung_mass_kg = 1400.0", "sprung_mass_kg = -1400.0");
  const std::string message = error_of(text);
  // the key is on line 12 of semar_t.toml
  EXPECT_NE(message.find("bad.toml:12:"), std::string::npos) << message;
  EXPECT_NE(message.find("chassis.sprung_mass_kg"), std::string::npos) << message;
  EXPECT_NE(message.find("must be within [50, 60000] kg"), std::string::npos) << message;
}

TEST(ParameterLoader, ZeroWheelbaseAndZeroFrictionAreRefused) {
  EXPECT_NE(error_of(replace(preset_text("b_segment"), "cg_to_front_axle_m = 1.056", "cg_to_front_axle_m = 0"))
                .find("chassis.cg_to_front_axle_m = 0 is not physically possible"),
            std::string::npos);
  EXPECT_NE(error_of(replace(preset_text("volvo_s90"), "drag_coefficient = 0.29", "drag_coefficient = -0.29"))
                .find("aero.drag_coefficient"),
            std::string::npos);
  EXPECT_NE(error_of(replace(preset_text("semar_t"), "ratio = 16.0", "ratio = 0.0")).find("steering.ratio"),
            std::string::npos);
}

TEST(ParameterLoader, MissingKeyWrongTypeAndSyntaxErrorsNameTheProblem) {
  EXPECT_NE(
      error_of(replace(preset_text("semar_t"), "track_rear_m = 1.3 ", "")).find("missing key 'chassis.track_rear_m'"),
      std::string::npos);
  EXPECT_NE(error_of(replace(preset_text("semar_t"), "track_rear_m = 1.3 ", "track_rear_m = \"wide\" "))
                .find("chassis.track_rear_m: expected a number"),
            std::string::npos);
  const std::string syntax = error_of(replace(preset_text("semar_t"), "track_rear_m = 1.3 ", "track_rear_m = = 1.3 "));
  EXPECT_NE(syntax.find("bad.toml:18:"), std::string::npos) << syntax;
  EXPECT_NE(error_of(replace(preset_text("semar_t"), "model = \"dugoff\"", "model = \"brush\"")).find("not one of"),
            std::string::npos);
}

TEST(ParameterLoader, KeysOfAnotherPowertrainTypeAreRejected) {
  std::string text = preset_text("semar_t") + "\n[powertrain.combustion]\nidle_speed_rpm = 800.0\n";
  EXPECT_NE(error_of(text).find("not used"), std::string::npos) << error_of(text);
}

TEST(ParameterLoader, PhysicallyUnstableBodyIsRefused) {
  // Springs at the softest a preset may have, too soft for the sprung mass's gravity roll moment
  // without anti-roll bars: the body would fall over.
  std::string text =
      replace(preset_text("semar_t"), "spring_rate_front_n_per_m = 18000.0", "spring_rate_front_n_per_m = 1000.0");
  text = replace(text, "spring_rate_rear_n_per_m = 18000.0", "spring_rate_rear_n_per_m = 1000.0");
  text = replace(text, "anti_roll_bar_front_n_m_per_rad = 60000.0", "anti_roll_bar_front_n_m_per_rad = 0.0");
  text = replace(text, "anti_roll_bar_rear_n_m_per_rad = 46000.0", "anti_roll_bar_rear_n_m_per_rad = 0.0");
  EXPECT_NE(error_of(text).find("fall over"), std::string::npos) << error_of(text);
}

TEST(ParameterLoader, InternalStepTooLongForTheWheelDynamicsIsRefused) {
  const std::string message =
      error_of(replace(preset_text("volvo_s90"), "max_internal_step_s = 0.001", "max_internal_step_s = 0.005"));
  EXPECT_NE(message.find("too long for this tire/wheel combination"), std::string::npos) << message;
}

// The 1-based line of the first occurrence of `needle` in `text`.
std::size_t line_of(const std::string& text, const std::string& needle) {
  return 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find(needle)), '\n');
}

// Issue 10 point 6: finite but degenerate values that the model integrated into NaN while the bench
// kept broadcasting zeros. Each is refused at its own line, naming the key and the accepted range.
TEST(ParameterRanges, TheDegenerateValuesOfIssueTenAreRefusedAtTheirKey) {
  struct Case {
    std::string from;
    std::string to;
    std::string expected;
  };
  const Case cases[] = {
      {"cg_to_front_axle_m = 0.95", "cg_to_front_axle_m = 1e-300",
       "chassis.cg_to_front_axle_m = 1e-300 is not physically possible: must be within [0.1, 10] m"},
      {"cg_to_rear_axle_m = 0.95", "cg_to_rear_axle_m = 1e-300",
       "chassis.cg_to_rear_axle_m = 1e-300 is not physically possible: must be within [0.1, 10] m"},
      {"radius_m = 0.28", "radius_m = 1e-300",
       "wheels.radius_m = 1e-300 is not physically possible: must be within [0.1, 1.5] m"},
      {"roll_centre_height_front_m = 0.0", "roll_centre_height_front_m = 1e300",
       "suspension.roll_centre_height_front_m = 1e+300 is not physically possible: must be within [-1, 5] m"},
  };
  for (const Case& c : cases) {
    const std::string text = replace(preset_text("semar_t"), c.from, c.to);
    const std::string message = error_of(text);
    EXPECT_EQ(message.find("bad.toml:" + std::to_string(line_of(text, c.to)) + ":"), 0U) << message;
    EXPECT_NE(message.find(": error: " + c.expected), std::string::npos) << message;
  }
}

// Where a key's value starts in `text` and how long it is: the number after `key =` in the key's
// table, or the first element of an array there. npos when the table does not have the key.
std::pair<std::size_t, std::size_t> value_of(const std::string& text, const std::string& table,
                                             const std::string& key) {
  const std::size_t header = text.find("\n[" + table + "]\n");
  if (header == std::string::npos) return {std::string::npos, 0};
  const std::size_t end = text.find("\n[", header + 1);
  for (std::size_t at = text.find('\n' + key, header); at < end; at = text.find('\n' + key, at + 1)) {
    std::size_t position = at + 1 + key.size();
    while (text[position] == ' ') ++position;
    if (text[position] != '=') continue;
    position = text.find_first_not_of(" [", position + 1);
    return {position, text.find_first_of(" ,]#\n", position) - position};
  }
  return {std::string::npos, 0};
}

struct EditedPreset {
  std::string text;
  std::size_t line = 0;  // of the edited value
};

// `text` with the value of `key` replaced by `value`, and the line of that value; none when `text` lacks the key.
std::optional<EditedPreset> edited(std::string text, const std::string& key, const std::string& value) {
  const std::size_t dot = key.rfind('.');
  const auto [position, length] = value_of(text, key.substr(0, dot), key.substr(dot + 1));
  if (position == std::string::npos) return std::nullopt;
  const std::size_t line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(position), '\n');
  return EditedPreset{text.replace(position, length, value), line};
}

// The shipped preset that has `key` (the electric, Dugoff semar_t first; volvo_s90 has the engine,
// the all-wheel drive and the Magic Formula), with its value replaced by `value`.
EditedPreset preset_with(const std::string& key, const std::string& value) {
  for (const char* name : {"semar_t", "volvo_s90", "b_segment"}) {
    if (std::optional<EditedPreset> result = edited(preset_text(name), key, value)) return *result;
  }
  // No shipped car has a limited-slip differential (volvo_s90 has what the production car has, open
  // ones): its keys are checked on volvo_s90 with both axles made limited-slip.
  if (key.starts_with("differential.")) {
    std::string text = preset_text("volvo_s90");
    const std::string open = "front = \"open\"\nrear = \"open\"\n";
    text.replace(text.find(open), open.size(),
                 "front = \"limited_slip\"\nrear = \"limited_slip\"\nfront_torque_bias_ratio = 2.5\n"
                 "front_preload_n_m = 50.0\nrear_torque_bias_ratio = 2.5\nrear_preload_n_m = 50.0\n");
    if (std::optional<EditedPreset> result = edited(std::move(text), key, value)) return *result;
  }
  // No shipped car sets camber (their validation is without it): its optional keys are checked on
  // volvo_s90, whose Magic Formula tire responds to camber.
  if (key.find("camber") != std::string::npos) {
    std::string text = preset_text("volvo_s90");
    const std::string table = "[suspension]\n";
    text.insert(text.find(table) + table.size(),
                "static_camber_front_deg = -0.5\nstatic_camber_rear_deg = -1.0\nroll_camber_front = 0.8\n"
                "roll_camber_rear = 0.6\n");
    if (std::optional<EditedPreset> result = edited(std::move(text), key, value)) return *result;
  }
  ADD_FAILURE() << "no shipped preset has " << key;
  return {};
}

// volvo_s90 with a dry Magic Formula row whose coefficient `index` (B, C, D, E) is `value`.
EditedPreset magic_formula_with(std::size_t index, const std::string& value) {
  std::array<std::string, 4> row{"10.0", "1.9", "1.0", "0.97"};
  row[index] = value;
  std::string text = preset_text("volvo_s90") + "\n[tires.magic_formula]\ndry = [" + row[0] + ", " + row[1] + ", " +
                     row[2] + ", " + row[3] + "]\n";
  const std::size_t line = line_of(text, "dry = [");
  return {std::move(text), line};
}

std::string toml_number(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  const std::string written = text.str();
  return written.find_first_of(".en") == std::string::npos ? written + ".0" : written;
}

// Every numeric key refuses NaN, both infinities and a value just outside each end of its range, at
// the key's own line; a key whose lower bound is excluded refuses the bound itself.
TEST(ParameterRanges, EveryKeyRefusesNonFiniteValuesAndValuesOutsideItsRange) {
  const std::vector<ParameterRange> ranges = parameter_ranges();
  ASSERT_GT(ranges.size(), 90U);
  for (const ParameterRange& range : ranges) {
    const double margin = 1e-6 * std::max(1.0, std::abs(range.minimum));
    const double below = range.minimum_excluded ? range.minimum : range.minimum - margin;
    const double above = range.maximum + 1e-6 * std::max(1.0, std::abs(range.maximum));
    const bool magic_formula = range.key.starts_with("tires.magic_formula ");
    const std::size_t coefficient = magic_formula ? std::string{"BCDE"}.find(range.key.back()) : 0;
    for (const std::string& value :
         {toml_number(below), toml_number(above), std::string{"nan"}, std::string{"inf"}, std::string{"-inf"}}) {
      const EditedPreset edited =
          magic_formula ? magic_formula_with(coefficient, value) : preset_with(range.key, value);
      if (edited.text.empty()) continue;
      const std::string message = error_of(edited.text);
      const std::string named = magic_formula ? "tires.magic_formula.dry " + std::string{range.key.back()} : range.key;
      const bool finite = !value.ends_with("nan") && !value.ends_with("inf");
      EXPECT_EQ(message.find("bad.toml:" + std::to_string(edited.line) + ":"), 0U) << message;
      EXPECT_NE(message.find(": error: " + named + (finite ? " = " + value.substr(0, 1) : ": value must be finite")),
                std::string::npos)
          << value << ": " << message;
      EXPECT_EQ(message.find("is not physically possible: must be within") != std::string::npos, finite) << message;
    }
  }
}

// Each steering key within its range, yet together (a light column under heavy active damping) a
// mode explicit RK4 cannot follow at 1 ms: semar_t's outputs were NaN within a second. Refused at the
// [steering] table; the same column with the shipped damping is accepted.
TEST(ParameterValidation, ASteeringColumnTooFastForTheInternalStepIsRefused) {
  const std::string light =
      replace(preset_text("semar_t"), "column_inertia_kg_m2 = 0.05", "column_inertia_kg_m2 = 0.005");
  EXPECT_EQ(error_of(light), "no error");
  const std::string text = replace(light, "assist_damping_n_m_s_per_rad = 3.0", "assist_damping_n_m_s_per_rad = 100.0");
  const std::string message = error_of(text);
  EXPECT_EQ(message.find("bad.toml:" + std::to_string(line_of(text, "[steering]")) +
                         ":1: error: steering: the "
                         "steering column's fastest mode"),
            0U)
      << message;
  EXPECT_NE(message.find("too fast for an internal step of 0.001 s"), std::string::npos) << message;
}

// Single keys at an end of their range that still combine into a mode the internal step cannot
// follow (each made NaN outputs in a step steer): a car's body on a 1 kg m^2 pitch inertia, and the
// bicycle model's yaw on a 1 kg m^2 yaw inertia at its 2 m/s speed floor.
TEST(ParameterValidation, BodyAndBicycleModesTooFastForTheInternalStepAreRefused) {
  const std::string pitch =
      replace(preset_text("semar_t"), "pitch_inertia_kg_m2 = 1263.5", "pitch_inertia_kg_m2 = 1.0");
  const std::string pitch_message = error_of(pitch);
  EXPECT_EQ(pitch_message.find("bad.toml:" + std::to_string(line_of(pitch, "pitch_inertia_kg_m2")) + ":"), 0U)
      << pitch_message;
  EXPECT_NE(pitch_message.find("error: chassis.pitch_inertia_kg_m2: the body's pitch mode on springs, dampers and "
                               "stops (6098 1/s) is too fast for an internal step of 0.001 s"),
            std::string::npos)
      << pitch_message;

  const std::string yaw =
      replace(preset_text("bicycle_carsim"), "yaw_inertia_kg_m2 = 1536.7", "yaw_inertia_kg_m2 = 1.0");
  const std::string yaw_message = error_of(yaw);
  EXPECT_EQ(yaw_message.find("bad.toml:" + std::to_string(line_of(yaw, "min_speed_m_per_s")) + ":"), 0U) << yaw_message;
  EXPECT_NE(yaw_message.find("the bicycle model's lateral and yaw modes at this floor speed"), std::string::npos)
      << yaw_message;
}

// Every shipped preset lies inside every range (a range too narrow for a real car would refuse it).
TEST(ParameterRanges, EveryShippedPresetValueIsInsideItsRange) {
  for (const char* name : testing::all_presets) {
    EXPECT_NO_THROW(load_preset(name)) << name;
  }
}

// docs/model.md lists every range the loader checks, with the same unit and bounds.
TEST(ParameterRanges, DocumentationListsEveryRangeWithItsBounds) {
  std::ifstream file{std::string{HILEMU_SOURCE_DIR} + "/docs/model.md"};
  std::map<std::string, std::vector<std::string>> rows;
  for (std::string line; std::getline(file, line);) {
    if (!line.starts_with("| `")) continue;
    std::vector<std::string> cells;
    std::stringstream row{line.substr(1)};
    for (std::string cell; std::getline(row, cell, '|');) {
      std::erase(cell, '`');
      cell.erase(0, cell.find_first_not_of(' '));
      cell.erase(cell.find_last_not_of(' ') + 1);
      cells.push_back(cell);
    }
    if (cells.size() >= 4) rows[cells[0]] = cells;
  }
  for (const ParameterRange& range : parameter_ranges()) {
    const auto found = rows.find(range.key);
    ASSERT_NE(found, rows.end()) << range.key << " has no row in docs/model.md";
    const std::vector<std::string>& cells = found->second;
    EXPECT_EQ(cells[1], range.unit) << range.key;
    const std::string& interval = cells[2];
    ASSERT_GE(interval.size(), 5U) << range.key;
    EXPECT_EQ(interval.front(), range.minimum_excluded ? '(' : '[') << range.key << ": " << interval;
    EXPECT_EQ(interval.back(), ']') << range.key << ": " << interval;
    const std::size_t comma = interval.find(',');
    EXPECT_EQ(std::strtod(interval.substr(1, comma - 1).c_str(), nullptr), range.minimum) << range.key;
    EXPECT_EQ(std::strtod(interval.substr(comma + 1).c_str(), nullptr), range.maximum) << range.key;
    EXPECT_FALSE(cells[3].empty()) << range.key << " has no reason";
  }
}

std::string validation_error_of(const VehicleParameters& parameters) {
  try {
    validate_vehicle_parameters(parameters);
  } catch (const ParameterError& error) {
    return error.what();
  }
  return "no error";
}

// A preset written for the Magic Formula (no explicit stiffnesses) switched to Dugoff after loading,
// as `hilemu scenario --tire dugoff` does, would be a car without grip that never stops: the check
// names the keys it lacks and points at the file's [tires] table (line 46 of volvo_s90.toml).
TEST(ParameterValidation, TireStiffnessesTheTireModelNeedsMustBeInTheFile) {
  VehicleParameters volvo = testing::preset("volvo_s90");
  volvo.tires.model = TireModelKind::dugoff;
  const std::string message = validation_error_of(volvo);
  EXPECT_NE(message.find("volvo_s90.toml:46:1: error: tires: the dugoff tire model needs "
                         "tires.cornering_stiffness_front_n_per_rad"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("tires.longitudinal_stiffness_rear_n"), std::string::npos) << message;
  volvo.tires.model = TireModelKind::saturating;
  EXPECT_NE(validation_error_of(volvo).find("the saturating tire model needs"), std::string::npos);
  volvo.tires.model = TireModelKind::magic_formula;
  EXPECT_EQ(validation_error_of(volvo), "no error");
  // Parameters built in code have no file: the zero stiffness itself is refused.
  VehicleParameters in_code = volvo;
  in_code.key_locations.clear();
  in_code.source_file.clear();
  in_code.tires.model = TireModelKind::dugoff;
  EXPECT_NE(validation_error_of(in_code).find("parameters: error: tires.cornering_stiffness_front_n_per_rad: 0 N/rad"),
            std::string::npos)
      << validation_error_of(in_code);
}

// A slip stiffness below twice the wheel load could not reach the friction limit before 50 % slip.
TEST(ParameterValidation, ATireStiffnessNoRoadTireHasIsRefusedAtItsLine) {
  const std::string text = replace(preset_text("semar_t"), "cornering_stiffness_front_n_per_rad = 40000.0",
                                   "cornering_stiffness_front_n_per_rad = 5000.0");
  const std::string message = error_of(text);
  const std::size_t line = 1 + std::count(text.begin(), text.begin() + text.find("cornering_stiffness_front"), '\n');
  EXPECT_NE(message.find("bad.toml:" + std::to_string(line) + ":"), std::string::npos) << message;
  EXPECT_NE(message.find("tires.cornering_stiffness_front_n_per_rad: 5000 N/rad is not physically possible with the "
                         "dugoff tire model: it must be at least twice the static wheel load, 7600 N/rad"),
            std::string::npos)
      << message;
}

// Checks across keys point at a key too, not only at the file.
TEST(ParameterValidation, CrossFieldProblemsCarryTheLineOfTheirKey) {
  const std::string text =
      replace(preset_text("volvo_s90"), "max_internal_step_s = 0.001", "max_internal_step_s = 0.005");
  const std::size_t line = 1 + std::count(text.begin(), text.begin() + text.find("max_internal_step_s"), '\n');
  EXPECT_NE(error_of(text).find("bad.toml:" + std::to_string(line) + ":"), std::string::npos) << error_of(text);
  EXPECT_NE(error_of(text).find(": error: integration.max_internal_step_s: 0.005 s is too long"), std::string::npos)
      << error_of(text);
}

// Camber changes nothing on a tire model without camber sensitivity (Dugoff, saturating, seed 002's
// Magic Formula): set there it would be silently ignored, so it is refused at its line.
TEST(ParameterLoader, CamberIsRefusedForATireModelThatDoesNotRespondToIt) {
  std::string text = preset_text("semar_t");
  const std::string table = "[suspension]\n";
  text.insert(text.find(table) + table.size(), "static_camber_front_deg = -1.0\n");
  const std::string message = error_of(text);
  EXPECT_EQ(message.find("bad.toml:" + std::to_string(line_of(text, "static_camber_front_deg")) + ":"), 0U) << message;
  EXPECT_NE(message.find("suspension.static_camber_front_deg: not used with this vehicle's tires.model (only a Magic "
                         "Formula 5.2 / 6.1 tire responds to camber); remove it"),
            std::string::npos)
      << message;
}

// tires.aligning_torque = "tir" takes the kingpin torque from the .tir file's MF 5.2 or 6.1 aligning
// moment. Where there is none to take (another tire model, the bicycle's single track) it would silently
// fall back to the trail model: refused at its line instead, with what to do.
TEST(ParameterLoader, AligningTorqueFromTheTirFileIsRefusedWhereThereIsNoTirMoment) {
  const std::string key = "aligning_torque = \"tir\"\n";
  const auto with_key = [&](std::string text) { return text.insert(text.find("[tires]\n") + 8, key); };
  EXPECT_EQ(parse_vehicle_parameters(with_key(preset_text("volvo_s90")), "ok.toml").tires.aligning_torque,
            AligningTorqueSource::tir);
  EXPECT_EQ(testing::preset("volvo_s90").tires.aligning_torque, AligningTorqueSource::trail) << "the default";

  const std::string dugoff = with_key(preset_text("semar_t"));
  std::string message = error_of(dugoff);
  EXPECT_EQ(message.find("bad.toml:" + std::to_string(line_of(dugoff, "aligning_torque")) + ":"), 0U) << message;
  EXPECT_NE(message.find("tires.aligning_torque: 'tir' takes the aligning moment from the tire's .tir file: it needs "
                         "the magic_formula_6 tire model (this vehicle's is dugoff); use 'trail'"),
            std::string::npos)
      << message;

  const std::string bicycle =
      replace(with_key(preset_text("volvo_s90")), "model = \"two_track\"", "model = \"bicycle\"");
  EXPECT_NE(error_of(bicycle).find("the bicycle model has one tire per axle"), std::string::npos) << error_of(bicycle);

  const std::string misspelt = replace(with_key(preset_text("volvo_s90")), "\"tir\"", "\"tyre\"");
  EXPECT_NE(error_of(misspelt).find("tires.aligning_torque: 'tyre' is not one of trail, tir"), std::string::npos)
      << error_of(misspelt);

  // An MF 5.2 file (PAC2002, the most common kind) has its own aligning moment: loaded, and its moment taken.
  MagicFormulaCoefficientSet mf52 = *testing::preset("volvo_s90").tires.tir;
  mf52.version = MagicFormulaVersion::mf52;
  mf52.fittyp = 6;
  mf52.PKY6 = 0.0;  // 6.1's, warned in a 5.2 file
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "hilemu_aligning_mf52.tir";
  std::ofstream{file} << write_tir(mf52);
  const VehicleParameters old_file =
      parse_vehicle_parameters(with_key(replace(preset_text("volvo_s90"), "tir_file = \"volvo_s90_245_45r18.tir\"",
                                                "tir_file = \"" + file.string() + "\"")),
                               "ok.toml");
  std::filesystem::remove(file);
  EXPECT_EQ(old_file.tires.aligning_torque, AligningTorqueSource::tir);
  EXPECT_EQ(old_file.tires.tir->version, MagicFormulaVersion::mf52);
  EXPECT_TRUE(old_file.tires.tir_warnings.empty()) << old_file.tires.tir_warnings.front();
}

// A .tir file of another tire (another size, a truck's load class) would run and give nonsense grip and
// stiffness: warned at the tires.tir_file key, the shipped pairing of car and file stays silent.
TEST(ParameterLoader, ATirFileForAnotherTireSizeOrLoadClassIsWarnedAtItsKey) {
  EXPECT_TRUE(testing::preset("volvo_s90").tires.tir_warnings.empty())
      << testing::preset("volvo_s90").tires.tir_warnings.front();
  const std::string larger = replace(preset_text("volvo_s90"), "radius_m = 0.3433", "radius_m = 0.3600");
  const VehicleParameters wheels = parse_vehicle_parameters(larger, "car.toml");
  ASSERT_EQ(wheels.tires.tir_warnings.size(), 1U);
  // At the key's value: column 12, after "tir_file = ".
  EXPECT_EQ(wheels.tires.tir_warnings[0],
            "car.toml:" + std::to_string(line_of(larger, "tir_file =")) +
                ":12: warning: tires.tir_file: wheels.radius_m = 0.36 m against the file's UNLOADED_RADIUS = 0.3513 m: "
                "a loaded tire rolls on a few per cent less than its unloaded radius (a file of another tire size?)");

  MagicFormulaCoefficientSet truck = *testing::preset("volvo_s90").tires.tir;
  truck.FNOMIN = 30000.0;
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "hilemu_truck_tire.tir";
  std::ofstream{file} << write_tir(truck);
  const std::string on_truck_tires = replace(preset_text("volvo_s90"), "tir_file = \"volvo_s90_245_45r18.tir\"",
                                             "tir_file = \"" + file.string() + "\"");
  const VehicleParameters loads = parse_vehicle_parameters(on_truck_tires, "car.toml");
  ASSERT_EQ(loads.tires.tir_warnings.size(), 1U);
  EXPECT_NE(loads.tires.tir_warnings[0].find(
                "warning: tires.tir_file: the static wheel loads (5478 N front, 4304 N rear) are far from the file's "
                "FNOMIN * LFZO = 30000 N, the load its coefficients are fitted around (a file "
                "of another load class?)"),
            std::string::npos)
      << loads.tires.tir_warnings[0];
  std::filesystem::remove(file);
}

TEST(PresetLookup, FindsByNameByPathAndInTheGivenDirectoriesInOrder) {
  EXPECT_EQ(find_preset("semar_t").filename(), "semar_t.toml");
  const std::string path = std::string{HILEMU_SOURCE_DIR} + "/emulator/presets/b_segment.toml";
  EXPECT_EQ(find_preset(path), std::filesystem::path{path});
  const std::filesystem::path data = std::filesystem::temp_directory_path() / "hilemu_data_test";
  std::filesystem::create_directories(data);
  std::filesystem::copy_file(path, data / "my_car.toml", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(path, data / "semar_t.toml", std::filesystem::copy_options::overwrite_existing);
  const std::vector<std::filesystem::path> directories{data, HILEMU_SOURCE_DIR "/emulator/presets"};
  EXPECT_EQ(find_preset("my_car", directories), data / "my_car.toml");
  EXPECT_EQ(find_preset("semar_t", directories), data / "semar_t.toml");  // the first directory wins
  EXPECT_EQ(find_preset("volvo_s90", directories).filename(), "volvo_s90.toml");
  EXPECT_EQ(available_presets(directories),
            (std::vector<std::string>{"b_segment", "bicycle_carsim", "my_car", "semar_t", "volvo_s90"}));
  EXPECT_THROW(find_preset("my_car"), ParameterError);  // not in the source tree's presets
  std::filesystem::remove_all(data);
  try {
    find_preset("no_such_car");
    FAIL() << "expected an error";
  } catch (const ParameterError& error) {
    EXPECT_NE(std::string{error.what()}.find("available: b_segment bicycle_carsim semar_t volvo_s90"),
              std::string::npos)
        << error.what();
  }
}

// Gear ratios first gear first: reversed, the car started in top gear and took 31 s to 100 km/h
// instead of 12, without a word. Refused at the key, as more gears than any gearbox has.
TEST(ParameterLoader, GearRatiosMustFallFromFirstGearToTheTopOne) {
  const std::string reversed = replace(preset_text("b_segment"), "gear_ratios = [3.45, 1.95, 1.28, 0.95, 0.76]",
                                       "gear_ratios = [0.76, 0.95, 1.28, 1.95, 3.45]");
  EXPECT_NE(error_of(reversed).find("bad.toml:" + std::to_string(line_of(reversed, "gear_ratios")) +
                                    ":15: error: powertrain.combustion.gear_ratios: must fall from first gear to "
                                    "the top one: gear 2's ratio 0.95 is not below gear 1's 0.76"),
            std::string::npos)
      << error_of(reversed);
  const std::string equal = replace(preset_text("b_segment"), "gear_ratios = [3.45, 1.95, 1.28, 0.95, 0.76]",
                                    "gear_ratios = [3.45, 1.95, 1.95, 0.95, 0.76]");
  EXPECT_NE(error_of(equal).find("gear 3's ratio 1.95 is not below gear 2's 1.95"), std::string::npos)
      << error_of(equal);
  std::string many = "gear_ratios = [";
  for (int gear = 0; gear < 33; ++gear) many += std::to_string(20.0 - 0.5 * gear) + (gear < 32 ? ", " : "]");
  EXPECT_NE(error_of(replace(preset_text("b_segment"), "gear_ratios = [3.45, 1.95, 1.28, 0.95, 0.76]", many))
                .find("has 33 gears, more than 32"),
            std::string::npos);
}

// A preset named by path is read only from a regular file of at most 4 MiB, and a refusal says what
// the path is: one linked to /dev/zero was "no such preset file", and a 70 MB file was parsed whole.
TEST(ParameterLoader, APresetPathThatIsNoRegularFileOrTooLargeIsRefusedWithWhatItIs) {
  const auto directory = std::filesystem::temp_directory_path() / ("hilemu_preset_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(directory);
  const auto error_of_preset = [](const std::string& name_or_path) {
    try {
      load_preset(name_or_path);
    } catch (const ParameterError& error) {
      return std::string{error.what()};
    }
    return std::string{"(loaded)"};
  };
  std::filesystem::create_symlink("/dev/zero", directory / "zero.toml");
  EXPECT_NE(error_of_preset((directory / "zero.toml").string())
                .find("zero.toml: error: is a character device, not a regular file"),
            std::string::npos);
  EXPECT_NE(error_of_preset((directory / "missing.toml").string()).find("missing.toml: error: no such preset file"),
            std::string::npos);
  std::ofstream(directory / "large.toml") << std::string(max_preset_file_bytes + 1, '#');
  EXPECT_NE(error_of_preset((directory / "large.toml").string()).find("more than the limit of 4 MiB"),
            std::string::npos);
  std::filesystem::remove_all(directory);
}

}  // namespace
}  // namespace hilemu::emulator
