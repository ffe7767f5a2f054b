// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "lara/belief/gain_dual.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"

using namespace lara;

namespace {

// A small grid: the tests check the program's properties, not its resolution.
GainDualParams small_grid() {
  GainDualParams g;
  g.output_nodes = 61;
  g.belief_nodes = 41;
  g.controls = 81;
  g.quadrature = 7;
  return g;
}

struct Costs {
  double mean = 0.0, se = 0.0;
  std::vector<double> each;
};

Costs simulate(const UnknownGainProblem& p, GainLaw law, std::shared_ptr<const GainDualSolution> solution, int n) {
  UnknownGainIntegrator env(p);
  UnknownGainTask task(p);
  GainAgentParams params;
  params.law = law;
  params.grid = small_grid();
  GainAgent agent(p, params, std::move(solution));
  Costs c;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    Rng rng(static_cast<std::uint64_t>(i) + 500);
    c.each.push_back(run_episode(env, task, agent, rng).cost());
    c.mean += c.each.back();
    sum2 += c.each.back() * c.each.back();
  }
  c.mean /= n;
  c.se = std::sqrt((sum2 / n - c.mean * c.mean) / n);
  return c;
}

}  // namespace

TEST_CASE("gain belief: the Kalman step is the exact posterior (quadrature on a fine grid)", "[unit]") {
  Rng rng(11);
  for (int sequence = 0; sequence < 20; ++sequence) {
    const double mean0 = rng.uniform(-2.0, 2.0), std0 = rng.uniform(0.2, 2.0), noise = rng.uniform(0.1, 2.0);
    const double b = mean0 + std0 * rng.normal();
    // The unnormalised log posterior over a grid of +- 12 prior deviations.
    const int n = 40001;
    std::vector<double> grid(n), logp(n);
    for (int k = 0; k < n; ++k) {
      grid[k] = mean0 + std0 * (-12.0 + 24.0 * k / (n - 1));
      const double z = (grid[k] - mean0) / std0;
      logp[k] = -0.5 * z * z;
    }
    GainBelief belief{mean0, std0};
    for (int t = 0; t < 8; ++t) {
      const double u = rng.uniform(-3.0, 3.0), dy = b * u + noise * rng.normal();
      belief = posterior_gain(belief, u, dy, noise);
      for (int k = 0; k < n; ++k) {
        const double r = (dy - grid[k] * u) / noise;
        logp[k] -= 0.5 * r * r;
      }
      double top = -INFINITY;
      for (const double l : logp) top = std::max(top, l);
      double z = 0.0, m1 = 0.0, m2 = 0.0;
      for (int k = 0; k < n; ++k) {
        const double w = std::exp(logp[k] - top);
        z += w, m1 += w * grid[k], m2 += w * grid[k] * grid[k];
      }
      const double mean = m1 / z, sd = std::sqrt(m2 / z - mean * mean);
      INFO("sequence " << sequence << " step " << t);
      CHECK(belief.mean == Approx(mean).margin(1e-6 * std0));
      CHECK(belief.std == Approx(sd).epsilon(1e-5));
    }
  }
}

TEST_CASE("gain belief: no push teaches nothing; bad input is named", "[unit]") {
  const GainBelief b = posterior_gain({0.3, 0.7}, 0.0, 5.0, 1.0);
  CHECK(b.mean == 0.3);
  CHECK(b.std == 0.7);
  CHECK_THROWS_WITH(posterior_gain({0.3, 0.7}, 1.0, 0.0, 0.0), Catch::Contains("noise must be positive"));
  CHECK_THROWS_WITH(posterior_gain({0.3, 0.0}, 1.0, 0.0, 1.0), Catch::Contains("positive finite std"));
  CHECK_THROWS_WITH(posterior_gain({0.3, 1.0}, NAN, 0.0, 1.0), Catch::Contains("u and dy must be finite"));
}

TEST_CASE("gain dual: one decision to go is the cautious law in closed form", "[unit]") {
  // V_1(eta, beta) = min_mu (eta + beta mu)^2 + 1 + mu^2 = eta^2 / (1 + beta^2) + 1, at
  // mu = -beta eta / (1 + beta^2). A candidate spacing h costs at most (1 + beta^2) (h / 2)^2.
  // The points are grid nodes (eta every 0.2, beta every 0.2): no interpolation error there.
  const GainDualParams g = small_grid();
  const auto solution = solve_gain_dual(3, g);
  const double h = 2.0 * g.control_max / (g.controls - 1);
  for (const double eta : {0.0, 0.8, 2.0, 5.0, 11.0}) {
    for (const double beta : {0.0, 0.4, 1.0, 2.0}) {
      INFO("eta " << eta << " beta " << beta);
      const double exact = eta * eta / (1.0 + beta * beta) + 1.0;
      CHECK(solution->value(eta, beta, 1) >= exact - 1e-9);
      CHECK(solution->value(eta, beta, 1) <= exact + (1.0 + beta * beta) * h * h / 4.0 + 1e-9);
      CHECK(solution->control(eta, beta, 1) ==
            Approx(gain_law_control(GainLaw::Cautious, g, nullptr, eta, beta, 1)).margin(h / 20.0 + 1e-12));
    }
  }
}

