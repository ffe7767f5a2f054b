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
