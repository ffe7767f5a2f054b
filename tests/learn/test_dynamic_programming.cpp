// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/QR>

#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/lqr.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

// A walk on [0, 4]: x' = clamp(x + u, 0, 4) with |u| <= 1, one decision per second.
class Chain final : public Environment {
 public:
  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return states_; }
  void reset(const ConstVectorRef& x, Rng&) override {
    states_.validate(x, "state");
    x_ = x;
  }
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override {
    actions_.validate(u, "action");
    x_(0) = std::clamp(x_(0) + std::clamp(u(0), -1.0, 1.0), 0.0, 4.0);
  }
  double decision_interval() const override { return 1.0; }

 private:
  BoxSpace states_ = BoxSpace::cube(1, 0.0, 4.0);
  BoxSpace actions_ = BoxSpace::cube(1, -1.0, 1.0);
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(1);
};

// Every decision costs 1; reaching x' >= 3.5 ends the trial with reward +10 instead.
class ChainGoal final : public Task {
 public:
  void initial_state(Rng&, VectorRef x0) const override { x0(0) = 0.0; }
  double reward(const ConstVectorRef&, const ConstVectorRef&,
                const ConstVectorRef& x_next) const override {
    return is_terminal(x_next) ? 10.0 : -1.0;
  }
  bool is_terminal(const ConstVectorRef& x_next) const override { return x_next(0) >= 3.5; }
  int time_limit() const override { return 20; }
};

// Nodes 0, 1, 2, 3, 4; candidate actions -1, 0, +1 (indices 0, 1, 2).
TransitionTable chain_table(KnownModel& model, double action_low = -1.0, double action_high = 1.0,
                            int actions = 3) {
  return TransitionTable(model, RegularGrid(BoxSpace::cube(1, 0.0, 4.0), 5),
                         RegularGrid(BoxSpace::cube(1, action_low, action_high), actions));
}

// The double integrator of SPEC section 6, twice: one instance is the model's scratch
// simulator, the other the environment the greedy agent acts in.
struct DoubleIntegratorDp {
  Scenario model_problem = make_problem("double-integrator");
  Scenario trial_problem = make_problem("double-integrator");
  KnownModel model{*model_problem.environment, *model_problem.task};

  TransitionTable table(int state_nodes, int action_nodes) {
    return TransitionTable(model, RegularGrid(model.state_space(), state_nodes),
                           RegularGrid(model.action_space(), action_nodes));
  }
  FiniteHorizonLqr lqr() const {
    return FiniteHorizonLqr(lqr_problem(*trial_problem.find<LinearQuadratic>()));
  }
};

}  // namespace

TEST_CASE("dp: value iteration on a 1-D chain gives the hand-computed values", "[unit]") {
  Chain env;
  ChainGoal task;
  KnownModel model(env, task);
  const TransitionTable table = chain_table(model);
  CHECK(table.state_count() == 5);
  CHECK(table.action_count() == 3);
  CHECK(table.reward(2, 2) == -1.0);
  CHECK_FALSE(table.terminal(2, 2));
  CHECK(table.reward(3, 2) == 10.0);
  CHECK(table.terminal(3, 2));
  CHECK(table.clamped_count() == 0);  // the chain clamps x itself

  SECTION("discounted, gamma = 0.9") {
    // V(4) = V(3) = 10 (one move reaches the goal); V(k) = -1 + 0.9 V(k + 1) below.
    const std::vector<double> expected{4.58, 6.2, 8.0, 10.0, 10.0};
    ValueIterationParams vp;
    vp.gamma = 0.9;
    vp.tolerance = 1e-12;
    const DpSolution vi = value_iteration(table, vp);
    PolicyIterationParams pp;
    pp.gamma = 0.9;
    const DpSolution pi = policy_iteration(table, pp);
    for (std::size_t k = 0; k < 5; ++k) {
      CHECK(vi.values()(static_cast<Eigen::Index>(k)) == Approx(expected[k]).margin(1e-12));
      CHECK(pi.values()(static_cast<Eigen::Index>(k)) == Approx(expected[k]).margin(1e-12));
    }
    // Move right everywhere; at node 4 "stay" (index 1) and "right" tie at 10, lowest wins.
    CHECK(vi.policy() == std::vector<int>{2, 2, 2, 2, 1});
    CHECK(pi.policy() == vi.policy());
    // The values are exact after 4 sweeps; the 5th changes nothing.
    CHECK(vi.convergence().iterations == 5);
    CHECK(vi.convergence().residual == 0.0);
    CHECK(vi.convergence().converged);
    CHECK(pi.convergence().converged);
    CHECK(vi.horizon() == 0);
    CHECK_FALSE(vi.finite_horizon());
    // Between nodes the value is interpolated: 0.7 V(1) + 0.3 V(2).
    CHECK(vi.value(Eigen::VectorXd::Constant(1, 1.3)) == Approx(0.7 * 6.2 + 0.3 * 8.0));
  }

  SECTION("finite horizon, N = 2") {
    FiniteHorizonParams fp;
    fp.horizon = 2;
    const DpSolution sol = finite_horizon_value_iteration(table, fp);
    REQUIRE(sol.horizon() == 2);
    CHECK(sol.values(2) == Eigen::VectorXd::Zero(5));
    // One decision left: only nodes 3 and 4 reach the goal.
    CHECK(sol.values(1) == (Eigen::VectorXd(5) << -1, -1, -1, 10, 10).finished());
    // Two left: node 2 steps to 3 (-1) then to the goal (+10).
    CHECK(sol.values(0) == (Eigen::VectorXd(5) << -2, -2, 9, 10, 10).finished());
    CHECK(sol.policy(0)[2] == 2);
    CHECK(sol.policy(1)[3] == 2);
    CHECK(sol.policy(1)[4] == 1);
    CHECK(sol.value(Eigen::VectorXd::Constant(1, 2.5), 0) == Approx(9.5));
    CHECK(sol.policy_action(2, 0) == Eigen::VectorXd::Constant(1, 1.0));
  }
}

