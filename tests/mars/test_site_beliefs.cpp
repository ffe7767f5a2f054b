// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Mars rover's beliefs over the target sites: Bayes' rule against posteriors computed by
// hand, the contact and carrying rules, and properties over random observation sequences.
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/rng.hpp"
#include "lara/mars/site_beliefs.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

// Two sites at (0, 0) and (10, 0), priors 0.6 / 0.4, the default quadratic detector (p0 0.9,
// horizon 3 m, no false reports) unless changed.
MarsRoverMission two_sites(double fp = 0.0) {
  MarsRoverMission m;
  m.sites = {Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0)};
  m.site_radii = {0.5, 0.5};
  m.priors = {0.6, 0.4};
  m.detector.false_positive = fp;
  return m;
}

RoverObservationLayout layout_for(int sites) {
  RoverObservationLayout l;
  l.ray_count = 0;
  l.detections = l.rays;
  l.site_count = sites;
  l.size = l.detections + sites;
  return l;
}

Eigen::VectorXd flags(double a, double b) { return Eigen::Vector2d(a, b); }

}  // namespace

TEST_CASE("beliefs: a non-detection near one site moves belief to the other by Bayes' rule", "[unit]") {
  SiteBeliefs b(two_sites(), layout_for(2));
  // At (1.5, 0): p(1.5) = 0.9 (1 - 0.25) = 0.675 at site 0; site 1 beyond the horizon.
  b.update(Eigen::Vector2d(1.5, 0), false, flags(0, 0));
  // By hand: 0.6 * 0.325 = 0.195 against 0.4 * 1 = 0.4.
  CHECK(b.beliefs()(0) == Approx(0.195 / 0.595).epsilon(1e-12));
  CHECK(b.beliefs()(1) == Approx(0.4 / 0.595).epsilon(1e-12));
  // A second look from 2 m: p(2) = 0.5; 0.195 * 0.5 = 0.0975 against 0.4.
  b.update(Eigen::Vector2d(2, 0), false, flags(0, 0));
  CHECK(b.beliefs()(0) == Approx(0.0975 / 0.4975).epsilon(1e-12));
}

TEST_CASE("beliefs: a detection without false reports is certain", "[unit]") {
  SiteBeliefs b(two_sites(), layout_for(2));
  b.update(Eigen::Vector2d(9, 0), false, flags(0, 1));
  CHECK(b.beliefs()(0) == 0.0);
  CHECK(b.beliefs()(1) == 1.0);
}

TEST_CASE("beliefs: false reports make a detection evidence, not proof", "[unit]") {
  SiteBeliefs b(two_sites(0.1), layout_for(2));
  // At (1, 0): p(1) = 0.9 (1 - 1/9) = 0.8. Rock at 0: flag 1 with 0.8. Rock at 1: a false
  // report with 0.1 (site 1 is beyond the horizon, so it says nothing).
  b.update(Eigen::Vector2d(1, 0), false, flags(1, 0));
  const double w0 = 0.6 * 0.8, w1 = 0.4 * 0.1;
  CHECK(b.beliefs()(0) == Approx(w0 / (w0 + w1)).epsilon(1e-12));
}

TEST_CASE("beliefs: the RockSample curve with both sites in view", "[unit]") {
  MarsRoverMission m = two_sites();
  m.sites[1] = Eigen::Vector2d(2, 0);
  m.detector.curve = DetectionCurve::RockSample;
  m.detector.d_half = 1.0;
  m.detector.horizon = 5.0;
  SiteBeliefs b(m, layout_for(2));
  // Both sites report, seen from (0, 0.5): d0 = 0.5, d1 = sqrt(4.25), accuracies
  // a = (1 + 2^-d) / 2. Rock at 0: a0 (site 0 right) times 1 - a1 (site 1 a false report);
  // rock at 1: 1 - a0 times a1.
  b.update(Eigen::Vector2d(0, 0.5), false, flags(1, 1));
  const double a0 = 0.5 * (1 + std::exp2(-0.5)), a1 = 0.5 * (1 + std::exp2(-std::sqrt(4.25)));
  const double w0 = 0.6 * a0 * (1 - a1), w1 = 0.4 * (1 - a0) * a1;
  CHECK(b.beliefs()(0) == Approx(w0 / (w0 + w1)).epsilon(1e-12));
  CHECK(detection_probability(m.detector, 0.0) == 1.0);
  CHECK(false_report_probability(m.detector, 1.0) == Approx(0.25));
  CHECK(detection_probability(m.detector, 5.0) == 0.0);
}

