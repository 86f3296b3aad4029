#pragma once
// A sweep case's vehicle: the preset file with some of its keys set to the case's values, then loaded
// by the emulator's own loader (so a value out of its physical range is refused as in a preset).
// Parameters are named by their preset key ("chassis.cg_height_m", units in the name, docs/model.md),
// plus derived ones that move several keys together (derived_parameters()).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "emulator/vehicle_parameters.hpp"

namespace hilemu::sweep {

// Derived parameters, by name and what they set:
//   suspension.roll_stiffness_n_m_per_rad  the suspension roll stiffness of both axles together,
//     sum of k_spring t^2 / 2 + k_anti_roll_bar (the two-track model's, two_track_model.cpp); a value
//     scales both axles' spring rates and anti-roll bars by the same factor, so the front/rear
//     distribution stays (the bars alone are too weak on b_segment to move it by -15 %).
std::vector<std::string> derived_parameters();
// Every name a sweep may vary: the preset keys that take one number (emulator::parameter_ranges())
// and the derived ones, in that order.
std::vector<std::string> vehicle_parameter_names();

class VehiclePreset {
 public:
  // Throws emulator::ParameterError when the file does not parse.
  explicit VehiclePreset(const std::filesystem::path& file);
  ~VehiclePreset();
  VehiclePreset(const VehiclePreset& other);
  VehiclePreset& operator=(const VehiclePreset&) = delete;

  const std::filesystem::path& file() const { return file_; }
  // The preset's value of a parameter (its unit as in the key), none when the preset does not set it.
  std::optional<double> value(const std::string& name) const;
  // Sets it (a key the preset lacks is added). Throws SweepError for a derived one the preset lacks.
  void set(const std::string& name, double value);
  // The preset with what was set, loaded and checked; messages name `source_name`. Throws ParameterError.
  emulator::VehicleParameters parameters(const std::string& source_name) const;

 private:
  struct Table;
  std::filesystem::path file_;
  std::unique_ptr<Table> table_;
};

}  // namespace hilemu::sweep
