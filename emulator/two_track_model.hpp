#pragma once
// The 7-DOF two-track model of seed 000 section II (vx, vy, yaw rate, four wheel spins) with roll and
// pitch of the sprung mass (seed 000 eqs. 14-15, corrected), planar pose, tire carcass deflections
// (a contact point on a carcass spring that sticks or slides, so forces stay finite and physical through
// 0 km/h), sticking brakes, a coupled driveline and the steering column. Fixed-step RK4, allocation-free; see
// docs/model.md.

#include <memory>

#include <Eigen/Core>

#include "emulator/aerodynamics.hpp"
#include "emulator/brake_system.hpp"
#include "emulator/differential.hpp"
#include "emulator/powertrain.hpp"
#include "emulator/steering_system.hpp"
#include "emulator/tires/tire_carcass.hpp"
#include "emulator/tires/tire_registry.hpp"
#include "emulator/vehicle_model.hpp"

namespace hilemu::emulator {

namespace two_track {  // the subsystems' shared structs (emulator/two_track/constants.hpp)
struct Constants;
struct StageContext;
struct Detail;
}  // namespace two_track

class TwoTrackModel final : public VehicleModel {
 public:
  // State vector layout.
  enum Index : int {
    longitudinal_velocity = 0,
    lateral_velocity,
    yaw_rate,
    position_x,
    position_y,
    heading,
    roll,
    roll_rate,
    pitch,
    pitch_rate,
    wheel_speed,                                                 // 4 entries
    tire_deflection_longitudinal = wheel_speed + 4,              // 4 entries, m, carcass deflection
    tire_deflection_lateral = tire_deflection_longitudinal + 4,  // 4 entries, m
    brake_deflection = tire_deflection_lateral + 4,              // 4 entries, rad, hold deflection of each brake
    steering_wheel_angle = brake_deflection + 4,                 // the 4 column states in SteeringState order
    steering_wheel_rate,
    column_angle,
    column_rate,
    state_size
  };
  using State = Eigen::Matrix<double, state_size, 1>;

  TwoTrackModel(const VehicleParameters& parameters, double step_size);
  ~TwoTrackModel() override;

  void reset(double initial_speed) override;
  void step(const VehicleInputs& inputs) override;
  // The state after the step; forces, loads, slips, torques and accelerations from the step's last RK
  // stage (docs/model.md section 7), assembled on first access after a step; not thread-safe.
  const VehicleOutputs& outputs() const override;
  double time() const override { return static_cast<double>(steps_) * step_size_; }
  double step_size() const override { return step_size_; }
  ModelKind kind() const override { return ModelKind::two_track; }
  const VehicleParameters& parameters() const override { return parameters_; }

  const State& state() const { return state_; }

  using Constants = two_track::Constants;
  using StageContext = two_track::StageContext;
  using Detail = two_track::Detail;

 private:
  // Templated on the concrete tire model (one std::visit per step, not a virtual call per stage), so
  // that the four tire evaluations are inlined into the stage.
  template <bool with_detail, typename Tire>
  void derivative(const Tire& tire, const State& x, const StageContext& context, State& rate, Detail* detail) const;
  template <typename Tire>
  void integrate(const Tire& tire);  // the sub-steps of one step
  void prepare_context(StageContext& context) const;
  // Re-evaluates sin/cos of heading, road-wheel angles, grade and bank only when they moved far enough
  // from the last anchor for the per-stage series correction to lose accuracy (|delta| > 0.02 rad).
  void update_anchors();
  void fill_outputs() const;

  VehicleParameters parameters_;
  double step_size_;
  int substeps_;
  double substep_;
  TireModelVariant tire_;
  TireCarcass carcass_;  // the tires' own state: carcass deflection and its relaxation
  Aerodynamics aerodynamics_;
  BrakeSystem brakes_;
  Powertrain powertrain_;
  Differentials differentials_;
  SteeringSystem steering_;

  // Constants derived from the parameters (see the constructor for the formulas).
  std::unique_ptr<Constants> constants_;
  std::unique_ptr<StageContext> context_;
  std::unique_ptr<Detail> detail_;  // written by the last stage of every step

  State state_ = State::Zero();
  long long steps_ = 0;
  DriveCommand drive_;
  double driveline_coupling_ = 1.0;  // 1/(1 + J_d*sum(w_i^2/J_i)), constant over a step
  SteeringCommand steering_command_;
  VehicleInputs inputs_;
  double specific_force_x_ = 0.0;  // m/s^2, mean over the last sub-step (geometric load transfer)
  double specific_force_y_ = 0.0;

  struct Anchors {
    double heading = 0.0, sin_heading = 0.0, cos_heading = 1.0;
    double steer = 0.0;
    PerWheel<double> steer_angle{}, sin_steer{}, cos_steer{1.0, 1.0, 1.0, 1.0}, steer_gain{};
    double grade = 0.0, sin_grade = 0.0, cos_grade = 1.0;
    double bank = 0.0, sin_bank = 0.0, cos_bank = 1.0;
  } anchors_;

  mutable VehicleOutputs outputs_;
  mutable bool outputs_valid_ = false;
};

}  // namespace hilemu::emulator
