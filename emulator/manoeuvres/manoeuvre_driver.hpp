#pragma once
// The built-in driver of a manoeuvre, one model step at a time: the speed controller (or the open-loop
// pedal step), the steering profile or path follower, the crosswind, the ideal-ABS stand-in and the
// example ESC, the road under the wheels, and when each phase ends. One class so that the SAME code
// drives a manoeuvre offline (runner.cpp: `hilemu scenario`) and in the live session
// (hil/session.hpp: `hilemu run --scenario`, and its replay): same outputs in, same commands out.
//
//   driver.reset(vehicle.outputs());                 // after vehicle.reset(manoeuvre.initial_speed)
//   while (driver.next_step(vehicle.outputs())) {    // false once the last phase has ended
//     driver.command(vehicle.outputs(), inputs);     // writes the driver inputs for this step
//     vehicle.step(inputs);
//     driver.stepped(vehicle.outputs());             // the road advances, end conditions are checked
//   }
//
// Driver inputs (what command() writes): steering_wheel_angle, accelerator_pedal,
// master_cylinder_pressure, wind.velocity_y, road (the manoeuvre's road, or its layout's conditions
// under the wheels), and esc (the ABS stand-in's or the example ESC's request, when the manoeuvre has
// one; EscRequest{} otherwise, unless told to keep an active ECU request).

#include <limits>
#include <memory>
#include <optional>

#include "emulator/manoeuvres/anti_lock_brake.hpp"
#include "emulator/manoeuvres/manoeuvre.hpp"
#include "emulator/manoeuvres/path_follower.hpp"
#include "emulator/manoeuvres/runner.hpp"
#include "emulator/manoeuvres/speed_controller.hpp"
#include "emulator/manoeuvres/stability_control.hpp"
#include "emulator/road.hpp"
#include "emulator/vehicle.hpp"

namespace hilemu::emulator::manoeuvres {

class ManoeuvreDriver {
 public:
  // The manoeuvre and the parameters must outlive the driver (a live series builds one per run, in a
  // tick: a copy of the parameters there cost hundreds of allocations). `road`: replaces the
  // manoeuvre's own (hilemu scenario --road).
  ManoeuvreDriver(const Manoeuvre& manoeuvre, const VehicleParameters& parameters,
                  const SpeedControllerSettings& speed_controller, std::shared_ptr<const Road> road, double dt);

  // Back to before the first phase, with the vehicle as reset.
  void reset(const VehicleOutputs& outputs);
  // Enters the next phase; false when there is none (the manoeuvre is over).
  bool begin_next_phase(const VehicleOutputs& outputs);
  // The current phase has a step left (its duration, or its end condition's hold, not yet over).
  bool phase_running() const noexcept;
  // Enters phases until one has a step left; false when the manoeuvre is over.
  bool next_step(const VehicleOutputs& outputs);

  // The command for the step starting at `outputs`, written into `inputs` (see above). With
  // `keep_active_esc`, an active inputs.esc (an ECU's request from the bus) is left as it is.
  const DriverCommand& command(const VehicleOutputs& outputs, VehicleInputs& inputs, bool keep_active_esc = false);
  // After the model stepped with the command.
  void stepped(const VehicleOutputs& outputs);
  // After the manoeuvre: the last command's inputs again (the run goes on holding them).
  void hold(VehicleInputs& inputs, bool keep_active_esc = false) const;
  // The command of the sample after the last step (road distance and conditions at the end).
  const DriverCommand& final_command();

  int phase() const noexcept { return phase_; }
  bool has_road_layout() const noexcept { return road_.has_value(); }

 private:
  void apply(VehicleInputs& inputs, bool keep_active_esc) const;
  // The target speed at the phase time and its derivative (Profile::derivative over +-dt, the
  // speed controller's feed-forward). The times of a step are mostly those of the step before
  // shifted by one (its t + dt is this t, its t is this t - dt): a value at the very same time is
  // taken from the step before instead of evaluating the profile again (a profile is a pure function).
  double target_speed(const Profile& profile, double time, double& acceleration);

  struct ProfileSample {
    double time = std::numeric_limits<double>::quiet_NaN();  // NaN: none
    double value = 0.0;
  };

  const Manoeuvre& manoeuvre_;
  const VehicleParameters* parameters_;
  SpeedControllerSettings speed_settings_;
  std::shared_ptr<const Road> layout_;
  double dt_;
  SpeedController speed_controller_;
  std::unique_ptr<PathFollower> follower_;
  std::optional<StabilityControl> stability_;
  std::optional<AntiLockBrake> anti_lock_;  // of the current phase, when it brakes with the ABS stand-in
  ProfileSample target_now_;                // of the current phase, at the last step's t ...
  ProfileSample target_ahead_;              // ... and t + dt
  std::optional<RoadTracker> road_;
  RoadConditions road_conditions_;
  DriverCommand command_;
  PedalCommand pedals_;
  PedalCommand entry_pedals_;
  EscRequest esc_;
  int phase_ = -1;
  long long step_ = 0;   // within the phase
  long long steps_ = 0;  // of the phase
  long long condition_step_ = -1;
  bool phase_ended_ = false;
};

}  // namespace hilemu::emulator::manoeuvres
