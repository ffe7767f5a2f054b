// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/dynamic_programming.hpp"


#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "lara/core/check.hpp"
#include "lara/core/solution_cache.hpp"
#include "lara/learn/registry.hpp"

namespace lara {
namespace {

constexpr double minus_infinity = -std::numeric_limits<double>::infinity();

// max_a [r(s, a) + gamma V(s'_a)] and its first maximiser.
double greedy_backup(const TransitionTable& table, Eigen::Index s, const Eigen::VectorXd& values,
                     double gamma, int& best_action) {
  double best = minus_infinity;
  best_action = 0;
  for (Eigen::Index a = 0; a < table.action_count(); ++a) {
    const double q = table.backup(s, a, values, gamma);
    if (q > best) {
      best = q;
      best_action = static_cast<int>(a);
    }
  }
  return best;
}

// The greedy policy on `values`; returns the Bellman residual max_s |(T V)(s) - V(s)|.
double greedy_policy(const TransitionTable& table, const Eigen::VectorXd& values, double gamma,
                     std::vector<int>& policy) {
  double residual = 0.0;
  policy.resize(static_cast<std::size_t>(table.state_count()));
  for (Eigen::Index s = 0; s < table.state_count(); ++s) {
    int a = 0;
    const double best = greedy_backup(table, s, values, gamma, a);
    policy[static_cast<std::size_t>(s)] = a;
    residual = std::max(residual, std::abs(best - values(s)));
  }
  return residual;
}

void check_gamma(double gamma, bool allow_one, const char* field) {
  LARA_CHECK(std::isfinite(gamma) && gamma >= 0.0 && (allow_one ? gamma <= 1.0 : gamma < 1.0),
             field, " must be in [0, 1", (allow_one ? "]" : ")"), ", got ", gamma);
}

}  // namespace

// --- KnownModel --------------------------------------------------------------------------------

KnownModel::KnownModel(Environment& simulator, const Task& task)
    : simulator_(&simulator), task_(&task), rng_(0, stream_id("known-model")),
      u_(simulator.action_space().dim()) {}

ModelOutcome KnownModel::transition(const ConstVectorRef& x, const ConstVectorRef& u,
                                    VectorRef x_next) {
  const BoxSpace& actions = simulator_->action_space();
  actions.validate(u, "action");
  u_ = u;
  actions.clamp(u_);
  simulator_->reset(x, rng_);
  simulator_->step(u_);
  x_next = simulator_->state();
  ModelOutcome out;
  out.reward = task_->reward(x, u_, x_next);
  out.terminal = task_->is_terminal(x_next);
  return out;
}

// --- TransitionTable ---------------------------------------------------------------------------

TransitionTable::TransitionTable(KnownModel& model, RegularGrid states, RegularGrid actions)
    : states_(std::move(states)), actions_(std::move(actions)),
      corners_(static_cast<std::size_t>(states_.corner_count())) {
  LARA_CHECK(states_.dim() == model.state_space().dim(), "transition_table.states must have ",
             model.state_space().dim(), " dimensions (the model's state), got ", states_.dim());
  LARA_CHECK(actions_.dim() == model.action_space().dim(), "transition_table.actions must have ",
             model.action_space().dim(), " dimensions (the model's action), got ", actions_.dim());
  const auto pairs = static_cast<std::size_t>(states_.size()) *
                     static_cast<std::size_t>(actions_.size());
  reward_.resize(pairs);
  terminal_.resize(pairs);
  index_.resize(pairs * corners_);
  weight_.resize(pairs * corners_);

  Eigen::MatrixXd candidates(actions_.dim(), actions_.size());
  for (Eigen::Index a = 0; a < actions_.size(); ++a) actions_.node(a, candidates.col(a));
  Eigen::VectorXd x(states_.dim()), x_next(states_.dim());
  GridCorners corners;
  for (Eigen::Index s = 0; s < states_.size(); ++s) {
    states_.node(s, x);
    for (Eigen::Index a = 0; a < actions_.size(); ++a) {
      const ModelOutcome out = model.transition(x, candidates.col(a), x_next);
      LARA_CHECK(std::isfinite(out.reward), "transition_table: the task's reward is ", out.reward,
                 " at state ", format_vector(x), " under action ",
                 format_vector(candidates.col(a)));
      const std::size_t k = pair(s, a);
      reward_[k] = out.reward;
      terminal_[k] = out.terminal ? 1 : 0;
      const std::size_t first = k * corners_;
      if (out.terminal) {
        // Zero weights on a valid node: the backup needs no branch for "bootstrap 0".
        std::fill(weight_.begin() + static_cast<std::ptrdiff_t>(first),
                  weight_.begin() + static_cast<std::ptrdiff_t>(first + corners_), 0.0);
        std::fill(index_.begin() + static_cast<std::ptrdiff_t>(first),
                  index_.begin() + static_cast<std::ptrdiff_t>(first + corners_), 0);
        continue;
      }
      if (!states_.box().contains(x_next)) ++clamped_;
      states_.corners(x_next, corners);
      for (std::size_t c = 0; c < corners_; ++c) {
        index_[first + c] = static_cast<std::int32_t>(corners.index[c]);
        weight_[first + c] = corners.weight[c];
      }
    }
  }
}

std::size_t TransitionTable::memory_bytes() const noexcept {
  return reward_.size() * sizeof(double) + terminal_.size() * sizeof(unsigned char) +
         index_.size() * sizeof(std::int32_t) + weight_.size() * sizeof(double);
}

// --- Parameters --------------------------------------------------------------------------------

void FiniteHorizonParams::validate() const { validate_params(*this); }

void ValueIterationParams::validate() const { validate_params(*this); }

void PolicyIterationParams::validate() const { validate_params(*this); }

void ValueGreedyParams::validate() const { validate_params(*this); }

// --- DpSolution --------------------------------------------------------------------------------

DpSolution::DpSolution(RegularGrid states, RegularGrid actions, double gamma, int horizon,
                       std::vector<Eigen::VectorXd> values, std::vector<std::vector<int>> policy,
                       DpConvergence convergence)
    : states_(std::move(states)), actions_(std::move(actions)), gamma_(gamma), horizon_(horizon),
      values_(std::move(values)), policy_(std::move(policy)), convergence_(convergence) {
  check_gamma(gamma_, true, "dp_solution.gamma");
  LARA_CHECK(horizon_ >= 0, "dp_solution.horizon must be non-negative, got ", horizon_);
  const std::size_t stages = horizon_ > 0 ? static_cast<std::size_t>(horizon_) : 1;
  LARA_CHECK(values_.size() == stages + (horizon_ > 0 ? 1 : 0), "dp_solution.values must hold ",
             stages + (horizon_ > 0 ? 1 : 0), " stages, got ", values_.size());
  LARA_CHECK(policy_.size() == stages, "dp_solution.policy must hold ", stages,
             " stages, got ", policy_.size());
  for (const Eigen::VectorXd& v : values_) {
    LARA_CHECK(v.size() == states_.size(), "dp_solution.values: a stage has ", v.size(),
               " entries, the grid ", states_.size(), " nodes");
  }
  for (const std::vector<int>& p : policy_) {
    LARA_CHECK(p.size() == static_cast<std::size_t>(states_.size()), "dp_solution.policy: a stage has ",
               p.size(), " entries, the grid ", states_.size(), " nodes");
    for (int a : p) {
      LARA_CHECK(a >= 0 && a < actions_.size(), "dp_solution.policy: action index ", a,
                 " is outside [0, ", actions_.size(), ")");
    }
  }
}

std::size_t DpSolution::stage(int t, int last, const char* what) const {
  if (horizon_ == 0) return 0;
  LARA_CHECK(t >= 0 && t <= last, "dp stage ", t, " of the ", what, " is outside [0, ", last, "]");
  return static_cast<std::size_t>(t);
}

const Eigen::VectorXd& DpSolution::values(int t) const {
  return values_[stage(t, horizon_, "values")];
}

const std::vector<int>& DpSolution::policy(int t) const {
  return policy_[stage(t, horizon_ - 1, "policy")];
}

Eigen::VectorXd DpSolution::policy_action(Eigen::Index node, int t) const {
  const std::vector<int>& p = policy(t);
  LARA_CHECK(node >= 0 && node < states_.size(), "dp node index ", node, " is outside [0, ",
             states_.size(), ")");
  return actions_.node(p[static_cast<std::size_t>(node)]);
}

double DpSolution::value(const ConstVectorRef& x, int t) const {
  return states_.interpolate(values(t), x);
}

// --- Solvers -----------------------------------------------------------------------------------

DpSolution finite_horizon_value_iteration(const TransitionTable& table,
                                          const FiniteHorizonParams& params) {
  params.validate();
  const Eigen::Index S = table.state_count();
  const auto N = static_cast<std::size_t>(params.horizon);
  std::vector<Eigen::VectorXd> values(N + 1, Eigen::VectorXd::Zero(S));
  std::vector<std::vector<int>> policy(N, std::vector<int>(static_cast<std::size_t>(S), 0));
  for (std::size_t t = N; t-- > 0;) {
    const Eigen::VectorXd& next = values[t + 1];
    Eigen::VectorXd& current = values[t];
    std::vector<int>& pi = policy[t];
    for (Eigen::Index s = 0; s < S; ++s) {
      current(s) = greedy_backup(table, s, next, params.gamma, pi[static_cast<std::size_t>(s)]);
    }
  }
  DpConvergence info;
  info.iterations = params.horizon;
  info.converged = true;
  return DpSolution(table.states(), table.actions(), params.gamma, params.horizon,
                    std::move(values), std::move(policy), info);
}

DpSolution value_iteration(const TransitionTable& table, const ValueIterationParams& params) {
  params.validate();
  const Eigen::Index S = table.state_count();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(S), next(S);
  DpConvergence info;
  int unused = 0;
  for (int k = 1; k <= params.max_iterations; ++k) {
    double change = 0.0;
    for (Eigen::Index s = 0; s < S; ++s) {
      next(s) = greedy_backup(table, s, values, params.gamma, unused);
      change = std::max(change, std::abs(next(s) - values(s)));
    }
    values.swap(next);
    info.iterations = k;
    info.residual = change;
    if (change < params.tolerance) {
      info.converged = true;
      break;
    }
  }
  std::vector<std::vector<int>> policy(1);
  greedy_policy(table, values, params.gamma, policy[0]);
  std::vector<Eigen::VectorXd> stages;
  stages.push_back(std::move(values));
  return DpSolution(table.states(), table.actions(), params.gamma, 0, std::move(stages),
                    std::move(policy), info);
}

DpSolution policy_iteration(const TransitionTable& table, const PolicyIterationParams& params) {
  params.validate();
  const Eigen::Index S = table.state_count();
  const double gamma = params.gamma;
  Eigen::VectorXd values = Eigen::VectorXd::Zero(S), next(S);
  std::vector<int> pi;
  greedy_policy(table, values, gamma, pi);  // myopic start: greedy on V = 0

  DpConvergence info;
  for (int improvement = 1; improvement <= params.max_improvements; ++improvement) {
    // Evaluation: Jacobi sweeps of V <- r_pi + gamma P_pi V, warm-started.
    bool evaluated = false;
    for (int sweep = 0; sweep < params.max_evaluation_sweeps; ++sweep) {
      double change = 0.0;
      for (Eigen::Index s = 0; s < S; ++s) {
        next(s) = table.backup(s, pi[static_cast<std::size_t>(s)], values, gamma);
        change = std::max(change, std::abs(next(s) - values(s)));
      }
      values.swap(next);
      ++info.evaluation_sweeps;
      if (change < params.evaluation_tolerance) {
        evaluated = true;
        break;
      }
    }
    // Improvement: switch only on a clear gain, so near-ties cannot cycle.
    int changed = 0;
    double residual = 0.0;
    for (Eigen::Index s = 0; s < S; ++s) {
      int best_action = 0;
      const double best = greedy_backup(table, s, values, gamma, best_action);
      residual = std::max(residual, std::abs(best - values(s)));
      int& current = pi[static_cast<std::size_t>(s)];
      if (best_action != current &&
          best > table.backup(s, current, values, gamma) + params.improvement_threshold) {
        current = best_action;
        ++changed;
      }
    }
    info.iterations = improvement;
    info.residual = residual;
    if (changed == 0) {
      info.converged = evaluated;
      break;
    }
  }
  std::vector<std::vector<int>> policy(1, std::move(pi));
  std::vector<Eigen::VectorXd> stages;
  stages.push_back(std::move(values));
  return DpSolution(table.states(), table.actions(), gamma, 0, std::move(stages),
                    std::move(policy), info);
}

// --- ValueGreedyAgent --------------------------------------------------------------------------

ValueGreedyAgent::ValueGreedyAgent(KnownModel& model, const DpSolution& solution,
                                   ValueGreedyParams params)
    : model_(&model), solution_(&solution), params_(params),
      x_next_(model.state_space().dim()), candidate_(model.action_space().dim()),
      trial_(model.action_space().dim()) {
  params_.validate();
  LARA_CHECK(solution.state_grid().dim() == model.state_space().dim(),
             "value_greedy.solution: its state grid has ", solution.state_grid().dim(),
             " dimensions, the model's state ", model.state_space().dim());
  LARA_CHECK(solution.action_grid().dim() == model.action_space().dim(),
             "value_greedy.solution: its action grid has ", solution.action_grid().dim(),
             " dimensions, the model's action ", model.action_space().dim());
}

int ValueGreedyAgent::value_stage(int t) const {
  if (!solution_->finite_horizon()) return 0;
  return std::min(t + 1, solution_->horizon());
}

double ValueGreedyAgent::lookahead(const ConstVectorRef& x, const ConstVectorRef& u, int t) {
  LARA_CHECK(t >= 0, "value_greedy decision time must be non-negative, got ", t);
  const ModelOutcome out = model_->transition(x, u, x_next_);
  if (out.terminal) return out.reward;
  const Eigen::VectorXd& v = solution_->values(value_stage(t));
  return out.reward + solution_->gamma() * solution_->state_grid().interpolate(v, x_next_);
}

double ValueGreedyAgent::greedy_action(const ConstVectorRef& x, int t, VectorRef u) {
  const RegularGrid& actions = solution_->action_grid();
  LARA_CHECK(u.size() == actions.dim(), "value_greedy action must have ", actions.dim(),
             " entries, got ", u.size());
  double best = minus_infinity;
  for (Eigen::Index a = 0; a < actions.size(); ++a) {
    actions.node(a, candidate_);
    const double q = lookahead(x, candidate_, t);
    if (q > best) {
      best = q;
      u = candidate_;
    }
  }
  if (params_.refine_iterations == 0) return best;

  // Golden-section search along each action dimension in turn, around the best so far.
  constexpr double ratio = 0.6180339887498949;  // (sqrt(5) - 1) / 2
  const BoxSpace& box = actions.box();
  for (int pass = 0; pass < params_.refine_passes; ++pass) {
    for (Eigen::Index i = 0; i < actions.dim(); ++i) {
      const double radius = params_.refine_radius * actions.spacing(i);
      double lo = std::max(box.low()(i), u(i) - radius);
      double hi = std::min(box.high()(i), u(i) + radius);
      trial_ = u;
      auto score = [&](double ui) {
        trial_(i) = ui;
        return lookahead(x, trial_, t);
      };
      double c = hi - ratio * (hi - lo), d = lo + ratio * (hi - lo);
      double fc = score(c), fd = score(d);
      for (int k = 0; k < params_.refine_iterations; ++k) {
        if (fc >= fd) {
          hi = d;
          d = c;
          fd = fc;
          c = hi - ratio * (hi - lo);
          fc = score(c);
        } else {
          lo = c;
          c = d;
          fc = fd;
          d = lo + ratio * (hi - lo);
          fd = score(d);
        }
      }
      const double found = fc >= fd ? c : d;
      const double f = std::max(fc, fd);
      if (f > best) {
        best = f;
        u(i) = found;
      }
    }
  }
  return best;
}

void ValueGreedyAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  greedy_action(z, t_, u);
  ++t_;
}

void ValueGreedyAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) {
  greedy_action(z, t_, u);
  ++t_;
}

// --- Evaluation --------------------------------------------------------------------------------

EpisodeResult evaluate_greedy_policy(Environment& env, const Task& task, KnownModel& model,
                                     const DpSolution& solution, const ValueGreedyParams& params,
                                     std::uint64_t seed) {
  LARA_CHECK(&env != &model.simulator(),
             "env must not be the model's simulator: the lookahead would move the trial's state; "
             "pass a second instance of the environment");
  ValueGreedyAgent greedy(model, solution, params);
  Agent& agent = greedy;
  Rng rng(seed);
  return run_episode(env, task, agent, rng);
}

namespace {

// One entry per dimension: a single value is repeated.
std::vector<int> per_dimension(const std::vector<int>& v, Eigen::Index n, const char* field) {
  if (v.size() == 1) return std::vector<int>(static_cast<std::size_t>(n), v.front());
  LARA_CHECK(static_cast<Eigen::Index>(v.size()) == n, field, " must have 1 or ", n, " entries, got ", v.size());
  return v;
}

}  // namespace

std::shared_ptr<const DpSolution> solve_finite_horizon(const Scenario& scenario, const std::vector<int>& nodes,
                                                        const std::vector<int>& actions) {
  LARA_CHECK(scenario.config, "value iteration: the scenario has no configuration");
  const Eigen::Index n = scenario.environment->state_space().dim();
  const std::vector<int> state_nodes = per_dimension(nodes, n, "value_iteration_agent.nodes");
  const std::vector<int> action_nodes =
      per_dimension(actions, scenario.environment->action_space().dim(), "value_iteration_agent.actions");
  double size = 1;
  for (int k : state_nodes) size *= k;
  LARA_CHECK(size <= 1e7, "value_iteration_agent.nodes: a grid of ", size, " nodes is too large (at most 1e7)");
  std::string key = scenario.config->canonical + " seed=" + std::to_string(scenario.seeded ? scenario.seed : 0);
  for (int k : state_nodes) key += " " + std::to_string(k);
  key += " /";
  for (int k : action_nodes) key += " " + std::to_string(k);

  static SolutionCache<DpSolution> cache;
  return cache.get(key, [&] {
    Scenario scratch = scenario.remake();
    KnownModel model(*scratch.environment, *scratch.task);
    const TransitionTable table(model, RegularGrid(model.state_space(), state_nodes),
                                RegularGrid(model.action_space(), action_nodes));
    FiniteHorizonParams fh;
    fh.horizon = scratch.task->time_limit();
    fh.gamma = 1.0;
    return std::make_shared<const DpSolution>(finite_horizon_value_iteration(table, fh));
  });
}

