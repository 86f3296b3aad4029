#include "emulator/parameter_loader.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <iomanip>
#include <sstream>

#include <toml++/toml.h>

#include "common/name_suggestion.hpp"
#include "common/regular_file.hpp"
#include "common/toml_parse.hpp"
#include "emulator/bicycle_model.hpp"
#include "emulator/data_file_lookup.hpp"
#include "emulator/steering_system.hpp"
#include "emulator/tires/magic_formula_6_tire.hpp"
#include "emulator/tires/tir_file.hpp"
#include "emulator/tires/tire_registry.hpp"

namespace hilemu::emulator {
namespace {

constexpr double rpm = 2.0 * std::numbers::pi / 60.0;  // rad/s per rpm
constexpr double degree = std::numbers::pi / 180.0;    // rad per deg
constexpr double bar = 1.0e5;                          // Pa per bar

// The physical range a key's value must lie in, in the unit of the file. Wide enough for every real
// road vehicle from a kart to a loaded truck, narrow enough to refuse the degenerate values (1e-300 m
// wheels, 1e300 m roll centres) that the model would integrate into NaN. docs/model.md §14 gives the
// reason for every bound; a test keeps that table and this one equal.
struct Range {
  std::string_view unit;  // as in the key name; "-" for a pure number
  double minimum;
  double maximum;
  bool minimum_excluded = false;  // (minimum, maximum]: the bound itself is meaningless (zero friction)
};

constexpr Range within(std::string_view unit, double minimum, double maximum) { return {unit, minimum, maximum}; }
constexpr Range above(std::string_view unit, double minimum, double maximum) { return {unit, minimum, maximum, true}; }

using Applies = bool (*)(const VehicleParameters&);

bool always(const VehicleParameters&) { return true; }
bool electric(const VehicleParameters& p) { return p.powertrain.kind == PowertrainKind::electric; }
bool combustion(const VehicleParameters& p) { return p.powertrain.kind == PowertrainKind::combustion; }
bool all_wheel_drive(const VehicleParameters& p) { return p.powertrain.layout == DriveLayout::all_wheel_drive; }
// The Magic Formula derives its stiffness from B*C*D*Fz (5.2/6.1: from the .tir file); the other tire
// models need explicit ones.
bool explicit_tire_stiffness(const VehicleParameters& p) {
  return p.tires.model != TireModelKind::magic_formula && p.tires.model != TireModelKind::magic_formula_6;
}
bool camber_sensitive_tire(const VehicleParameters& p) { return p.tires.model == TireModelKind::magic_formula_6; }
bool limited_slip_front(const VehicleParameters& p) {
  return p.powertrain.differential.front.kind == DifferentialKind::limited_slip;
}
bool limited_slip_rear(const VehicleParameters& p) {
  return p.powertrain.differential.rear.kind == DifferentialKind::limited_slip;
}

struct NumberField {
  std::string_view table;
  std::string_view key;
  double& (*target)(VehicleParameters&);
  Range range;
  double scale = 1.0;  // file unit -> SI
  Applies applies = always;
  bool required = true;  // false: may be left out where it applies (the member keeps its default)
};

struct ArrayField {
  std::string_view table;
  std::string_view key;
  std::vector<double>& (*target)(VehicleParameters&);
  Range range;  // of every element
  double scale = 1.0;
  Applies applies = always;
  bool required = true;
};

// clang-format off
#define HILEMU_FIELD(table, key, member, range, ...) \
  NumberField{table, key, [](VehicleParameters& p) -> double& { return p.member; }, range, __VA_ARGS__}
const std::vector<NumberField>& number_fields() {
  static const std::vector<NumberField> fields{
      HILEMU_FIELD("chassis", "sprung_mass_kg", chassis.sprung_mass, within("kg", 50.0, 60000.0)),
      HILEMU_FIELD("chassis", "unsprung_mass_front_kg", chassis.unsprung_mass_front, within("kg", 0.0, 1500.0)),
      HILEMU_FIELD("chassis", "unsprung_mass_rear_kg", chassis.unsprung_mass_rear, within("kg", 0.0, 1500.0)),
      HILEMU_FIELD("chassis", "cg_to_front_axle_m", chassis.cg_to_front_axle, within("m", 0.1, 10.0)),
      HILEMU_FIELD("chassis", "cg_to_rear_axle_m", chassis.cg_to_rear_axle, within("m", 0.1, 10.0)),
      HILEMU_FIELD("chassis", "track_front_m", chassis.track_front, within("m", 0.5, 3.0)),
      HILEMU_FIELD("chassis", "track_rear_m", chassis.track_rear, within("m", 0.5, 3.0)),
      HILEMU_FIELD("chassis", "cg_height_m", chassis.cg_height, within("m", 0.1, 4.0)),
      HILEMU_FIELD("chassis", "roll_inertia_kg_m2", chassis.roll_inertia, within("kg m^2", 1.0, 1e7)),
      HILEMU_FIELD("chassis", "pitch_inertia_kg_m2", chassis.pitch_inertia, within("kg m^2", 1.0, 1e7)),
      HILEMU_FIELD("chassis", "yaw_inertia_kg_m2", chassis.yaw_inertia, within("kg m^2", 1.0, 1e7)),

      HILEMU_FIELD("suspension", "spring_rate_front_n_per_m", suspension.spring_rate_front, within("N/m", 1e3, 1e7)),
      HILEMU_FIELD("suspension", "spring_rate_rear_n_per_m", suspension.spring_rate_rear, within("N/m", 1e3, 1e7)),
      HILEMU_FIELD("suspension", "damping_front_n_s_per_m", suspension.damping_front, within("N s/m", 0.0, 1e6)),
      HILEMU_FIELD("suspension", "damping_rear_n_s_per_m", suspension.damping_rear, within("N s/m", 0.0, 1e6)),
      HILEMU_FIELD("suspension", "anti_roll_bar_front_n_m_per_rad", suspension.anti_roll_bar_front, within("N m/rad", 0.0, 1e8)),
      HILEMU_FIELD("suspension", "anti_roll_bar_rear_n_m_per_rad", suspension.anti_roll_bar_rear, within("N m/rad", 0.0, 1e8)),
      HILEMU_FIELD("suspension", "roll_centre_height_front_m", suspension.roll_centre_height_front, within("m", -1.0, 5.0)),
      HILEMU_FIELD("suspension", "roll_centre_height_rear_m", suspension.roll_centre_height_rear, within("m", -1.0, 5.0)),
      HILEMU_FIELD("suspension", "pitch_centre_height_m", suspension.pitch_centre_height, within("m", -1.0, 5.0)),
      HILEMU_FIELD("suspension", "tire_vertical_stiffness_n_per_m", suspension.tire_vertical_stiffness, within("N/m", 1e4, 1e8)),
      HILEMU_FIELD("suspension", "bump_travel_front_m", suspension.bump_travel_front, within("m", 0.005, 1.0)),
      HILEMU_FIELD("suspension", "bump_travel_rear_m", suspension.bump_travel_rear, within("m", 0.005, 1.0)),
      HILEMU_FIELD("suspension", "rebound_travel_front_m", suspension.rebound_travel_front, within("m", 0.005, 1.0)),
      HILEMU_FIELD("suspension", "rebound_travel_rear_m", suspension.rebound_travel_rear, within("m", 0.005, 1.0)),
      HILEMU_FIELD("suspension", "travel_stop_stiffness_n_per_m", suspension.travel_stop_stiffness, within("N/m", 1e3, 1e9)),
      HILEMU_FIELD("suspension", "static_camber_front_deg", suspension.static_camber_front, within("deg", -10.0, 10.0), degree, camber_sensitive_tire, false),
      HILEMU_FIELD("suspension", "static_camber_rear_deg", suspension.static_camber_rear, within("deg", -10.0, 10.0), degree, camber_sensitive_tire, false),
      HILEMU_FIELD("suspension", "roll_camber_front", suspension.roll_camber_front, within("deg/deg", -1.0, 1.5), 1.0, camber_sensitive_tire, false),
      HILEMU_FIELD("suspension", "roll_camber_rear", suspension.roll_camber_rear, within("deg/deg", -1.0, 1.5), 1.0, camber_sensitive_tire, false),

      HILEMU_FIELD("wheels", "radius_m", wheels.radius, within("m", 0.1, 1.5)),
      HILEMU_FIELD("wheels", "inertia_front_kg_m2", wheels.inertia_front, within("kg m^2", 0.01, 500.0)),
      HILEMU_FIELD("wheels", "inertia_rear_kg_m2", wheels.inertia_rear, within("kg m^2", 0.01, 500.0)),
      HILEMU_FIELD("wheels", "rolling_resistance_coefficient", wheels.rolling_resistance_coefficient, within("-", 0.0, 0.1)),

      HILEMU_FIELD("tires", "cornering_stiffness_front_n_per_rad", tires.cornering_stiffness_front, within("N/rad", 1e3, 1e7), 1.0, explicit_tire_stiffness),
      HILEMU_FIELD("tires", "cornering_stiffness_rear_n_per_rad", tires.cornering_stiffness_rear, within("N/rad", 1e3, 1e7), 1.0, explicit_tire_stiffness),
      HILEMU_FIELD("tires", "longitudinal_stiffness_front_n", tires.longitudinal_stiffness_front, within("N", 1e3, 1e7), 1.0, explicit_tire_stiffness),
      HILEMU_FIELD("tires", "longitudinal_stiffness_rear_n", tires.longitudinal_stiffness_rear, within("N", 1e3, 1e7), 1.0, explicit_tire_stiffness),
      HILEMU_FIELD("tires", "pneumatic_trail_m", tires.pneumatic_trail, within("m", 0.0, 0.5)),
      HILEMU_FIELD("tires", "mechanical_trail_m", tires.mechanical_trail, within("m", -0.5, 0.5)),
      HILEMU_FIELD("tires", "relaxation_length_longitudinal_m", tires.relaxation_length_longitudinal, within("m", 0.01, 5.0)),
      HILEMU_FIELD("tires", "relaxation_length_lateral_m", tires.relaxation_length_lateral, within("m", 0.01, 5.0)),
      HILEMU_FIELD("tires", "low_speed_damping_time_s", tires.low_speed_damping_time, within("s", 0.0, 1.0)),
      HILEMU_FIELD("tires", "low_speed_damping_speed_m_per_s", tires.low_speed_damping_speed, within("m/s", 0.01, 10.0)),
      HILEMU_FIELD("tires", "static_friction_speed_m_per_s", tires.static_friction_speed, within("m/s", 0.01, 10.0)),

      HILEMU_FIELD("aero", "drag_coefficient", aero.drag_coefficient, within("-", 0.0, 2.0)),
      HILEMU_FIELD("aero", "frontal_area_m2", aero.frontal_area, within("m^2", 0.0, 20.0)),
      HILEMU_FIELD("aero", "air_density_kg_per_m3", aero.air_density, within("kg/m^3", 0.0, 2.0)),
      HILEMU_FIELD("aero", "drag_height_m", aero.drag_height, within("m", 0.0, 5.0)),
      HILEMU_FIELD("aero", "side_force_coefficient", aero.side_force_coefficient, within("-", 0.0, 3.0)),
      HILEMU_FIELD("aero", "side_area_m2", aero.side_area, within("m^2", 0.0, 100.0)),
      HILEMU_FIELD("aero", "centre_of_pressure_ahead_of_cg_m", aero.centre_of_pressure_ahead_of_cg, within("m", -10.0, 10.0)),

      HILEMU_FIELD("steering", "ratio", steering.ratio, within("-", 0.5, 50.0)),
      HILEMU_FIELD("steering", "ackermann_factor", steering.ackermann_factor, within("-", 0.0, 1.0)),
      HILEMU_FIELD("steering", "steering_wheel_inertia_kg_m2", steering.steering_wheel_inertia, within("kg m^2", 0.005, 1.0)),
      HILEMU_FIELD("steering", "column_inertia_kg_m2", steering.column_inertia, within("kg m^2", 0.005, 5.0)),
      HILEMU_FIELD("steering", "torsion_bar_stiffness_n_m_per_rad", steering.torsion_bar_stiffness, within("N m/rad", 1.0, 5000.0)),
      HILEMU_FIELD("steering", "torsion_bar_damping_n_m_s_per_rad", steering.torsion_bar_damping, within("N m s/rad", 0.0, 100.0)),
      HILEMU_FIELD("steering", "column_friction_n_m", steering.column_friction, within("N m", 0.0, 100.0)),
      HILEMU_FIELD("steering", "column_damping_n_m_s_per_rad", steering.column_damping, within("N m s/rad", 0.0, 100.0)),
      HILEMU_FIELD("steering", "steering_wheel_damping_n_m_s_per_rad", steering.steering_wheel_damping, within("N m s/rad", 0.0, 100.0)),
      HILEMU_FIELD("steering", "assist_gain", steering.assist_gain, within("-", 0.0, 100.0)),
      HILEMU_FIELD("steering", "assist_speed_decay_s_per_m", steering.assist_speed_decay, within("s/m", 0.0, 1.0)),
      HILEMU_FIELD("steering", "assist_damping_n_m_s_per_rad", steering.assist_damping, within("N m s/rad", 0.0, 100.0)),

      HILEMU_FIELD("brakes", "torque_per_pressure_front_n_m_per_bar", brakes.torque_per_pressure_front, within("N m/bar", 0.1, 5000.0), 1.0 / bar),
      HILEMU_FIELD("brakes", "torque_per_pressure_rear_n_m_per_bar", brakes.torque_per_pressure_rear, within("N m/bar", 0.1, 5000.0), 1.0 / bar),
      HILEMU_FIELD("brakes", "max_pressure_bar", brakes.max_pressure, within("bar", 1.0, 500.0), bar),
      HILEMU_FIELD("brakes", "hydraulic_time_constant_s", brakes.hydraulic_time_constant, within("s", 0.0, 2.0)),
      HILEMU_FIELD("brakes", "hold_stiffness_n_m_per_rad", brakes.hold_stiffness, within("N m/rad", 100.0, 1e8)),
      HILEMU_FIELD("brakes", "hold_damping_n_m_s_per_rad", brakes.hold_damping, within("N m s/rad", 0.0, 1e6)),
      HILEMU_FIELD("brakes", "park_holding_torque_n_m", brakes.park_holding_torque, within("N m", 0.0, 1e6)),

      HILEMU_FIELD("powertrain", "front_torque_share", powertrain.front_torque_share, within("-", 0.0, 1.0), 1.0, all_wheel_drive),
      HILEMU_FIELD("powertrain", "driveline_efficiency", powertrain.driveline_efficiency, within("-", 0.3, 1.0)),

      HILEMU_FIELD("powertrain.electric", "max_torque_n_m", powertrain.electric.max_torque, within("N m", 1.0, 50000.0), 1.0, electric),
      HILEMU_FIELD("powertrain.electric", "max_power_kw", powertrain.electric.max_power, within("kW", 0.1, 5000.0), 1000.0, electric),
      HILEMU_FIELD("powertrain.electric", "max_speed_rpm", powertrain.electric.max_speed, within("rpm", 100.0, 50000.0), rpm, electric),
      HILEMU_FIELD("powertrain.electric", "reduction_ratio", powertrain.electric.reduction_ratio, within("-", 0.5, 50.0), 1.0, electric),
      HILEMU_FIELD("powertrain.electric", "rotor_inertia_kg_m2", powertrain.electric.rotor_inertia, within("kg m^2", 0.0, 10.0), 1.0, electric),

      HILEMU_FIELD("powertrain.combustion", "idle_speed_rpm", powertrain.combustion.idle_speed, within("rpm", 100.0, 3000.0), rpm, combustion),
      HILEMU_FIELD("powertrain.combustion", "max_speed_rpm", powertrain.combustion.max_speed, within("rpm", 500.0, 20000.0), rpm, combustion),
      HILEMU_FIELD("powertrain.combustion", "engine_inertia_kg_m2", powertrain.combustion.engine_inertia, within("kg m^2", 0.0, 50.0), 1.0, combustion),
      HILEMU_FIELD("powertrain.combustion", "transmission_inertia_kg_m2", powertrain.combustion.transmission_inertia, within("kg m^2", 0.0, 50.0), 1.0, combustion),
      HILEMU_FIELD("powertrain.combustion", "reverse_ratio", powertrain.combustion.reverse_ratio, within("-", 0.1, 30.0), 1.0, combustion),
      HILEMU_FIELD("powertrain.combustion", "final_drive_ratio", powertrain.combustion.final_drive_ratio, within("-", 0.5, 20.0), 1.0, combustion),
      HILEMU_FIELD("powertrain.combustion", "first_gear_torque_limit", powertrain.combustion.first_gear_torque_limit, above("-", 0.0, 1.0), 1.0, combustion),
      HILEMU_FIELD("powertrain.combustion", "upshift_speed_light_rpm", powertrain.combustion.upshift_speed_light, within("rpm", 100.0, 20000.0), rpm, combustion),
      HILEMU_FIELD("powertrain.combustion", "upshift_speed_full_rpm", powertrain.combustion.upshift_speed_full, within("rpm", 100.0, 20000.0), rpm, combustion),
      HILEMU_FIELD("powertrain.combustion", "downshift_speed_rpm", powertrain.combustion.downshift_speed, within("rpm", 100.0, 20000.0), rpm, combustion),
      HILEMU_FIELD("powertrain.combustion", "min_shift_interval_s", powertrain.combustion.min_shift_interval, within("s", 0.0, 10.0), 1.0, combustion),

      HILEMU_FIELD("differential", "front_torque_bias_ratio", powertrain.differential.front.torque_bias_ratio, within("-", 1.0, 20.0), 1.0, limited_slip_front),
      HILEMU_FIELD("differential", "front_preload_n_m", powertrain.differential.front.preload, within("N m", 0.0, 5000.0), 1.0, limited_slip_front),
      HILEMU_FIELD("differential", "rear_torque_bias_ratio", powertrain.differential.rear.torque_bias_ratio, within("-", 1.0, 20.0), 1.0, limited_slip_rear),
      HILEMU_FIELD("differential", "rear_preload_n_m", powertrain.differential.rear.preload, within("N m", 0.0, 5000.0), 1.0, limited_slip_rear),

      HILEMU_FIELD("bicycle", "min_speed_m_per_s", bicycle.min_speed, within("m/s", 0.1, 10.0)),
      HILEMU_FIELD("integration", "max_internal_step_s", integration.max_internal_step, within("s", 1e-5, 0.01)),
  };
  return fields;
}
#undef HILEMU_FIELD

#define HILEMU_ARRAY(table, key, member, range, ...) \
  ArrayField{table, key, [](VehicleParameters& p) -> std::vector<double>& { return p.member; }, range, __VA_ARGS__}
const std::vector<ArrayField>& array_fields() {
  static const std::vector<ArrayField> fields{
      HILEMU_ARRAY("powertrain.combustion", "map_speed_rpm", powertrain.combustion.map_speed, within("rpm", 0.0, 20000.0), rpm, combustion),
      HILEMU_ARRAY("powertrain.combustion", "full_load_torque_n_m", powertrain.combustion.full_load_torque, within("N m", 0.0, 10000.0), 1.0, combustion),
      HILEMU_ARRAY("powertrain.combustion", "drag_torque_n_m", powertrain.combustion.drag_torque, within("N m", 0.0, 5000.0), 1.0, combustion),
      HILEMU_ARRAY("powertrain.combustion", "gear_ratios", powertrain.combustion.gear_ratios, within("-", 0.1, 30.0), 1.0, combustion),
  };
  return fields;
}
#undef HILEMU_ARRAY
// clang-format on

// The Magic Formula rows [B, C, D, E]: D is the peak friction coefficient of its road condition.
constexpr std::array<std::string_view, 4> magic_formula_coefficients{"B", "C", "D", "E"};
constexpr std::array<Range, 4> magic_formula_ranges{
    within("-", 0.1, 100.0),
    within("-", 0.1, 3.0),
    above("-", 0.0, max_friction_coefficient),
    within("-", -10.0, 1.0),
};

// Keys whose value is a string (an enumeration or free text), with their allowed values.
struct StringField {
  std::string_view table;
  std::string_view key;
  std::vector<std::string_view> choices;  // empty: free text
};

const std::vector<StringField>& string_fields() {
  static const std::vector<StringField> fields{
      {"vehicle", "name", {}},
      {"vehicle", "description", {}},
      {"vehicle", "model", {"two_track", "bicycle"}},
      {"tires", "model", {tire_model_names().begin(), tire_model_names().end()}},
      {"tires", "tir_file", {}},
      {"tires", "aligning_torque", {"trail", "tir"}},
      {"differential", "front", {"open", "limited_slip", "locked"}},
      {"differential", "rear", {"open", "limited_slip", "locked"}},
      {"powertrain", "type", {"electric", "combustion"}},
      {"powertrain", "layout", {"fwd", "rwd", "awd"}},
  };
  return fields;
}

// Optional Magic Formula rows [B, C, D, E] (default: seed 002 Table 2.2).
constexpr std::array<std::string_view, 4> magic_formula_conditions{"dry", "wet", "snow", "ice"};
constexpr std::string_view magic_formula_table = "tires.magic_formula";

bool contains(const Range& range, double number) {
  const bool above_minimum = range.minimum_excluded ? number > range.minimum : number >= range.minimum;
  return above_minimum && number <= range.maximum;
}

// "[0.1, 1.5] m", "(0, 2]": the interval notation docs/model.md uses.
std::string describe(const Range& range) {
  std::ostringstream text;
  text << (range.minimum_excluded ? '(' : '[') << range.minimum << ", " << range.maximum << ']';
  if (range.unit != "-") text << ' ' << range.unit;
  return text.str();
}

std::string join_path(std::string_view table, std::string_view key) {
  return table.empty() ? std::string{key} : std::string{table} + "." + std::string{key};
}

class Reader {
 public:
  Reader(const toml::table& root, std::string source, std::filesystem::path directory)
      : root_(root), source_(std::move(source)), directory_(std::move(directory)) {}

