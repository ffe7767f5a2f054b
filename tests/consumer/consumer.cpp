// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// A downstream program: builds the double integrator and its LQR through the public headers,
// runs one trial and checks the cost against the Riccati value. Exit 0 on success.
#include <cmath>
#include <cstdio>

#include <lara/lara.hpp>

int main() {
  lara::Scenario scenario = lara::make_problem("double-integrator");
  auto agent = lara::make_agent("lqr", scenario);
  lara::Rng rng(7);
  const lara::EpisodeResult result =
      lara::run_episode(*scenario.environment, *scenario.task, *agent, rng);
  const double optimum = *lara::reference_cost(scenario);
  std::printf("lara %s: cost %.6f, optimum %.6f, %d steps\n", lara::kVersion, result.cost(),
              optimum, result.steps);
  return std::abs(result.cost() - optimum) < 1e-9 && result.steps == 200 ? 0 : 1;
}
