#pragma once
// The classical fourth-order Runge-Kutta step both vehicle models integrate with. One fixed
// association order, x += h/6 (((k1 + 2 k2) + 2 k3) + k4), so that every build and every model gives
// the same bits; the stage rates stay available for the RK4-weighted mean of a rate over the step
// (the models feed their mean specific force into the next sub-step's load transfer). The fourth stage
// may be a different callable: the two-track model evaluates it with its output detail, so that the
// outputs of a step come from the step's own last stage instead of an extra evaluation.

namespace hilemu::emulator {

template <typename State>
struct RungeKuttaStages {
  State k1, k2, k3, k4;

  // RK4-weighted mean of one component's rate over the step.
  double mean_rate(int index) const { return (((k1[index] + 2.0 * k2[index]) + 2.0 * k3[index]) + k4[index]) / 6.0; }
};

// Advances `state` by `h`; `derivative(x, rate)` writes the time derivative of x into rate.
// `last_derivative` evaluates the fourth stage (at t + h, on x + h k3).
template <typename State, typename Derivative, typename LastDerivative>
void runge_kutta_step(State& state, double h, Derivative&& derivative, LastDerivative&& last_derivative,
                      RungeKuttaStages<State>& stages) {
  State stage;
  derivative(state, stages.k1);
  stage = state + (0.5 * h) * stages.k1;
  derivative(stage, stages.k2);
  stage = state + (0.5 * h) * stages.k2;
  derivative(stage, stages.k3);
  stage = state + h * stages.k3;
  last_derivative(stage, stages.k4);
  state += (h / 6.0) * (((stages.k1 + 2.0 * stages.k2) + 2.0 * stages.k3) + stages.k4);
}

template <typename State, typename Derivative>
void runge_kutta_step(State& state, double h, Derivative&& derivative, RungeKuttaStages<State>& stages) {
  runge_kutta_step(state, h, derivative, derivative, stages);
}

}  // namespace hilemu::emulator
