#pragma once
// The 3-DOF dynamic bicycle model of seed 003 (linear tires, small angles) as a runtime vehicle:
// states vx, vy, yaw rate and the planar pose, plus the steering column and a vehicle-level sticking
// brake. Longitudinal forces come from the same powertrain and brakes as the two-track model, without
// wheel spin dynamics (wheels roll without slip). Valid for forward driving above a few m/s; below
// bicycle.min_speed the slip-angle denominators are floored (seed 003 divides by vx).
// Each axle's force is bounded by the road: the linear lateral force and the longitudinal force
// together lie within the friction circle mu_axle * Fz_axle (mu_axle the mean of the axle's two wheels'
// road friction, Fz_axle its static share of the weight plus the quasi-static longitudinal load
// transfer of the previous step), so that --mu and a road's friction act on this model too
// (docs/model.md section 11).

#include <memory>

#include <Eigen/Core>

#include "emulator/aerodynamics.hpp"
#include "emulator/brake_system.hpp"
#include "emulator/powertrain.hpp"
#include "emulator/steering_system.hpp"
#include "emulator/vehicle_model.hpp"

namespace hilemu::emulator {

// The linear single-track data of seed 003: per-tire cornering stiffness (the model uses 2*C per axle).
struct BicycleConstants {
  double mass = 0.0;             // kg
  double yaw_inertia = 0.0;      // kg·m^2
  double front = 0.0;            // m, a
  double rear = 0.0;             // m, b
  double cornering_front = 0.0;  // N/rad, per tire (cfc)
  double cornering_rear = 0.0;   // N/rad, per tire (crc)
};

// From any preset: Dugoff/saturating use their stiffness, the Magic Formula its slope B*C*D*Fz at the
// static load on a dry road.
BicycleConstants bicycle_constants(const VehicleParameters& parameters);

class BicycleModel final : public VehicleModel {
 public:
  enum Index : int {
    longitudinal_velocity = 0,
    lateral_velocity,
    yaw_rate,
    position_x,
    position_y,
    heading,
    brake_deflection,      // m, vehicle-level hold deflection
    steering_wheel_angle,  // the 4 column states in SteeringState order
    steering_wheel_rate,
    column_angle,
    column_rate,
    state_size
  };
  using State = Eigen::Matrix<double, state_size, 1>;

  BicycleModel(const VehicleParameters& parameters, double step_size);

  void reset(double initial_speed) override;
  void step(const VehicleInputs& inputs) override;
  const VehicleOutputs& outputs() const override;
  double time() const override { return static_cast<double>(steps_) * step_size_; }
  double step_size() const override { return step_size_; }
  ModelKind kind() const override { return ModelKind::bicycle; }
  const VehicleParameters& parameters() const override { return parameters_; }
  const State& state() const { return state_; }

 private:
  struct Context {
    double sin_heading0 = 0.0, cos_heading0 = 1.0, heading0 = 0.0;
    double brake_force_capacity = 0.0;  // N
    double front_brake_fraction = 0.5;
    double friction_limit_front = 0.0;    // N, mu_axle * Fz_axle: the radius of the axle's friction circle
    double friction_limit_rear = 0.0;     // N
    double rolling_front_fraction = 0.5;  // of the rolling resistance, by the axles' loads
    double sin_grade = 0.0;
    double normal_gravity_factor = 1.0;  // cos(grade) cos(bank)
    double lateral_gravity = 0.0;        // m/s^2, g cos(grade) sin(bank), towards -y
    double wind_x = 0.0, wind_y = 0.0;   // m/s, earth frame
  };
  struct Detail {
    double front_lateral = 0.0, rear_lateral = 0.0, front_longitudinal = 0.0, rear_longitudinal = 0.0;
    double brake_force = 0.0, kingpin = 0.0, torsion_bar = 0.0, assist = 0.0;
    double longitudinal_acceleration = 0.0, lateral_acceleration = 0.0;
    double specific_x = 0.0, specific_y = 0.0;
    double aero_longitudinal = 0.0, aero_lateral = 0.0;
  };
  struct AxleLoads {
    double front = 0.0, rear = 0.0;  // N, normal to the road plane
  };
  AxleLoads axle_loads(double normal_gravity_factor) const;  // cos(grade) cos(bank)
  template <bool with_detail>
  void derivative(const State& x, const Context& context, State& rate, Detail* detail) const;
  void prepare_context(Context& context) const;
  void fill_outputs() const;

  VehicleParameters parameters_;
  BicycleConstants constants_;
  double step_size_;
  int substeps_;
  double substep_;
  BrakeSystem brakes_;
  Powertrain powertrain_;
  SteeringSystem steering_;
  Aerodynamics aerodynamics_;
  State state_ = State::Zero();
  long long steps_ = 0;
  DriveCommand drive_;
  SteeringCommand steering_command_;
  VehicleInputs inputs_;
  // Specific forces of the last step (m/s^2): the quasi-static load transfer of the next step.
  double specific_force_x_ = 0.0, specific_force_y_ = 0.0;
  mutable VehicleOutputs outputs_;
  mutable bool outputs_valid_ = false;
};

}  // namespace hilemu::emulator
