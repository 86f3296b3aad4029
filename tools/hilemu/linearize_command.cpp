// hilemu linearize: continuous and discretised A, B of seed 003's dynamic bicycle model at a steady
// cornering operating point, for MPC designers (seed 003 sections 4-5).
//
//   hilemu linearize --vehicle bicycle_carsim --speed 16.7 [--steer 1.5] [--step 0.05]

#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include "emulator/linearization.hpp"
#include "emulator/parameter_loader.hpp"
#include "hil/data_directories.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {
namespace {

struct LinearizeOptions {
  std::string vehicle;
  double speed = 0.0;      // m/s
  double steer_deg = 0.0;  // deg, road-wheel angle
  double step = 0.05;      // s (seed 003 samples at 0.05 s)
};

template <typename Matrix>
void print_matrix(std::ostream& out, const std::string& name, const Matrix& matrix) {
  const Eigen::IOFormat format(Eigen::FullPrecision, 0, "  ", "\n", "  [", "]");
  const Matrix tidy = (matrix.array() + 0.0).matrix();  // prints -0 as 0
  out << name << " =\n" << std::scientific << std::setprecision(9) << tidy.format(format) << "\n\n";
}

int run(const LinearizeOptions& options) {
  using namespace hilemu::emulator;
  const VehicleParameters parameters = load_preset(options.vehicle, hil::preset_directories());
  for (const std::string& warning : parameters.tires.tir_warnings) std::cerr << warning << '\n';  // the .tir file's
  const BicycleConstants constants = bicycle_constants(parameters);
  const double steer = options.steer_deg * std::numbers::pi / 180.0;
  const LinearModel model = linearize_bicycle(constants, options.speed, steer);
  const DiscreteModel euler = discretize_euler(model, options.step);
  const DiscreteModel exact = discretize_zero_order_hold(model, options.step);
  std::ostream& out = std::cout;
  out << "# seed 003 dynamic bicycle model, vehicle " << parameters.name << " (" << parameters.source_file << ")\n"
      << "# m = " << constants.mass << " kg, Iz = " << constants.yaw_inertia << " kg*m^2, a = " << constants.front
      << " m, b = " << constants.rear << " m, Cf = " << constants.cornering_front
      << " N/rad, Cr = " << constants.cornering_rear << " N/rad (per tire)\n"
      << "# state x = [vy (m/s), vx (m/s), heading (rad), yaw_rate (rad/s), Y (m), X (m)], input u = [steer (rad)]\n"
      << "# operating point: steady cornering, steer = " << steer << " rad, x0 = ["
      << (model.operating_state.array() + 0.0).transpose() << "]\n\n";  // + 0.0: -0 prints as 0
  print_matrix(out, "A (continuous)", model.a);
  print_matrix(out, "B (continuous)", model.b);
  out << "# forward Euler, T = " << options.step << " s (seed 003 section 5): A_d = I + T*A, B_d = T*B\n";
  print_matrix(out, "A_d (euler)", euler.a);
  print_matrix(out, "B_d (euler)", euler.b);
  out << "# zero-order hold, T = " << options.step << " s: exact for piecewise-constant steer\n";
  print_matrix(out, "A_d (zoh)", exact.a);
  print_matrix(out, "B_d (zoh)", exact.b);
  return 0;
}

}  // namespace

void add_linearize_command(CLI::App& app) {
  auto options = std::make_shared<LinearizeOptions>();
  auto* command = app.add_subcommand(
      "linearize",
      "Print continuous and discretised A, B of the dynamic bicycle model (seed 003) at an operating point");
  command->add_option("--vehicle", options->vehicle, "preset name (e.g. bicycle_carsim) or path to a .toml file")
      ->required();
  command->add_option("--speed", options->speed, "longitudinal speed at the operating point [m/s]")
      ->required()
      ->check(CLI::PositiveNumber);
  command->add_option("--steer", options->steer_deg, "road-wheel steering angle at the operating point [deg]")
      ->check(CLI::Range(-45.0, 45.0));
  command->add_option("--step", options->step, "discretisation step [s] (default 0.05, as seed 003)")
      ->check(CLI::Range(1e-6, 10.0));
  command->callback([options] { command_exit_status() = run(*options); });
}

}  // namespace hilemu::hil
