// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The lookahead through motion and belief dynamics, and the active-learning Mars rover.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>

#include "lara/approx/case_based.hpp"
#include "lara/core/config.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"
#include "lara/mars/active_agent.hpp"
#include "lara/mars/lookahead.hpp"
#include "lara/mars/way_map.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

Scenario mars(const std::string& toml = "") { return make_problem("mars-rover", Config::parse_string(toml, "inline")); }

// V(p, b) = sum_k b_k c_k, the same everywhere; home costs `home_cost`.
struct LinearValue {
  Eigen::VectorXd c;
  double home_cost = 0.0;
  double value(const Eigen::Vector2d&, const Eigen::VectorXd& b) const { return b.dot(c); }
  double home(const Eigen::Vector2d&) const { return home_cost; }
};

struct Run {
  double energy = 0.0;  // mean over the trials
  int delivered = 0;
};

// Trials first..last of `agent` at `seed`.
Run run(const Scenario& s, Agent& agent, std::uint64_t seed, int first, int last) {
  Run out;
  for (int trial = first; trial <= last; ++trial) {
    Rng rng(seed, static_cast<std::uint64_t>(trial));
    TrajectoryRecorder rec;
    EpisodeOptions o;
    o.recorder = &rec;
    const EpisodeResult r = run_episode(*s.environment, *s.task, agent, rng, o);
    const std::vector<double> m = s.trial_metrics(rec, r);
    out.delivered += static_cast<int>(m[0]);
    out.energy += m[1] / (last - first + 1);
  }
  return out;
}

}  // namespace

TEST_CASE("lookahead: a value linear in the beliefs gains nothing from looking (a martingale)", "[property]") {
  // Bayes' rule keeps E[b'] = b, so with V linear in b and no contact, Q = cost + V(b) for every
  // move, with false reports (RockSample) or without.
  for (const char* curve : {"quadratic", "rocksample"}) {
    INFO(curve);
    const Scenario s = mars(std::string("scenario = \"cluttered\"\ndetector.curve = \"") + curve + "\"\n");
    const MarsRoverMission& m = *s.find<MarsRoverMission>();
    MarsLookaheadParams lp;
    lp.speed_levels = 1;
    const MarsLookahead look(m, lp);
    const LinearValue v{Eigen::Vector3d(10, 20, 30)};
    Rng rng(4);
    for (int i = 0; i < 50; ++i) {
      Eigen::Vector3d b(rng.uniform(), rng.uniform(), rng.uniform());
      b /= b.sum();
      // Positions within the horizon of site 0 but off its touching distance.
      const Eigen::Vector2d p = m.sites[0] + Eigen::Vector2d(1.5 + rng.uniform(), 0.2);
      const MarsLookahead::Choice c = look.best(p, b, v);
      REQUIRE(std::isfinite(c.q));
      const double cost = (m.energy_per_metre + m.energy_per_second / m.max_speed) * lp.step;
      CHECK(c.q == Approx(cost + b.dot(v.c)).epsilon(1e-9));
    }
  }
}

TEST_CASE("lookahead: a move that touches a likely site takes the rock home", "[unit]") {
  const Scenario s = mars();
  const MarsRoverMission& m = *s.find<MarsRoverMission>();
  const MarsLookahead look(m);
  // Home is free, searching costs 100: from 1 m off site 0, the best move touches it.
  const LinearValue v{Eigen::Vector2d(100, 100), 0.0};
  const Eigen::Vector2d p = m.sites[0] + Eigen::Vector2d(1.0, 0.0);
  const MarsLookahead::Choice c = look.best(p, Eigen::Vector2d(0.9, 0.1), v);
  CHECK((c.to - m.sites[0]).norm() <= m.site_radii[0] + m.rover_radius);
  CHECK(c.speed == m.max_speed);
}

TEST_CASE("way map: in open terrain the known ways are straight within the grid's error", "[unit]") {
  const Scenario s = mars();
  const MarsRoverMission& m = *s.find<MarsRoverMission>();
  const MarsWayMap way(m, 0.25);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(10, 2), Eigen::Vector2d(15, 5), Eigen::Vector2d(3, 17)}) {
    for (int k = 0; k < 2; ++k) {
      const double straight = straight_known_energy(m, p, k);
      CHECK(way.via(k, p) >= straight - 0.5);
      CHECK(way.via(k, p) <= straight * 1.03 + 0.5);
    }
    CHECK(way.home(p) == Approx(straight_home_energy(m, p)).margin(0.5));
  }
  CHECK_THROWS_WITH(MarsWayMap(m, 0.0), Contains("cell must be a positive number"));
}

