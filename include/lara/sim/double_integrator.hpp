// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The double integrator: a car of mass m on a frictionless line, pushed by a bounded force
/// (SPEC section 6; thesis ch. 4). State x = (p, v), action u (force), p' = v, v' = u / m.
#pragma once

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/task.hpp"
#include "lara/sim/integrator.hpp"

namespace lara {

/// Physical parameters; defaults are the SPEC's.
struct DoubleIntegratorParams {
  double mass = 1.0;               ///< m, kg; > 0
  double position_bound = 1.0;     ///< the box is |p| <= position_bound, m; > 0
  double velocity_bound = 1.0;     ///< and |v| <= velocity_bound, m/s; > 0
  double force_bound = 1.0;        ///< |u| <= force_bound, N; > 0
  double decision_interval = 0.05; ///< Delta, seconds per decision; > 0
  int substeps = 4;                ///< integrator sub-steps per decision; >= 1
  IntegratorKind integrator = IntegratorKind::RK4;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// The exact discretisation x_{t+1} = A x_t + B u_t of the double integrator at interval Delta
/// (zero-order hold): A = [[1, Delta], [0, 1]], B = [Delta^2 / (2m), Delta / m]^T.
struct DiscreteLinearModel {
  Eigen::MatrixXd A, B;
};

/// The double-integrator environment with perfect perception (z = x). The state is not
/// confined to the box: leaving it is the task's business (DoubleIntegratorTask).
class DoubleIntegrator final : public Environment {
 public:
  explicit DoubleIntegrator(const DoubleIntegratorParams& params = {});

  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return states_; }
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override;
  double decision_interval() const override { return params_.decision_interval; }

  const DoubleIntegratorParams& params() const noexcept { return params_; }
  /// The exact zero-order-hold discretisation at the decision interval.
  DiscreteLinearModel discrete_model() const;
  /// The exact state after holding force u for t seconds from x (the analytic solution).
  Eigen::Vector2d exact_flow(const Eigen::Vector2d& x, double u, double t) const;

 private:
  DoubleIntegratorParams params_;
  BoxSpace states_, actions_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(2);
};

/// The regulation task of SPEC section 6.
struct DoubleIntegratorTaskParams {
  Eigen::Vector2d start{1.0, 0.0};  ///< start state (p, v); must lie in the box
  double exit_reward = -50.0;       ///< reward of the transition that leaves the box (ends the trial)
  int time_limit = 200;             ///< decisions per trial (10 s at Delta = 0.05); truncation
  double position_weight = 1.0;     ///< w_p in r = -(w_p p^2 + w_u u^2) Delta; >= 0
  double action_weight = 1.0;       ///< w_u; >= 0
  void validate() const;
};

/// Reward r = -(w_p p^2 + w_u u^2) * Delta on the pre-step state (the integral of the quadratic
/// cost with p held at its decision-time value); the transition that leaves the box instead
/// gets `exit_reward` and ends the trial. With the defaults the optimal cost from (1, 0) is the
/// finite-horizon LQR value, about 1.4394; doing nothing costs 10.
class DoubleIntegratorTask final : public Task {
 public:
  DoubleIntegratorTask(const DoubleIntegratorParams& env, const DoubleIntegratorTaskParams& task = {});

  void initial_state(Rng& rng, VectorRef x0) const override;
  double reward(const ConstVectorRef& x, const ConstVectorRef& u,
                const ConstVectorRef& x_next) const override;
  bool is_terminal(const ConstVectorRef& x_next) const override;
  int time_limit() const override { return params_.time_limit; }

  const DoubleIntegratorTaskParams& params() const noexcept { return params_; }
  /// The quadratic cost weights of the reward as LQR matrices: Q = Delta diag(w_p, 0),
  /// R = Delta w_u.
  Eigen::MatrixXd state_cost() const;
  Eigen::MatrixXd action_cost() const;

 private:
  DoubleIntegratorTaskParams params_;
  double dt_;
  double p_bound_, v_bound_;
};

}  // namespace lara
