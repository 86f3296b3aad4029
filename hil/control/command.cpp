#include "hil/control/command.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "emulator/parameter_loader.hpp"
#include "emulator/portable_math.hpp"
#include "hil/faults/fault_builder.hpp"
#include "hil/faults/fault_json.hpp"
#include "hil/name_suggestions.hpp"
#include "hil/session_setup.hpp"

namespace hilemu::hil::control {
namespace {

using nlohmann::json;

struct CommandSpec {
  std::string_view name;
  CommandKind kind;
  std::vector<std::string_view> arguments;  // the keys it takes besides "id" and "command"
};

const std::vector<CommandSpec>& command_specs() {
  static const std::vector<CommandSpec> specs = {
      {"status", CommandKind::status, {}},
      {"state", CommandKind::state, {}},
      {"set_friction", CommandKind::set_friction, {"value", "wheels", "clear"}},
      {"set_wind", CommandKind::set_wind, {"velocity_x", "velocity_y", "clear"}},
      {"scenario.start", CommandKind::scenario_start, {"name", "options", "driver"}},
      {"scenario.stop", CommandKind::scenario_stop, {}},
      {"scenario.reset", CommandKind::scenario_reset, {}},
      {"fault.inject", CommandKind::fault_inject, {"fault"}},
      {"fault.clear", CommandKind::fault_clear, {"name", "all"}},
      {"marker", CommandKind::marker, {"text"}},
      {"stop", CommandKind::stop, {}},
  };
  return specs;
}

std::vector<std::string> names_of(const std::vector<std::string_view>& views) { return {views.begin(), views.end()}; }

std::string list(const std::vector<std::string_view>& names) {
  std::string text;
  for (const std::string_view name : names) text += (text.empty() ? "" : ", ") + std::string(name);
  return text.empty() ? "none" : text;
}

double number(const json& request, std::string_view command, const char* key) {
  const json& value = request.at(key);
  if (!value.is_number()) {
    throw CommandError(fmt::format("{}: '{}' must be a number, not {}", command, key, value.dump()));
  }
  const double result = value.get<double>();
  if (!std::isfinite(result)) throw CommandError(fmt::format("{}: '{}' must be finite", command, key));
  return result;
}

bool flag(const json& request, std::string_view command, const char* key) {
  if (!request.contains(key)) return false;
  const json& value = request.at(key);
  if (!value.is_boolean()) throw CommandError(fmt::format("{}: '{}' must be true or false", command, key));
  return value.get<bool>();
}

const std::string& text_of(const json& request, std::string_view command, const char* key) {
  if (!request.contains(key)) throw CommandError(fmt::format("{}: needs '{}'", command, key));
  const json& value = request.at(key);
  if (!value.is_string()) throw CommandError(fmt::format("{}: '{}' must be a string", command, key));
  return value.get_ref<const std::string&>();
}

void parse_friction(const json& request, Command& command) {
  const bool clear = flag(request, "set_friction", "clear");
  if (clear) {
    if (request.contains("value") || request.contains("wheels")) {
      throw CommandError("set_friction: 'clear' takes no 'value' nor 'wheels'");
    }
    return;  // every wheel nullopt: the road's friction again
  }
  if (!request.contains("value")) throw CommandError("set_friction: needs 'value' (0 < value <= 2), or 'clear': true");
  const double value = number(request, "set_friction", "value");
  if (!(value > 0.0 && value <= emulator::max_friction_coefficient)) {
    throw CommandError(fmt::format("set_friction: value {} is outside (0, {}], the friction coefficients of a road",
                                   value, emulator::max_friction_coefficient));
  }
  static constexpr std::string_view wheel_names[] = {"FL", "FR", "RL", "RR"};
  if (!request.contains("wheels")) {
    command.friction = {value, value, value, value};
    return;
  }
  const json& wheels = request.at("wheels");
  if (!wheels.is_array() || wheels.empty()) {
    throw CommandError("set_friction: 'wheels' must be a non-empty list of FL, FR, RL, RR");
  }
  for (const json& wheel : wheels) {
    const auto found = wheel.is_string()
                           ? std::find(std::begin(wheel_names), std::end(wheel_names), wheel.get<std::string>())
                           : std::end(wheel_names);
    if (found == std::end(wheel_names)) {
      throw CommandError(fmt::format("set_friction: wheel {} is none of FL, FR, RL, RR", wheel.dump()));
    }
    auto& slot = command.friction[static_cast<std::size_t>(found - std::begin(wheel_names))];
    if (slot) throw CommandError(fmt::format("set_friction: wheel {} is listed twice", wheel.dump()));
    slot = value;
  }
}

void parse_wind(const json& request, Command& command) {
  if (flag(request, "set_wind", "clear")) {
    if (request.contains("velocity_x") || request.contains("velocity_y")) {
      throw CommandError("set_wind: 'clear' takes no velocity");
    }
    return;
  }
  if (!request.contains("velocity_x") && !request.contains("velocity_y")) {
    throw CommandError("set_wind: needs 'velocity_x' and/or 'velocity_y' (m/s, earth frame), or 'clear': true");
  }
  emulator::Wind wind;
  if (request.contains("velocity_x")) wind.velocity_x = number(request, "set_wind", "velocity_x");
  if (request.contains("velocity_y")) wind.velocity_y = number(request, "set_wind", "velocity_y");
  if (emulator::portable::hypot(wind.velocity_x, wind.velocity_y) > max_wind_speed) {
    throw CommandError(fmt::format("set_wind: {:g} m/s is faster than {:g} m/s",
                                   emulator::portable::hypot(wind.velocity_x, wind.velocity_y), max_wind_speed));
  }
  command.wind = wind;
}

void parse_scenario(const json& request, const Setup& setup, Command& command) {
  const std::string& name = text_of(request, "scenario.start", "name");
  std::map<std::string, double, std::less<>> options;
  if (request.contains("options")) {
    const json& given = request.at("options");
    if (!given.is_object()) throw CommandError("scenario.start: 'options' must be an object {NAME: NUMBER}");
    for (const auto& [key, value] : given.items()) {
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        throw CommandError(fmt::format("scenario.start: option '{}' must be a number, not {}", key, value.dump()));
      }
      options[key] = value.get<double>();
    }
  }
  const std::string driver = request.contains("driver") ? text_of(request, "scenario.start", "driver") : "seed001";
  try {
    command.scenario = make_scenario_drive(
        setup, name, options, driver, {"scenario.start: name", "scenario.start: options", "scenario.start: driver"});
  } catch (const SetupError& error) {
    throw CommandError(error.what());
  }
}

}  // namespace

