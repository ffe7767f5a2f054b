// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The double integrator: a car of mass m on a frictionless line, pushed by a bounded force
/// (SPEC section 6; thesis ch. 4). State x = (p, v), action u (force), p' = v, v' = u / m.
#pragma once

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/task.hpp"
#include "lara/sim/integrator.hpp"

namespace lara {

/// Physical parameters; defaults are the SPEC's. Fields, units and limits: the table below.
struct DoubleIntegratorParams {
  double mass = 1.0;
  double position_bound = 1.0;
  double velocity_bound = 1.0;
  double force_bound = 1.0;
  double decision_interval = 0.05;
  int substeps = 4;
  IntegratorKind integrator = IntegratorKind::RK4;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<DoubleIntegratorParams> {
  static constexpr const char* name = "double_integrator";
  static auto fields() {
    using P = DoubleIntegratorParams;
    return std::make_tuple(
        field("mass", &P::mass).above(0).unit("kg").doc("m in v' = u / m"),
        field("position_bound", &P::position_bound).above(0).unit("m").doc("the box is |p| <= position_bound"),
        field("velocity_bound", &P::velocity_bound).above(0).unit("m/s").doc("and |v| <= velocity_bound"),
        field("force_bound", &P::force_bound).above(0).unit("N").doc("|u| <= force_bound"),
        field("decision_interval", &P::decision_interval).above(0).max(3600).unit("s").doc("Delta, time per decision"),
        field("substeps", &P::substeps).min(1).max(1000).doc("integrator sub-steps per decision"),
        field("integrator", &P::integrator).doc("integration scheme"));
  }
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

/// The regulation task of SPEC section 6. Fields, units and limits: the table below.
struct DoubleIntegratorTaskParams {
  Eigen::Vector2d start{1.0, 0.0};
  bool random_start = false;
  double exit_reward = -50.0;
  int time_limit = 200;
  double position_weight = 1.0;
  double action_weight = 1.0;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<DoubleIntegratorTaskParams> {
  static constexpr const char* name = "double_integrator_task";
  static auto fields() {
    using P = DoubleIntegratorTaskParams;
    return std::make_tuple(
        field("start", &P::start).unit("m, m/s").doc("start state (p, v); must lie in the box"),
        field("random_start", &P::random_start).doc("start uniformly in the box instead (from the trial's stream)"),
        field("exit_reward", &P::exit_reward).doc("reward of the transition that leaves the box (ends the trial)"),
        field("time_limit", &P::time_limit).min(1).max(100000000).doc("decisions per trial (truncation)"),
        field("position_weight", &P::position_weight).min(0).doc("w_p in r = -(w_p p^2 + w_u u^2) Delta"),
        field("action_weight", &P::action_weight).min(0).doc("w_u"));
  }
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

/// The exact discrete model and quadratic cost of a double-integrator task (for LQR agents and
/// linear observers).
LinearQuadratic linear_quadratic(const DoubleIntegrator& env, const DoubleIntegratorTask& task);

/// The keys of the `double-integrator` problem's [problem] table: the dynamics and the task.
struct DoubleIntegratorProblem {
  DoubleIntegratorParams dynamics;
  DoubleIntegratorTaskParams task;
};

template <>
struct ParamTraits<DoubleIntegratorProblem> {
  static constexpr const char* name = "double_integrator";
  static auto fields() {
    using P = DoubleIntegratorProblem;
    return std::make_tuple(field("dynamics", &P::dynamics).flatten(), field("task", &P::task).flatten());
  }
};

}  // namespace lara
