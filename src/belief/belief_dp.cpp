// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/belief/belief_dp.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "lara/core/check.hpp"
#include "lara/core/solution_cache.hpp"
#include "lara/belief/belief.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

QuadratureRule gauss_hermite(int n) {
  LARA_CHECK(n >= 1 && n <= 64, "gauss_hermite: the number of nodes must be in [1, 64], got ", n);
  // The Jacobi matrix of the monic probabilists' Hermite polynomials: zero diagonal,
  // off-diagonal sqrt(k). Its eigenvalues are the nodes; the squared first components of its
  // unit eigenvectors are the weights of the standard normal.
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) jacobi(k - 1, k) = jacobi(k, k - 1) = std::sqrt(static_cast<double>(k));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(jacobi);
  QuadratureRule rule{eigen.eigenvalues(), eigen.eigenvectors().row(0).transpose().array().square()};
  rule.weights /= rule.weights.sum();
  return rule;
}

QuadratureRule gauss_legendre(int n) {
  LARA_CHECK(n >= 1 && n <= 64, "gauss_legendre: the number of nodes must be in [1, 64], got ", n);
  Eigen::MatrixXd jacobi = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    jacobi(k - 1, k) = jacobi(k, k - 1) = k / std::sqrt(4.0 * k * k - 1.0);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(jacobi);
  QuadratureRule rule{eigen.eigenvalues(), 2.0 * eigen.eigenvectors().row(0).transpose().array().square()};
  return rule;
}

void ParamTraits<BeliefDpParams>::check(const BeliefDpParams& p) {
  const double nodes = static_cast<double>(p.position_nodes) * p.velocity_nodes * p.belief_nodes;
  LARA_CHECK(nodes <= 2e7, "belief_dp: a grid of ", nodes, " nodes is too large (at most 2e7)");
}

namespace {

constexpr int kHypotheses = 2;  // light, heavy
constexpr double kMaxBytes = 8e9;  // what a solve may hold

// Where one successor of a (p, v) node lands: the cell's lowest corner in the (p, v) grid and
// the fractions, or base = -1 when it leaves the box.
struct MotionSuccessor {
  std::int32_t base;
  double fp, fv;
};

// Where one successor belief lands in the belief grid.
struct BeliefSuccessor {
  std::int32_t base;
  double f;
};

RegularGrid belief_grid(const UnknownMassProblem& p, const BeliefDpParams& g) {
  validate_params(p);
  validate_params(g);
  // What the solve holds: V_0 ... V_N and the motion and belief tables.
  const double nodes = static_cast<double>(g.position_nodes) * g.velocity_nodes * g.belief_nodes;
  const double pairs = static_cast<double>(g.position_nodes) * g.velocity_nodes * g.actions * 2.0 * g.quadrature;
  const double bytes = (p.task.time_limit + 1.0) * nodes * sizeof(double) + pairs * sizeof(MotionSuccessor) +
                       static_cast<double>(g.belief_nodes) * g.actions * 2.0 * g.quadrature * sizeof(BeliefSuccessor);
  LARA_CHECK(bytes <= kMaxBytes, "belief_dp: the grid (", nodes, " nodes), actions (", g.actions, "), quadrature (",
             g.quadrature, ") and time_limit (", p.task.time_limit, ") need ", bytes / 1e9,
             " GB; at most ", kMaxBytes / 1e9, " GB");
  return RegularGrid(BoxSpace(Eigen::Vector3d(-p.position_bound, -p.velocity_bound, 0.0),
                              Eigen::Vector3d(p.position_bound, p.velocity_bound, 1.0), {"p", "v", "P(light)"}),
                     {g.position_nodes, g.velocity_nodes, g.belief_nodes});
}

}  // namespace