  [[noreturn]] void fail(const toml::node* where, const std::string& message) const {
    std::ostringstream text;
    text << source_;
    if (where != nullptr && where->source().begin.line > 0) {
      text << ':' << where->source().begin.line << ':' << where->source().begin.column;
    }
    text << ": error: " << message;
    throw ParameterError(text.str());
  }

  const toml::table* table(std::string_view path) const {
    const toml::node* node = root_.at_path(path).node();
    return node != nullptr ? node->as_table() : nullptr;
  }

  const toml::node* node(std::string_view table_path, std::string_view key) const {
    const toml::table* parent = table(table_path);
    return parent != nullptr ? parent->get(key) : nullptr;
  }

  // The closest existing node to point at when a key is missing: its table, else the file start.
  const toml::node* anchor(std::string_view table_path) const {
    const toml::table* parent = table(table_path);
    return parent != nullptr ? static_cast<const toml::node*>(parent) : nullptr;
  }

  void check_unknown_keys() const { check_table(root_, ""); }

  // Remembers where each key and table of the file is (VehicleParameters::key_locations).
  void record_locations(VehicleParameters& parameters) const { record_table(root_, "", parameters); }

  std::string read_string(std::string_view table_path, std::string_view key, bool required) const {
    const std::string path = join_path(table_path, key);
    const toml::node* value = node(table_path, key);
    if (value == nullptr) {
      if (required) fail(anchor(table_path), "missing key '" + path + "'");
      return {};
    }
    if (!value->is_string()) fail(value, path + ": expected a string");
    std::string text{value->as_string()->get()};
    for (const StringField& field : string_fields()) {
      if (field.table != table_path || field.key != key || field.choices.empty()) continue;
      if (std::find(field.choices.begin(), field.choices.end(), text) == field.choices.end()) {
        std::string list;
        for (std::string_view choice : field.choices) list += (list.empty() ? "" : ", ") + std::string{choice};
        fail(value, path + ": '" + text + "' is not one of " + list);
      }
    }
    return text;
  }

