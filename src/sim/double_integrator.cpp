// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/double_integrator.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"

namespace lara {

void DoubleIntegratorParams::validate() const {
  LARA_CHECK(std::isfinite(mass) && mass > 0, "double_integrator.mass must be positive, got ", mass);
  LARA_CHECK(std::isfinite(position_bound) && position_bound > 0,
             "double_integrator.position_bound must be positive, got ", position_bound);
  LARA_CHECK(std::isfinite(velocity_bound) && velocity_bound > 0,
             "double_integrator.velocity_bound must be positive, got ", velocity_bound);
  LARA_CHECK(std::isfinite(force_bound) && force_bound > 0,
             "double_integrator.force_bound must be positive, got ", force_bound);
  LARA_CHECK(std::isfinite(decision_interval) && decision_interval > 0,
             "double_integrator.decision_interval must be positive, got ", decision_interval);
  LARA_CHECK(substeps >= 1, "double_integrator.substeps must be at least 1, got ", substeps);
}

DoubleIntegrator::DoubleIntegrator(const DoubleIntegratorParams& params) : params_(params) {
  params_.validate();
  states_ = BoxSpace(Eigen::Vector2d(-params_.position_bound, -params_.velocity_bound),
                     Eigen::Vector2d(params_.position_bound, params_.velocity_bound), {"p", "v"});
  actions_ = BoxSpace(Eigen::VectorXd::Constant(1, -params_.force_bound),
                      Eigen::VectorXd::Constant(1, params_.force_bound), {"u"});
}

void DoubleIntegrator::reset(const ConstVectorRef& x, Rng& /*rng: deterministic*/) {
  states_.validate(x, "state");
  x_ = x;
}

void DoubleIntegrator::step(const ConstVectorRef& u) {
  actions_.validate(u, "action");
  const double a = std::clamp(u(0), -params_.force_bound, params_.force_bound) / params_.mass;
  Eigen::Vector2d x = x_;
  integrate(
      [a](const Eigen::Vector2d& s, Eigen::Vector2d& ds) {
        ds(0) = s(1);
        ds(1) = a;
      },
      x, params_.decision_interval, params_.substeps, params_.integrator);
  x_ = x;
}

DiscreteLinearModel DoubleIntegrator::discrete_model() const {
  const double dt = params_.decision_interval, m = params_.mass;
  DiscreteLinearModel model{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1)};
  model.A << 1.0, dt, 0.0, 1.0;
  model.B << 0.5 * dt * dt / m, dt / m;
  return model;
}

Eigen::Vector2d DoubleIntegrator::exact_flow(const Eigen::Vector2d& x, double u, double t) const {
  const double a = u / params_.mass;
  return {x(0) + x(1) * t + 0.5 * a * t * t, x(1) + a * t};
}

void DoubleIntegratorTaskParams::validate() const {
  LARA_CHECK(start.allFinite(), "double_integrator_task.start must be finite, got ",
             format_vector(start));
  LARA_CHECK(std::isfinite(exit_reward), "double_integrator_task.exit_reward must be finite, got ",
             exit_reward);
  LARA_CHECK(time_limit >= 1, "double_integrator_task.time_limit must be at least 1, got ",
             time_limit);
  LARA_CHECK(std::isfinite(position_weight) && position_weight >= 0,
             "double_integrator_task.position_weight must be non-negative, got ", position_weight);
  LARA_CHECK(std::isfinite(action_weight) && action_weight >= 0,
             "double_integrator_task.action_weight must be non-negative, got ", action_weight);
}

DoubleIntegratorTask::DoubleIntegratorTask(const DoubleIntegratorParams& env,
                                           const DoubleIntegratorTaskParams& task)
    : params_(task), dt_(env.decision_interval), p_bound_(env.position_bound),
      v_bound_(env.velocity_bound) {
  env.validate();
  params_.validate();
  LARA_CHECK(std::abs(params_.start(0)) <= p_bound_ && std::abs(params_.start(1)) <= v_bound_,
             "double_integrator_task.start ", format_vector(params_.start),
             " is outside the box |p| <= ", p_bound_, ", |v| <= ", v_bound_);
}

void DoubleIntegratorTask::initial_state(Rng& /*rng: fixed start*/, VectorRef x0) const {
  x0 = params_.start;
}

double DoubleIntegratorTask::reward(const ConstVectorRef& x, const ConstVectorRef& u,
                                    const ConstVectorRef& x_next) const {
  if (is_terminal(x_next)) return params_.exit_reward;
  return -(params_.position_weight * x(0) * x(0) + params_.action_weight * u(0) * u(0)) * dt_;
}

bool DoubleIntegratorTask::is_terminal(const ConstVectorRef& x_next) const {
  return !(std::abs(x_next(0)) <= p_bound_ && std::abs(x_next(1)) <= v_bound_);
}

Eigen::MatrixXd DoubleIntegratorTask::state_cost() const {
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2, 2);
  Q(0, 0) = params_.position_weight * dt_;
  return Q;
}

Eigen::MatrixXd DoubleIntegratorTask::action_cost() const {
  return Eigen::MatrixXd::Constant(1, 1, params_.action_weight * dt_);
}

}  // namespace lara
