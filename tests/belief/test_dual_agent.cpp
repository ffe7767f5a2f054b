// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/belief/dual_agent.hpp"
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

namespace {

// Rollouts of the real environment holding each of the agent's forces for `hold` decisions from
// (p0, 0), the mass drawn from the prior P(light) = 0.7: the mean reward and its standard error.
std::pair<double, double> rollouts(const Scenario& s, double force, double p0, int hold, int n) {
  const UnknownMassProblem& p = *s.find<UnknownMassProblem>();
  UnknownMassDoubleIntegrator env(p);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    Rng rng(7, static_cast<std::uint64_t>(i));
    const double m = rng.bernoulli(0.7) ? p.mass.light_mass : p.mass.heavy_mass;
    env.reset(Eigen::Vector3d(p0, 0.0, m), rng);
    double r = 0.0;
    for (int k = 0; k < hold; ++k) {
      const Eigen::VectorXd x = env.state();
      env.step(Eigen::VectorXd::Constant(1, force));
      r += s.task->reward(x, Eigen::VectorXd::Constant(1, force), env.state());
      if (s.task->is_terminal(env.state())) break;
    }
    sum += r, sum2 += r * r;
  }
  const double mean = sum / n;
  return {mean, std::sqrt((sum2 / n - mean * mean) / n)};
}

}  // namespace

