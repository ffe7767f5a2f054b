// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The belief updates against exact posteriors computed another way: the product of the
// likelihoods for two hypotheses, and numerical quadrature on a fine grid of theta for the
// Gaussian, over random force and gust sequences run through the real environment.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "lara/belief/belief.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

struct Record {
  std::vector<double> force, dv;
};

// A trial of random forces (some outside the box, some zero) on the real environment; records
// the applied force and the sensed velocity change, and feeds the perception as the agent would.
Record run(const UnknownMassProblem& p, double mass, std::uint64_t seed, int steps, Perception& belief,
           Eigen::VectorXd& s) {
  UnknownMassDoubleIntegrator env(p);
  Rng rng(seed), forces(seed, 99);
  env.reset(Eigen::Vector3d(0.0, 0.0, mass), rng);
  Eigen::VectorXd z(2), u(1);
  env.observe(z);
  belief.start(z, s);
  Record r;
  for (int t = 0; t < steps; ++t) {
    u(0) = forces.bernoulli(0.1) ? 0.0 : forces.uniform(-1.3, 1.3) * p.force_bound;
    const double v = env.state()(1);
    env.step(u);
    env.observe(z);
    belief.update(u, z, s);
    r.force.push_back(std::clamp(u(0), -p.force_bound, p.force_bound));
    r.dv.push_back(z(1) - v);
  }
  return r;
}

double log_likelihood(const Record& r, double theta, double dt, double sigma) {
  double l = 0.0;
  for (std::size_t k = 0; k < r.force.size(); ++k) {
    const double e = (r.dv[k] - dt * r.force[k] * theta) / sigma;
    l -= 0.5 * e * e;
  }
  return l;
}

}  // namespace

TEST_CASE("belief: P(light) equals the normalised product of likelihoods", "[property]") {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    UnknownMassProblem p;
    Rng draw(seed, 5);
    p.mass.velocity_noise = draw.uniform(0.02, 0.4);
    p.mass.prior_light = draw.uniform(0.05, 0.95);
    const double mass = draw.bernoulli(0.5) ? p.mass.light_mass : p.mass.heavy_mass;
    const int steps = 1 + static_cast<int>(draw.below(60));
    MassHypothesesPerception belief(p);
    Eigen::VectorXd s(3);
    const Record r = run(p, mass, seed, steps, belief, s);
    const double ll = log_likelihood(r, 1.0 / p.mass.light_mass, p.decision_interval, p.mass.velocity_noise);
    const double lh = log_likelihood(r, 1.0 / p.mass.heavy_mass, p.decision_interval, p.mass.velocity_noise);
    const double top = std::max(ll, lh);
    const double wl = p.mass.prior_light * std::exp(ll - top), wh = (1 - p.mass.prior_light) * std::exp(lh - top);
    INFO("seed " << seed << " steps " << steps);
    CHECK(s(2) == Approx(wl / (wl + wh)).epsilon(1e-9).margin(1e-12));
    CHECK(s(2) >= 0.0);
    CHECK(s(2) <= 1.0);
  }
}

TEST_CASE("belief: the Kalman step equals the posterior by quadrature", "[property]") {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    UnknownMassProblem p;
    p.mass.prior = MassPrior::Gaussian;
    Rng draw(seed, 6);
    p.mass.velocity_noise = draw.uniform(0.02, 0.4);
    p.mass.inverse_mass_mean = draw.uniform(0.5, 2.0);
    p.mass.inverse_mass_std = draw.uniform(0.02, 0.24) * p.mass.inverse_mass_mean;
    const double mass = 1.0 / (p.mass.inverse_mass_mean + draw.uniform(-2, 2) * p.mass.inverse_mass_std);
    const int steps = 1 + static_cast<int>(draw.below(60));
    InverseMassPerception belief(p);
    Eigen::VectorXd s(4);
    const Record r = run(p, mass, seed, steps, belief, s);
    // The unrestricted Gaussian prior times the likelihoods on a fine grid of theta.
    const double mu0 = p.mass.inverse_mass_mean, s0 = p.mass.inverse_mass_std;
    const int n = 200000;
    const double lo = mu0 - 12 * s0, hi = mu0 + 12 * s0, step = (hi - lo) / n;
    std::vector<double> logw(n + 1);
    double top = -INFINITY;
    for (int i = 0; i <= n; ++i) {
      const double theta = lo + step * i, d = (theta - mu0) / s0;
      logw[i] = -0.5 * d * d + log_likelihood(r, theta, p.decision_interval, p.mass.velocity_noise);
      top = std::max(top, logw[i]);
    }
    double z = 0, m1 = 0, m2 = 0;
    for (int i = 0; i <= n; ++i) {
      const double theta = lo + step * i, w = std::exp(logw[i] - top);
      z += w, m1 += w * theta, m2 += w * theta * theta;
    }
    const double mean = m1 / z, sd = std::sqrt(m2 / z - mean * mean);
    INFO("seed " << seed << " steps " << steps);
    CHECK(s(2) == Approx(mean).epsilon(1e-6));
    CHECK(s(3) == Approx(sd).epsilon(1e-4));
    CHECK(s(3) <= s0);
  }
}