TEST_CASE("dp: a successor between nodes is a lottery over the two nodes", "[unit]") {
  // Actions {0, +0.5}: from node k < 3 the move lands halfway to k + 1, so
  // V(k) = -1 + 0.9 (V(k) + V(k + 1)) / 2, i.e. V(k) = (-1 + 0.45 V(k + 1)) / 0.55; V(3) = V(4) = 10.
  Chain env;
  ChainGoal task;
  KnownModel model(env, task);
  const TransitionTable table = chain_table(model, 0.0, 0.5, 2);
  std::vector<double> expected(5, 10.0);
  for (int k = 2; k >= 0; --k) {
    expected[static_cast<std::size_t>(k)] = (-1.0 + 0.45 * expected[static_cast<std::size_t>(k) + 1]) / 0.55;
  }
  CHECK(expected[2] == Approx(3.5 / 0.55));
  ValueIterationParams vp;
  vp.gamma = 0.9;
  vp.tolerance = 1e-13;
  const DpSolution vi = value_iteration(table, vp);
  PolicyIterationParams pp;
  pp.gamma = 0.9;
  pp.evaluation_tolerance = 1e-13;
  const DpSolution pi = policy_iteration(table, pp);
  for (Eigen::Index k = 0; k < 5; ++k) {
    CHECK(vi.values()(k) == Approx(expected[static_cast<std::size_t>(k)]).margin(1e-10));
    CHECK(pi.values()(k) == Approx(expected[static_cast<std::size_t>(k)]).margin(1e-10));
  }
  CHECK(vi.policy() == std::vector<int>{1, 1, 1, 1, 0});
  CHECK(pi.policy() == vi.policy());
}

TEST_CASE("dp: the greedy agent walks the chain with continuous actions", "[unit]") {
  Chain env, simulator;
  ChainGoal task;
  KnownModel model(simulator, task);
  ValueIterationParams vp;
  vp.gamma = 0.9;
  const DpSolution sol = value_iteration(chain_table(model), vp);
  ValueGreedyAgent agent(model, sol);
  Eigen::VectorXd u(1);
  // Off the nodes: +1 reaches 1.3, worth 0.7 V(1) + 0.3 V(2); the golden-section search around
  // +1 finds nothing better, so the grid action is kept exactly.
  const double score = agent.greedy_action(Eigen::VectorXd::Constant(1, 0.3), 0, u);
  CHECK(u(0) == 1.0);
  CHECK(score == Approx(-1.0 + 0.9 * (0.7 * 6.2 + 0.3 * 8.0)).margin(1e-6));
  // From 0: three steps of -1, then the goal (+10).
  const EpisodeResult r = evaluate_greedy_policy(env, task, model, sol);
  CHECK(r.steps == 4);
  CHECK(r.outcome == Outcome::Terminated);
  CHECK(r.total_reward == Approx(7.0));
  CHECK_THROWS_WITH(evaluate_greedy_policy(simulator, task, model, sol),
                    Contains("env must not be the model's simulator"));
}

