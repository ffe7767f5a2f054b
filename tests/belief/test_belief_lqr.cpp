// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/belief/belief_lqr.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/learn/registry.hpp"

using namespace lara;

namespace {

// The LQR of the chapter-4 double integrator with mass m over the problem's horizon: the oracle.
FiniteHorizonLqr known_mass_lqr(const UnknownMassProblem& p, double m) {
  const DoubleIntegrator env(p.dynamics(m));
  const DoubleIntegratorTask task(p.dynamics(m), p.task);
  return FiniteHorizonLqr(lqr_problem(linear_quadratic(env, task)));
}

}  // namespace

TEST_CASE("belief LQR: with a known mass its gains are the LQR's at every decision", "[unit]") {
  UnknownMassProblem p;
  for (const double m : {0.5, 1.0, 2.0}) {
    BeliefLqrParams params;
    params.assumed_mass = m;
    BeliefLqrAgent agent(p, BeliefControl::Cautious, params, 1);
    const FiniteHorizonLqr lqr = known_mass_lqr(p, m);
    Eigen::VectorXd u(1);
    Eigen::Vector2d z(0.5, 0.0);
    agent.start(z, u);
    for (int t = 0; t < p.task.time_limit; ++t) {
      INFO("mass " << m << " decision " << t);
      CHECK(agent.gain()(0) == Approx(lqr.gain(t)(0, 0)).epsilon(1e-10));
      CHECK(agent.gain()(1) == Approx(lqr.gain(t)(0, 1)).epsilon(1e-10));
      z = Eigen::Vector2d(0.5 - 0.005 * t, -0.1);
      agent.step(0.0, z, u);
    }
  }
}

TEST_CASE("belief LQR: certainty equivalence acts on the mean, caution shrinks the gain", "[unit]") {
  UnknownMassProblem p;
  p.mass.prior_light = 0.3;
  BeliefLqrAgent ce(p, BeliefControl::CertaintyEquivalence, {}, 1);
  BeliefLqrAgent cautious(p, BeliefControl::Cautious, {}, 1);
  Eigen::VectorXd u(1), w(1);
  ce.start(Eigen::Vector2d(0.5, 0.0), u);
  cautious.start(Eigen::Vector2d(0.5, 0.0), w);
  const double theta = 0.3 * 2.0 + 0.7 * 0.5;
  const FiniteHorizonLqr lqr = known_mass_lqr(p, 1.0 / theta);
  CHECK(ce.gain()(0) == Approx(lqr.gain(0)(0, 0)).epsilon(1e-10));
  CHECK(ce.gain()(1) == Approx(lqr.gain(0)(0, 1)).epsilon(1e-10));
  CHECK(u(0) == Approx(-lqr.gain(0)(0, 0) * 0.5).epsilon(1e-10));
  // Variance 0.3 * 0.7 * 1.5^2 = 0.4725 against a squared mean of 0.9025: a gentler push, and a
  // higher expected cost.
  CHECK(cautious.gain()(0) < ce.gain()(0));
  CHECK(cautious.gain()(1) < ce.gain()(1));
  CHECK(cautious.gain()(0) > 0.0);
  CHECK(std::abs(w(0)) < std::abs(u(0)));
  CHECK(*cautious.state_value(Eigen::Vector2d(0.5, 0.0)) < *ce.state_value(Eigen::Vector2d(0.5, 0.0)));
}

TEST_CASE("belief LQR: learning moves the belief towards the true mass, a fixed policy keeps the prior", "[unit]") {
  for (const double mass : {0.5, 2.0}) {
    Scenario s = make_problem("double-integrator-unknown-mass",
                              Config::parse_string("true_mass = " + std::to_string(mass) + "\n", "inline"));
    for (const bool learn : {true, false}) {
      BeliefLqrParams params;
      params.learn = learn;
      BeliefLqrAgent agent(*s.find<UnknownMassProblem>(), BeliefControl::CertaintyEquivalence, params, 1);
      double right = 0.0;
      const int n = 20;
      for (int i = 0; i < n; ++i) {
        Rng rng(static_cast<std::uint64_t>(i));
        run_episode(*s.environment, *s.task, agent, rng);
        const double b = agent.internal_state()(2);
        right += mass == 0.5 ? b : 1.0 - b;
        if (!learn) CHECK(b == 0.5);
      }
      INFO("mass " << mass << " learn " << learn);
      // Measured 0.66 (light) and 0.77 (heavy): one trial's pushes teach, but slowly; that
      // is what makes this a dual-control problem.
      if (learn) CHECK(right / n > 0.6);
    }
  }
}

TEST_CASE("belief LQR: registered agents are deterministic per seed, dither follows the seed", "[unit]") {
  Scenario s = make_problem("double-integrator-unknown-mass");
  auto cost = [&](const char* name, const char* params, std::uint64_t seed) {
    auto agent = make_agent(name, s, Config::parse_string(params, "inline"), seed);
    Rng rng(3);
    return run_episode(*s.environment, *s.task, *agent, rng).cost();
  };
  CHECK(cost("certainty-equivalence", "", 1) == cost("certainty-equivalence", "", 2));
  CHECK(cost("cautious", "", 1) != cost("certainty-equivalence", "", 1));
  const double a = cost("certainty-equivalence", "exploration_noise = 0.3\n", 1);
  CHECK(a == cost("certainty-equivalence", "exploration_noise = 0.3\n", 1));
  CHECK(a != cost("certainty-equivalence", "exploration_noise = 0.3\n", 2));
  CHECK_THROWS_WITH(make_agent("cautious", make_problem("double-integrator")),
                    Catch::Matchers::Contains("needs a double integrator with an unknown mass"));
  // A noisy sensor would make the belief updates wrong: every belief agent refuses it.
  Scenario sensed = make_problem("double-integrator-unknown-mass",
                                 Config::parse_string("sensor = { keep = [0, 1], noise = [0.0, 0.05] }\n", "inline"));
  for (const char* name : {"certainty-equivalence", "cautious", "dual", "belief-value-iteration"}) {
    INFO(name);
    CHECK_THROWS_WITH(make_agent(name, sensed), Catch::Matchers::Contains("needs the exact sensation (p, v)"));
  }
}
