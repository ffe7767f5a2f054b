// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The exact reference of the two-site Mars rover: its known-site ways against straight lines,
// bounds on the value of not knowing, and its policy driven in the Box2D world against the
// energy it predicts.
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/config.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"
#include "lara/mars/exact_reference.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

Scenario mars(const std::string& toml = "") { return make_problem("mars-rover", Config::parse_string(toml, "inline")); }

// A coarse grid keeps the solves of these tests under a second.
MarsReferenceParams coarse() {
  MarsReferenceParams p;
  p.cell = 1.0;
  p.belief_points = 21;
  return p;
}

}  // namespace

TEST_CASE("reference: a known site costs the straight way there and home, within the grid's error", "[unit]") {
  const Scenario s = mars();
  const MarsRoverMission& m = *s.find<MarsRoverMission>();
  const MarsExactReference ref(m, m.base, coarse());
  const double per_metre = m.energy_per_metre + m.energy_per_second / m.max_speed;
  for (int k = 0; k < 2; ++k) {
    // Straight: from the base centre to touching site k (0.75 m short of its centre), then
    // back to touching the base (1.25 m short of its centre).
    const double d = (m.sites[static_cast<std::size_t>(k)] - m.base).norm();
    const double straight = per_metre * ((d - 0.75) + (d - 1.25));
    INFO("site " << k);
    CHECK(ref.known_energy(k, m.base) >= straight - per_metre * 2.0);  // grid nodes touch up to a cell early
    CHECK(ref.known_energy(k, m.base) <= straight * 1.03 + per_metre * 1.0);
  }
  CHECK(ref.known_energy(-1, m.base) == 0.0);
}

TEST_CASE("reference: not knowing costs more than knowing and less than visiting blindly", "[unit]") {
  const Scenario s = mars();
  const MarsRoverMission& m = *s.find<MarsRoverMission>();
  const MarsExactReference ref(m, m.base, coarse());
  const double c0 = ref.known_energy(0, m.base), c1 = ref.known_energy(1, m.base);
  const double v = ref.expected_energy();
  // Full information: the prior's mix of the known costs, a lower bound.
  CHECK(v > 0.5 * (c0 + c1) + 1.0);
  // Blind: to site 0, then (half the time) on to site 1 and home, with no detector at all.
  const double per_metre = m.energy_per_metre + m.energy_per_second / m.max_speed;
  const double blind = 0.5 * c0 + 0.5 * (per_metre * (m.sites[0] - m.base).norm() + ref.known_energy(1, m.sites[0]));
  CHECK(v < blind);
  CHECK(ref.sweeps() > 1);
  // Certain beliefs give the known costs.
  CHECK(ref.expected_energy(m.base, 1.0) == Approx(c0));
  CHECK(ref.expected_energy(m.base, 0.0) == Approx(c1));
  // The value rises from either certainty (concave in b).
  CHECK(ref.expected_energy(m.base, 0.5) > 0.5 * (c0 + c1));
}

TEST_CASE("reference: its policy in the Box2D world spends what it predicts", "[integration]") {
  // 60 trials of the mars-dp agent at seed 1 against the solved expectation, both priors.
  for (const char* prior : {"equal", "lower-left-90"}) {
    INFO(prior);
    const Scenario s = mars(std::string("prior = \"") + prior + "\"\n");
    const Config grid = Config::parse_string("cell = 1.0\nbelief_points = 21\n", "inline");
    auto agent = make_agent("mars-dp", s, grid, 1);
    const double predicted = shared_mars_reference(s, coarse())->expected_energy();
    double total = 0.0;
    const int n = 60;
    for (int trial = 1; trial <= n; ++trial) {
      Rng rng(1, static_cast<std::uint64_t>(trial));
      TrajectoryRecorder rec;
      EpisodeOptions o;
      o.recorder = &rec;
      const EpisodeResult r = run_episode(*s.environment, *s.task, *agent, rng, o);
      const std::vector<double> m = s.trial_metrics(rec, r);
      REQUIRE(m[0] == 1.0);
      total += m[1];
    }
    WARN(prior << " predicted " << predicted << " simulated " << total / n);
    CHECK(total / n == Approx(predicted).epsilon(0.08));
  }
}

TEST_CASE("reference: missions it does not solve are refused by reason", "[unit]") {
  CHECK_THROWS_WITH(make_agent("mars-dp", mars("scenario = \"cluttered\"\n")), Contains("needs exactly two sites, the mission has 3"));
  CHECK_THROWS_WITH(make_agent("mars-dp", mars("detector.curve = \"rocksample\"\n")), Contains("without false reports"));
  CHECK_THROWS_WITH(make_agent("mars-dp", mars(), Config::parse_string("cell = 0\n", "inline")), Contains("cell must be > 0, got 0"));
  const Scenario s = mars();
  MarsReferenceParams p = coarse();
  p.max_sweeps = 1;
  CHECK_THROWS_WITH(MarsExactReference(*s.find<MarsRoverMission>(), Eigen::Vector2d(10, 2), p), Contains("did not converge"));
}