HypothesesValueIteration::HypothesesValueIteration(const UnknownMassProblem& problem, const BeliefDpParams& params)
    : problem_(problem), params_(params), grid_(belief_grid(problem, params)), rule_(gauss_hermite(params.quadrature)),
      task_(problem.dynamics(1.0), problem.task) {
  LARA_CHECK(problem_.mass.prior == MassPrior::Hypotheses,
             "belief value iteration needs the problem's prior = \"hypotheses\", got \"", enum_name(problem_.mass.prior),
             "\"");
  const MassUncertainty& m = problem_.mass;
  const double dt = problem_.decision_interval, sigma = m.velocity_noise;
  const double theta[kHypotheses] = {1.0 / m.light_mass, 1.0 / m.heavy_mass};
  const int np = params_.position_nodes, nv = params_.velocity_nodes, nb = params_.belief_nodes;
  const int npv = np * nv, na = params_.actions, nj = params_.quadrature, nhj = kHypotheses * nj;
  forces_ = Eigen::VectorXd::LinSpaced(na, -problem_.force_bound, problem_.force_bound);
  const RegularGrid motion(BoxSpace(grid_.box().low().head<2>(), grid_.box().high().head<2>()), {np, nv});
  const RegularGrid beliefs(BoxSpace(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)), {nb});
  const DoubleIntegratorTask& task = task_;

  // The tables: motion successors per ((p, v) node, force, hypothesis, rule node), belief
  // successors per (belief node, force, hypothesis, rule node), rewards per ((p, v) node, force).
  std::vector<MotionSuccessor> motion_next(static_cast<std::size_t>(npv) * na * nhj);
  std::vector<BeliefSuccessor> belief_next(static_cast<std::size_t>(nb) * na * nhj);
  std::vector<double> reward(static_cast<std::size_t>(npv) * na);
  GridCell cell;
  Eigen::VectorXd x(2), x_next(2), b1(1);
  for (int ipv = 0; ipv < npv; ++ipv) {
    motion.node(ipv, x);
    for (int a = 0; a < na; ++a) {
      const double u = forces_(a);
      reward[static_cast<std::size_t>(ipv) * na + a] = task.reward(x, Eigen::VectorXd::Constant(1, u), x);
      for (int h = 0; h < kHypotheses; ++h) {
        for (int j = 0; j < nj; ++j) {
          const double v_next = x(1) + dt * u * theta[h] + sigma * rule_.nodes(j);
          x_next << x(0) + dt * 0.5 * (x(1) + v_next), v_next;
          MotionSuccessor& out = motion_next[(static_cast<std::size_t>(ipv) * na + a) * nhj + h * nj + j];
          if (task.is_terminal(x_next)) {
            out = {-1, 0.0, 0.0};
            continue;
          }
          motion.locate(x_next, cell);
          out = {static_cast<std::int32_t>(cell.base), cell.fraction[0], cell.fraction[1]};
        }
      }
    }
  }
  for (int ib = 0; ib < nb; ++ib) {
    const double b = static_cast<double>(ib) / (nb - 1);
    for (int a = 0; a < na; ++a) {
      const double h_reg = dt * forces_(a);
      for (int h = 0; h < kHypotheses; ++h) {
        for (int j = 0; j < nj; ++j) {
          const double dv = h_reg * theta[h] + sigma * rule_.nodes(j);
          b1(0) = posterior_light(b, h_reg, dv, m.light_mass, m.heavy_mass, sigma);
          beliefs.locate(b1, cell);
          belief_next[(static_cast<std::size_t>(ib) * na + a) * nhj + h * nj + j] = {
              static_cast<std::int32_t>(cell.base), cell.fraction[0]};
        }
      }
    }
  }

  const int horizon = problem_.task.time_limit;
  const double exit_reward = problem_.task.exit_reward;
  values_.assign(static_cast<std::size_t>(horizon) + 1, Eigen::VectorXd::Zero(grid_.size()));
  for (int t = horizon - 1; t >= 0; --t) {
    const double* next = values_[static_cast<std::size_t>(t) + 1].data();
    double* now = values_[static_cast<std::size_t>(t)].data();
    for (int ib = 0; ib < nb; ++ib) {
      const double b = static_cast<double>(ib) / (nb - 1);
      const double weight[kHypotheses] = {b, 1.0 - b};
      for (int ipv = 0; ipv < npv; ++ipv) {
        double best = -INFINITY;
        for (int a = 0; a < na; ++a) {
          const double r = reward[static_cast<std::size_t>(ipv) * na + a];
          const MotionSuccessor* ms = &motion_next[(static_cast<std::size_t>(ipv) * na + a) * nhj];
          const BeliefSuccessor* bs = &belief_next[(static_cast<std::size_t>(ib) * na + a) * nhj];
          double q = 0.0;
          for (int h = 0; h < kHypotheses; ++h) {
            if (weight[h] == 0.0) continue;
            double e = 0.0;
            for (int j = 0; j < nj; ++j) {
              const MotionSuccessor& s = ms[h * nj + j];
              if (s.base < 0) {
                e += rule_.weights(j) * exit_reward;
                continue;
              }
              const BeliefSuccessor& sb = bs[h * nj + j];
              const double* v0 = next + s.base + static_cast<std::ptrdiff_t>(npv) * sb.base;
              const double* v1 = v0 + npv;
              const double gp = 1.0 - s.fp, gv = 1.0 - s.fv;
              const double lo = gv * (gp * v0[0] + s.fp * v0[1]) + s.fv * (gp * v0[np] + s.fp * v0[np + 1]);
              const double hi = gv * (gp * v1[0] + s.fp * v1[1]) + s.fv * (gp * v1[np] + s.fp * v1[np + 1]);
              e += rule_.weights(j) * (r + (1.0 - sb.f) * lo + sb.f * hi);
            }
            q += weight[h] * e;
          }
          best = std::max(best, q);
        }
        now[ipv + static_cast<std::ptrdiff_t>(npv) * ib] = best;
      }
    }
  }
}

