// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// A downstream program: checks that every built-in registry entry survived the static
// library's link (the registrations are kept by one generated function, not by static objects),
// then builds the double integrator and its LQR through the public headers, runs one trial and
// checks the cost against the Riccati value. Exit 0 on success.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <lara/lara.hpp>

namespace {

bool has_all(const std::vector<std::string>& names, const std::vector<std::string>& wanted, const char* what) {
  for (const auto& w : wanted) {
    if (std::find(names.begin(), names.end(), w) == names.end()) {
      std::printf("missing %s '%s'\n", what, w.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace

int main() {
  const bool listed = has_all(lara::problem_names(), {"double-integrator", "pendulum", "rover-navigation"}, "problem") &&
                      has_all(lara::agents().names(),
                              {"lookahead", "lqr", "motor-schemas", "sarsa", "value-iteration", "zero"}, "agent") &&
                      has_all(lara::approximators().names(), {"case-based", "cmac", "instance-based", "lookup-table"},
                              "approximator") &&
                      has_all(lara::perceptions().names(), {"observer"}, "perception function");
  lara::Scenario scenario = lara::make_problem("double-integrator");
  auto agent = lara::make_agent("lqr", scenario);
  lara::Rng rng(7);
  const lara::EpisodeResult result =
      lara::run_episode(*scenario.environment, *scenario.task, *agent, rng);
  const double optimum = *lara::reference_cost(scenario);
  std::printf("lara %s: cost %.6f, optimum %.6f, %d steps; %zu problems, %zu agents registered\n", lara::kVersion,
              result.cost(), optimum, result.steps, lara::problem_names().size(), lara::agents().names().size());
  return listed && std::abs(result.cost() - optimum) < 1e-9 && result.steps == 200 ? 0 : 1;
}
