// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/belief/gain_dual.hpp"

#include <algorithm>
#include <cmath>

#include "lara/belief/belief_dp.hpp"
#include "lara/core/check.hpp"
#include "lara/core/registry.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/solution_cache.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

GainBelief posterior_gain(const GainBelief& prior, double u, double dy, double noise) {
  LARA_CHECK(std::isfinite(u) && std::isfinite(dy), "gain belief update: u and dy must be finite, got ", u, " and ",
             dy);
  LARA_CHECK(std::isfinite(prior.mean) && prior.std > 0.0 && std::isfinite(prior.std),
             "gain belief update: the prior needs a finite mean and a positive finite std, got ", prior.mean, " and ",
             prior.std);
  LARA_CHECK(noise > 0.0 && std::isfinite(noise), "gain belief update: noise must be positive and finite, got ",
             noise);
  const double p = prior.std * prior.std, s2 = noise * noise;
  const double denom = u * u * p + s2;
  const double gain = u * p / denom;
  return {prior.mean + gain * (dy - prior.mean * u), std::sqrt(p * s2 / denom)};
}

GainDualSolution::GainDualSolution(int horizon, const GainDualParams& params) : params_(params) {
  validate_params(params_);
  LARA_CHECK(horizon >= 1, "GainDualSolution: the horizon must be at least 1, got ", horizon);
  const double bytes = 8.0 * (horizon + 1.0) * params_.output_nodes * params_.belief_nodes;
  LARA_CHECK(bytes <= 8e9, "GainDualSolution: ", params_.output_nodes, " x ", params_.belief_nodes,
             " nodes over ", horizon, " stages need ", bytes / 1e9, " GB (limit 8)");
  h_eta_ = params_.output_max / (params_.output_nodes - 1);
  h_beta_ = params_.belief_max / (params_.belief_nodes - 1);
  const QuadratureRule rule = gauss_hermite(params_.quadrature);
  nodes_ = rule.nodes;
  weights_ = rule.weights;
  controls_ = Eigen::VectorXd::LinSpaced(params_.controls, -params_.control_max, params_.control_max);

  const int n_eta = params_.output_nodes, n_beta = params_.belief_nodes;
  values_.assign(1, Eigen::VectorXd::Zero(n_eta * n_beta));
  values_.reserve(horizon + 1);
  for (int k = 1; k <= horizon; ++k) {
    Eigen::VectorXd next(n_eta * n_beta);
    const Eigen::VectorXd& prev = values_.back();
    for (int i = 0; i < n_eta; ++i) {
      for (int j = 0; j < n_beta; ++j) {
        const double eta = i * h_eta_, beta = j * h_beta_;
        double best = INFINITY;
        for (Eigen::Index a = 0; a < controls_.size(); ++a) best = std::min(best, backup(prev, eta, beta, controls_(a)));
        next(i * n_beta + j) = best;
      }
    }
    values_.push_back(std::move(next));
  }
}

double GainDualSolution::lookup(const Eigen::VectorXd& v, double eta, double beta) const {
  eta = std::abs(eta);
  beta = std::min(std::abs(beta), params_.belief_max);
  const int n_eta = params_.output_nodes, n_beta = params_.belief_nodes;
  const double fj = beta / h_beta_;
  const int j = std::min(static_cast<int>(fj), n_beta - 2);
  const double tj = fj - j;
  auto at_row = [&](int i) { return (1.0 - tj) * v(i * n_beta + j) + tj * v(i * n_beta + j + 1); };
  if (eta >= params_.output_max) {
    // Along the last cell's slope in eta^2.
    const double top = at_row(n_eta - 1), below = at_row(n_eta - 2);
    const double e1 = params_.output_max, e0 = e1 - h_eta_;
    const double slope = (top - below) / (e1 * e1 - e0 * e0);
    return top + slope * (eta * eta - e1 * e1);
  }
  const double fi = eta / h_eta_;
  const int i = std::min(static_cast<int>(fi), n_eta - 2);
  const double ti = fi - i;
  return (1.0 - ti) * at_row(i) + ti * at_row(i + 1);
}

double GainDualSolution::value(double eta, double beta, int to_go) const {
  LARA_CHECK(to_go >= 0 && to_go <= horizon(), "GainDualSolution.value: decisions to go must be in [0, ",
             horizon(), "], got ", to_go);
  return lookup(values_[to_go], eta, beta);
}

double GainDualSolution::action_cost(double eta, double beta, double mu, int to_go) const {
  LARA_CHECK(to_go >= 1 && to_go <= horizon(), "GainDualSolution.action_cost: decisions to go must be in [1, ",
             horizon(), "], got ", to_go);
  return backup(values_[to_go - 1], eta, beta, mu);
}

double GainDualSolution::backup(const Eigen::VectorXd& next, double eta, double beta, double mu) const {
  const double spread = std::sqrt(1.0 + mu * mu), mean = eta + beta * mu;
  double cost = mean * mean + 1.0 + mu * mu;
  for (Eigen::Index q = 0; q < nodes_.size(); ++q) {
    const double xi = nodes_(q);
    cost += weights_(q) * lookup(next, mean + spread * xi, spread * beta + mu * xi);
  }
  return cost;
}

