// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/double_integrator.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"

namespace lara {

void DoubleIntegratorParams::validate() const { validate_params(*this); }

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
  if (params_.integrator == IntegratorKind::RK4) {
    // integrate()'s RK4 for p' = v, v' = a written out in scalars: the same operations in the
    // same order (so the same bits), without the stages' position entries, which nothing reads.
    const double h = params_.decision_interval / params_.substeps;
    double p = x(0), v = x(1);
    for (int s = 0; s < params_.substeps; ++s) {
      const double k1p = v, k2p = v + (0.5 * h) * a, k3p = v + (0.5 * h) * a, k4p = v + h * a;
      p += (h / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
      v += (h / 6.0) * (a + 2.0 * a + 2.0 * a + a);
    }
    x << p, v;
  } else {
    integrate(
        [a](const Eigen::Vector2d& s, Eigen::Vector2d& ds) {
          ds(0) = s(1);
          ds(1) = a;
        },
        x, params_.decision_interval, params_.substeps, params_.integrator);
  }
  check_finite_result(x, x_, "DoubleIntegrator.step", "the state (p, v)");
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

void DoubleIntegratorTaskParams::validate() const { validate_params(*this); }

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

void DoubleIntegratorTask::initial_state(Rng& rng, VectorRef x0) const {
  if (params_.random_start) {
    x0(0) = p_bound_ * (2.0 * rng.uniform() - 1.0);
    x0(1) = v_bound_ * (2.0 * rng.uniform() - 1.0);
    return;
  }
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

namespace lara {

LinearQuadratic linear_quadratic(const DoubleIntegrator& env, const DoubleIntegratorTask& task) {
  const DiscreteLinearModel m = env.discrete_model();
  return LinearQuadratic{m.A, m.B, task.state_cost(), task.action_cost(), task.time_limit()};
}

}  // namespace lara

LARA_REGISTRATION(problem_double_integrator) {
  register_problem(ProblemEntry::of<DoubleIntegratorProblem>(
      "double-integrator", "a car on a frictionless line pushed to rest at the origin (SPEC section 6; thesis ch. 4)",
      [](const DoubleIntegratorProblem& p, std::uint64_t, Scenario& s) {
        auto env = std::make_unique<DoubleIntegrator>(p.dynamics);
        auto task = std::make_unique<DoubleIntegratorTask>(p.dynamics, p.task);
        s.provide(linear_quadratic(*env, *task));
        // The LQR is the exact optimum from a fixed start (its bound on u is never active).
        if (!p.task.random_start) s.reference = "lqr";
        // The exit step leaves the box by at most one decision's motion.
        s.observation_low = 2.0 * env->state_space().low();
        s.observation_high = 2.0 * env->state_space().high();
        s.environment = std::move(env);
        s.task = std::move(task);
      }));
}
