#include "hil/mapping/model_section.hpp"

#include <string>
#include <vector>

#include <fmt/format.h>

#include "hil/mapping/table_fields.hpp"

namespace hilemu::hil::mapping {
namespace {
// driving_direction reads "standstill" below this: a threshold above 10 km/h would call a moving car parked.
constexpr double max_standstill_speed_kmh = 10.0;
}  // namespace

void resolve_model(Resolution& resolution, const toml::node& node) {
  Diagnostics& diagnostics = resolution.diagnostics;
  const toml::table* table = expect_table(diagnostics, node, "[model]");
  if (table == nullptr) return;
  check_keys(diagnostics, *table, {"steering_mode", "standstill_speed_kmh", "on_fault"}, "[model]");
  if (auto mode = read_string(diagnostics, *table, "steering_mode", "[model]")) {
    if (*mode == "wheel_angle") {
      resolution.mapping.steering_mode = emulator::SteeringInputMode::wheel_angle;
    } else if (*mode == "driver_torque") {
      resolution.mapping.steering_mode = emulator::SteeringInputMode::driver_torque;
    } else {
      diagnostics.error(table->get("steering_mode")->source(), "[model]",
                        fmt::format("steering_mode '{}' is not 'wheel_angle' nor 'driver_torque'{}", *mode,
                                    did_you_mean(*mode, std::vector<std::string>{"wheel_angle", "driver_torque"})));
    }
  }
  if (auto policy = read_string(diagnostics, *table, "on_fault", "[model]")) {
    if (*policy == "stop") {
      resolution.mapping.on_fault = ModelFaultPolicy::stop;
    } else if (*policy == "invalid") {
      resolution.mapping.on_fault = ModelFaultPolicy::invalid;
    } else {
      diagnostics.error(table->get("on_fault")->source(), "[model]",
                        fmt::format("on_fault '{}' is not 'stop' nor 'invalid'{}", *policy,
                                    did_you_mean(*policy, std::vector<std::string>{"stop", "invalid"})));
    }
  }
  if (auto speed = read_number(diagnostics, *table, "standstill_speed_kmh", "[model]")) {
    if (!(*speed >= 0.0 && *speed <= max_standstill_speed_kmh)) {
      diagnostics.error(table->get("standstill_speed_kmh")->source(), "[model]",
                        fmt::format("standstill_speed_kmh = {:g} must be from 0 to {:g} km/h (a car faster than that "
                                    "is driving)",
                                    *speed, max_standstill_speed_kmh));
    }
    resolution.mapping.standstill_speed = *speed / 3.6;
  }
}

}  // namespace hilemu::hil::mapping
