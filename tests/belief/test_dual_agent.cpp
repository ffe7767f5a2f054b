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

TEST_CASE("dual: prior_light is the belief's start, not the environment's prior", "[unit]") {
  // With the mass fixed the environment ignores its prior, so an agent told P(light) = 0.9 on a
  // problem whose prior is 0.8 plans exactly as the agent of a problem whose prior is 0.9.
  Scenario s08 = problem("prior_light = 0.8\ntrue_mass = 0.5\n");
  Scenario s09 = problem("prior_light = 0.9\ntrue_mass = 0.5\n");
  const Config told = Config::parse_string("prior_light = 0.9\n", "inline");
  auto a = make_agent("dual", s08, told, 1);
  auto b = make_agent("dual", s09, Config(), 1);
  auto plain = make_agent("dual", s08, Config(), 1);
  const std::vector<double> ca = costs(s08, *a, 6, 3), cb = costs(s09, *b, 6, 3), cp = costs(s08, *plain, 6, 3);
  CHECK(ca == cb);
  CHECK(ca != cp);
  // The light car costs less when the agent weighs it more (the trade-off it is for); measured
  // at this seed over 6 trials: 0.97 against 1.05.
  INFO("told 0.9: " << mean(ca, 0, 6) << ", the prior's 0.8: " << mean(cp, 0, 6));
  CHECK(mean(ca, 0, 6) < mean(cp, 0, 6));
  // Saved agents remember it: another value is refused, naming the field.
  const std::string bytes = dynamic_cast<DualAgent&>(*a).to_bytes();
  auto same = make_agent("dual", s08, told, 1);
  CHECK_NOTHROW(dynamic_cast<DualAgent&>(*same).from_bytes(bytes));
  CHECK(dynamic_cast<DualAgent&>(*same).to_bytes() == bytes);
  auto other = make_agent("dual", s08, Config::parse_string("prior_light = 0.85\n", "inline"), 1);
  CHECK_THROWS_WITH(dynamic_cast<DualAgent&>(*other).from_bytes(bytes), Contains("dual.prior_light"));
  CHECK_THROWS_WITH(dynamic_cast<DualAgent&>(*plain).from_bytes(bytes), Contains("planning field count"));
  // Out of range, or under a Gaussian prior, it is refused by name.
  CHECK_THROWS_WITH(make_agent("dual", s08, Config::parse_string("prior_light = 1\n", "inline"), 1),
                    Contains("prior_light"));
  CHECK_THROWS_WITH(make_agent("dual", problem("preset = \"unknown-parameter\"\n"), told, 1),
                    Contains("prior_light = 0.9 needs the two-hypothesis prior"));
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

TEST_CASE("dual: an agent saved between trials continues bit for bit after loading", "[unit]") {
  for (const char* preset : {"multiple-hypotheses", "unknown-parameter"}) {
    INFO(preset);
    Scenario s = problem(std::string("preset = \"") + preset + "\"\n");
    auto a = make_agent("dual", s, Config(), 1);
    costs(s, *a, 5, 3);
    auto& saved = dynamic_cast<DualAgent&>(*a);
    const std::string bytes = saved.to_bytes();
    auto b = make_agent("dual", s, Config(), 2);  // another seed: V's state comes from the bytes
    auto& loaded = dynamic_cast<DualAgent&>(*b);
    loaded.from_bytes(bytes);
    CHECK(loaded.to_bytes() == bytes);
    CHECK(costs(s, *a, 5, 4) == costs(s, *b, 5, 4));
    CHECK(saved.to_bytes() == loaded.to_bytes());

    SECTION("every truncation and damaged checksums are refused, the agent unchanged") {
      const std::string before = loaded.to_bytes();
      for (std::size_t n = 0; n < bytes.size(); n += 97) {
        CHECK_THROWS_AS(loaded.from_bytes(bytes.substr(0, n)), std::runtime_error);
      }
      for (std::size_t i = 20; i < bytes.size(); i += 211) {
        std::string damaged = bytes;
        damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
        CHECK_THROWS_AS(loaded.from_bytes(damaged), std::runtime_error);
      }
      CHECK(loaded.to_bytes() == before);
    }
  }
}

TEST_CASE("dual: loading checks the planning fields but not the true mass", "[unit]") {
  Scenario drawn = problem("");
  auto a = make_agent("dual", drawn, Config(), 1);
  costs(drawn, *a, 2, 3);
  const std::string bytes = dynamic_cast<DualAgent&>(*a).to_bytes();
  // The environment's mass is not the agent's knowledge: a fixed true mass loads.
  Scenario fixed = problem("true_mass = 2\n");
  auto b = make_agent("dual", fixed, Config(), 1);
  CHECK_NOTHROW(dynamic_cast<DualAgent&>(*b).from_bytes(bytes));
  // Nor is `learn`, the flag's start: the saved flag (learning) replaces it.
  auto frozen = make_agent("dual", drawn, Config::parse_string("learn = false\n", "inline"), 1);
  auto& f = dynamic_cast<DualAgent&>(*frozen);
  REQUIRE_FALSE(f.learning());
  f.from_bytes(bytes);
  CHECK(f.learning());
  CHECK(f.to_bytes() == bytes);
  // Another noise level, another prior or other parameters are refused, naming the field.
  Scenario noisier = problem("velocity_noise = 0.2\n");
  auto c = make_agent("dual", noisier, Config(), 1);
  CHECK_THROWS_WITH(dynamic_cast<DualAgent&>(*c).from_bytes(bytes), Contains("problem.velocity_noise"));
  auto d = make_agent("dual", drawn, Config::parse_string("horizon = 3\n", "inline"), 1);
  CHECK_THROWS_WITH(dynamic_cast<DualAgent&>(*d).from_bytes(bytes), Contains("dual.horizon"));
  // Not during a trial.
  auto& agent = dynamic_cast<DualAgent&>(*a);
  Eigen::VectorXd z(2), u(1);
  z << 0.5, 0.0;
  agent.start(z, u);
  CHECK(agent.in_trial());
  CHECK_THROWS_WITH(agent.to_bytes(), Contains("between trials"));
  CHECK_THROWS_WITH(agent.from_bytes(bytes), Contains("between trials"));
  agent.end(0.0, z, Outcome::Truncated);
  CHECK_NOTHROW(agent.to_bytes());
}

TEST_CASE("dual: with learning off V stays as it is, bit for bit, and the actions are the learner's", "[unit]") {
  Scenario s = problem("");
  auto a = make_agent("dual", s, Config(), 1);
  auto b = make_agent("dual", s, Config(), 1);
  costs(s, *a, 5, 3);
  costs(s, *b, 5, 3);
  auto& frozen = dynamic_cast<DualAgent&>(*a);
  REQUIRE(frozen.set_learning(false));
  CHECK_FALSE(frozen.learning());
  const std::string before = frozen.to_bytes();
  // One greedy trial: V unchanged, so every decision of a second one is the same.
  const std::vector<double> first = costs(s, *a, 3, 4);
  CHECK(costs(s, *a, 3, 4) == first);
  auto& learner = dynamic_cast<DualAgent&>(*b);
  // The first decision of the learner sees the same V as the frozen agent's, so the same force.
  Eigen::VectorXd z(2), ua(1), ub(1);
  z << 0.5, 0.0;
  frozen.start(z, ua);
  learner.start(z, ub);
  CHECK(ua(0) == ub(0));
  frozen.end(0.0, z, Outcome::Truncated);
  learner.end(0.0, z, Outcome::Truncated);
  // V unchanged by the greedy trials and the decision above: the same bytes as before them.
  CHECK(frozen.to_bytes() == before);
  // The learning flag is saved and restored.
  frozen.set_learning(true);
  CHECK(frozen.to_bytes() != before);
  frozen.from_bytes(before);
  CHECK_FALSE(frozen.learning());
}

TEST_CASE("dual: learn = false never backs up, from the first trial on", "[unit]") {
  Scenario s = problem("");
  auto a = make_agent("dual", s, Config::parse_string("learn = false\n", "inline"), 1);
  auto& agent = dynamic_cast<DualAgent&>(*a);
  CHECK_FALSE(agent.learning());
  const std::string before = agent.to_bytes(), v_before = agent.value_function().to_bytes();
  const std::vector<double> first = costs(s, *a, 3, 4);
  CHECK(agent.to_bytes() == before);
  CHECK(costs(s, *a, 3, 4) == first);
  // The learner from the same start (the same V bytes) moves V with its first backups.
  auto b = make_agent("dual", s, Config(), 1);
  auto& learner = dynamic_cast<DualAgent&>(*b);
  CHECK(learner.value_function().to_bytes() == v_before);
  costs(s, *b, 3, 4);
  CHECK(learner.value_function().to_bytes() != v_before);
}