  // The value of a number or array field: required where the field applies to this vehicle, refused
  // where it does not (a key of another powertrain kind); nullptr then.
  template <typename Field>
  const toml::node* applicable_value(const Field& field, const VehicleParameters& parameters,
                                     const std::string& path) const {
    const toml::node* value = node(field.table, field.key);
    if (!field.applies(parameters)) {
      if (value != nullptr)
        fail(value, path + ": not used with this vehicle's " + context(field.table) + "; remove it");
      return nullptr;
    }
    if (value == nullptr && field.required) fail(anchor(field.table), "missing key '" + path + "'");
    return value;
  }

  void read_number(const NumberField& field, VehicleParameters& parameters) const {
    const std::string path = join_path(field.table, field.key);
    const toml::node* value = applicable_value(field, parameters, path);
    if (value == nullptr) return;
    if (!value->is_number()) fail(value, path + ": expected a number");
    const double number = value->value<double>().value_or(std::nan(""));
    check(value, path, number, field.range);
    field.target(parameters) = number * field.scale;
  }

  void read_array(const ArrayField& field, VehicleParameters& parameters) const {
    const std::string path = join_path(field.table, field.key);
    const toml::node* value = applicable_value(field, parameters, path);
    if (value == nullptr) return;
    const toml::array* array = value->as_array();
    if (array == nullptr || array->empty()) fail(value, path + ": expected a non-empty array of numbers");
    std::vector<double>& target = field.target(parameters);
    target.clear();
    for (const toml::node& element : *array) {
      if (!element.is_number()) fail(&element, path + ": expected a number");
      const double number = element.value<double>().value_or(std::nan(""));
      check(&element, path, number, field.range);
      target.push_back(number * field.scale);
    }
  }