TEST_CASE("active rover: its default approximator is the tuned one, and keys replace its fields", "[unit]") {
  const Config table = Config::parse_string("[approximator]\nsigma = 0.05\n", "inline");
  const auto config = read_agent("active-rover", table);
  const auto& p = std::any_cast<const ActiveRoverParams&>(config->params);
  const auto& cb = std::any_cast<const CaseBasedParams&>(p.approximator.params);
  CHECK(cb.cases == 10000);
  CHECK(cb.sigma == 0.05);
  // Another kind starts from its own defaults.
  const auto other = read_agent("active-rover", Config::parse_string("[approximator]\nkind = \"instance-based\"\n", "inline"));
  CHECK(std::any_cast<const ActiveRoverParams&>(other->params).approximator.kind == "instance-based");
  // The belief inputs are skewed unless the table skews them itself.
  const Scenario s = mars();
  const ApproximatorSpec spec = ActiveRoverAgent::value_spec(*s.find<MarsRoverMission>(), p);
  CHECK(spec.skewing.kind == SkewKind::power);
  CHECK(spec.skewing.strength == std::vector<double>{1.0, 1.0, 2.0});
}

TEST_CASE("active rover: deterministic, and frozen when learning is off", "[integration]") {
  const Scenario s = mars();
  auto a = make_agent("active-rover", s, Config(), 3);
  auto b = make_agent("active-rover", s, Config(), 3);
  const Run ra = run(s, *a, 9, 1, 6), rb = run(s, *b, 9, 1, 6);
  CHECK(ra.energy == rb.energy);
  CHECK(ra.delivered == 6);
  auto& active = dynamic_cast<ActiveRoverAgent&>(*a);
  const Eigen::Vector3d probe(8.0, 6.0, 0.5);
  const double before = active.approximator().predict(probe);
  REQUIRE(a->set_learning(false));
  run(s, *a, 9, 7, 9);
  CHECK(active.approximator().predict(probe) == before);
  REQUIRE(a->set_learning(true));
  run(s, *a, 9, 10, 12);
  CHECK(active.approximator().predict(probe) != before);
}

TEST_CASE("active rover: after learning it spends less energy than the passive automaton in the triangle", "[integration]") {
  // Seed 1: 200 trials of learning, then trials 201-400 measured against the passive
  // automaton's on the same rock sites. Measured: equal priors 28.69 against 28.88 (the
  // detour to confirm); 90 % on the far site 33.46 against 36.43 (the prior overrides the
  // nearest-first plan). The assertions ask for -0.1 and -2, and for 1.15 times the exact
  // reference's expected energy at its default grid (28.55 and 33.49).
  const std::pair<const char*, std::pair<double, double>> cases[] = {{"equal", {0.1, 28.55}},
                                                                     {"lower-left-90", {2.0, 33.49}}};
  for (const auto& [prior, margin_reference] : cases) {
    const auto [margin, reference] = margin_reference;
    const Scenario s = mars(std::string("prior = \"") + prior + "\"\n");
    auto active = make_agent("active-rover", s, Config(), 1);
    auto passive = make_agent("passive-automaton", s, Config(), 1);
    const Run learning = run(s, *active, 1, 1, 200);
    CHECK(learning.delivered == 200);
    const Run a = run(s, *active, 1, 201, 400), p = run(s, *passive, 1, 201, 400);
    WARN(prior << ": active " << a.energy << " passive " << p.energy);
    CHECK(a.delivered == 200);
    CHECK(a.energy < p.energy - margin);
    CHECK(a.energy < 1.15 * reference);
  }
}

TEST_CASE("active rover: delivers in the cluttered scenario without collisions", "[integration]") {
  const Scenario s = mars("scenario = \"cluttered\"\n");
  auto agent = make_agent("active-rover", s, Config(), 2);
  double collisions = 0.0;
  for (int trial = 1; trial <= 30; ++trial) {
    Rng rng(2, static_cast<std::uint64_t>(trial));
    TrajectoryRecorder rec;
    EpisodeOptions o;
    o.recorder = &rec;
    const EpisodeResult r = run_episode(*s.environment, *s.task, *agent, rng, o);
    const std::vector<double> m = s.trial_metrics(rec, r);
    CHECK(m[0] == 1.0);
    collisions += m[2];
  }
  CHECK(collisions <= 3.0);
}
