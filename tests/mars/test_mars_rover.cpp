// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Mars-rover problem (layouts, detector curves, metrics) and its finite-state agents.
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/config.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"
#include "lara/mars/automata.hpp"
#include "lara/sim/mars_rover.hpp"
#include "lara/sim/world.hpp"

using namespace lara;
using Catch::Matchers::Contains;
using S = RoverStateIndex;

namespace {

Scenario mars(const std::string& toml = "") { return make_problem("mars-rover", Config::parse_string(toml, "inline")); }

struct Trial {
  EpisodeResult result;
  std::vector<double> metrics;
};

Trial run(const Scenario& s, Agent& agent, std::uint64_t seed, int trial) {
  Rng rng(seed, static_cast<std::uint64_t>(trial));
  TrajectoryRecorder rec;
  EpisodeOptions o;
  o.recorder = &rec;
  Trial t;
  t.result = run_episode(*s.environment, *s.task, agent, rng, o);
  t.metrics = s.trial_metrics(rec, t.result);
  return t;
}

}  // namespace

TEST_CASE("mars rover: the built-in scenarios and priors", "[unit]") {
  for (MarsScenario sc : {MarsScenario::Collinear, MarsScenario::Triangle, MarsScenario::Cluttered}) {
    const WorldLayout equal = mars_rover_world(sc, MarsPrior::Equal);
    const WorldLayout skewed = mars_rover_world(sc, MarsPrior::LowerLeft90);
    REQUIRE(equal.sites.size() == (sc == MarsScenario::Cluttered ? 3U : 2U));
    CHECK(equal.sites[0].prior == equal.sites[1].prior);
    CHECK(skewed.sites[0].prior == 0.9);
    double total = 0.0;
    for (const TargetSite& s : skewed.sites) total += s.prior;
    CHECK(total == Approx(1.0));
    // Site 0 is the lower-left one.
    for (const TargetSite& s : equal.sites) CHECK(s.center.sum() >= equal.sites[0].center.sum());
    CHECK(equal.obstacles.size() == (sc == MarsScenario::Cluttered ? 14U : 0U));
  }
  // The triangle's lower-left site, the one the 90 % prior favours, is the farther from the base.
  const WorldLayout triangle = mars_rover_world(MarsScenario::Triangle, MarsPrior::Equal);
  CHECK((triangle.sites[0].center - triangle.base.center).norm() >
        (triangle.sites[1].center - triangle.base.center).norm() + 5.0);
}

TEST_CASE("mars rover: the world files in experiments/mars-rover/worlds are the built-in layouts", "[unit]") {
  const std::string folder = std::string(LARA_TEST_DATA_DIR) + "/../../experiments/mars-rover/worlds/";
  for (MarsScenario sc : {MarsScenario::Collinear, MarsScenario::Triangle, MarsScenario::Cluttered}) {
    for (MarsPrior prior : {MarsPrior::Equal, MarsPrior::LowerLeft90}) {
      const std::string path = folder + enum_name(sc) + "-" + enum_name(prior) + ".json";
      INFO(path);
      CHECK(read_world_file(path) == mars_rover_world(sc, prior));
    }
  }
}

TEST_CASE("mars rover: the RockSample detector reports with its accuracy", "[unit]") {
  // Rock on site 0; the rover at rest 1 m from site 0 and 1.5 m from site 1, within the horizon
  // of both. Accuracy a(d) = (1 + 2^-d) / 2: site 0 reports with a(1) = 0.75, site 1 falsely
  // with 1 - a(1.5) = 0.3232.
  WorldLayout w;
  w.sites = {TargetSite{{10, 10}, 0.5, 1.0}, TargetSite{{11, 11.5}, 0.5, 1.0}};
  w.start = {11, 10};
  RoverWorldParams p;
  p.detector.curve = DetectionCurve::RockSample;
  p.detector.horizon = 4.0;
  RoverWorld world(w, p);
  Eigen::VectorXd x = world.start_state(0.0, 0), z(world.observation_layout().size);
  Rng rng(3);
  world.reset(x, rng);
  const int n = 20000;
  double hits0 = 0, hits1 = 0;
  for (int i = 0; i < n; ++i) {
    world.observe(z);
    hits0 += z(world.observation_layout().detections);
    hits1 += z(world.observation_layout().detections + 1);
  }
  const double a1 = 0.75, f15 = 0.5 * (1 - std::exp2(-1.5));
  // Within 4.5 binomial standard deviations.
  CHECK(std::abs(hits0 / n - a1) < 4.5 * std::sqrt(a1 * (1 - a1) / n));
  CHECK(std::abs(hits1 / n - f15) < 4.5 * std::sqrt(f15 * (1 - f15) / n));
}

