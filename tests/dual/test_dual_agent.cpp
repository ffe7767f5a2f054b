// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/dual/dual_agent.hpp"
#include "lara/learn/registry.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

Scenario problem(const std::string& text) {
  return make_problem("double-integrator-unknown-mass", Config::parse_string(text, "inline"));
}

std::vector<double> costs(Scenario& s, Agent& agent, int trials, std::uint64_t seed) {
  std::vector<double> out;
  for (int i = 0; i < trials; ++i) {
    Rng rng(seed, static_cast<std::uint64_t>(i));
    out.push_back(run_episode(*s.environment, *s.task, agent, rng).cost());
  }
  return out;
}

double mean(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double sum = 0.0;
  for (std::size_t i = from; i < to; ++i) sum += x[i];
  return sum / static_cast<double>(to - from);
}

}  // namespace

TEST_CASE("dual: the first scores are the expected rewards of holding each force", "[oracle]") {
  // Before any backup V is 0 everywhere, so a score is the expected reward over the hold: check
  // it against rollouts of the real environment with the mass drawn from the prior (the agent's
  // mean path given the summed gust ignores the path's spread within the hold: a small effect).
  // Far from the box's edges: near them the rule's few nodes misjudge the chance of leaving
  // (docs/results-chapter6.md, open problems).
  Scenario s = problem("prior_light = 0.7\nforce_bound = 0.5\nstart = [0.2, 0.0]\n");
  auto agent = make_agent("dual", s, Config::parse_string("horizon = 4\nforces = 5\n", "inline"), 1);
  auto& dual = dynamic_cast<DualAgent&>(*agent);
  Eigen::VectorXd u(1);
  dual.start(Eigen::Vector2d(0.2, 0.0), u);
  const UnknownMassProblem& p = *s.find<UnknownMassProblem>();
  UnknownMassDoubleIntegrator env(p);
  const int n = 20000;
  for (Eigen::Index a = 0; a < dual.forces().size(); ++a) {
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
      Rng rng(7, static_cast<std::uint64_t>(i));
      const double m = rng.bernoulli(0.7) ? p.mass.light_mass : p.mass.heavy_mass;
      env.reset(Eigen::Vector3d(0.2, 0.0, m), rng);
      double r = 0.0;
      for (int k = 0; k < 4; ++k) {
        const Eigen::VectorXd x = env.state();
        env.step(Eigen::VectorXd::Constant(1, dual.forces()(a)));
        r += s.task->reward(x, Eigen::VectorXd::Constant(1, dual.forces()(a)), env.state());
        if (s.task->is_terminal(env.state())) break;
      }
      sum += r, sum2 += r * r;
    }
    const double mc = sum / n, se = std::sqrt((sum2 / n - mc * mc) / n);
    INFO("force " << dual.forces()(a) << " score " << dual.scores()(a) << " rollouts " << mc << " +- " << se);
    // Measured: within 8.2e-6 at every force (the spread of the path within the hold).
    CHECK(std::abs(dual.scores()(a) - mc) < 4 * se + 2e-5);
  }
}

TEST_CASE("dual: deterministic per seed, and it learns on both presets", "[learning]") {
  for (const char* preset : {"multiple-hypotheses", "unknown-parameter"}) {
    Scenario s = problem(std::string("preset = \"") + preset + "\"\ntrue_mass = 0.5\n");
    auto a = make_agent("dual", s, Config(), 1);
    auto b = make_agent("dual", s, Config(), 1);
    const std::vector<double> ca = costs(s, *a, 40, 3), cb = costs(s, *b, 40, 3);
    CHECK(ca == cb);
    INFO(preset << ": trials 1-10 " << mean(ca, 0, 10) << ", trials 31-40 " << mean(ca, 30, 40));
    // Measured at this seed: 1.19 -> 0.67 (hypotheses) and 1.06 -> 0.66 (unknown parameter).
    CHECK(mean(ca, 30, 40) < 0.7 * mean(ca, 0, 10));
    auto& dual = dynamic_cast<DualAgent&>(*a);
    CHECK(dual.value_function().size() > 0);
  }
}

TEST_CASE("dual: refuses problems without an unknown mass, names a bad parameter", "[unit]") {
  CHECK_THROWS_WITH(make_agent("dual", make_problem("double-integrator")), Contains("needs a double integrator with an unknown mass"));
  CHECK_THROWS_WITH(make_agent("dual", problem(""), Config::parse_string("forces = 1\n", "inline")), Contains("forces"));
  const BoxSpace box = DualAgent::value_box(*problem("preset = \"unknown-parameter\"\n").find<UnknownMassProblem>());
  CHECK(box.dim() == 5);
  CHECK(box.name(4) == "t / N");
}
