#pragma once
// Aerodynamic forces on the body from the air-relative velocity (vehicle velocity minus wind, in the
// vehicle frame): drag along x (seed 002 eq. 2.2 with the relative longitudinal speed), a side force
// that grows with the aerodynamic sideslip, and its yaw moment about the CG through the centre of
// pressure. Both models (two-track, bicycle) use this one formula; see docs/model.md section 3.

#include <cmath>

#include "emulator/vehicle_parameters.hpp"

namespace hilemu::emulator {

struct AeroForces {
  double longitudinal = 0.0;  // N, vehicle x (negative = drag)
  double lateral = 0.0;       // N, vehicle y
  double yaw_moment = 0.0;    // N·m about the CG, positive left
};

class Aerodynamics {
 public:
  explicit Aerodynamics(const AeroParameters& parameters)
      : drag_factor_(0.5 * parameters.air_density * parameters.drag_coefficient * parameters.frontal_area),
        side_factor_(0.5 * parameters.air_density * parameters.side_force_coefficient * parameters.side_area),
        centre_of_pressure_(parameters.centre_of_pressure_ahead_of_cg) {}

  // `wind_x`, `wind_y`: the wind velocity (where the air moves to) in the vehicle frame, m/s.
  AeroForces forces(double vx, double vy, double wind_x, double wind_y) const {
    const double u = vx - wind_x;  // air-relative velocity of the car
    const double v = vy - wind_y;
    // F_y = -1/2 rho C_s A_s |V_a| v_a: linear in the aerodynamic sideslip at small angles
    // (C_Y = C_s sin(beta_a)), the cross-flow drag of the side in a pure crosswind.
    const double lateral = v == 0.0 ? 0.0 : -side_factor_ * std::sqrt(u * u + v * v) * v;
    return {-drag_factor_ * u * std::abs(u), lateral, centre_of_pressure_ * lateral};
  }

 private:
  double drag_factor_;         // 1/2 rho C_D A_f, kg/m
  double side_factor_;         // 1/2 rho C_s A_s, kg/m
  double centre_of_pressure_;  // m ahead of the CG
};

// The wind given in the earth frame (VehicleInputs::wind) in the vehicle frame at heading psi.
inline void wind_in_vehicle_frame(double wind_x, double wind_y, double sin_heading, double cos_heading, double& along,
                                  double& across) {
  along = wind_x * cos_heading + wind_y * sin_heading;
  across = wind_y * cos_heading - wind_x * sin_heading;
}

}  // namespace hilemu::emulator