std::string_view to_string(CommandKind kind) {
  for (const CommandSpec& spec : command_specs()) {
    if (spec.kind == kind) return spec.name;
  }
  return "?";
}

namespace {

// A request as JSON, refusing what the JSON library would take silently or throw unlocated: a key given
// twice in one object ({"command": "status", "command": "stop"} would stop the run: the last wins, while
// a script or a proxy that reads the first sees a read) and a number beyond a double (1e400).
json parse_request(std::string_view line) {
  std::vector<std::set<std::string>> keys;  // of each object being read, outermost first
  std::string repeated;
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == json::parse_event_t::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second &&
        repeated.empty()) {
      repeated = parsed.get<std::string>();
    }
    return true;
  };
  json request;
  try {
    request = json::parse(line, check);
  } catch (const json::parse_error& error) {
    // nlohmann's byte is 1-based, the position after the offending character.
    throw CommandError(fmt::format("not JSON at byte {}: {}", error.byte, error.what()));
  } catch (const json::out_of_range&) {
    throw CommandError("a number is beyond the range of a double (about 1.8e308)");
  } catch (const json::exception& error) {
    throw CommandError(fmt::format("not a valid request: {}", error.what()));
  }
  if (!repeated.empty()) throw CommandError(fmt::format("the key \"{}\" is given twice", repeated));
  return request;
}

}  // namespace