namespace {

// The greedy agent on a shared solution, with its own scratch model (a KnownModel drives a
// simulator, so every agent needs its own).
class ValueIterationAgent final : public Agent {
 public:
  ValueIterationAgent(std::shared_ptr<const DpSolution> solution, const Scenario& scenario,
                      const ValueGreedyParams& params)
      : solution_(std::move(solution)),
        scratch_(scenario.remake()),
        model_(*scratch_.environment, *scratch_.task),
        greedy_(model_, *solution_, params) {}
  void start(const ConstVectorRef& z, VectorRef u) override { greedy_.start(z, u); }
  void step(double r, const ConstVectorRef& z, VectorRef u) override { greedy_.step(r, z, u); }
  void end(double r, const ConstVectorRef& z, Outcome o) override { greedy_.end(r, z, o); }
  std::string name() const override { return "value-iteration"; }
  /// V_0(z) of the solution.
  std::optional<double> state_value(const ConstVectorRef& z) const override { return solution_->value(z, 0); }

 private:
  std::shared_ptr<const DpSolution> solution_;
  Scenario scratch_;
  KnownModel model_;
  ValueGreedyAgent greedy_;
};

std::string value_iteration_requirement(const Scenario& s) {
  if (const std::string why = needs_full_state(s); !why.empty()) return why;
  if (const auto* fixed = s.find<NoStateReset>()) return "needs a model that can start from any state: " + fixed->why;
  if (s.environment->state_space().dim() > 4) return "needs a state of at most 4 dimensions (a grid over the box)";
  return "";
}

}  // namespace

}  // namespace lara

LARA_REGISTRATION(agent_value_iteration) {
  register_agent(AgentEntry::of<ValueIterationAgentParams>(
      "value-iteration",
      "greedy on the finite-horizon value iteration of the known model over a state grid (the optimal approach; "
      "reactive)",
      value_iteration_requirement, [](const ValueIterationAgentParams& p, const Scenario& s, std::uint64_t) {
        return std::make_unique<ValueIterationAgent>(solve_finite_horizon(s, p.nodes, p.actions), s, p.greedy);
      }));
}