double HypothesesValueIteration::value(const Eigen::Vector3d& s, int t) const {
  LARA_CHECK(t >= 0 && t <= horizon(), "belief value iteration: stage ", t, " is outside [0, ", horizon(), "]");
  return grid_.interpolate(values_[static_cast<std::size_t>(t)], s);
}

void HypothesesValueIteration::action_values(const Eigen::Vector3d& s, int t, Eigen::VectorXd& q) const {
  LARA_CHECK(t >= 0 && t < horizon(), "belief value iteration: decision ", t, " is outside [0, ", horizon(), ")");
  LARA_CHECK(s.allFinite(), "belief value iteration: the state must be finite, got ", format_vector(s));
  const MassUncertainty& m = problem_.mass;
  const double dt = problem_.decision_interval, sigma = m.velocity_noise;
  const double theta[kHypotheses] = {1.0 / m.light_mass, 1.0 / m.heavy_mass};
  const double b = std::clamp(s(2), 0.0, 1.0);
  const double weight[kHypotheses] = {b, 1.0 - b};
  const DoubleIntegratorTask& task = task_;
  const Eigen::VectorXd& next = values_[static_cast<std::size_t>(t) + 1];
  q.resize(forces_.size());
  GridCorners corners;
  Eigen::Vector2d x_next;
  Eigen::Vector3d s_next;
  for (Eigen::Index a = 0; a < forces_.size(); ++a) {
    const double u = forces_(a);
    const double r = task.reward(s.head<2>(), Eigen::VectorXd::Constant(1, u), s.head<2>());
    double total = 0.0;
    for (int h = 0; h < kHypotheses; ++h) {
      if (weight[h] == 0.0) continue;
      double e = 0.0;
      for (Eigen::Index j = 0; j < rule_.nodes.size(); ++j) {
        const double dv = dt * u * theta[h] + sigma * rule_.nodes(j);
        x_next << s(0) + dt * 0.5 * (2.0 * s(1) + dv), s(1) + dv;
        if (task.is_terminal(x_next)) {
          e += rule_.weights(j) * problem_.task.exit_reward;
          continue;
        }
        s_next << x_next, posterior_light(b, dt * u, dv, m.light_mass, m.heavy_mass, sigma);
        grid_.corners(s_next, corners);
        e += rule_.weights(j) * (r + RegularGrid::interpolate(next, corners));
      }
      total += weight[h] * e;
    }
    q(a) = total;
  }
}

