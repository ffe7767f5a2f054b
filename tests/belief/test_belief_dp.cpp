// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/belief/belief_dp.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/registry.hpp"

using namespace lara;
using Catch::Matchers::Contains;

TEST_CASE("belief DP: the Gauss-Hermite rule integrates polynomials of degree < 2n exactly", "[unit]") {
  for (int n : {1, 2, 5, 7, 12}) {
    const QuadratureRule rule = gauss_hermite(n);
    REQUIRE(rule.nodes.size() == n);
    for (int k = 0; k < 2 * n; ++k) {
      double e = 0.0;
      for (int j = 0; j < n; ++j) e += rule.weights(j) * std::pow(rule.nodes(j), k);
      // E[X^k] of the standard normal: 0 for odd k, (k - 1)!! for even k.
      // The scale of the terms is E[X^(k + k mod 2)].
      const int even = k + k % 2;
      double scale = 1.0;
      for (int i = even - 1; i > 0; i -= 2) scale *= i;
      const double exact = k % 2 ? 0.0 : scale;
      INFO("n " << n << " k " << k);
      CHECK(e == Approx(exact).margin(1e-11 * scale));
    }
  }
  CHECK_THROWS_WITH(gauss_hermite(0), Contains("[1, 64]"));
}

TEST_CASE("belief DP: a known mass gives the chapter-4 value iteration on the same grid", "[oracle]") {
  // With a one-node rule (the gust's mean, 0) and a certain belief (b = 1 or 0 stays put) the
  // backup is the deterministic one of learn/dynamic_programming.hpp. (With more nodes and a
  // vanishing noise a successor on the box's edge exits with probability 1/2, so the boundary
  // nodes differ, as they should.)
  UnknownMassProblem p;
  p.mass.velocity_noise = 1e-9;
  p.task.time_limit = 40;
  BeliefDpParams g;
  g.position_nodes = g.velocity_nodes = 21;
  g.belief_nodes = 3;
  g.actions = 9;
  g.quadrature = 1;
  const HypothesesValueIteration vi(p, g);
  for (const double b : {0.0, 1.0}) {
    const double m = b == 1.0 ? p.mass.light_mass : p.mass.heavy_mass;
    DoubleIntegrator env(p.dynamics(m));
    const DoubleIntegratorTask task(p.dynamics(m), p.task);
    KnownModel model(env, task);
    const TransitionTable table(model, RegularGrid(env.state_space(), 21), RegularGrid(env.action_space(), 9));
    FiniteHorizonParams fh;
    fh.horizon = p.task.time_limit;
    const DpSolution exact = finite_horizon_value_iteration(table, fh);
    double worst = 0.0;
    for (Eigen::Index node = 0; node < table.state_count(); ++node) {
      const Eigen::VectorXd x = table.states().node(node);
      worst = std::max(worst, std::abs(vi.value(Eigen::Vector3d(x(0), x(1), b)) - exact.values(0)(node)));
    }
    INFO("b = " << b);
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("belief DP: the greedy agent's simulated cost is the solved value", "[oracle]") {
  UnknownMassProblem p;
  p.mass.prior_light = 0.7;
  BeliefDpParams g;
  g.position_nodes = g.velocity_nodes = g.belief_nodes = 41;
  g.actions = 11;
  g.quadrature = 5;
  auto vi = solve_hypotheses(p, g);
  const double predicted = -vi->value(Eigen::Vector3d(0.5, 0.0, 0.7));
  // Trials with the mass drawn from the prior, as the value assumes.
  UnknownMassDoubleIntegrator env(p);
  UnknownMassTask task(p);
  BeliefGreedyAgent agent(vi, p);
  const int n = 2000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    Rng rng(static_cast<std::uint64_t>(i) + 1000);
    const double c = run_episode(env, task, agent, rng).cost();
    sum += c, sum2 += c * c;
  }
  const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
  INFO("predicted " << predicted << " simulated " << mean << " +- " << se);
  // The grid MDP's value and the continuous system's cost differ by the interpolation error,
  // which is pessimistic here: measured 1.481 against 1.421 +- 0.094 on this grid, 1.808
  // against 1.423 +- 0.079 on 25 x 25 x 25 and 1.379 against 1.465 +- 0.107 on 61 x 61 x 61
  // (21 forces, 7 nodes).
  CHECK(std::abs(mean - predicted) < 3 * se + 0.05 * predicted);
}

TEST_CASE("belief DP: agents sharing a solve start from their own prior", "[unit]") {
  // The solution is cached without the prior; each agent must still begin at its scenario's.
  for (const double prior : {0.01, 0.99, 0.01}) {
    Scenario s = make_problem("double-integrator-unknown-mass",
                              Config::parse_string("prior_light = " + std::to_string(prior) + "\ntime_limit = 5\n"));
    auto agent = make_agent("belief-value-iteration", s,
                            Config::parse_string("position_nodes = 5\nvelocity_nodes = 5\nbelief_nodes = 5\n"
                                                 "actions = 3\nquadrature = 2\n"));
    Eigen::VectorXd u(1);
    agent->start(Eigen::Vector2d(0.5, 0.0), u);
    CHECK(dynamic_cast<BeliefGreedyAgent&>(*agent).internal_state()(2) == Approx(prior));
  }
}

TEST_CASE("belief DP: one solve per problem whatever the prior, start and true mass", "[unit]") {
  UnknownMassProblem p;
  p.task.time_limit = 5;
  BeliefDpParams g;
  g.position_nodes = g.velocity_nodes = g.belief_nodes = 5;
  g.actions = 3;
  g.quadrature = 2;
  auto a = solve_hypotheses(p, g);
  p.mass.prior_light = 0.9;
  p.mass.true_mass = 2.0;
  p.task.start = Eigen::Vector2d(0.1, 0.2);
  CHECK(solve_hypotheses(p, g) == a);
  p.mass.velocity_noise = 0.2;
  CHECK(solve_hypotheses(p, g) != a);
  p.mass.prior = MassPrior::Gaussian;
  CHECK_THROWS_WITH(HypothesesValueIteration(p, g), Contains("prior = \"hypotheses\""));
  CHECK_THROWS_WITH(make_agent("belief-value-iteration", make_problem("double-integrator-unknown-mass",
                                                                      Config::parse_string("preset = \"unknown-parameter\"\n"))),
                    Contains("needs the unknown mass's prior = \"hypotheses\""));
  g.belief_nodes = 1;
  CHECK_THROWS_WITH(HypothesesValueIteration(UnknownMassProblem(), g), Contains("belief_nodes"));
  // 4.2e6 nodes over 60 decisions: 2 GB of values; 1001 forces x 2 x 64 nodes: 80 GB of tables.
  g.belief_nodes = g.position_nodes = g.velocity_nodes = 161;
  g.actions = 1001;
  g.quadrature = 64;
  CHECK_THROWS_WITH(HypothesesValueIteration(UnknownMassProblem(), g), Contains("GB; at most 8 GB"));
}
