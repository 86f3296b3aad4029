// Preset files: all four seed presets load; every kind of bad file is refused with file:line and the key.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "emulator/parameter_loader.hpp"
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
  EXPECT_NE(message.find("must be > 0"), std::string::npos) << message;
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
  // Springs far too soft for the sprung mass's gravity roll moment: the body would fall over.
  std::string text =
      replace(preset_text("semar_t"), "spring_rate_front_n_per_m = 18000.0", "spring_rate_front_n_per_m = 100.0");
  text = replace(text, "spring_rate_rear_n_per_m = 18000.0", "spring_rate_rear_n_per_m = 100.0");
  text = replace(text, "anti_roll_bar_front_n_m_per_rad = 60000.0", "anti_roll_bar_front_n_m_per_rad = 0.0");
  text = replace(text, "anti_roll_bar_rear_n_m_per_rad = 46000.0", "anti_roll_bar_rear_n_m_per_rad = 0.0");
  EXPECT_NE(error_of(text).find("fall over"), std::string::npos) << error_of(text);
}

TEST(ParameterLoader, InternalStepTooLongForTheWheelDynamicsIsRefused) {
  const std::string message =
      error_of(replace(preset_text("volvo_s90"), "max_internal_step_s = 0.001", "max_internal_step_s = 0.005"));
  EXPECT_NE(message.find("too long for this tire/wheel combination"), std::string::npos) << message;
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
// names the keys it lacks and points at the file's [tires] table (line 45 of volvo_s90.toml).
TEST(ParameterValidation, TireStiffnessesTheTireModelNeedsMustBeInTheFile) {
  VehicleParameters volvo = testing::preset("volvo_s90");
  volvo.tires.model = TireModelKind::dugoff;
  const std::string message = validation_error_of(volvo);
  EXPECT_NE(message.find("volvo_s90.toml:45:1: error: tires: the dugoff tire model needs "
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
                                   "cornering_stiffness_front_n_per_rad = 500.0");
  const std::string message = error_of(text);
  const std::size_t line = 1 + std::count(text.begin(), text.begin() + text.find("cornering_stiffness_front"), '\n');
  EXPECT_NE(message.find("bad.toml:" + std::to_string(line) + ":"), std::string::npos) << message;
  EXPECT_NE(message.find("tires.cornering_stiffness_front_n_per_rad: 500 N/rad is not physically possible with the "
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

}  // namespace
}  // namespace hilemu::emulator
