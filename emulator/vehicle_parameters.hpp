#pragma once
// Every number that describes one vehicle, in SI units (angles rad, speeds rad/s, pressures Pa).
// Filled from a preset file (emulator/presets/*.toml, see parameter_loader.hpp); the loader refuses
// physically impossible values, so the models can rely on them being positive where it matters.

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hilemu::emulator {

enum class ModelKind { two_track, bicycle };
enum class TireModelKind { dugoff, magic_formula, saturating, magic_formula_6 };
// Where the two-track model's kingpin torque takes the tires' aligning moment from: the preset's trail
// model (docs/model.md section 10) or the .tir file's MF 6.1 aligning moment.
enum class AligningTorqueSource { trail, tir };
enum class PowertrainKind { electric, combustion };
enum class DriveLayout { front_wheel_drive, rear_wheel_drive, all_wheel_drive };

struct MagicFormulaCoefficientSet;  // emulator/tires/tir_file.hpp

struct ChassisParameters {
  double sprung_mass = 0.0;          // kg
  double unsprung_mass_front = 0.0;  // kg, per wheel
  double unsprung_mass_rear = 0.0;   // kg, per wheel
  double cg_to_front_axle = 0.0;     // m, l_f (centre of gravity of the whole vehicle)
  double cg_to_rear_axle = 0.0;      // m, l_r
  double track_front = 0.0;          // m
  double track_rear = 0.0;           // m
  double cg_height = 0.0;            // m, whole vehicle, above ground
  double roll_inertia = 0.0;         // kg·m^2, sprung mass about its roll axis
  double pitch_inertia = 0.0;        // kg·m^2, sprung mass about its pitch axis
  double yaw_inertia = 0.0;          // kg·m^2, whole vehicle
};

struct SuspensionParameters {
  double spring_rate_front = 0.0;         // N/m, per wheel, at the wheel
  double spring_rate_rear = 0.0;          // N/m
  double damping_front = 0.0;             // N·s/m, per wheel, at the wheel
  double damping_rear = 0.0;              // N·s/m
  double anti_roll_bar_front = 0.0;       // N·m/rad, roll stiffness added by the bar
  double anti_roll_bar_rear = 0.0;        // N·m/rad
  double roll_centre_height_front = 0.0;  // m
  double roll_centre_height_rear = 0.0;   // m
  double pitch_centre_height = 0.0;       // m
  double tire_vertical_stiffness = 0.0;   // N/m, per tire, in series with the suspension
  // Wheel travel from the static position to the bump stop (compression) and to the rebound stop
  // (extension), at the wheel; beyond them the stop spring (in series with the tire) takes over.
  double bump_travel_front = 0.0;      // m
  double bump_travel_rear = 0.0;       // m
  double rebound_travel_front = 0.0;   // m
  double rebound_travel_rear = 0.0;    // m
  double travel_stop_stiffness = 0.0;  // N/m, per wheel, bump and rebound stops
  // Camber, for the tire models that respond to it (Magic Formula 5.2 / 6.1; optional, default 0). The
  // static camber of both wheels of an axle, negative with the top of the wheel towards the car (the
  // usual setting); the roll camber, the camber change relative to the road per unit of body roll: 1 =
  // the wheel leans with the body, 0 = it stays upright (docs/model.md section 7, "Camber").
  double static_camber_front = 0.0;  // rad
  double static_camber_rear = 0.0;   // rad
  double roll_camber_front = 0.0;    // rad/rad
  double roll_camber_rear = 0.0;     // rad/rad
};

struct WheelParameters {
  double radius = 0.0;                          // m, effective rolling radius
  double inertia_front = 0.0;                   // kg·m^2, per wheel (wheel, tire, hub, brake disc)
  double inertia_rear = 0.0;                    // kg·m^2
  double rolling_resistance_coefficient = 0.0;  // -
};

// Magic Formula coefficients B, C, D, E for one road condition (seed 002 Table 2.2).
struct MagicFormulaCoefficients {
  double stiffness_factor = 0.0;  // B
  double shape_factor = 0.0;      // C
  double peak_factor = 0.0;       // D (= peak friction coefficient of that condition)
  double curvature_factor = 0.0;  // E
};

struct TireParameters {
  TireModelKind model = TireModelKind::dugoff;
  double cornering_stiffness_front = 0.0;     // N/rad, per tire (Dugoff, saturating, bicycle)
  double cornering_stiffness_rear = 0.0;      // N/rad
  double longitudinal_stiffness_front = 0.0;  // N per unit slip, per tire
  double longitudinal_stiffness_rear = 0.0;
  AligningTorqueSource aligning_torque = AligningTorqueSource::trail;
  double pneumatic_trail = 0.0;                 // m, at zero lateral utilisation (the trail model)
  double mechanical_trail = 0.0;                // m, caster trail
  double relaxation_length_longitudinal = 0.0;  // m
  double relaxation_length_lateral = 0.0;       // m
  double low_speed_damping_time = 0.0;          // s, carcass damping added near standstill
  double low_speed_damping_speed = 0.0;         // m/s, speed below which that damping acts
  // m/s: below this rolling speed a tire with a falling force-slip curve (Magic Formula) slides on
  // its peak, not its sliding friction: rubber friction rises to its static value as sliding slows.
  double static_friction_speed = 0.0;
  // Road conditions ordered dry, wet, snow, ice; the wheel's friction coefficient selects (and
  // interpolates between) them by their peak factor D.
  std::array<MagicFormulaCoefficients, 4> magic_formula{{
      {10.0, 1.9, 1.0, 0.97},  // dry tarmac, seed 002 Table 2.2
      {12.0, 2.3, 0.82, 1.0},  // wet tarmac
      {5.0, 2.0, 0.3, 1.0},    // snow
      {4.0, 2.0, 0.1, 1.0},    // ice
  }};
  // magic_formula_6: the coefficients read from the preset's tires.tir_file (resolved path kept for messages).
  std::string tir_file;
  std::shared_ptr<const MagicFormulaCoefficientSet> tir;
  std::shared_ptr<const std::string> tir_text;  // the file's bytes as read: a recording records their digest
  std::vector<std::string> tir_warnings;  // the reader's warnings (unknown keys, file:line), for the caller to show
};

struct AeroParameters {
  double drag_coefficient = 0.0;                // -
  double frontal_area = 0.0;                    // m^2
  double air_density = 1.225;                   // kg/m^3
  double drag_height = 0.0;                     // m, height at which the drag acts
  double side_force_coefficient = 0.0;          // -, C_s: side force / (1/2 rho A_s |V_a| v_a)
  double side_area = 0.0;                       // m^2, projected side area A_s
  double centre_of_pressure_ahead_of_cg = 0.0;  // m, where the side force acts (negative = behind)
};

struct SteeringParameters {
  double ratio = 0.0;                   // steering-wheel angle / road-wheel angle
  double ackermann_factor = 0.0;        // 0 = parallel steer, 1 = full Ackermann
  double steering_wheel_inertia = 0.0;  // kg·m^2
  double column_inertia = 0.0;          // kg·m^2, lower column + EPS motor + rack + road wheels, at the column
  double torsion_bar_stiffness = 0.0;   // N·m/rad
  double torsion_bar_damping = 0.0;     // N·m·s/rad
  double column_friction = 0.0;         // N·m, Coulomb friction at the column
  double column_damping = 0.0;          // N·m·s/rad
  double steering_wheel_damping = 0.0;  // N·m·s/rad (driver_torque mode)
  double assist_gain = 0.0;             // K_a of seed 001 eq. (2.1)
  double assist_speed_decay = 0.0;      // s/m, alpha of seed 001 eq. (2.2)
  double assist_damping = 0.0;          // N·m·s/rad, active column damping of the built-in assist law
};

struct BrakeParameters {
  double torque_per_pressure_front = 0.0;  // N·m/Pa, per wheel
  double torque_per_pressure_rear = 0.0;   // N·m/Pa, per wheel
  double max_pressure = 0.0;               // Pa
  double hydraulic_time_constant = 0.0;    // s, first-order lag from request to wheel pressure
  double hold_stiffness = 0.0;             // N·m/rad, torsional stiffness of a sticking brake
  double hold_damping = 0.0;               // N·m·s/rad
  double park_holding_torque = 0.0;        // N·m per driven wheel in park
};

struct ElectricDriveParameters {
  double max_torque = 0.0;       // N·m, motor
  double max_power = 0.0;        // W, motor
  double max_speed = 0.0;        // rad/s, motor
  double reduction_ratio = 0.0;  // motor speed / wheel speed
  double rotor_inertia = 0.0;    // kg·m^2
};

struct CombustionDriveParameters {
  std::vector<double> map_speed;         // rad/s, engine speed breakpoints, ascending
  std::vector<double> full_load_torque;  // N·m at full pedal
  std::vector<double> drag_torque;       // N·m, friction torque (positive) at zero pedal
  double idle_speed = 0.0;               // rad/s
  double max_speed = 0.0;                // rad/s, fuel cut
  double engine_inertia = 0.0;           // kg·m^2
  double transmission_inertia = 0.0;     // kg·m^2
  std::vector<double> gear_ratios;       // forward gears, first to last
  double reverse_ratio = 0.0;            // magnitude
  double final_drive_ratio = 0.0;
  double first_gear_torque_limit = 1.0;  // fraction of the engine torque allowed in first gear
  double upshift_speed_light = 0.0;      // rad/s, engine speed to upshift at light pedal
  double upshift_speed_full = 0.0;       // rad/s, at full pedal
  double downshift_speed = 0.0;          // rad/s
  double min_shift_interval = 0.0;       // s
};

// Per axle: how the axle's drive torque is split between its wheels (emulator/differential.hpp).
enum class DifferentialKind { open, limited_slip, locked };
struct AxleDifferentialParameters {
  DifferentialKind kind = DifferentialKind::open;
  double torque_bias_ratio = 1.0;  // limited_slip: largest ratio of the slower to the faster wheel's torque
  double preload = 0.0;            // N·m, limited_slip: locking torque at zero drive torque
};
struct DifferentialParameters {
  AxleDifferentialParameters front, rear;
};

struct PowertrainParameters {
  PowertrainKind kind = PowertrainKind::electric;
  DriveLayout layout = DriveLayout::rear_wheel_drive;
  double front_torque_share = 0.0;    // all_wheel_drive: fraction of the torque sent to the front axle
  double driveline_efficiency = 1.0;  // -
  DifferentialParameters differential;
  ElectricDriveParameters electric;
  CombustionDriveParameters combustion;
};

struct BicycleParameters {
  double min_speed = 0.0;  // m/s, floor of |vx| in the slip-angle denominators
};

struct IntegrationParameters {
  double max_internal_step = 0.001;  // s; longer steps are split into equal sub-steps no longer than this
};

struct VehicleParameters {
  std::string name;
  std::string description;
  std::string source_file;  // where it was loaded from (empty when built in code)
  // "file:line:column" of every key and table the file gave ("tires", "tires.model", ...), so that
  // checks made after loading (validate_vehicle_parameters, e.g. after a CLI override) can point at it.
  std::map<std::string, std::string, std::less<>> key_locations;
  ModelKind model = ModelKind::two_track;
  ChassisParameters chassis;
  SuspensionParameters suspension;
  WheelParameters wheels;
  TireParameters tires;
  AeroParameters aero;
  SteeringParameters steering;
  BrakeParameters brakes;
  PowertrainParameters powertrain;
  BicycleParameters bicycle;
  IntegrationParameters integration;

  double total_mass() const {
    return chassis.sprung_mass + 2.0 * chassis.unsprung_mass_front + 2.0 * chassis.unsprung_mass_rear;
  }
  double wheelbase() const { return chassis.cg_to_front_axle + chassis.cg_to_rear_axle; }
};

inline constexpr double standard_gravity = 9.80665;  // m/s^2

}  // namespace hilemu::emulator