TEST_CASE("dp: finite-horizon value iteration reproduces the double integrator's LQR",
          "[unit]") {
  // State grid 201 x 201 over [-1, 1]^2 (spacing h = 0.01), 21 candidate forces in [-1, 1]
  // (spacing 0.1), N = 200 = the task's time limit; about 1 s in Release. One solve serves the
  // three checks below.
  DoubleIntegratorDp di;
  const TransitionTable table = di.table(201, 21);
  CHECK(table.clamped_count() == 0);  // leaving the box is terminal, so no successor is clamped
  FiniteHorizonParams fp;
  fp.horizon = di.trial_problem.task->time_limit();
  REQUIRE(fp.horizon == 200);
  const DpSolution sol = finite_horizon_value_iteration(table, fp);
  const double reference = *reference_cost(di.trial_problem);
  REQUIRE(reference == Approx(1.4394).margin(1e-4));

  // 1. The cost of running the greedy policy from (1, 0). Measured: 1.44067 against the LQR's
  // 1.43943 (+0.09%; +0.30% without the golden-section refinement). The LQR is the true
  // optimum, so no policy beats it; the requirement is 2%, and 0.5% guards the measured value.
  const EpisodeResult run = evaluate_greedy_policy(*di.trial_problem.environment,
                                                   *di.trial_problem.task, di.model, sol);
  CHECK(run.steps == 200);
  CHECK(run.outcome == Outcome::Truncated);
  CHECK(run.cost() >= reference - 1e-9);
  CHECK(run.cost() <= 1.02 * reference);
  CHECK(run.cost() <= 1.005 * reference);

  // 2. The value function itself at (1, 0): measured -1.44869 (+0.64%); interpolation and the
  // action grid cost it a little. Tolerance 1%.
  const double vi_cost = -sol.value(Eigen::Vector2d(1.0, 0.0), 0);
  CHECK(vi_cost == Approx(reference).epsilon(0.01));

  // 3. Near the origin the greedy action follows the LQR gain. On a 5 x 5 lattice of off-node
  // states in [-0.2, 0.2]^2 the greedy (refined) action at t = 0 is compared with -K_0 x.
  // Tolerance: 0.035 N (a third of the action spacing; measured largest gap 0.025) and a
  // least-squares gain within 6% of K_0 per entry (measured +3.9% and +1.9%). The gap is the
  // interpolation's O(h) numerical diffusion, which acts like an extra cost on |v| near the
  // origin: it shrinks with the state spacing h (largest gap 0.043 at h = 0.02, 0.025 at
  // h = 0.01), not with more candidate actions.
  const FiniteHorizonLqr lqr = di.lqr();
  ValueGreedyAgent agent(di.model, sol);
  Eigen::MatrixXd states(25, 2);
  Eigen::VectorXd forces(25), u(1);
  double largest_gap = 0.0;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Eigen::Vector2d x(-0.2 + 0.08 * (i + 0.37), -0.2 + 0.08 * (j + 0.61));
      agent.greedy_action(x, 0, u);
      const double u_lqr = lqr.action(x, 0)(0);
      largest_gap = std::max(largest_gap, std::abs(u(0) - u_lqr));
      states.row(5 * i + j) = x.transpose();
      forces(5 * i + j) = -u(0);
    }
  }
  CHECK(largest_gap <= 0.035);
  const Eigen::Vector2d fitted = states.colPivHouseholderQr().solve(forces);
  const Eigen::MatrixXd& K0 = lqr.gain(0);
  CHECK(fitted(0) == Approx(K0(0, 0)).epsilon(0.06));
  CHECK(fitted(1) == Approx(K0(0, 1)).epsilon(0.06));
}

TEST_CASE("dp: at the grid nodes the greedy agent repeats the grid policy", "[unit]") {
  DoubleIntegratorDp di;
  const TransitionTable table = di.table(31, 11);
  const DpSolution sol = finite_horizon_value_iteration(table, {});
  ValueGreedyParams grid_only;
  grid_only.refine_iterations = 0;
  ValueGreedyAgent agent(di.model, sol, grid_only);
  Eigen::VectorXd u(1);
  for (int t : {0, 100, 199}) {
    for (Eigen::Index s = 0; s < table.state_count(); s += 37) {
      const Eigen::VectorXd x = table.states().node(s);
      const double q = agent.greedy_action(x, t, u);
      CHECK(u == sol.policy_action(s, t));
      CHECK(q == Approx(sol.values(t)(s)).margin(1e-12));
    }
  }
  // The agent counts its own decisions from start().
  agent.start(Eigen::Vector2d(0.5, 0.0), u);
  agent.step(0.0, Eigen::Vector2d(0.5, 0.0), u);
  CHECK(agent.decisions() == 2);
}

