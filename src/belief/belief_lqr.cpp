// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/belief/belief_lqr.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

std::pair<double, double> theta_moments(const UnknownMassProblem& problem, const ConstVectorRef& s) {
  const MassUncertainty& m = problem.mass;
  if (m.prior == MassPrior::Hypotheses) {
    const double b = s(2), tl = 1.0 / m.light_mass, th = 1.0 / m.heavy_mass;
    return {b * tl + (1.0 - b) * th, b * (1.0 - b) * (tl - th) * (tl - th)};
  }
  return {s(2), s(3) * s(3)};
}

BeliefLqrAgent::BeliefLqrAgent(const UnknownMassProblem& problem, BeliefControl control,
                               const BeliefLqrParams& params, std::uint64_t seed)
    : problem_(problem), control_(control), params_(params), belief_(make_mass_belief(problem)),
      rng_(seed, stream_id("exploration")), s_(belief_->state_space().dim()) {
  validate_params(params_);
}

void BeliefLqrAgent::solve(double mu, double var) {
  const double dt = problem_.decision_interval;
  const double q = problem_.task.position_weight * dt, r = problem_.task.action_weight * dt;
  const double b0 = 0.5 * dt * dt, b1 = dt;
  const double spread = control_ == BeliefControl::Cautious ? mu * mu + var : mu * mu;
  const int horizon = problem_.task.time_limit;
  const int t = std::min(t_, horizon - 1);
  // P = [[p00, p01], [p01, p11]]; P_N = 0.
  double p00 = 0.0, p01 = 0.0, p11 = 0.0;
  for (int k = horizon - 1; k >= t; --k) {
    p_next_ = {p00, p01, p01, p11};
    // A' P A with A = [[1, dt], [0, 1]].
    const double a00 = p00, a01 = dt * p00 + p01, a11 = dt * dt * p00 + 2.0 * dt * p01 + p11;
    // f = b0' P A (a row), g = b0' P b0.
    const double pb0 = p00 * b0 + p01 * b1, pb1 = p01 * b0 + p11 * b1;
    const double f0 = pb0, f1 = dt * pb0 + pb1;
    const double g = b0 * pb0 + b1 * pb1;
    const double denom = r + spread * g;
    k_p_ = mu * f0 / denom;
    k_v_ = mu * f1 / denom;
    const double c = mu * mu / denom;
    p00 = q + a00 - c * f0 * f0;
    p01 = a01 - c * f0 * f1;
    p11 = a11 - c * f1 * f1;
  }
  p_now_ = {p00, p01, p01, p11};
}

void BeliefLqrAgent::act(VectorRef u) {
  double force;
  if (params_.assumed_mass > 0.0) {
    solve(1.0 / params_.assumed_mass, 0.0);
  } else {
    const auto [mu, var] = theta_moments(problem_, s_);
    solve(mu, var);
  }
  force = -(k_p_ * s_(0) + k_v_ * s_(1));
  if (params_.exploration_noise > 0.0) force += params_.exploration_noise * rng_.normal();
  u(0) = std::clamp(force, -problem_.force_bound, problem_.force_bound);
  u_prev_ = u(0);
  ++t_;
}

void BeliefLqrAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  belief_->start(z, s_);
  act(u);
}

void BeliefLqrAgent::step(double, const ConstVectorRef& z, VectorRef u) {
  if (params_.learn) {
    belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
  } else {
    s_.head<2>() = z.head<2>();
  }
  act(u);
}

void BeliefLqrAgent::end(double, const ConstVectorRef& z, Outcome) {
  if (params_.learn) {
    belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
  } else {
    s_.head<2>() = z.head<2>();
  }
}

Eigen::Vector2d BeliefLqrAgent::gain() const { return {k_p_, k_v_}; }

std::optional<double> BeliefLqrAgent::state_value(const ConstVectorRef& z) const {
  const double p = z(0), v = z(1);
  return -(p_now_[0] * p * p + 2.0 * p_now_[1] * p * v + p_now_[3] * v * v);
}

}  // namespace lara

namespace lara {
namespace {

AgentEntry belief_lqr_entry(BeliefControl control, std::string description) {
  return AgentEntry::of<BeliefLqrParams>(
      enum_name(control), std::move(description), needs_unknown_mass,
      [control](const BeliefLqrParams& p, const Scenario& s, std::uint64_t seed) -> std::unique_ptr<Agent> {
        return std::make_unique<BeliefLqrAgent>(*s.find<UnknownMassProblem>(), control, p, seed);
      });
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(agent_belief_lqr) {
  lara::register_agent(lara::belief_lqr_entry(
      lara::BeliefControl::CertaintyEquivalence,
      "the LQR of the believed mean inverse mass, re-solved each decision (thesis ch. 6's fixed and random-exploration policies)"));
  lara::register_agent(lara::belief_lqr_entry(
      lara::BeliefControl::Cautious, "the LQR of the expected cost under the current belief's variance: pushes gently while unsure"));
}