double GainDualSolution::control(double eta, double beta, int to_go) const {
  // By symmetry the law at (eta, beta) is the one at (|eta|, |beta|) times sign(eta) sign(beta).
  const double sign = (eta < 0.0 ? -1.0 : 1.0) * (beta < 0.0 ? -1.0 : 1.0);
  eta = std::abs(eta);
  beta = std::abs(beta);
  Eigen::Index best = 0;
  double best_cost = INFINITY;
  for (Eigen::Index a = 0; a < controls_.size(); ++a) {
    const double c = action_cost(eta, beta, controls_(a), to_go);
    if (c < best_cost) best_cost = c, best = a;
  }
  const double step = controls_(1) - controls_(0);
  double mu = controls_(best);
  const double centre = mu;
  for (int r = -20; r <= 20; ++r) {
    const double m = std::clamp(centre + r * step / 20.0, -params_.control_max, params_.control_max);
    const double c = action_cost(eta, beta, m, to_go);
    if (c < best_cost) best_cost = c, mu = m;
  }
  return sign * mu;
}

std::shared_ptr<const GainDualSolution> solve_gain_dual(int horizon, const GainDualParams& params) {
  const std::string key = std::to_string(horizon) + " / " + format_params(params);
  static SolutionCache<GainDualSolution> cache;
  return cache.get(key, [&] { return std::make_shared<const GainDualSolution>(horizon, params); });
}

double gain_law_control(GainLaw law, const GainDualParams& grid, const GainDualSolution* solution, double eta,
                        double beta, int to_go) {
  const double limit = grid.control_max;
  switch (law) {
    case GainLaw::CertaintyEquivalence: {
      // mu = -eta / beta, clipped; at beta = 0 the clip itself, towards the origin.
      if (eta == 0.0) return 0.0;
      if (std::abs(beta) * limit > std::abs(eta)) return -eta / beta;
      return (eta > 0.0) == (beta >= 0.0) ? -limit : limit;
    }
    case GainLaw::Cautious:
      return std::clamp(-beta * eta / (1.0 + beta * beta), -limit, limit);
    case GainLaw::Dual:
      LARA_CHECK(solution != nullptr, "gain_law_control: the dual law needs a solution");
      return solution->control(eta, beta, to_go);
  }
  return 0.0;
}

GainAgent::GainAgent(const UnknownGainProblem& problem, const GainAgentParams& params,
                     std::shared_ptr<const GainDualSolution> solution)
    : problem_(problem), params_(params), solution_(std::move(solution)) {
  validate_params(params_);
  validate_params(problem_);
  if (params_.law == GainLaw::Dual) {
    LARA_CHECK(solution_ && solution_->horizon() >= problem_.time_limit,
               "GainAgent: the dual law needs a solution over at least the time limit (", problem_.time_limit,
               " decisions)");
  }
}

void GainAgent::act(VectorRef u) {
  const double sigma = problem_.noise;
  const int to_go = std::max(1, problem_.time_limit - t_);
  const double mu = gain_law_control(params_.law, params_.grid, solution_.get(), y_ / sigma,
                                     belief_.mean / belief_.std, to_go);
  u(0) = std::clamp(mu * sigma / belief_.std, -problem_.control_bound, problem_.control_bound);
  u_prev_ = u(0);
  ++t_;
}

void GainAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  belief_ = {problem_.gain_mean, problem_.gain_std};
  y_ = z(0);
  act(u);
}

void GainAgent::step(double, const ConstVectorRef& z, VectorRef u) {
  belief_ = posterior_gain(belief_, u_prev_, z(0) - y_, problem_.noise);
  y_ = z(0);
  act(u);
}

void GainAgent::end(double, const ConstVectorRef& z, Outcome) {
  belief_ = posterior_gain(belief_, u_prev_, z(0) - y_, problem_.noise);
  y_ = z(0);
}

std::optional<double> GainAgent::state_value(const ConstVectorRef& z) const {
  if (params_.law != GainLaw::Dual) return std::nullopt;
  const double sigma = problem_.noise;
  const int to_go = std::clamp(problem_.time_limit - t_, 0, solution_->horizon());
  return -sigma * sigma * solution_->value(z(0) / sigma, belief_.mean / belief_.std, to_go);
}

}  // namespace lara

namespace lara {
namespace {

std::string needs_unknown_gain(const Scenario& s) {
  if (!s.find<UnknownGainProblem>()) return "needs the integrator with an unknown gain";
  if (s.config && !s.config->sensor.keep.empty()) {
    return "needs the exact sensation y: its belief update assumes it (remove the problem's sensor table)";
  }
  return "";
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(agent_unknown_gain) {
  lara::register_agent(lara::AgentEntry::of<lara::GainAgentParams>(
      "unknown-gain",
      "certainty-equivalence, cautious or the optimal dual law (dynamic programming) of the integrator with an unknown gain",
      lara::needs_unknown_gain, [](const lara::GainAgentParams& p, const lara::Scenario& s, std::uint64_t) {
        const auto& problem = *s.find<lara::UnknownGainProblem>();
        std::shared_ptr<const lara::GainDualSolution> solution;
        if (p.law == lara::GainLaw::Dual) solution = lara::solve_gain_dual(problem.time_limit, p.grid);
        return std::make_unique<lara::GainAgent>(problem, p, std::move(solution));
      }));
}
