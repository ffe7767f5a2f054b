// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The dynamic-programming reference solver of the optimal approach (SPEC section 2; thesis
/// ch. 3.1): value iteration and policy iteration over a regular state grid with multilinear
/// interpolation of V between the nodes, candidate actions from a regular action grid, and the
/// agent that acts greedily on the result by one-step lookahead through the known model.
///
/// **The discrete problem.** From node s under candidate action a the model gives the reward
/// r(s, a), whether the trial ends (terminal: the value beyond is 0) and the successor x'; the
/// value at x' is the multilinear interpolation sum_c w_c V(i_c) over the corners of the cell
/// holding x' (x' clamped into the grid's box). The weights are non-negative and sum to 1, so
/// this is an exact finite Markov decision process with transition probabilities w_c: value
/// iteration converges geometrically (rate gamma) and policy iteration terminates, and both
/// reach the same optimum of that MDP. Its error against the continuous problem comes from the
/// grid spacing h (interpolation, O(h^2) per decision) and the action spacing.
///
/// **Complexity**, for S state nodes in d dimensions, A candidate actions and C = 2^d corners:
/// building the TransitionTable runs S A model steps and takes S A (9 + 12 C) bytes; one
/// sweep of value iteration costs O(S A C); finite-horizon value iteration N sweeps and stores
/// (N + 1) S values and N S action indices; one policy-evaluation sweep costs O(S C), one
/// improvement O(S A C). The greedy agent costs (A + passes * m * (iterations + 2)) model
/// steps and interpolations per decision for an m-dimensional action.
///
/// **Double integrator** (SPEC section 6, the tests' reference case): a 201 x 201 state grid
/// over the box [-1, 1]^2 (spacing h = 0.01) and 21 candidate forces in [-1, 1] (spacing 0.1),
/// finite-horizon value iteration over the task's 200 decisions: the table takes 48 MB and the
/// solve about 1 s in Release. Run through run_episode from (1, 0), the greedy agent costs
/// 1.44067 against the LQR optimum 1.43943 (+0.09%; +0.30% without the golden-section
/// refinement), and the grid value there is -1.44869 (+0.64%). Near the origin its action is
/// within 0.025 N of the LQR's -K_0 x for |p|, |v| <= 0.2; that gap is the interpolation's O(h)
/// numerical diffusion (0.043 N at h = 0.02). A 101 x 101 grid already gives +0.22% in 0.2 s.
/// The tests (tests/learn/test_dynamic_programming.cpp) check these with stated tolerances.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/task.hpp"
#include "lara/core/params.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/grid.hpp"

namespace lara {

/// What one step of the known model gives besides the successor state.
struct ModelOutcome {
  double reward = 0.0;    ///< r = task.reward(x, u, x'), including any terminal reward
  bool terminal = false;  ///< task.is_terminal(x'): the value beyond x' is 0
};

/// A known deterministic model x' = F(x, u) with r = R(x, u, x') and terminal(x'), built from
/// an environment and a task (SPEC section 2). The action is clamped into the environment's
/// action box before it is applied and rewarded, as run_episode does. The model is exact for
/// deterministic environments only: a stochastic one would be sampled with one fixed stream.
class KnownModel {
 public:
  /// Keeps references to `simulator` and `task`; both must outlive the model. The simulator is
  /// the model's scratch space: every transition() calls `simulator.reset(x)` and
  /// `simulator.step(u)`, so it must not be the environment of a running trial (use a second
  /// instance; evaluate_greedy_policy checks this).
  KnownModel(Environment& simulator, const Task& task);

  /// One transition from state x under action u: writes x' into `x_next` and returns the
  /// reward and the terminal flag. Throws std::invalid_argument naming "state" or "action" for
  /// a wrong dimension or a non-finite entry. Not const (it drives the simulator); not
  /// thread-safe.
  ModelOutcome transition(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next);

  /// The simulator's state box (the natural box for the state grid).
  const BoxSpace& state_space() const { return simulator_->state_space(); }
  /// The simulator's action box (the natural box for the candidate-action grid).
  const BoxSpace& action_space() const { return simulator_->action_space(); }
  /// The environment the model steps.
  const Environment& simulator() const noexcept { return *simulator_; }
  /// The task that scores the transitions.
  const Task& task() const noexcept { return *task_; }

 private:
  Environment* simulator_;
  const Task* task_;
  Rng rng_;
  Eigen::VectorXd u_;  // scratch: the clamped action
};

/// The model evaluated once for every (state node, candidate action) pair: the reward, the
/// terminal flag and the interpolation corners and weights of the successor, so that each
/// backup is a 2^d-term dot product (SPEC section 2). Immutable after construction.
class TransitionTable {
 public:
  /// Runs `model.transition(node s, action a)` for every node of `states` and every node of
  /// `actions` (S A model steps). Throws std::invalid_argument naming "transition_table.states"
  /// or "transition_table.actions" when a grid's dimension differs from the model's state or
  /// action dimension. A non-terminal successor outside the states' box is clamped into it
  /// (counted by clamped_count()). The table keeps copies of both grids, no reference to the
  /// model.
  TransitionTable(KnownModel& model, RegularGrid states, RegularGrid actions);