TEST_CASE("dp: policy iteration and discounted value iteration agree", "[unit]") {
  // 51 x 51 states, 11 actions, gamma = 0.95 per decision. Measured: identical policies on all
  // 2601 nodes, values within 1.9e-7; PI needs 8 improvements (1345 evaluation sweeps), VI 231
  // sweeps.
  DoubleIntegratorDp di;
  const TransitionTable table = di.table(51, 11);
  ValueIterationParams vp;
  vp.gamma = 0.95;
  vp.tolerance = 1e-8;
  const DpSolution vi = value_iteration(table, vp);
  PolicyIterationParams pp;
  pp.gamma = 0.95;
  const DpSolution pi = policy_iteration(table, pp);
  CHECK(vi.convergence().converged);
  CHECK(vi.convergence().residual < vp.tolerance);
  CHECK(pi.convergence().converged);
  CHECK(pi.convergence().iterations < vi.convergence().iterations);
  CHECK(pi.convergence().residual < 1e-6);

  Eigen::Index same = 0;
  double largest_q_gap = 0.0;
  for (Eigen::Index s = 0; s < table.state_count(); ++s) {
    const int a = vi.policy()[static_cast<std::size_t>(s)];
    const int b = pi.policy()[static_cast<std::size_t>(s)];
    if (a == b) {
      ++same;
    } else {
      largest_q_gap = std::max(largest_q_gap, std::abs(table.backup(s, a, vi.values(), 0.95) -
                                                       table.backup(s, b, vi.values(), 0.95)));
    }
  }
  CHECK(same >= table.state_count() * 99 / 100);
  CHECK(largest_q_gap <= 1e-6);  // where they differ, the two actions are near-ties
  // Both within gamma tol / (1 - gamma) ~ 2e-7 of the optimum of the grid problem.
  CHECK((vi.values() - pi.values()).cwiseAbs().maxCoeff() <= 1e-6);
}

TEST_CASE("dp: bad parameters and mismatched grids are rejected naming the field", "[unit]") {
  Chain env;
  ChainGoal task;
  KnownModel model(env, task);
  const TransitionTable table = chain_table(model);

  ValueIterationParams vp;
  vp.gamma = 1.0;
  CHECK_THROWS_WITH(value_iteration(table, vp), Contains("value_iteration.gamma must be in [0, 1), got 1"));
  vp = {};
  vp.tolerance = 0.0;
  CHECK_THROWS_WITH(value_iteration(table, vp), Contains("value_iteration.tolerance must be > 0"));
  PolicyIterationParams pp;
  pp.gamma = -0.1;
  CHECK_THROWS_WITH(policy_iteration(table, pp), Contains("policy_iteration.gamma must be in [0, 1)"));
  pp = {};
  pp.improvement_threshold = -1.0;
  CHECK_THROWS_WITH(policy_iteration(table, pp),
                    Contains("policy_iteration.improvement_threshold must be >= 0"));
  FiniteHorizonParams fp;
  fp.horizon = 0;
  CHECK_THROWS_WITH(finite_horizon_value_iteration(table, fp),
                    Contains("finite_horizon.horizon must be in [1, 100000000], got 0"));
  fp = {};
  fp.gamma = 1.5;
  CHECK_THROWS_WITH(finite_horizon_value_iteration(table, fp), Contains("finite_horizon.gamma"));

  CHECK_THROWS_WITH(TransitionTable(model, RegularGrid(BoxSpace::cube(2, 0.0, 4.0), 3),
                                    RegularGrid(BoxSpace::cube(1, -1.0, 1.0), 3)),
                    Contains("transition_table.states must have 1 dimensions"));
  CHECK_THROWS_WITH(TransitionTable(model, RegularGrid(BoxSpace::cube(1, 0.0, 4.0), 3),
                                    RegularGrid(BoxSpace::cube(2, -1.0, 1.0), 3)),
                    Contains("transition_table.actions must have 1 dimensions"));

  fp = {};
  fp.horizon = 2;
  const DpSolution sol = finite_horizon_value_iteration(table, fp);
  CHECK_THROWS_WITH(sol.values(3), Contains("dp stage 3 of the values is outside [0, 2]"));
  CHECK_THROWS_WITH(sol.policy(2), Contains("dp stage 2 of the policy is outside [0, 1]"));
  ValueGreedyParams gp;
  gp.refine_radius = 0.0;
  CHECK_THROWS_WITH(ValueGreedyAgent(model, sol, gp), Contains("value_greedy.refine_radius must be > 0"));
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd x_next(1);
  CHECK_THROWS_WITH(model.transition(Eigen::VectorXd::Constant(1, std::nan("")), u, x_next),
                    Contains("state[0] must be finite"));
  CHECK_THROWS_WITH(model.transition(Eigen::VectorXd::Zero(1), Eigen::Vector2d(0, 0), x_next),
                    Contains("action must have 1 entries, got 2"));
}