TEST_CASE("belief: no push teaches nothing, certainty stays, huge evidence stays finite", "[unit]") {
  CHECK(posterior_light(0.3, 0.0, 0.7, 0.5, 2.0, 0.1) == Approx(0.3).epsilon(1e-15));
  const InverseMassBelief same = posterior_inverse_mass({1.2, 0.3}, 0.0, 5.0, 0.1);
  CHECK(same.mean == 1.2);
  CHECK(same.std == 0.3);
  CHECK(posterior_light(0.0, 0.1, 0.05, 0.5, 2.0, 0.1) == 0.0);
  CHECK(posterior_light(1.0, 0.1, -0.05, 0.5, 2.0, 0.1) == 1.0);
  // 1e4 noise deviations either way: the belief saturates without NaN.
  CHECK(posterior_light(0.5, 0.1, 1e3, 0.5, 2.0, 0.1) == 1.0);
  CHECK(posterior_light(0.5, 0.1, -1e3, 0.5, 2.0, 0.1) == 0.0);
  // A noise far below the squared-noise underflow stays finite.
  CHECK(posterior_light(0.5, 0.05, 0.1, 0.5, 2.0, 1e-200) == 1.0);
  CHECK(posterior_light(0.5, 0.0, 0.1, 0.5, 2.0, 1e-200) == 0.5);
  CHECK(posterior_inverse_mass({1.25, 0.3}, 0.0, 0.1, 1e-200).mean == 1.25);
  CHECK(std::isfinite(posterior_inverse_mass({1.25, 0.3}, 0.05, 0.1, 1e-200).mean));
  // A push whose outcome lies halfway between the hypotheses' predictions is no evidence.
  const double h = 0.1, halfway = 0.5 * h * (2.0 + 0.5);
  CHECK(posterior_light(0.4, h, halfway, 0.5, 2.0, 0.1) == Approx(0.4).epsilon(1e-12));
}

TEST_CASE("belief: the mass moments are those of the restricted posterior", "[unit]") {
  // Against a direct Riemann sum on a grid 100x finer than the rule's.
  for (const double r : {0.02, 0.1, 0.2, 0.24}) {
    const InverseMassBelief b{1.3, 1.3 * r};
    const double lo = 1.3 - 4 * b.std, hi = 1.3 + 4 * b.std;
    const auto [mean, sd] = mass_moments(b, lo, hi);
    const int n = 400000;
    double z = 0, m1 = 0, m2 = 0;
    for (int i = 0; i < n; ++i) {
      const double theta = lo + (hi - lo) * (i + 0.5) / n, d = (theta - b.mean) / b.std;
      const double w = std::exp(-0.5 * d * d);
      z += w, m1 += w / theta, m2 += w / (theta * theta);
    }
    const double ref_mean = m1 / z;
    INFO("r = " << r);
    CHECK(mean == Approx(ref_mean).epsilon(1e-8));
    CHECK(sd == Approx(std::sqrt(m2 / z - ref_mean * ref_mean)).epsilon(1e-6));
    // The mean of 1/theta lies above 1/mean (Jensen) and the spread grows with r.
    CHECK(mean > 1.0 / 1.3);
  }
  // A narrow posterior near a bound, and one beyond it.
  const auto [m, sd] = mass_moments({1.0, 1e-6}, 0.5, 2.0);
  CHECK(m == Approx(1.0).epsilon(1e-9));
  CHECK(sd == Approx(1e-6).epsilon(1e-3));
  CHECK(mass_moments({5.0, 0.01}, 0.5, 2.0).first == 0.5);
  // Narrower than rounding: the point mass at the mean, not at a bound.
  CHECK(mass_moments({1.25, 1e-18}, 0.05, 2.45).first == Approx(0.8).epsilon(1e-12));
  // Off-centre, cut by the lower bound of theta: against a direct Riemann sum.
  const auto [m_off, sd_off] = mass_moments({0.6, 0.1}, 0.5, 2.0);
  double z = 0, m1 = 0, m2 = 0;
  for (int i = 0; i < 400000; ++i) {
    const double theta = 0.5 + 1.5 * (i + 0.5) / 400000, d = (theta - 0.6) / 0.1, w = std::exp(-0.5 * d * d);
    z += w, m1 += w / theta, m2 += w / (theta * theta);
  }
  CHECK(m_off == Approx(m1 / z).epsilon(1e-8));
  CHECK(sd_off == Approx(std::sqrt(m2 / z - (m1 / z) * (m1 / z))).epsilon(1e-6));
  CHECK_THROWS_WITH(mass_moments({1.0, 0.1}, 0.0, 2.0), Contains("0 < low < high"));
  CHECK_THROWS_WITH(mass_moments({1.0, 0.0}, 0.5, 2.0), Contains("positive std"));
}

TEST_CASE("belief: perceptions check their problem and their inputs", "[unit]") {
  UnknownMassProblem p;
  CHECK_THROWS_WITH(InverseMassPerception(p), Contains("prior = \"gaussian\""));
  p.mass.prior = MassPrior::Gaussian;
  CHECK_THROWS_WITH(MassHypothesesPerception(p), Contains("prior = \"hypotheses\""));
  InverseMassPerception belief(p);
  CHECK(belief.state_space().dim() == 4);
  CHECK(belief.state_space().name(3) == "theta std");
  Eigen::VectorXd s(4);
  belief.start(Eigen::Vector2d(0.1, 0.2), s);
  CHECK(s == Eigen::Vector4d(0.1, 0.2, p.mass.inverse_mass_mean, p.mass.inverse_mass_std));
  CHECK_THROWS_WITH(belief.update(Eigen::VectorXd::Constant(1, NAN), Eigen::Vector2d(0, 0), s), Contains("action"));
  CHECK_THROWS_WITH(belief.update(Eigen::VectorXd::Zero(1), Eigen::Vector2d(0, INFINITY), s), Contains("sensation"));
  CHECK(make_mass_belief(p)->name() == "inverse-mass");
}