  /// The state grid S.
  const RegularGrid& states() const noexcept { return states_; }
  /// The candidate actions: the nodes of this grid, in its flat order.
  const RegularGrid& actions() const noexcept { return actions_; }
  /// Number of state nodes.
  Eigen::Index state_count() const noexcept { return states_.size(); }
  /// Number of candidate actions.
  Eigen::Index action_count() const noexcept { return actions_.size(); }
  /// r(s, a).
  double reward(Eigen::Index s, Eigen::Index a) const { return reward_[pair(s, a)]; }
  /// Whether the transition from node s under action a ends the trial.
  bool terminal(Eigen::Index s, Eigen::Index a) const { return terminal_[pair(s, a)] != 0; }
  /// The interpolated value of the successor, sum_c w_c V(i_c); 0 for a terminal transition.
  /// `values` has one entry per state node (unchecked).
  double next_value(Eigen::Index s, Eigen::Index a, const Eigen::VectorXd& values) const {
    const std::size_t k = pair(s, a) * corners_;
    const double* v = values.data();
    double sum = 0.0;
    // Terminal transitions store zero weights, so they need no branch here.
    for (std::size_t c = 0; c < corners_; ++c) sum += weight_[k + c] * v[index_[k + c]];
    return sum;
  }
  /// The backup r(s, a) + gamma * next_value(s, a, values).
  double backup(Eigen::Index s, Eigen::Index a, const Eigen::VectorXd& values, double gamma) const {
    return reward_[pair(s, a)] + gamma * next_value(s, a, values);
  }
  /// Non-terminal transitions whose successor left the states' box and was clamped into it: a
  /// sign that the grid does not cover the reachable region.
  Eigen::Index clamped_count() const noexcept { return clamped_; }
  /// Bytes held by the table (not counting the grids).
  std::size_t memory_bytes() const noexcept;

 private:
  std::size_t pair(Eigen::Index s, Eigen::Index a) const {
    return static_cast<std::size_t>(s) * static_cast<std::size_t>(actions_.size()) +
           static_cast<std::size_t>(a);
  }
  RegularGrid states_, actions_;
  std::size_t corners_;
  std::vector<double> reward_;
  std::vector<unsigned char> terminal_;
  std::vector<std::int32_t> index_;
  std::vector<double> weight_;
  Eigen::Index clamped_ = 0;
};

/// Finite-horizon value iteration: V_N = 0, V_t = max_a [r + gamma V_{t+1}(x')] for
/// t = N-1, ..., 0 — the discrete counterpart of the finite-horizon LQR (SPEC section 2).
struct FiniteHorizonParams {
  int horizon = 200;
  double gamma = 1.0;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<FiniteHorizonParams> {
  static constexpr const char* name = "finite_horizon";
  static auto fields() {
    using P = FiniteHorizonParams;
    return std::make_tuple(
        field("horizon", &P::horizon).min(1).max(100000000).doc("N, decisions (200: the double-integrator task's limit)"),
        field("gamma", &P::gamma).above(0).max(1).doc("discount per decision (1: the plain sum)"));
  }
};

/// Discounted infinite-horizon value iteration: V_{k+1} = max_a [r + gamma V_k(x')] from V_0 = 0
/// until max_s |V_{k+1}(s) - V_k(s)| < tolerance; then ||V - V*|| <= gamma tolerance / (1 - gamma).
struct ValueIterationParams {
  double gamma = 0.95;
  double tolerance = 1e-6;
  int max_iterations = 100000;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<ValueIterationParams> {
  static constexpr const char* name = "value_iteration";
  static auto fields() {
    using P = ValueIterationParams;
    return std::make_tuple(
        field("gamma", &P::gamma).min(0).below(1).doc("discount per decision"),
        field("tolerance", &P::tolerance).above(0).doc("stop when the largest change of a sweep is below this"),
        field("max_iterations", &P::max_iterations).min(1).doc("sweeps before giving up (converged = false)"));
  }
};

/// Policy iteration for the discounted problem: iterative policy evaluation (Jacobi sweeps,
/// warm-started from the previous policy's values) to `evaluation_tolerance`, then greedy
/// improvement, until no node changes its action. The first policy is greedy on V = 0.
///
/// The improvement threshold's default 1e-6 lies above the evaluation error gamma tol / (1 -
/// gamma) ~ 2e-7 of the defaults, so evaluation round-off cannot make the policy cycle between
/// near-ties.
struct PolicyIterationParams {
  double gamma = 0.95;
  double evaluation_tolerance = 1e-8;
  int max_evaluation_sweeps = 100000;
  int max_improvements = 1000;
  double improvement_threshold = 1e-6;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<PolicyIterationParams> {
  static constexpr const char* name = "policy_iteration";
  static auto fields() {
    using P = PolicyIterationParams;
    return std::make_tuple(
        field("gamma", &P::gamma).min(0).below(1).doc("discount per decision"),
        field("evaluation_tolerance", &P::evaluation_tolerance).above(0).doc("evaluation stops when a sweep changes V by less"),
        field("max_evaluation_sweeps", &P::max_evaluation_sweeps).min(1).doc("sweeps per evaluation"),
        field("max_improvements", &P::max_improvements).min(1).doc("improvement steps before giving up"),
        field("improvement_threshold", &P::improvement_threshold).min(0)
            .doc("a node switches action only when the best candidate beats its current one by more"));
  }
};

/// How a solve ended.
struct DpConvergence {
  /// Value iteration: sweeps (N for the finite horizon). Policy iteration: improvement steps.
  int iterations = 0;
  /// Policy iteration: policy-evaluation sweeps over all evaluations (0 otherwise).
  int evaluation_sweeps = 0;
  /// The Bellman residual max_s |(T V)(s) - V(s)|: for value iteration the largest change of
  /// the last sweep (0 for the finite horizon, which is exact by construction); for policy
  /// iteration measured on the final values.
  double residual = 0.0;
  /// Whether the stopping rule was met within the iteration limits.
  bool converged = false;
};

/// The result of a solve: the value function on the grid (per stage for a finite horizon), the
/// greedy policy on the grid, and how the solve ended. Immutable.
class DpSolution {
 public:
  /// Assembles a solution; the solvers below build these. For a finite horizon N >= 1,
  /// `values` holds V_0 ... V_N and `policy` pi_0 ... pi_{N-1}; for a stationary (discounted)
  /// solution `horizon` is 0 and each holds one entry. Throws std::invalid_argument when the
  /// sizes disagree with the grids.
  DpSolution(RegularGrid states, RegularGrid actions, double gamma, int horizon,
             std::vector<Eigen::VectorXd> values, std::vector<std::vector<int>> policy,
             DpConvergence convergence);