TEST_CASE("beliefs: reaching a site without the rock rules it out; carrying pins the rock", "[unit]") {
  SiteBeliefs b(two_sites(), layout_for(2), SiteBeliefParams{0.4, false});
  b.update(Eigen::Vector2d(0.5, 0), false, flags(0, 0));  // not yet in contact; detections off
  CHECK(b.beliefs()(0) == Approx(0.6));
  b.update(Eigen::Vector2d(0.3, 0), false, flags(0, 0));
  CHECK(b.beliefs()(0) == 0.0);
  CHECK(b.beliefs()(1) == 1.0);
  b.update(Eigen::Vector2d(9.8, 0), true, flags(0, 0));
  CHECK(b.carrying());
  CHECK(b.beliefs()(1) == 1.0);
  // On the way home the other site comes nearer: the rock stays where it was picked up.
  b.update(Eigen::Vector2d(0.2, 0), true, flags(0, 0));
  CHECK(b.beliefs()(1) == 1.0);
  CHECK(b.beliefs()(0) == 0.0);
  b.reset();
  CHECK(b.beliefs()(0) == Approx(0.6));
  CHECK_FALSE(b.carrying());
}

TEST_CASE("beliefs: an impossible observation restarts from the priors", "[unit]") {
  SiteBeliefs b(two_sites(), layout_for(2));
  b.update(Eigen::Vector2d(9, 0), false, flags(0, 1));   // certain: site 1
  b.update(Eigen::Vector2d(0.5, 0), false, flags(1, 0));  // now site 0 reports: impossible
  CHECK(b.restarts() == 1);
  CHECK(b.beliefs()(0) == Approx(0.6));
}

TEST_CASE("beliefs: bad input is refused by name", "[unit]") {
  SiteBeliefs b(two_sites(), layout_for(2));
  CHECK_THROWS_WITH(b.update(Eigen::Vector2d(NAN, 0), false, flags(0, 0)), Contains("position estimate must be finite"));
  CHECK_THROWS_WITH(b.update(Eigen::Vector2d(0, 0), false, Eigen::VectorXd::Zero(3)), Contains("3 flags for 2 sites"));
  MarsRoverMission m = two_sites();
  m.priors = {0, 0};
  CHECK_THROWS_WITH(SiteBeliefs(m, layout_for(2)), Contains("priors"));
  CHECK_THROWS_WITH(SiteBeliefs(two_sites(), layout_for(3)), Contains("reports 3 sites"));
  CHECK_THROWS_WITH(SiteBeliefs(two_sites(), layout_for(2), SiteBeliefParams{0.0, true}), Contains("beliefs.contact_radius"));
}

TEST_CASE("beliefs: along random paths they stay a distribution and match a batch posterior", "[property]") {
  // Three sites, false reports on: the sequential update equals the batch product of every
  // observation's likelihood (Bayes' rule is order-free), and the beliefs always sum to 1.
  MarsRoverMission m;
  m.sites = {Eigen::Vector2d(2, 2), Eigen::Vector2d(4, 3), Eigen::Vector2d(3, 5)};
  m.site_radii = {0.5, 0.5, 0.5};
  m.priors = {0.5, 0.3, 0.2};
  m.detector.false_positive = 0.05;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    SiteBeliefs b(m, layout_for(3), SiteBeliefParams{0.01, true});
    Eigen::VectorXd batch = Eigen::Map<const Eigen::VectorXd>(m.priors.data(), 3);
    for (int t = 0; t < 50; ++t) {
      const Eigen::Vector2d p(1 + 4 * rng.uniform(), 1 + 5 * rng.uniform());
      Eigen::VectorXd f(3), d(3);
      for (int k = 0; k < 3; ++k) {
        f(k) = rng.uniform() < 0.2 ? 1.0 : 0.0;
        d(k) = (p - m.sites[static_cast<std::size_t>(k)]).norm();
      }
      if ((d.array() <= 0.01).any()) continue;  // contact would rule a site out
      b.update(p, false, f);
      batch = SiteBeliefs::posterior(batch, m.detector, d, f);
      REQUIRE(b.beliefs().sum() == Approx(1.0).epsilon(1e-12));
      REQUIRE(b.beliefs().minCoeff() >= 0.0);
    }
    REQUIRE(b.restarts() == 0);
    const Eigen::VectorXd expected = batch / batch.sum();
    for (int k = 0; k < 3; ++k) CHECK(b.beliefs()(k) == Approx(expected(k)).epsilon(1e-9));
  }
}
