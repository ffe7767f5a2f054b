// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The umbrella header alone is enough to use every area (tests/core/umbrella.cmake checks that
// every public header is reachable from it).
#include "lara/lara.hpp"

#include <catch2/catch.hpp>

TEST_CASE("umbrella: lara.hpp alone builds and runs a problem with a learner", "[unit]") {
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = lara::make_agent("sarsa", s, lara::Config::parse_string("approximator = { kind = \"cmac\" }", ""), 1);
  lara::Rng rng(0);
  const lara::EpisodeResult r = lara::run_episode(*s.environment, *s.task, *agent, rng);
  CHECK(r.steps > 0);
  CHECK(lara::approximators().find("case-based") != nullptr);
  CHECK(lara::student_t_975(1) == Approx(12.706).epsilon(1e-4));
}