TEST_CASE("gain dual: the law is odd in eta and in beta, and the laws have their closed forms", "[unit]") {
  const GainDualParams g = small_grid();
  const auto solution = solve_gain_dual(10, g);
  for (const double eta : {0.5, 2.0, 4.0}) {
    for (const double beta : {0.3, 1.0, 3.0}) {
      const double mu = solution->control(eta, beta, 10);
      CHECK(solution->control(-eta, beta, 10) == -mu);
      CHECK(solution->control(eta, -beta, 10) == -mu);
      CHECK(solution->value(-eta, -beta, 10) == solution->value(eta, beta, 10));
    }
  }
  CHECK(gain_law_control(GainLaw::CertaintyEquivalence, g, nullptr, 2.0, 0.5, 1) == -4.0);
  CHECK(gain_law_control(GainLaw::CertaintyEquivalence, g, nullptr, 2.0, 0.1, 1) == -g.control_max);
  CHECK(gain_law_control(GainLaw::CertaintyEquivalence, g, nullptr, -2.0, 0.0, 1) == g.control_max);
  CHECK(gain_law_control(GainLaw::Cautious, g, nullptr, 2.0, 0.5, 1) == Approx(-0.8));
  CHECK_THROWS_WITH(gain_law_control(GainLaw::Dual, g, nullptr, 2.0, 0.5, 1), Catch::Contains("needs a solution"));
}

TEST_CASE("gain dual: with the gain's sign unknown, caution turns off and the dual law probes", "[unit]") {
  // bhat = 0: the cautious law's push -bhat y / (bhat^2 + P) is zero whatever y, so the belief
  // never moves and y drifts as a random walk (expected cost N (N + 1) / 2 sigma^2).
  UnknownGainProblem p;
  p.gain_mean = 0.0;
  p.time_limit = 10;
  const auto solution = solve_gain_dual(p.time_limit, small_grid());
  for (const GainLaw law : {GainLaw::Cautious, GainLaw::Dual}) {
    UnknownGainIntegrator env(p);
    UnknownGainTask task(p);
    GainAgentParams params;
    params.law = law;
    params.grid = small_grid();
    GainAgent agent(p, params, solution);
    Rng rng(7);
    run_episode(env, task, agent, rng);
    INFO(enum_name(law));
    if (law == GainLaw::Cautious) {
      CHECK(agent.belief().std == p.gain_std);
      CHECK(agent.belief().mean == 0.0);
    } else {
      CHECK(agent.belief().std < 0.5 * p.gain_std);
    }
  }
}

TEST_CASE("gain dual: simulated costs match the program's value and rank the laws", "[unit]") {
  UnknownGainProblem p;  // prior N(1, 1), sigma 1, y0 = 0
  p.time_limit = 10;
  const auto solution = solve_gain_dual(p.time_limit, small_grid());
  const int n = 3000;
  const Costs dual = simulate(p, GainLaw::Dual, solution, n);
  const Costs ce = simulate(p, GainLaw::CertaintyEquivalence, nullptr, n);
  const Costs cautious = simulate(p, GainLaw::Cautious, nullptr, n);
  const double predicted = solution->value(0.0, 1.0, p.time_limit);
  INFO("predicted " << predicted << " dual " << dual.mean << " +- " << dual.se << " ce " << ce.mean << " +- " << ce.se
                    << " cautious " << cautious.mean << " +- " << cautious.se);
  CHECK(std::abs(dual.mean - predicted) < 3.0 * dual.se + 0.02 * predicted);
  // Known-gain floor: sigma^2 per decision.
  CHECK(dual.mean > p.time_limit);
  // Paired over the same gains and noises.
  auto paired = [&](const Costs& other) {
    double d = 0.0, d2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = other.each[i] - dual.each[i];
      d += x, d2 += x * x;
    }
    d /= n;
    return std::make_pair(d, std::sqrt((d2 / n - d * d) / n));
  };
  const auto [vs_ce, se_ce] = paired(ce);
  const auto [vs_cautious, se_cautious] = paired(cautious);
  CHECK(vs_ce > 3.0 * se_ce);
  CHECK(vs_cautious > 3.0 * se_cautious);
}

TEST_CASE("gain dual: the registered agent runs every law, deterministically per seed", "[unit]") {
  Scenario s = make_problem("integrator-unknown-gain", Config::parse_string("time_limit = 8", "inline"));
  auto cost = [&](const char* params, std::uint64_t seed) {
    auto agent = make_agent("unknown-gain", s, Config::parse_string(params, "inline"), 1);
    Rng rng(seed);
    return run_episode(*s.environment, *s.task, *agent, rng).cost();
  };
  const char* dual = "law = \"dual\"\noutput_nodes = 41\nbelief_nodes = 21\ncontrols = 41";
  CHECK(cost(dual, 3) == cost(dual, 3));
  CHECK(cost("law = \"cautious\"", 3) != cost("law = \"certainty-equivalence\"", 3));
  CHECK_THROWS_WITH(make_agent("unknown-gain", s, Config::parse_string("law = \"bold\"", "inline"), 1),
                    Catch::Contains("law"));
  Scenario other = make_problem("double-integrator");
  CHECK_THROWS_WITH(make_agent("unknown-gain", other, Config{}, 1), Catch::Contains("unknown gain"));
}