std::unique_ptr<Command> parse_command(std::string_view line, const Setup& setup, std::string& id) {
  id = "null";
  json request = parse_request(line);
  if (!request.is_object()) throw CommandError("a request is a JSON object {\"id\": ..., \"command\": NAME, ...}");
  if (request.contains("id")) id = request.at("id").dump();
  if (!request.contains("command") || !request.at("command").is_string()) {
    throw CommandError("the request has no \"command\": NAME (status, state, set_friction, ...)");
  }
  const std::string name = request.at("command").get<std::string>();
  const auto& specs = command_specs();
  const auto spec =
      std::find_if(specs.begin(), specs.end(), [&](const CommandSpec& known) { return known.name == name; });
  if (spec == specs.end()) {
    std::vector<std::string> names;
    for (const CommandSpec& known : specs) names.emplace_back(known.name);
    throw CommandError("unknown command '" + name + "'" + did_you_mean(name, names));
  }
  for (const auto& [key, value] : request.items()) {
    if (key == "id" || key == "command") continue;
    if (std::find(spec->arguments.begin(), spec->arguments.end(), key) == spec->arguments.end()) {
      throw CommandError(fmt::format("{}: unknown argument '{}'{} (it takes: {})", name, key,
                                     did_you_mean(key, names_of(spec->arguments)), list(spec->arguments)));
    }
  }
  auto command = std::make_unique<Command>();
  command->kind = spec->kind;
  command->id = id;
  switch (spec->kind) {
    case CommandKind::set_friction:
      parse_friction(request, *command);
      break;
    case CommandKind::set_wind:
      parse_wind(request, *command);
      break;
    case CommandKind::scenario_start:
      parse_scenario(request, setup, *command);
      break;
    case CommandKind::fault_inject: {
      if (!request.contains("fault") || !request.at("fault").is_object()) {
        throw CommandError("fault.inject: needs 'fault': {kind, signal|message|bus, ...} (docs/faults.md)");
      }
      // Checked here, off the loop: a bad fault is answered without reaching the session.
      const faults::FaultContext context{*setup.mapping, *setup.database,
                                         std::chrono::nanoseconds(std::llround(setup.options.step * 1e9))};
      try {
        command->fault = faults::fault_from_json(request.at("fault").dump(), context);
      } catch (const faults::FaultError& error) {
        throw CommandError(error.what());
      }
      break;
    }
    case CommandKind::fault_clear: {
      command->all = flag(request, "fault.clear", "all");
      if (command->all == request.contains("name")) {
        throw CommandError("fault.clear: give 'name' (the fault's) or 'all': true");
      }
      if (!command->all) command->text = text_of(request, "fault.clear", "name");
      break;
    }
    case CommandKind::marker: {
      command->text = text_of(request, "marker", "text");
      if (command->text.size() > max_marker_bytes) {
        throw CommandError(
            fmt::format("marker: the text has {} bytes, more than {}", command->text.size(), max_marker_bytes));
      }
      break;
    }
    default:
      break;
  }
  if (changes_run(spec->kind)) {
    request.erase("id");
    command->record = std::make_unique<std::string>(request.dump());
  }
  return command;
}

void apply_command(Session& session, Command& command, std::uint64_t tick) {
  command.tick = tick;
  command.ok = true;
  command.error = nullptr;
  const auto refuse = [&command](const char* why) {
    command.ok = false;
    command.error = why;
  };
  switch (command.kind) {
    case CommandKind::set_friction:
      session.set_friction_override(command.friction);
      break;
    case CommandKind::set_wind:
      session.set_wind_override(command.wind);
      break;
    case CommandKind::scenario_start:
      session.start_scenario(command.scenario);
      break;
    case CommandKind::scenario_stop:
      if (!session.stop_scenario()) refuse("no scenario is driving (scenario.start NAME first)");
      break;
    case CommandKind::scenario_reset:
      if (!session.reset_scenario()) refuse("there is no scenario to reset (scenario.start NAME first)");
      break;
    case CommandKind::fault_inject: {
      if (!command.fault) {
        refuse("fault.inject: the fault was applied already");
        break;
      }
      FaultChange change = session.inject_fault(std::move(*command.fault));
      command.fault.reset();
      if (!change.ok()) {
        command.error_text = std::move(change.error);
        refuse(command.error_text.c_str());
      } else {
        command.text = std::move(change.name);
      }
      break;
    }
    case CommandKind::fault_clear: {
      if (command.all) {
        command.faults_cleared = session.clear_all_faults();
        break;
      }
      FaultChange change = session.clear_fault(command.text);
      if (!change.ok()) {
        command.error_text = std::move(change.error);
        refuse(command.error_text.c_str());
      } else {
        command.faults_cleared = 1;
      }
      break;
    }
    case CommandKind::marker:
    case CommandKind::stop:
      break;
    case CommandKind::status:
    case CommandKind::state:
      refuse("a read is answered after the tick");
      break;
  }
}

void answer_read(const Session& session, Command& command, std::uint64_t tick) {
  command.tick = tick;
  command.ok = true;
  StatusSnapshot& status = command.status;
  // As the exit summary: the time the model has reached (model steps x step; the model's own clock
  // restarts at each scenario reset).
  status.simulated_time =
      static_cast<double>(session.model_steps()) * std::chrono::duration<double>(session.step()).count();
  if (command.kind == CommandKind::state) {
    command.outputs = session.vehicle_outputs();
    return;
  }
  const StatusValues& values = session.status();
  status.state = values.state;
  status.scenario = session.scenario_drive();
  status.scenario_running = session.scenario_running();
  status.scenario_between_runs = session.between_runs();
  status.scenario_runs = session.scenario_run_ticks().size();
  status.model_steps = session.model_steps();
  status.frames_received = status.frames_rejected = status.frames_sent = 0;
  for (const std::uint64_t count : values.bus_frames_received) status.frames_received += count;
  for (const std::uint64_t count : values.bus_frames_rejected) status.frames_rejected += count;
  for (const std::uint64_t count : values.bus_frames_sent) status.frames_sent += count;
  status.inputs_in_fail_safe = values.inputs_in_fail_safe;
  status.friction_override = session.friction_override();
  status.wind_override = session.wind_override();
  if (!session.faults().empty()) status.faults = session.faults().status();
  status.unlisted_faults = session.faults().unlisted();
}