  // tires.tir_file (magic_formula_6 only): a path relative to the preset's directory, else to the
  // shipped tire data (a preset directory's ../tires, then the source tree's emulator/tires/data).
  void read_tir_file(VehicleParameters& parameters) const {
    const toml::node* value = node("tires", "tir_file");
    if (parameters.tires.model != TireModelKind::magic_formula_6) {
      if (value != nullptr) fail(value, "tires.tir_file: not used with this vehicle's tires.model; remove it");
      return;
    }
    const std::string name = read_string("tires", "tir_file", true);
    const std::filesystem::path given{name};
    const std::filesystem::path& preset_directory = directory_;
    std::vector<std::filesystem::path> candidates;
    if (given.is_absolute()) {
      candidates.push_back(given);
    } else {
      candidates = {preset_directory / given, preset_directory / ".." / "tires" / given,
                    std::filesystem::path{HILEMU_SOURCE_TIRES_DIR} / given};
    }
    std::error_code error;
    for (const std::filesystem::path& candidate : candidates) {
      // Something in the way (a directory, a FIFO, a link to nothing) is refused, not passed over for
      // the shipped file of the same name: the run would use another tire without a word.
      const std::filesystem::file_status link = std::filesystem::symlink_status(candidate, error);
      if (link.type() == std::filesystem::file_type::not_found) continue;
      if (!std::filesystem::is_regular_file(candidate, error)) {
        fail(value, "tires.tir_file: '" + candidate.string() + "' is not a regular file" +
                        (std::filesystem::is_symlink(link) ? " (a link to nothing, or to no file)" : ""));
      }
      TirFile file = emulator::read_tir_file(candidate);
      parameters.tires.tir_file = candidate.string();
      parameters.tires.tir = std::make_shared<const MagicFormulaCoefficientSet>(file.coefficients);
      parameters.tires.tir_warnings = std::move(file.warnings);
      parameters.tires.tir_text = std::make_shared<const std::string>(std::move(file.text));
      return;
    }
    std::string searched;
    for (const std::filesystem::path& candidate : candidates) searched.append(" ").append(candidate.string());
    fail(value, "tires.tir_file: no such .tir file '" + name + "'; searched:" + searched);
  }

