// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/sim/double_integrator.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

FiniteHorizonLqr double_integrator_lqr(const DoubleIntegrator& env, const DoubleIntegratorTask& task) {
  return FiniteHorizonLqr(lqr_problem(linear_quadratic(env, task)));
}

LqrProblem scalar_problem(int horizon) {
  LqrProblem p;
  p.A = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.Q = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.R = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.horizon = horizon;
  return p;
}

}  // namespace

TEST_CASE("lqr: a scalar problem matches the hand-computed recursion", "[unit]") {
  // x' = x + u, cost x^2 + u^2, Qf = 0. P_2 = 0; K_1 = 0, P_1 = 1; K_0 = 1/2, P_0 = 1 + 1/2.
  FiniteHorizonLqr lqr(scalar_problem(2));
  CHECK(lqr.gain(1)(0, 0) == 0.0);
  CHECK(lqr.cost_to_go(1)(0, 0) == 1.0);
  CHECK(lqr.gain(0)(0, 0) == 0.5);
  CHECK(lqr.cost_to_go(0)(0, 0) == 1.5);
  CHECK(lqr.cost(Eigen::VectorXd::Constant(1, 2.0)) == 6.0);
}

TEST_CASE("lqr: the double integrator's optimal cost from (1, 0) is about 1.4394", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const auto& env = dynamic_cast<const DoubleIntegrator&>(*s.environment);
  const auto& task = dynamic_cast<const DoubleIntegratorTask&>(*s.task);
  const FiniteHorizonLqr lqr = double_integrator_lqr(env, task);
  const double optimum = lqr.cost(Eigen::Vector2d(1.0, 0.0));
  CHECK(optimum == Approx(1.4394).margin(5e-5));
  CHECK(*reference_cost(s) == optimum);
}

TEST_CASE("lqr: simulating the LQR policy costs exactly the Riccati value", "[unit]") {
  Scenario s = make_problem("double-integrator");
  auto agent = make_agent("lqr", s);
  Rng rng(0);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult r = run_episode(*s.environment, *s.task, *agent, rng, options);
  CHECK(r.steps == 200);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.cost() == Approx(*reference_cost(s)).epsilon(1e-12));
  // The force bound is never active, so the clamped simulation is the unconstrained optimum.
  const double max_force = rec.actions().cwiseAbs().maxCoeff();
  CHECK(max_force == Approx(0.97).margin(0.01));
  CHECK(max_force < 1.0);
  // The car ends near the origin.
  CHECK(std::abs(rec.state(200)(0)) < 0.05);
}

TEST_CASE("lqr: the LQR cost equals simulating the policy from other starts", "[unit]") {
  DoubleIntegrator env;
  for (const Eigen::Vector2d& start : {Eigen::Vector2d(-0.5, 0.2), Eigen::Vector2d(0.3, -0.4)}) {
    DoubleIntegratorTaskParams tp;
    tp.start = start;
    DoubleIntegratorTask task(env.params(), tp);
    LqrAgent agent(double_integrator_lqr(env, task));
    Rng rng(0);
    const EpisodeResult r = run_episode(env, task, agent, rng);
    CHECK(r.cost() == Approx(agent.lqr().cost(start)).epsilon(1e-12));
  }
}

TEST_CASE("lqr: malformed problems are rejected naming the matrix", "[unit]") {
  LqrProblem p = scalar_problem(3);
  p.B = Eigen::MatrixXd::Zero(2, 1);
  CHECK_THROWS_WITH(FiniteHorizonLqr(p), Contains("lqr.B must be 1 x 1, got 2 x 1"));
  p = scalar_problem(0);
  CHECK_THROWS_WITH(FiniteHorizonLqr(p), Contains("lqr.horizon must be at least 1, got 0"));
  p = scalar_problem(3);
  p.R(0, 0) = -5.0;
  CHECK_THROWS_WITH(FiniteHorizonLqr(p), Contains("not positive definite"));
  p = scalar_problem(3);
  p.Q(0, 0) = std::nan("");
  CHECK_THROWS_WITH(FiniteHorizonLqr(p), Contains("lqr.Q must be finite"));
  FiniteHorizonLqr ok(scalar_problem(3));
  CHECK_THROWS_WITH(ok.gain(3), Contains("outside [0, 3)"));
  CHECK_THROWS_WITH(ok.cost(Eigen::Vector2d(1, 1)), Contains("lqr state must have 1 entries, got 2"));
}