  /// The state grid the values live on.
  const RegularGrid& state_grid() const noexcept { return states_; }
  /// The candidate actions the policy indexes.
  const RegularGrid& action_grid() const noexcept { return actions_; }
  /// The discount per decision used in the backups.
  double gamma() const noexcept { return gamma_; }
  /// N for a finite-horizon solution, 0 for a stationary one.
  int horizon() const noexcept { return horizon_; }
  /// True for a finite-horizon solution.
  bool finite_horizon() const noexcept { return horizon_ > 0; }
  /// The node values of V_t (flat order of state_grid()). Finite horizon: t in [0, N], with
  /// V_N = 0; stationary: t is ignored. Throws std::invalid_argument naming "dp stage".
  const Eigen::VectorXd& values(int t = 0) const;
  /// The greedy action index (into action_grid()) per node at decision t, t in [0, N) for a
  /// finite horizon; ignored when stationary. Throws std::invalid_argument naming "dp stage".
  const std::vector<int>& policy(int t = 0) const;
  /// The greedy grid action of node `node` at decision t.
  Eigen::VectorXd policy_action(Eigen::Index node, int t = 0) const;
  /// V_t(x) by multilinear interpolation (x clamped into the grid's box).
  double value(const ConstVectorRef& x, int t = 0) const;
  /// How the solve ended.
  const DpConvergence& convergence() const noexcept { return convergence_; }