  void read_magic_formula(VehicleParameters& parameters) const {
    for (std::size_t index = 0; index < magic_formula_conditions.size(); ++index) {
      const std::string path = join_path(magic_formula_table, magic_formula_conditions[index]);
      const toml::node* value = node(magic_formula_table, magic_formula_conditions[index]);
      if (value == nullptr) continue;
      const toml::array* array = value->as_array();
      if (array == nullptr || array->size() != 4) fail(value, path + ": expected [B, C, D, E]");
      std::array<double, 4> numbers{};
      for (std::size_t i = 0; i < 4; ++i) {
        const toml::node& element = *array->get(i);
        if (!element.is_number()) fail(&element, path + ": expected a number");
        numbers[i] = element.value<double>().value_or(std::nan(""));
        check(&element, path + " " + std::string{magic_formula_coefficients[i]}, numbers[i], magic_formula_ranges[i]);
      }
      parameters.tires.magic_formula[index] = {numbers[0], numbers[1], numbers[2], numbers[3]};
    }
  }

 private:
  static std::string context(std::string_view table) {
    if (table.starts_with("powertrain.")) return "powertrain.type";
    if (table == "tires") return "tires.model";
    if (table == "suspension") return "tires.model (only a Magic Formula 5.2 / 6.1 tire responds to camber)";
    if (table == "differential") return "differential.front / differential.rear";
    return "powertrain.layout";
  }

  void check(const toml::node* where, const std::string& path, double number, const Range& range) const {
    if (!std::isfinite(number)) fail(where, path + ": value must be finite");
    if (!contains(range, number)) {
      std::ostringstream message;
      message.precision(12);  // 499.9995 rpm must not read as the bound 500 it misses
      message << path << " = " << number << " is not physically possible: must be within " << describe(range);
      fail(where, message.str());
    }
  }

  std::set<std::string> known_keys(std::string_view table_path) const {
    std::set<std::string> keys;
    for (const NumberField& field : number_fields())
      if (field.table == table_path) keys.emplace(field.key);
    for (const ArrayField& field : array_fields())
      if (field.table == table_path) keys.emplace(field.key);
    for (const StringField& field : string_fields())
      if (field.table == table_path) keys.emplace(field.key);
    if (table_path == magic_formula_table)
      for (std::string_view condition : magic_formula_conditions) keys.emplace(condition);
    // sub-tables
    auto add_child = [&](std::string_view full) {
      const std::string prefix = table_path.empty() ? "" : std::string{table_path} + ".";
      if (!full.starts_with(prefix) || full.size() == prefix.size()) return;
      const std::string_view rest = full.substr(prefix.size());
      keys.emplace(rest.substr(0, rest.find('.')));
    };
    for (const NumberField& field : number_fields()) add_child(field.table);
    for (const ArrayField& field : array_fields()) add_child(field.table);
    for (const StringField& field : string_fields()) add_child(field.table);
    add_child(magic_formula_table);
    return keys;
  }

  std::string location(const toml::node& where) const {
    std::ostringstream text;
    text << source_;
    if (where.source().begin.line > 0) text << ':' << where.source().begin.line << ':' << where.source().begin.column;
    return text.str();
  }

  void record_table(const toml::table& table, const std::string& path, VehicleParameters& parameters) const {
    if (!path.empty()) parameters.key_locations[path] = location(table);
    for (const auto& [key, value] : table) {
      const std::string full = join_path(path, key.str());
      if (const toml::table* child = value.as_table()) {
        record_table(*child, full, parameters);
      } else {
        parameters.key_locations[full] = location(value);
      }
    }
  }

  void check_table(const toml::table& table, const std::string& path) const {
    const std::set<std::string> keys = known_keys(path);
    for (const auto& [key, value] : table) {
      const std::string name{key.str()};
      const std::string full = join_path(path, name);
      if (keys.count(name) == 0) {
        const std::vector<std::string> best =
            common::closest_names(name, std::vector<std::string>(keys.begin(), keys.end()), 1);
        std::string message = "unknown key '" + full + "'";
        if (!best.empty()) message += "; did you mean '" + join_path(path, best.front()) + "'?";
        fail(&value, message);
      }
      if (const toml::table* child = value.as_table()) check_table(*child, full);
    }
  }