std::string format_error(std::string_view id, std::string_view error) {
  json answer = json::object();
  answer["id"] = json::parse(id);
  answer["ok"] = false;
  answer["error"] = std::string(error);
  return answer.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string format_answer(const Command& command) {
  if (!command.ok) return format_error(command.id, command.error != nullptr ? command.error : "refused");
  json answer = json::object();
  answer["id"] = json::parse(command.id);
  answer["ok"] = true;
  answer["tick"] = command.tick;
  switch (command.kind) {
    case CommandKind::status: {
      const StatusSnapshot& status = command.status;
      answer["simulated_time"] = status.simulated_time;
      answer["emulator_state"] = std::string(to_string(status.state));
      if (status.scenario) {
        answer["scenario"] = {{"name", status.scenario->name},
                              {"running", status.scenario_running},
                              {"finished", !status.scenario_running},
                              {"between_runs", status.scenario_between_runs},
                              {"runs", status.scenario_runs}};
      } else {
        answer["scenario"] = nullptr;
      }
      json faults = json::array();
      for (const faults::FaultStatus& fault : status.faults) {
        faults.push_back({{"name", fault.name},
                          {"kind", std::string(faults::to_string(fault.kind))},
                          {"target", fault.target},
                          {"start_tick", fault.start},
                          {"end_tick", fault.end == faults::open_end ? json(nullptr) : json(fault.end)},
                          {"frames_affected", fault.frames_affected},
                          {"cleared", fault.cleared}});
      }
      answer["faults"] = std::move(faults);
      answer["faults_not_listed"] = status.unlisted_faults.count == 0
                                        ? json(nullptr)
                                        : json{{"count", status.unlisted_faults.count},
                                               {"frames_affected", status.unlisted_faults.frames_affected}};
      json friction = json::array();
      bool any = false;
      for (const auto& mu : status.friction_override) {
        friction.push_back(mu ? json(*mu) : json(nullptr));
        any = any || mu.has_value();
      }
      answer["friction_override"] = any ? friction : json(nullptr);
      answer["wind_override"] = status.wind_override ? json{{"velocity_x", status.wind_override->velocity_x},
                                                            {"velocity_y", status.wind_override->velocity_y}}
                                                     : json(nullptr);
      answer["counts"] = {{"model_steps", status.model_steps},
                          {"frames_received", status.frames_received},
                          {"frames_rejected", status.frames_rejected},
                          {"frames_sent", status.frames_sent},
                          {"inputs_in_fail_safe", status.inputs_in_fail_safe},
                          {"commands_applied", status.commands_applied},
                          {"markers", status.markers}};
      break;
    }
    case CommandKind::state: {
      const emulator::VehicleOutputs& outputs = command.outputs;
      answer["simulated_time"] = command.status.simulated_time;
      answer["speed"] = outputs.vehicle_speed;
      answer["lateral_velocity"] = outputs.lateral_velocity;
      answer["yaw_rate"] = outputs.yaw_rate;
      answer["lateral_acceleration"] = outputs.lateral_acceleration;
      answer["longitudinal_acceleration"] = outputs.longitudinal_acceleration;
      answer["sideslip_angle"] = outputs.sideslip_angle;
      answer["roll_angle"] = outputs.roll_angle;
      answer["pitch_angle"] = outputs.pitch_angle;
      answer["steering_wheel_angle"] = outputs.steering_wheel_angle;
      answer["position_x"] = outputs.position_x;
      answer["position_y"] = outputs.position_y;
      answer["heading"] = outputs.heading;
      answer["wheel_angular_speed"] = outputs.wheel_angular_speed;
      break;
    }
    case CommandKind::fault_inject:
      answer["name"] = command.text;
      break;
    case CommandKind::fault_clear:
      answer["cleared"] = command.faults_cleared;
      break;
    default:
      break;
  }
  return answer.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace hilemu::hil::control