TEST_CASE("mars rover: the problem's metrics follow the instance's energy costs", "[unit]") {
  const Scenario s = mars("energy_weight = 2.0\ntime_penalty = 0.5\nrock_site = 0\n");
  const MarsRoverMission& m = *s.find<MarsRoverMission>();
  CHECK(m.energy_per_metre == 2.0);
  CHECK(m.energy_per_second == 0.5);
  CHECK(m.priors == std::vector<double>{0.5, 0.5});
  auto agent = make_agent("automaton", s, Config(), 1);
  const Trial t = run(s, *agent, 7, 1);
  REQUIRE(t.metrics.size() == 6);
  CHECK(t.metrics[5] == 0.0);  // rock_site
  CHECK(t.metrics[0] == 1.0);  // delivered
  CHECK(t.metrics[1] == Approx(2.0 * t.metrics[4] + 0.5 * t.metrics[3]));
  CHECK(t.metrics[3] == Approx(0.1 * t.result.steps));
  // The reward is minus the energy plus the delivery bonus (no collisions in the triangle).
  CHECK(t.metrics[2] == 0.0);
  CHECK(t.result.total_reward == Approx(100.0 - t.metrics[1]).epsilon(1e-9));
}

TEST_CASE("mars rover: the plans visit the nearest site, or the nearest likely one, first", "[unit]") {
  MarsRoverMission m;
  m.sites = {Eigen::Vector2d(0, 10), Eigen::Vector2d(0, 2), Eigen::Vector2d(0, 5)};
  m.priors = {0.5, 0.1, 0.4};
  // Nearest: 2 m, then 3 m on, then 5 m on, whatever the priors.
  CHECK(site_plan(m, Eigen::Vector2d(0, 0), SitePlan::Nearest) == std::vector<int>{1, 2, 0});
  // Likely-nearest from the origin: scores 0.05, 0.05, 0.08 -> site 2; from (0, 5): site 0
  // (0.5 / 5 = 0.1) before site 1 (0.1 / 3).
  CHECK(site_plan(m, Eigen::Vector2d(0, 0), SitePlan::LikelyNearest) == std::vector<int>{2, 0, 1});
  m.priors = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  CHECK(site_plan(m, Eigen::Vector2d(0, 0), SitePlan::LikelyNearest) == std::vector<int>{1, 2, 0});
}

TEST_CASE("mars rover: both automata deliver the rock in every scenario, deterministically", "[integration]") {
  for (const char* scenario : {"collinear", "triangle", "cluttered"}) {
    const Scenario s = mars(std::string("scenario = \"") + scenario + "\"\n");
    for (const char* name : {"automaton", "passive-automaton"}) {
      INFO(scenario << " " << name);
      auto a = make_agent(name, s, Config(), 5);
      auto b = make_agent(name, s, Config(), 5);
      for (int trial = 1; trial <= 4; ++trial) {
        const Trial ta = run(s, *a, 11, trial), tb = run(s, *b, 11, trial);
        CHECK(ta.result.outcome == Outcome::Terminated);
        CHECK(ta.result.total_reward == tb.result.total_reward);
        CHECK(ta.metrics == tb.metrics);
      }
    }
  }
}

TEST_CASE("mars rover: in the triangle the passive automaton spends less energy than the automaton", "[integration]") {
  // Equal priors, 40 trials at seed 1 (the same rock sites for both: the initial-state stream
  // draws them). Measured: 30.37 against 29.30 over 200 trials at seeds 100-109; the assertion asks
  // for half of that difference.
  const Scenario s = mars();
  auto fixed = make_agent("automaton", s, Config(), 1);
  auto passive = make_agent("passive-automaton", s, Config(), 1);
  double fixed_energy = 0.0, passive_energy = 0.0;
  for (int trial = 1; trial <= 40; ++trial) {
    const Trial f = run(s, *fixed, 1, trial), p = run(s, *passive, 1, trial);
    REQUIRE(f.metrics[0] == 1.0);
    REQUIRE(p.metrics[0] == 1.0);
    CHECK(p.metrics[1] <= f.metrics[1] + 0.5);  // never much worse, trial by trial
    fixed_energy += f.metrics[1];
    passive_energy += p.metrics[1];
  }
  CHECK(passive_energy / 40 < fixed_energy / 40 - 0.5);
}

TEST_CASE("mars rover: agents and parameters are checked", "[unit]") {
  CHECK_THROWS_WITH(make_agent("automaton", make_problem("double-integrator")), Contains("needs the Mars-rover mission"));
  CHECK_THROWS_WITH(make_agent("passive-automaton", mars(), Config::parse_string("skip_below = 0.5\nconfirm_above = 0.4\n", "inline")),
                    Contains("skip_below (0.5) must be below confirm_above (0.4)"));
  CHECK_THROWS_WITH(mars("scenario = \"square\"\n"), Contains("square"));
  CHECK_THROWS_WITH(mars("rock_site = 2\n"), Contains("rock_site 2"));
}
