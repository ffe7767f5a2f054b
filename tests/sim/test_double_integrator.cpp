// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <limits>

#include "lara/core/episode.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/sim/double_integrator.hpp"

using namespace lara;
using Catch::Matchers::Contains;

TEST_CASE("double integrator: defaults are the SPEC's", "[unit]") {
  DoubleIntegrator env;
  DoubleIntegratorTask task(env.params());
  CHECK(env.decision_interval() == 0.05);
  CHECK(env.params().substeps == 4);
  CHECK(env.params().integrator == IntegratorKind::RK4);
  CHECK(env.action_space().high()(0) == 1.0);
  CHECK(env.state_space().name(1) == "v");
  CHECK(task.time_limit() == 200);
  Eigen::VectorXd x0(2);
  Rng rng(0);
  task.initial_state(rng, x0);
  CHECK(x0 == Eigen::Vector2d(1.0, 0.0));
}

TEST_CASE("double integrator: doing nothing costs 10 over 200 decisions", "[unit]") {
  DoubleIntegrator env;
  DoubleIntegratorTask task(env.params());
  ReactiveAgent zero = ReactiveAgent::zero();
  Rng rng(0);
  const EpisodeResult r = run_episode(env, task, zero, rng);
  CHECK(r.steps == 200);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.cost() == Approx(10.0).epsilon(1e-12));
}

TEST_CASE("double integrator: leaving the box ends the trial with the exit reward", "[unit]") {
  DoubleIntegrator env;
  DoubleIntegratorTask task(env.params());
  ReactiveAgent push("push", [](const ConstVectorRef&, VectorRef u) { u(0) = 1.0; });
  Rng rng(0);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult r = run_episode(env, task, push, rng, options);
  CHECK(r.outcome == Outcome::Terminated);
  CHECK(r.steps == 1);  // from p = 1, any push forward leaves at once
  CHECK(rec.reward(0) == -50.0);
  CHECK(r.total_reward == -50.0);
  // Reward of an ordinary step: -(p^2 + u^2) * dt on the pre-step state.
  CHECK(task.reward(Eigen::Vector2d(0.5, 0.0), Eigen::VectorXd::Constant(1, -0.5),
                    Eigen::Vector2d(0.4, 0.0)) == Approx(-(0.25 + 0.25) * 0.05));
}

TEST_CASE("double integrator: bad parameters and inputs are rejected naming the field", "[unit]") {
  DoubleIntegratorParams p;
  p.mass = 0.0;
  CHECK_THROWS_WITH(DoubleIntegrator(p), Contains("double_integrator.mass must be > 0, got 0"));
  p = {};
  p.substeps = 0;
  CHECK_THROWS_WITH(DoubleIntegrator(p), Contains("double_integrator.substeps"));
  p = {};
  p.decision_interval = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(DoubleIntegrator(p), Contains("double_integrator.decision_interval"));
  DoubleIntegratorTaskParams t;
  t.start = Eigen::Vector2d(2.0, 0.0);
  CHECK_THROWS_WITH(DoubleIntegratorTask(DoubleIntegratorParams{}, t),
                    Contains("double_integrator_task.start [2, 0] is outside the box"));

  DoubleIntegrator env;
  Rng rng(0);
  CHECK_THROWS_WITH(env.reset(Eigen::Vector3d(0, 0, 0), rng), Contains("state must have 2 entries, got 3"));
  CHECK_THROWS_WITH(env.reset(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0), rng),
                    Contains("state[0] must be finite"));
  env.reset(Eigen::Vector2d(0, 0), rng);
  CHECK_THROWS_WITH(env.step(Eigen::Vector2d(0, 0)), Contains("action must have 1 entries, got 2"));
  CHECK_THROWS_WITH(env.step(Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity())),
                    Contains("action[0] must be finite"));
  // An action beyond the bound is clamped, not rejected.
  env.step(Eigen::VectorXd::Constant(1, 5.0));
  CHECK(env.state()(1) == Approx(0.05));
}

TEST_CASE("double integrator: a step that overflows raises, naming the states, and keeps the state", "[unit]") {
  DoubleIntegrator env;
  Rng rng(0);
  const Eigen::Vector2d huge(1.7e308, 1.7e308);
  env.reset(huge, rng);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  CHECK_THROWS_AS(env.step(u), std::domain_error);
  CHECK_THROWS_WITH(env.step(u), Catch::Matchers::StartsWith("DoubleIntegrator.step: the state (p, v) became "
                                                             "non-finite: [inf, 1.6999"));
  CHECK((env.state().array() == huge.array()).all());
}
