// A case's vehicle: the preset with the case's keys set and loaded by the preset loader, so that a
// swept value means what the same value in the preset file means.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "emulator/parameter_loader.hpp"
#include "sweep/vehicle_override.hpp"

namespace hilemu::sweep {
namespace {

TEST(VehicleOverride, AKeySetIsTheValueThePresetLoaderGives) {
  VehiclePreset preset{emulator::find_preset("b_segment")};
  ASSERT_EQ(preset.value("chassis.cg_height_m"), 0.52);
  preset.set("chassis.cg_height_m", 0.6);
  preset.set("tires.cornering_stiffness_front_n_per_rad", 30000.0);
  const emulator::VehicleParameters parameters = preset.parameters("b_segment with a case");
  EXPECT_EQ(parameters.chassis.cg_height, 0.6);
  EXPECT_EQ(parameters.tires.cornering_stiffness_front, 30000.0);
  // Everything else as in the preset, exactly (the file goes through TOML text and back).
  const emulator::VehicleParameters original = emulator::load_preset("b_segment");
  EXPECT_EQ(parameters.chassis.sprung_mass, original.chassis.sprung_mass);
  EXPECT_EQ(parameters.suspension.anti_roll_bar_rear, original.suspension.anti_roll_bar_rear);
  EXPECT_EQ(parameters.powertrain.combustion.full_load_torque, original.powertrain.combustion.full_load_torque);
}

// A preset with its own .tir next to it: a case's copy of it runs on that tire, as `scenario` does, not
// on the shipped file of the same name (the copy was looked up from the working directory, and a sweep
// gave the shipped tire's results without a word). Something in the way of the file is refused.
TEST(VehicleOverride, ACasesCopyOfAPresetTakesTheTirFileNextToThePreset) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "hilemu_sweep_local_tir";
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  std::filesystem::copy_file(emulator::find_preset("volvo_s90"), directory / "car.toml");
  const std::filesystem::path shipped_tir = emulator::load_preset("volvo_s90").tires.tir_file;
  std::filesystem::copy_file(shipped_tir, directory / shipped_tir.filename());
  const VehiclePreset preset{directory / "car.toml"};
  EXPECT_EQ(preset.parameters("car.toml with sweep case 0").tires.tir_file,
            (directory / shipped_tir.filename()).string());
  std::filesystem::remove(directory / shipped_tir.filename());
  std::filesystem::create_directory(directory / shipped_tir.filename());
  try {
    preset.parameters("car.toml with sweep case 0");
    ADD_FAILURE() << "a directory in the way of the .tir file was passed over";
  } catch (const emulator::ParameterError& error) {
    EXPECT_NE(std::string(error.what()).find("is not a regular file"), std::string::npos) << error.what();
  }
  std::filesystem::remove_all(directory);
}

TEST(VehicleOverride, AValueOutsideItsPhysicalRangeIsRefusedAsInAPreset) {
  VehiclePreset preset{emulator::find_preset("b_segment")};
  preset.set("chassis.cg_height_m", 9.0);
  try {
    preset.parameters("b_segment with sweep case 4");
    FAIL() << "a 9 m CG height loaded";
  } catch (const emulator::ParameterError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("b_segment with sweep case 4"), std::string::npos) << message;
    EXPECT_NE(message.find("chassis.cg_height_m = 9 is not physically possible"), std::string::npos) << message;
  }
}

TEST(VehicleOverride, TheRollStiffnessScalesSpringsAndBarsOfBothAxlesAlikeSoTheDistributionStays) {
  VehiclePreset preset{emulator::find_preset("b_segment")};
  // b_segment: 32/28 kN/m springs on a 1.45 m track, 2.8/1.9 kN*m/rad bars.
  const double base = 32000.0 * 1.45 * 1.45 / 2.0 + 2800.0 + 28000.0 * 1.45 * 1.45 / 2.0 + 1900.0;
  ASSERT_NEAR(*preset.value("suspension.roll_stiffness_n_m_per_rad"), base, 1e-9);
  preset.set("suspension.roll_stiffness_n_m_per_rad", base * 1.1);
  EXPECT_NEAR(*preset.value("suspension.roll_stiffness_n_m_per_rad"), base * 1.1, 1e-6);
  EXPECT_NEAR(*preset.value("suspension.spring_rate_front_n_per_m"), 32000.0 * 1.1, 1e-9);
  EXPECT_NEAR(*preset.value("suspension.spring_rate_rear_n_per_m"), 28000.0 * 1.1, 1e-9);
  EXPECT_NEAR(*preset.value("suspension.anti_roll_bar_front_n_m_per_rad"), 2800.0 * 1.1, 1e-9);
  EXPECT_NEAR(*preset.value("suspension.anti_roll_bar_rear_n_m_per_rad"), 1900.0 * 1.1, 1e-9);
}

}  // namespace
}  // namespace hilemu::sweep
