// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include "lara/core/episode.hpp"
#include "lara/experiment/scenarios.hpp"

using namespace lara;
using Catch::Matchers::Contains;

TEST_CASE("scenarios: registered problems and agents build and run", "[unit]") {
  for (const auto& problem : problem_names()) {
    for (const auto& name : agent_names(problem)) {
      Scenario s = make_problem(problem);
      auto agent = make_agent(name, s);
      CHECK(agent->name() == name);
      Rng rng(0);
      const EpisodeResult r = run_episode(*s.environment, *s.task, *agent, rng);
      CHECK(r.steps > 0);
    }
  }
}

TEST_CASE("scenarios: problem options reach the simulator", "[unit]") {
  ProblemOptions options;
  options.integrator = IntegratorKind::Euler;
  options.substeps = 2;
  Scenario s = make_problem("double-integrator", options);
  const auto& env = dynamic_cast<const DoubleIntegrator&>(*s.environment);
  CHECK(env.params().integrator == IntegratorKind::Euler);
  CHECK(env.params().substeps == 2);
  options.substeps = -1;
  CHECK_THROWS_WITH(make_problem("double-integrator", options), Contains("substeps"));
}

TEST_CASE("scenarios: unknown names list the known ones", "[unit]") {
  CHECK_THROWS_WITH(make_problem("moon-lander"),
                    "unknown problem 'moon-lander'; known problems: double-integrator, pendulum");
  Scenario s = make_problem("double-integrator");
  CHECK_THROWS_WITH(make_agent("oracle", s), Contains("known agents: lookahead, lqr, sarsa, zero"));
}

TEST_CASE("scenarios: the pendulum swing-up has a value-iteration reference", "[unit]") {
  // Default grid 101 x 101, 21 torques: a greedy cost of 19.99 per trial (finer grids give
  // 20.09-20.27, see docs/results-chapter4.md); doing nothing costs 400 * pi^2 * 0.05 = 197.
  const auto ref = reference_cost(make_problem("pendulum"));
  REQUIRE(ref.has_value());
  CHECK(*ref == Approx(19.9869).epsilon(1e-4));
  ProblemOptions gym;
  gym.preset = "gymnasium-v1";
  CHECK_FALSE(reference_cost(make_problem("pendulum", gym)).has_value());
  CHECK_THROWS_WITH(pendulum_reference(gym), Contains("preset must be 'swingup'"));
  PendulumReferenceParams bad;
  bad.actions = 1;
  CHECK_THROWS_WITH(pendulum_reference({}, bad), Contains("pendulum_reference.actions must be at least 2, got 1"));
}