 private:
  std::size_t stage(int t, int last, const char* what) const;
  RegularGrid states_, actions_;
  double gamma_;
  int horizon_;
  std::vector<Eigen::VectorXd> values_;
  std::vector<std::vector<int>> policy_;
  DpConvergence convergence_;
};

/// Finite-horizon value iteration over N stages on `table` (N sweeps, O(N S A C)). Ties between
/// actions go to the lowest action index.
DpSolution finite_horizon_value_iteration(const TransitionTable& table,
                                          const FiniteHorizonParams& params = {});
/// Discounted value iteration on `table` (O(S A C) per sweep); the returned policy is greedy on
/// the final values, ties to the lowest action index.
DpSolution value_iteration(const TransitionTable& table, const ValueIterationParams& params = {});
/// Discounted policy iteration on `table`.
DpSolution policy_iteration(const TransitionTable& table, const PolicyIterationParams& params = {});

/// The local search that makes the greedy agent's action continuous.
/// Golden-section iterations refine the best grid action within +- refine_radius action-grid
/// spacings (clamped to the action box), each shrinking the bracket by 0.618.
struct ValueGreedyParams {
  int refine_iterations = 30;
  int refine_passes = 1;
  double refine_radius = 1.0;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<ValueGreedyParams> {
  static constexpr const char* name = "value_greedy";
  static auto fields() {
    using P = ValueGreedyParams;
    return std::make_tuple(
        field("refine_iterations", &P::refine_iterations).min(0).max(200)
            .doc("golden-section iterations per action dimension and pass; 0 keeps the grid action"),
        field("refine_passes", &P::refine_passes).min(1).max(100).doc("passes of the coordinate search over the action dimensions"),
        field("refine_radius", &P::refine_radius).above(0).unit("action-grid spacings").doc("half-width of the search bracket"));
  }
};

/// A reactive agent (s = z, fixed policy; thesis table 2) that acts greedily on a DP value
/// function by one-step lookahead through the known model: at state x it scores every
/// candidate action of the solution's action grid by r + gamma V(x') (0 beyond a terminal x'),
/// takes the best (ties to the lowest index), then refines it by golden-section search on each
/// action dimension so that the action is continuous; a refinement is kept only when it scores
/// higher. With a finite-horizon solution it counts its decisions from start() and looks ahead
/// with V_{t+1}; past the horizon it keeps using V_N = 0, as LqrAgent keeps its last gain.
/// Assumes perfect perception (z = x).
class ValueGreedyAgent final : public Agent {
 public:
  /// Keeps references to `model` and `solution`; both must outlive the agent, and the model's
  /// simulator must not be the environment the agent acts in. The solution's grids must match
  /// the model's dimensions (std::invalid_argument naming "value_greedy.solution").
  ValueGreedyAgent(KnownModel& model, const DpSolution& solution, ValueGreedyParams params = {});

  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double, const ConstVectorRef&, Outcome) override {}
  std::string name() const override { return "dp-greedy"; }

  /// The lookahead score r(x, u) + gamma V_{t+1}(x') of action u in state x at decision t
  /// (V for a stationary solution).
  double lookahead(const ConstVectorRef& x, const ConstVectorRef& u, int t);
  /// Writes the greedy (refined) action for state x at decision t into u and returns its
  /// lookahead score. Does not advance the agent's decision counter.
  double greedy_action(const ConstVectorRef& x, int t, VectorRef u);
  /// The decisions taken since start().
  int decisions() const noexcept { return t_; }

 private:
  int value_stage(int t) const;
  KnownModel* model_;
  const DpSolution* solution_;
  ValueGreedyParams params_;
  int t_ = 0;
  Eigen::VectorXd x_next_, candidate_, trial_;  // scratch, sized once
};

/// "The cost of running that policy": one trial of (env, task) from the task's start state,
/// through run_episode, with a ValueGreedyAgent on `solution` whose lookahead uses `model`.
/// `env` must not be the model's simulator (std::invalid_argument naming "env"); use a second
/// instance of the environment. The result's cost() is minus the summed reward.
EpisodeResult evaluate_greedy_policy(Environment& env, const Task& task, KnownModel& model,
                                     const DpSolution& solution,
                                     const ValueGreedyParams& params = {},
                                     std::uint64_t seed = 0);

/// The keys of a value-iteration [agent] table (the optimal approach, SPEC section 2): the grid
/// of a finite-horizon solve over the task's time limit (gamma 1) on the state box, and the
/// greedy agent's refinement.
struct ValueIterationAgentParams {
  std::vector<int> nodes{101};
  std::vector<int> actions{21};
  ValueGreedyParams greedy;
};

template <>
struct ParamTraits<ValueIterationAgentParams> {
  static constexpr const char* name = "value_iteration_agent";
  static auto fields() {
    using P = ValueIterationAgentParams;
    return std::make_tuple(
        field("nodes", &P::nodes).min(2).max(100000).size(1, 4).doc("grid nodes per state dimension (one for all)"),
        field("actions", &P::actions).min(2).max(10000).size(1, 4)
            .doc("candidate actions per action dimension (one for all), bounds included"),
        field("greedy", &P::greedy).flatten());
  }
};

/// The finite-horizon value iteration of a scenario (gamma 1 over the task's time limit, its
/// own reward) on `nodes` x `actions` grids over its state and action boxes, with multilinear
/// interpolation. Solved once per process for each problem instance and grid, then shared
/// (thread-safe; concurrent callers of one grid wait for its solve). The angle of a pendulum is
/// not treated as periodic: the wrapped successor is interpolated inside the box. Needs perfect
/// perception (the sensation is the state) and a finite state box.
std::shared_ptr<const DpSolution> solve_finite_horizon(const Scenario& scenario, const std::vector<int>& nodes,
                                                        const std::vector<int>& actions);

}  // namespace lara