  const toml::table& root_;
  std::string source_;
  std::filesystem::path directory_;  // where a relative tires.tir_file is looked up first
};

std::string location_of(const VehicleParameters& p, std::string_view key);

// N per wheel, front and rear, standing on level ground (the whole mass split by the axle distances).
struct StaticWheelLoads {
  double front;
  double rear;
};
StaticWheelLoads static_wheel_loads(const VehicleParameters& p) {
  const double weight = p.total_mass() * standard_gravity, wheelbase = p.wheelbase();
  return {weight * p.chassis.cg_to_rear_axle / wheelbase / 2.0, weight * p.chassis.cg_to_front_axle / wheelbase / 2.0};
}

// A .tir file describes one tire size and load class. One that does not fit the car (another size, a
// truck's tire) still runs, so a warning, at the tire_file key, with what does not fit.
void warn_of_a_tire_file_for_another_tire(VehicleParameters& p) {
  if (p.tires.model != TireModelKind::magic_formula_6 || p.tires.tir == nullptr) return;
  const MagicFormulaCoefficientSet& c = *p.tires.tir;
  const std::string where = location_of(p, "tires.tir_file") + ": warning: tires.tir_file: ";
  const auto number = [](double value, int digits) {
    std::ostringstream text;
    text << std::setprecision(digits) << value;
    return text.str();
  };
  // The rolling radius of a loaded tire is below its unloaded radius, by a few per cent.
  const double radius = p.wheels.radius, unloaded = c.UNLOADED_RADIUS;
  if (unloaded > 0.0 && (radius > unloaded || radius < 0.85 * unloaded)) {
    p.tires.tir_warnings.push_back(where + "wheels.radius_m = " + number(radius, 4) + " m against the file's " +
                                   "UNLOADED_RADIUS = " + number(unloaded, 4) +
                                   " m: a loaded tire rolls on a few per cent less than its unloaded radius "
                                   "(a file of another tire size?)");
  }
  // The file's load sensitivity is fitted around FNOMIN: a car's static wheel loads are near it.
  const double nominal = c.FNOMIN * c.LFZO;
  if (p.total_mass() > 0.0 && p.wheelbase() > 0.0 && nominal > 0.0) {
    const auto [front, rear] = static_wheel_loads(p);
    const auto outside = [&](double load) { return load < nominal / 3.0 || load > 3.0 * nominal; };
    if (outside(front) || outside(rear)) {
      const auto newton = [](double load) { return std::to_string(std::llround(load)) + " N"; };
      p.tires.tir_warnings.push_back(where + "the static wheel loads (" + newton(front) + " front, " + newton(rear) +
                                     " rear) are far from the file's FNOMIN * LFZO = " + newton(nominal) +
                                     ", the load its coefficients are fitted around (a file of another load class?)");
    }
  }
}

VehicleParameters read(const toml::table& root, const std::string& source, const std::filesystem::path& directory) {
  Reader reader{root, source, directory};
  reader.check_unknown_keys();

  VehicleParameters parameters;
  parameters.source_file = source;
  parameters.name = reader.read_string("vehicle", "name", true);
  parameters.description = reader.read_string("vehicle", "description", false);
  parameters.model =
      reader.read_string("vehicle", "model", true) == "bicycle" ? ModelKind::bicycle : ModelKind::two_track;
  const std::string tire = reader.read_string("tires", "model", true);
  parameters.tires.model = find_tire_model(tire).value_or(TireModelKind::dugoff);  // the name was checked
  reader.read_tir_file(parameters);
  parameters.tires.aligning_torque = reader.read_string("tires", "aligning_torque", false) == "tir"
                                         ? AligningTorqueSource::tir
                                         : AligningTorqueSource::trail;
  auto differential_kind = [&](std::string_view key) {
    const std::string kind = reader.read_string("differential", key, false);
    return kind == "limited_slip" ? DifferentialKind::limited_slip
           : kind == "locked"     ? DifferentialKind::locked
                                  : DifferentialKind::open;
  };
  parameters.powertrain.differential.front.kind = differential_kind("front");
  parameters.powertrain.differential.rear.kind = differential_kind("rear");
  parameters.powertrain.kind = reader.read_string("powertrain", "type", true) == "combustion"
                                   ? PowertrainKind::combustion
                                   : PowertrainKind::electric;
  const std::string layout = reader.read_string("powertrain", "layout", true);
  parameters.powertrain.layout = layout == "fwd"   ? DriveLayout::front_wheel_drive
                                 : layout == "awd" ? DriveLayout::all_wheel_drive
                                                   : DriveLayout::rear_wheel_drive;
  for (const NumberField& field : number_fields()) reader.read_number(field, parameters);
  for (const ArrayField& field : array_fields()) reader.read_array(field, parameters);
  reader.read_magic_formula(parameters);
  reader.record_locations(parameters);
  if (parameters.powertrain.layout == DriveLayout::front_wheel_drive) parameters.powertrain.front_torque_share = 1.0;
  if (parameters.powertrain.layout == DriveLayout::rear_wheel_drive) parameters.powertrain.front_torque_share = 0.0;

  // Array shapes are checked here because only the reader knows where the arrays are.
  if (parameters.powertrain.kind == PowertrainKind::combustion) {
    const CombustionDriveParameters& engine = parameters.powertrain.combustion;
    const toml::node* speeds = reader.node("powertrain.combustion", "map_speed_rpm");
    if (engine.full_load_torque.size() != engine.map_speed.size() ||
        engine.drag_torque.size() != engine.map_speed.size()) {
      reader.fail(
          speeds,
          "powertrain.combustion: map_speed_rpm, full_load_torque_n_m and drag_torque_n_m must have the same length");
    }
    for (std::size_t i = 1; i < engine.map_speed.size(); ++i) {
      if (!(engine.map_speed[i] > engine.map_speed[i - 1])) {
        reader.fail(speeds, "powertrain.combustion.map_speed_rpm: breakpoints must be strictly ascending");
      }
    }
  }
  validate_vehicle_parameters(parameters);
  warn_of_a_tire_file_for_another_tire(parameters);
  return parameters;
}

}  // namespace

namespace {

// Where a problem with `key` shows in the file: the key itself, else the closest enclosing table
// that the file has, else the file (or "parameters" when they were built in code).
std::string location_of(const VehicleParameters& p, std::string_view key) {
  std::string path{key};
  while (true) {
    const auto found = p.key_locations.find(path);
    if (found != p.key_locations.end()) return found->second;
    const std::size_t dot = path.rfind('.');
    if (dot == std::string::npos) break;
    path.resize(dot);
  }
  return p.source_file.empty() ? std::string{"parameters"} : p.source_file;
}

}  // namespace

namespace {
constexpr std::size_t max_gears = 32;  // a heavy truck's range-and-splitter box has 18 to 24
std::string ratio_text(double ratio) {
  std::ostringstream text;
  text << ratio;
  return text.str();
}
}  // namespace

void validate_vehicle_parameters(const VehicleParameters& p) {
  // `key` names the preset key the problem is about; the message then starts with its file:line.
  auto fail = [&](std::string_view key, const std::string& message) {
    throw ParameterError(location_of(p, key) + ": error: " + std::string{key} + ": " + message);
  };
  const double mass = p.total_mass();
  const double wheelbase = p.wheelbase();
  if (!(mass > 0.0)) fail("chassis.sprung_mass_kg", "the total mass must be > 0");
  if (!(wheelbase > 0.0))
    fail("chassis.cg_to_front_axle_m", "the wheelbase (cg_to_front_axle_m + cg_to_rear_axle_m) must be > 0");
  const double unsprung = mass - p.chassis.sprung_mass;
  const double sprung_height = (mass * p.chassis.cg_height - unsprung * p.wheels.radius) / p.chassis.sprung_mass;
  if (!(sprung_height > 0.0)) {
    fail("chassis.cg_height_m",
         "below the wheel centres once the unsprung masses are taken out; "
         "the sprung centre of gravity would be underground");
  }
  const double roll_axis = (p.suspension.roll_centre_height_front * p.chassis.cg_to_rear_axle +
                            p.suspension.roll_centre_height_rear * p.chassis.cg_to_front_axle) /
                           wheelbase;
  const double roll_arm = sprung_height - roll_axis;
  const double roll_stiffness = p.suspension.spring_rate_front * p.chassis.track_front * p.chassis.track_front / 2.0 +
                                p.suspension.anti_roll_bar_front +
                                p.suspension.spring_rate_rear * p.chassis.track_rear * p.chassis.track_rear / 2.0 +
                                p.suspension.anti_roll_bar_rear;
  if (p.model == ModelKind::two_track && !(roll_stiffness > p.chassis.sprung_mass * standard_gravity * roll_arm)) {
    fail("suspension",
         "the roll stiffness of springs and anti-roll bars is below the sprung mass's gravity roll "
         "moment (m_s g h'); the body would fall over");
  }
  if (p.brakes.max_pressure <= 0.0) fail("brakes.max_pressure_bar", "must be > 0");

  // The explicit tire stiffnesses (Dugoff, saturating; the Magic Formula derives its own from B*C*D*Fz)
  // must exist and be those of a road tire: a slip stiffness below twice the wheel's static load would
  // need more than 50 % slip (or a 27 deg slip angle) to use the friction mu = 1 (road tires: 5-30
  // times their load). Zero, e.g. a preset written for the Magic Formula run with --tire dugoff,
  // would make a car without grip that never stops.
  const auto [load_front, load_rear] = static_wheel_loads(p);
  if (p.tires.model == TireModelKind::magic_formula_6 && p.tires.tir == nullptr) {
    fail("tires.model",
         "the magic_formula_6 tire model needs tires.tir_file (a .tir file of MF 5.2 / 6.1 coefficients)");
  }
  if (p.tires.aligning_torque == AligningTorqueSource::tir) {
    if (p.tires.model != TireModelKind::magic_formula_6) {
      fail("tires.aligning_torque",
           "'tir' takes the aligning moment from the tire's .tir file: it needs the "
           "magic_formula_6 tire model (this vehicle's is " +
               std::string{tire_model_name(p.tires.model)} + "); use 'trail'");
    }
    if (p.model == ModelKind::bicycle) {
      fail("tires.aligning_torque",
           "'tir': the bicycle model has one tire per axle and no .tir tire; its kingpin "
           "torque uses the trail model (tires.pneumatic_trail_m); use 'trail'");
    }
    if (!(p.tires.tir->UNLOADED_RADIUS > 0.0)) {
      fail("tires.aligning_torque",
           "'tir': the .tir file has no UNLOADED_RADIUS > 0, the length the aligning moment scales with");
    }
  }
  if (explicit_tire_stiffness(p)) {
    const std::string model{tire_model_name(p.tires.model)};
    struct Stiffness {
      std::string_view key;
      double value;
      double load;
      std::string_view unit;
    };
    const Stiffness stiffnesses[] = {
        {"tires.cornering_stiffness_front_n_per_rad", p.tires.cornering_stiffness_front, load_front, "N/rad"},
        {"tires.cornering_stiffness_rear_n_per_rad", p.tires.cornering_stiffness_rear, load_rear, "N/rad"},
        {"tires.longitudinal_stiffness_front_n", p.tires.longitudinal_stiffness_front, load_front, "N"},
        {"tires.longitudinal_stiffness_rear_n", p.tires.longitudinal_stiffness_rear, load_rear, "N"},
    };
    std::string missing;
    for (const Stiffness& s : stiffnesses) {
      if (!p.key_locations.empty() && !p.key_locations.contains(s.key))
        missing += (missing.empty() ? "" : ", ") + std::string{s.key};
    }
    if (!missing.empty()) {
      const auto chosen = p.key_locations.find("tires.model");
      fail("tires",
           "the " + model + " tire model needs " + missing +
               " (N/rad and N per unit slip, per tire), which this table does not give" +
               (chosen != p.key_locations.end() ? " (the file names its tire model at " + chosen->second + ")" : ""));
    }
    for (const Stiffness& s : stiffnesses) {
      if (!(s.value >= 2.0 * s.load)) {
        std::ostringstream message;
        message << s.value << " " << s.unit << " is not physically possible with the " << model
                << " tire model: it must be at least twice the static wheel load, " << std::llround(2.0 * s.load) << " "
                << s.unit << " (a road tire's slip stiffness is 5-30 times its load)";
        fail(s.key, message.str());
      }
    }
  }

  // Explicit RK4 is stable for |lambda*h| < 2.78. The stiffest modes are the wheel on its tire carcass
  // (oscillation sqrt(C R^2/(sigma J))) and, at standstill, the carcass damping on a free wheel
  // (C tau R^2/(sigma J)); refuse an internal step the model cannot integrate.
  const double slope = p.tires.magic_formula[0].stiffness_factor * p.tires.magic_formula[0].shape_factor *
                       p.tires.magic_formula[0].peak_factor;
  double stiffness_front =
      p.tires.model == TireModelKind::magic_formula ? slope * load_front : p.tires.longitudinal_stiffness_front;
  double stiffness_rear =
      p.tires.model == TireModelKind::magic_formula ? slope * load_rear : p.tires.longitudinal_stiffness_rear;
  if (p.tires.model == TireModelKind::magic_formula_6) {
    const MagicFormula6 formula{*p.tires.tir};
    stiffness_front = formula.evaluate(0.0, 0.0, 0.0, load_front, 1.0).longitudinal_stiffness;
    stiffness_rear = formula.evaluate(0.0, 0.0, 0.0, load_rear, 1.0).longitudinal_stiffness;
  }
  const double radius2 = p.wheels.radius * p.wheels.radius;
  const double sigma = p.tires.relaxation_length_longitudinal;
  const double stiff = std::max(stiffness_front * radius2 / (sigma * p.wheels.inertia_front),
                                stiffness_rear * radius2 / (sigma * p.wheels.inertia_rear));
  const double h = p.integration.max_internal_step;
  if (h * std::sqrt(stiff) > 2.5 || h * stiff * p.tires.low_speed_damping_time > 2.5) {
    std::ostringstream message;
    message << h << " s is too long for this tire/wheel combination (explicit RK4 would diverge); use at most "
            << 2.5 / std::max(std::sqrt(stiff), stiff * p.tires.low_speed_damping_time)
            << " s, or a longer relaxation length / shorter low_speed_damping_time_s";
    fail("integration.max_internal_step_s", message.str());
  }
  if (h > 0.01) fail("integration.max_internal_step_s", "must be <= 0.01 s");

  // The body's roll and pitch on springs, tires and (at the ends of travel) stops: each inertia and
  // stiffness within its range can still make a mode RK4 cannot follow (a 1 kg m^2 pitch inertia on
  // a car). Bound each by its oscillation with the stops engaged plus its damping rate.
  const SuspensionParameters& suspension = p.suspension;
  const double tire = suspension.tire_vertical_stiffness;
  auto in_series = [](double first, double second) { return first * second / (first + second); };
  const double stop = in_series(suspension.travel_stop_stiffness, tire);
  const double half_track_front2 = p.chassis.track_front * p.chassis.track_front / 2.0;
  const double half_track_rear2 = p.chassis.track_rear * p.chassis.track_rear / 2.0;
  const double front2 = p.chassis.cg_to_front_axle * p.chassis.cg_to_front_axle;
  const double rear2 = p.chassis.cg_to_rear_axle * p.chassis.cg_to_rear_axle;
  const double roll_spring =
      in_series(suspension.spring_rate_front * half_track_front2 + suspension.anti_roll_bar_front,
                tire * half_track_front2) +
      in_series(suspension.spring_rate_rear * half_track_rear2 + suspension.anti_roll_bar_rear,
                tire * half_track_rear2) +
      stop * (half_track_front2 + half_track_rear2);
  const double roll_damping = suspension.damping_front * half_track_front2 + suspension.damping_rear * half_track_rear2;
  const double pitch_spring = 2.0 * (suspension.spring_rate_front * front2 + suspension.spring_rate_rear * rear2) +
                              2.0 * stop * (front2 + rear2);
  const double pitch_damping = 2.0 * (suspension.damping_front * front2 + suspension.damping_rear * rear2);
  struct BodyMode {
    std::string_view key;
    std::string_view name;
    double rate;  // 1/s
  };
  const BodyMode body_modes[] = {
      {"chassis.roll_inertia_kg_m2", "roll",
       std::sqrt(roll_spring / p.chassis.roll_inertia) + roll_damping / p.chassis.roll_inertia},
      {"chassis.pitch_inertia_kg_m2", "pitch",
       std::sqrt(pitch_spring / p.chassis.pitch_inertia) + pitch_damping / p.chassis.pitch_inertia},
  };
  for (const BodyMode& mode : body_modes) {
    if (h * mode.rate > 2.5) {
      std::ostringstream message;
      message << "the body's " << mode.name << " mode on springs, dampers and stops (" << std::llround(mode.rate)
              << " 1/s) is too fast for an internal step of " << h
              << " s (explicit RK4 would diverge); use a larger inertia, softer springs or less damping";
      fail(mode.key, message.str());
    }
  }

  // The bicycle model's lateral and yaw modes are fastest at its speed floor: (2 C_f + 2 C_r)/(m v)
  // and 2 (C_f a^2 + C_r b^2)/(I_z v). Checked for every preset, since --model can switch to it.
  const BicycleConstants bicycle = bicycle_constants(p);
  const double floor_speed = p.bicycle.min_speed;
  const double bicycle_rate = 2.0 * (bicycle.cornering_front + bicycle.cornering_rear) / (bicycle.mass * floor_speed) +
                              2.0 *
                                  (bicycle.cornering_front * bicycle.front * bicycle.front +
                                   bicycle.cornering_rear * bicycle.rear * bicycle.rear) /
                                  (bicycle.yaw_inertia * floor_speed);
  if (h * bicycle_rate > 2.5) {
    std::ostringstream message;
    message << "with these tire stiffnesses and chassis.yaw_inertia_kg_m2 the bicycle model's lateral and yaw "
               "modes at this floor speed ("
            << std::llround(bicycle_rate) << " 1/s) are too fast for an internal step of " << h
            << " s (explicit RK4 would diverge); raise the floor to at least " << floor_speed * h * bicycle_rate / 2.5
            << " m/s";
    fail("bicycle.min_speed_m_per_s", message.str());
  }

  // The steering column is integrated with the same internal step. Each key within its range can
  // still combine into a mode RK4 cannot follow (heavy damping on a light column: NaN within a
  // second). Bound its fastest eigenvalue by the torsion-bar oscillation of the two inertias plus
  // every damping rate, the friction's slope near standstill included, and refuse what diverges.
  const SteeringParameters& steering = p.steering;
  const double wheel_mobility = 1.0 / steering.steering_wheel_inertia;
  const double column_mobility = 1.0 / steering.column_inertia;
  const double oscillation = std::sqrt(steering.torsion_bar_stiffness * (wheel_mobility + column_mobility));
  const double damping = steering.torsion_bar_damping * (wheel_mobility + column_mobility) +
                         (steering.column_damping + steering.assist_damping +
                          steering.column_friction / steering_friction_smoothing_speed) *
                             column_mobility +
                         steering.steering_wheel_damping * wheel_mobility;
  if (h * (oscillation + damping) > 2.5) {
    std::ostringstream message;
    message << "the steering column's fastest mode (" << std::llround(oscillation + damping)
            << " 1/s) is too fast for an internal step of " << h << " s (explicit RK4 would diverge); "
            << "use heavier steering_wheel_inertia_kg_m2 / column_inertia_kg_m2 or less stiffness, damping and "
               "friction, or at most max_internal_step_s = "
            << 2.5 / (oscillation + damping) << " s";
    fail("steering", message.str());
  }
  if (p.powertrain.kind == PowertrainKind::combustion) {
    const CombustionDriveParameters& engine = p.powertrain.combustion;
    if (engine.map_speed.size() < 2) fail("powertrain.combustion.map_speed_rpm", "needs at least two breakpoints");
    if (!(engine.max_speed > engine.idle_speed))
      fail("powertrain.combustion.max_speed_rpm", "must exceed idle_speed_rpm");
    if (!(engine.upshift_speed_light > engine.downshift_speed) ||
        !(engine.upshift_speed_full > engine.downshift_speed)) {
      fail("powertrain.combustion.downshift_speed_rpm", "must be below both upshift speeds (else the gearbox hunts)");
    }
    if (engine.gear_ratios.empty()) fail("powertrain.combustion.gear_ratios", "must not be empty");
    // First gear first: the gearbox shifts up to the next lower ratio. Reversed (0.76 ... 3.45) it
    // started in top gear and shifted into first, and accelerated 0-100 in 31 s instead of 12.
    if (engine.gear_ratios.size() > max_gears) {
      fail("powertrain.combustion.gear_ratios",
           "has " + std::to_string(engine.gear_ratios.size()) + " gears, more than " + std::to_string(max_gears));
    }
    for (std::size_t gear = 1; gear < engine.gear_ratios.size(); ++gear) {
      if (!(engine.gear_ratios[gear] < engine.gear_ratios[gear - 1])) {
        fail("powertrain.combustion.gear_ratios",
             "must fall from first gear to the top one: gear " + std::to_string(gear + 1) + "'s ratio " +
                 ratio_text(engine.gear_ratios[gear]) + " is not below gear " + std::to_string(gear) + "'s " +
                 ratio_text(engine.gear_ratios[gear - 1]));
      }
    }
  }
}

VehicleParameters parse_vehicle_parameters(std::string_view text, const std::string& source_name,
                                           const std::filesystem::path& directory) {
  try {
    const toml::table root = common::parse_toml(text, source_name);
    return read(root, source_name, directory);
  } catch (const toml::parse_error& error) {
    std::ostringstream message;
    message << source_name << ':' << error.source().begin.line << ':' << error.source().begin.column
            << ": error: " << error.description();
    throw ParameterError(message.str());
  }
}

VehicleParameters parse_vehicle_parameters(std::string_view text, const std::string& source_name) {
  return parse_vehicle_parameters(text, source_name, std::filesystem::path{source_name}.parent_path());
}

namespace {

// A preset path that is not a readable regular file: what it is instead (a FIFO would block the
// reader, /dev/zero never end).
[[noreturn]] void refuse_preset_file(const std::filesystem::path& file, const FileReadError& error) {
  std::error_code ignored;
  const bool missing = !std::filesystem::exists(file, ignored);
  throw ParameterError(file.string() + ": error: " + (missing ? std::string{"no such preset file"} : error.reason()));
}

}  // namespace

VehicleParameters load_vehicle_parameters(const std::filesystem::path& file) {
  std::string text;
  try {
    text = read_regular_file(file, max_preset_file_bytes);
  } catch (const FileReadError& error) {
    refuse_preset_file(file, error);
  }
  return parse_vehicle_parameters(text, file.string());
}

std::vector<ParameterRange> parameter_ranges() {
  std::vector<ParameterRange> ranges;
  auto add = [&](std::string key, const Range& range) {
    ranges.push_back({std::move(key), std::string{range.unit}, range.minimum, range.maximum, range.minimum_excluded});
  };
  for (const NumberField& field : number_fields()) add(join_path(field.table, field.key), field.range);
  for (const ArrayField& field : array_fields()) add(join_path(field.table, field.key), field.range);
  for (std::size_t i = 0; i < magic_formula_coefficients.size(); ++i)
    add(std::string{magic_formula_table} + " " + std::string{magic_formula_coefficients[i]}, magic_formula_ranges[i]);
  return ranges;
}

std::vector<std::filesystem::path> source_preset_directories() { return {HILEMU_SOURCE_PRESETS_DIR}; }

std::vector<std::string> available_presets(const std::vector<std::filesystem::path>& directories) {
  return toml_names(directories);
}

std::filesystem::path find_preset(const std::string& name_or_path,
                                  const std::vector<std::filesystem::path>& directories) {
  const std::filesystem::path given{name_or_path};
  if (looks_like_path(name_or_path)) {
    try {
      require_regular_file(given);
    } catch (const FileReadError& error) {
      refuse_preset_file(given, error);
    }
    return given;
  }
  if (auto found = find_named_toml(name_or_path, directories)) return *found;
  std::string message = "error: no vehicle preset named '" + name_or_path + "'; searched:";
  for (const std::filesystem::path& directory : directories) message.append(" ").append(directory.string());
  message += "; available:";
  for (const std::string& name : available_presets(directories)) message.append(" ").append(name);
  throw ParameterError(message);
}

VehicleParameters load_preset(const std::string& name_or_path, const std::vector<std::filesystem::path>& directories) {
  return load_vehicle_parameters(find_preset(name_or_path, directories));
}

}  // namespace hilemu::emulator