// The value arrays only: the tables are freed after the solve.
std::size_t HypothesesValueIteration::memory_bytes() const noexcept {
  return values_.size() * static_cast<std::size_t>(grid_.size()) * sizeof(double);
}

std::shared_ptr<const HypothesesValueIteration> solve_hypotheses(const UnknownMassProblem& problem,
                                                                 const BeliefDpParams& params) {
  // The solution depends neither on the prior P(light) (only where a trial starts on it), nor
  // on the start or the true mass: those are left out of the key.
  UnknownMassProblem normal = problem;
  normal.mass.prior_light = 0.5;
  normal.mass.true_mass = 0.0;
  normal.task.start = Eigen::Vector2d(0.0, 0.0);
  normal.task.random_start = false;
  const std::string key = format_params(normal) + " / " + format_params(params);
  static SolutionCache<HypothesesValueIteration> cache;
  return cache.get(key, [&] { return std::make_shared<const HypothesesValueIteration>(problem, params); });
}

BeliefGreedyAgent::BeliefGreedyAgent(std::shared_ptr<const HypothesesValueIteration> solution,
                                     const UnknownMassProblem& problem, BeliefAssumption assume)
    : solution_(std::move(solution)), assume_(assume), belief_(std::make_unique<MassHypothesesPerception>(problem)),
      s_(3) {}

double BeliefGreedyAgent::assumed_light() const {
  switch (assume_) {
    case BeliefAssumption::MostLikely:
      return s_(2) >= 0.5 ? 1.0 : 0.0;
    case BeliefAssumption::Light:
      return 1.0;
    case BeliefAssumption::Heavy:
      return 0.0;
    case BeliefAssumption::Belief:
      break;
  }
  return s_(2);
}

void BeliefGreedyAgent::act(VectorRef u) {
  const int t = std::min(t_, solution_->horizon() - 1);
  solution_->action_values(Eigen::Vector3d(s_(0), s_(1), assumed_light()), t, q_);
  Eigen::Index best = 0;
  for (Eigen::Index a = 1; a < q_.size(); ++a) {
    if (q_(a) > q_(best)) best = a;
  }
  u(0) = solution_->forces()(best);
  u_prev_ = u(0);
  ++t_;
}

void BeliefGreedyAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  belief_->start(z, s_);
  act(u);
}

void BeliefGreedyAgent::step(double, const ConstVectorRef& z, VectorRef u) {
  belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
  act(u);
}

void BeliefGreedyAgent::end(double, const ConstVectorRef& z, Outcome) {
  belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
}

std::optional<double> BeliefGreedyAgent::state_value(const ConstVectorRef& z) const {
  const Eigen::Vector3d s(z(0), z(1), assumed_light());
  return solution_->value(s, std::min(t_, solution_->horizon()));
}

}  // namespace lara

namespace lara {
namespace {

std::string needs_two_hypotheses(const Scenario& s) {
  if (std::string why = needs_unknown_mass(s); !why.empty()) return why;
  return s.find<UnknownMassProblem>()->mass.prior == MassPrior::Hypotheses
             ? ""
             : "needs the unknown mass's prior = \"hypotheses\"";
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(agent_belief_value_iteration) {
  lara::register_agent(lara::AgentEntry::of<lara::BeliefDpAgentParams>(
      "belief-value-iteration",
      "Bayes-optimal for two mass hypotheses: greedy on value iteration over (p, v, P(light)) (thesis ch. 6 reference)",
      lara::needs_two_hypotheses, [](const lara::BeliefDpAgentParams& p, const lara::Scenario& s, std::uint64_t) {
        const auto& problem = *s.find<lara::UnknownMassProblem>();
        return std::make_unique<lara::BeliefGreedyAgent>(lara::solve_hypotheses(problem, p.grid), problem, p.assume);
      }));
}