TEST_CASE("dual: the first scores are the expected rewards of holding each force", "[oracle]") {
  // Before any backup V is 0 everywhere, so a score is the expected reward over the hold.
  SECTION("in a box too large to leave: the motion and the mixture") {
    // The agent's mean path given the summed gust ignores the path's spread within the hold.
    Scenario s = problem("prior_light = 0.7\nposition_bound = 5\nvelocity_bound = 5\nstart = [0.2, 0.0]\n");
    auto agent = make_agent("dual", s, Config::parse_string("horizon = 4\nforces = 5\n", "inline"), 1);
    auto& dual = dynamic_cast<DualAgent&>(*agent);
    Eigen::VectorXd u(1);
    dual.start(Eigen::Vector2d(0.2, 0.0), u);
    for (Eigen::Index a = 0; a < dual.forces().size(); ++a) {
      const auto [mc, se] = rollouts(s, dual.forces()(a), 0.2, 4, 20000);
      INFO("force " << dual.forces()(a) << " score " << dual.scores()(a) << " rollouts " << mc << " +- " << se);
      // Measured: within 8e-6 at every force (the spread of the path within the hold).
      CHECK(std::abs(dual.scores()(a) - mc) < 4 * se + 2e-5);
    }
  }
  SECTION("next to the box: the chance of leaving") {
    // From (0.5, 0) with up to 2 N the light car leaves in a good share of the holds. The
    // agent leaves out the running cost of the decisions before an exit (about 0.1 here).
    Scenario s = problem("prior_light = 0.7\n");
    auto agent = make_agent("dual", s, Config::parse_string("horizon = 4\nforces = 5\n", "inline"), 1);
    auto& dual = dynamic_cast<DualAgent&>(*agent);
    Eigen::VectorXd u(1);
    dual.start(Eigen::Vector2d(0.5, 0.0), u);
    for (Eigen::Index a = 0; a < dual.forces().size(); ++a) {
      const auto [mc, se] = rollouts(s, dual.forces()(a), 0.5, 4, 100000);
      INFO("force " << dual.forces()(a) << " score " << dual.scores()(a) << " rollouts " << mc << " +- " << se);
      // Measured: -6.307 against -6.415 +- 0.050 at -2 N, within 0.013 at the other forces.
      CHECK(std::abs(dual.scores()(a) - mc) < 4 * se + 0.15);
    }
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
    // Measured at this seed: 1.11 -> 0.62 (hypotheses) and 1.05 -> 0.64 (unknown parameter).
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

TEST_CASE("dual: the known-mass prior value is the belief's mix of the known-mass optima, above the Bayes value",
          "[oracle]") {
  Scenario s = problem("prior_light = 0.8\n");
  const UnknownMassProblem& p = *s.find<UnknownMassProblem>();
  // The two-node belief program and the full one on the same (p, v) grid, forces and rule.
  BeliefDpParams g;
  g.position_nodes = g.velocity_nodes = 25;
  g.actions = 11;
  g.quadrature = 5;
  BeliefDpParams known_grid = g;
  known_grid.belief_nodes = 2;
  g.belief_nodes = 25;
  const auto known = solve_hypotheses(p, known_grid);
  const auto bayes = solve_hypotheses(p, g);
  double worst = -INFINITY;
  for (const double pos : {-0.6, 0.0, 0.5}) {
    for (const double vel : {-0.4, 0.0, 0.3}) {
      for (const double b : {0.0, 0.25, 0.5, 0.8, 1.0}) {
        const double mix = b * known->value(Eigen::Vector3d(pos, vel, 1.0)) +
                           (1.0 - b) * known->value(Eigen::Vector3d(pos, vel, 0.0));
        const double v = bayes->value(Eigen::Vector3d(pos, vel, b));
        worst = std::max(worst, v - mix);
        // Being told the mass can only help: the mix bounds the Bayes value from above. At b = 0
        // and 1 both programs are the known-mass one.
        if (b == 0.0 || b == 1.0) CHECK(v == Approx(mix).epsilon(1e-9));
      }
    }
  }
  INFO("largest excess of the Bayes value over the mix (0 at b = 0 and 1): " << worst);
  CHECK(worst <= 1e-9);

  // A fresh agent's V is the mix (its approximator is 0 everywhere; alpha 1e-6 keeps the first
  // backup from moving it by more than 1e-5).
  auto agent = make_agent(
      "dual", s, Config::parse_string("prior_value = \"known-mass\"\nprior_nodes = 25\nalpha = 1e-6\n", "inline"), 1);
  Eigen::VectorXd u(1);
  const Eigen::Vector2d z(0.5, 0.0);
  agent->start(z, u);
  const KnownMassValues fresh(p, 25, 10);
  const double expected = 0.8 * fresh.at_theta(2.0, 0.5, 0.0, 1) + 0.2 * fresh.at_theta(0.5, 0.5, 0.0, 1);
  BeliefDpParams agent_grid;  // the agent's: default forces and rule
  agent_grid.position_nodes = agent_grid.velocity_nodes = 25;
  agent_grid.belief_nodes = 2;
  CHECK(fresh.at_theta(2.0, 0.5, 0.0, 1) == solve_hypotheses(p, agent_grid)->value(Eigen::Vector3d(0.5, 0.0, 1.0), 1));
  // After start() the agent has decided once (t = 1).
  CHECK(agent->state_value(z).value() == Approx(expected).margin(1e-5));
}

TEST_CASE("dual: under a Gaussian prior the known-mass prior value interpolates solved masses", "[oracle]") {
  Scenario s = problem("preset = \"unknown-parameter\"\n");
  const UnknownMassProblem& p = *s.find<UnknownMassProblem>();
  const KnownMassValues values(p, 25, 4);
  const std::vector<double>& thetas = values.thetas();
  REQUIRE(thetas.size() == 4);
  CHECK(thetas.front() == Approx(1.25 + 4 * 0.3));
  CHECK(thetas.back() == Approx(1.25 - 4 * 0.3));
  // The second pair of masses as a two-hypothesis program of its own.
  UnknownMassProblem pair = p;
  pair.mass.prior = MassPrior::Hypotheses;
  pair.mass.light_mass = 1.0 / thetas[2];
  pair.mass.heavy_mass = 1.0 / thetas[3];
  BeliefDpParams g;
  g.position_nodes = g.velocity_nodes = 25;
  g.belief_nodes = 2;
  const auto program = solve_hypotheses(pair, g);
  for (const int t : {0, 30}) {
    const double light = program->value(Eigen::Vector3d(0.3, -0.1, 1.0), t);
    const double heavy = program->value(Eigen::Vector3d(0.3, -0.1, 0.0), t);
    CHECK(values.at_theta(thetas[2], 0.3, -0.1, t) == light);
    CHECK(values.at_theta(thetas[3], 0.3, -0.1, t) == heavy);
    const double mid = 0.25 * thetas[2] + 0.75 * thetas[3];
    CHECK(values.at_theta(mid, 0.3, -0.1, t) == Approx(0.25 * light + 0.75 * heavy).epsilon(1e-12));
    // A nearly certain belief is the value at its mean; beyond the range, the end's value.
    Eigen::Vector4d certain(0.3, -0.1, mid, 1e-12);
    CHECK(values.expected(certain, t) == Approx(values.at_theta(mid, 0.3, -0.1, t)).epsilon(1e-9));
    CHECK(values.at_theta(0.0, 0.3, -0.1, t) == heavy);
  }
  CHECK_THROWS_WITH(KnownMassValues(p, 25, 3), Contains("prior_masses must be even"));
}

TEST_CASE("dual: with the known-mass prior it beats the plain agent from the first trials", "[learning]") {
  Scenario s = problem("prior_light = 0.8\n");
  const Config plain = Config::parse_string("horizon = 2\nalpha = 1.0\n[approximator]\nkind = \"case-based\"\ncases = 300\nsigma = 0.3\n", "inline");
  const Config known = Config::parse_string(
      "horizon = 2\nalpha = 1.0\nprior_value = \"known-mass\"\nprior_nodes = 25\n[approximator]\nkind = \"case-based\"\ncases = 300\nsigma = 0.3\n",
      "inline");
  auto a = make_agent("dual", s, plain, 1);
  auto b = make_agent("dual", s, known, 1);
  auto c = make_agent("dual", s, known, 1);
  const std::vector<double> ca = costs(s, *a, 30, 5), cb = costs(s, *b, 30, 5), cc = costs(s, *c, 30, 5);
  CHECK(cb == cc);
  INFO("plain " << mean(ca, 0, 30) << ", known-mass prior " << mean(cb, 0, 30));
  // Measured at this seed: 7.77 (plain) and 1.31 (known-mass prior) over trials 1-30.
  CHECK(mean(cb, 0, 30) < 0.6 * mean(ca, 0, 30));
}
