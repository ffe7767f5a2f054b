// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/scenario.hpp"
#include "lara/sim/unknown_mass.hpp"

using namespace lara;
using Catch::Matchers::Contains;

TEST_CASE("unknown mass: one step is the exact motion under the force and the gust", "[unit]") {
  UnknownMassProblem p;
  UnknownMassDoubleIntegrator env(p);
  CHECK(env.state_space().dim() == 3);
  CHECK(env.observation_space().dim() == 2);
  Rng rng(7);
  env.reset(Eigen::Vector3d(0.3, -0.2, 2.0), rng);
  env.step(Eigen::VectorXd::Constant(1, 1.5));
  const double w = env.last_noise();
  CHECK(w != 0.0);
  const double v_next = -0.2 + 0.05 * 1.5 / 2.0 + w;
  CHECK(env.state()(1) == Approx(v_next).epsilon(1e-15));
  CHECK(env.state()(0) == Approx(0.3 + 0.05 * 0.5 * (-0.2 + v_next)).epsilon(1e-15));
  CHECK(env.state()(2) == 2.0);
  Eigen::VectorXd z(2);
  env.observe(z);
  CHECK(z == env.state().head<2>());

  // The force is clamped into the box; the same stream gives the same gusts.
  Rng again(7);
  env.reset(Eigen::Vector3d(0.3, -0.2, 2.0), again);
  env.step(Eigen::VectorXd::Constant(1, 50.0));
  CHECK(env.last_noise() == w);
  CHECK(env.state()(1) == Approx(-0.2 + 0.05 * 2.0 / 2.0 + w).epsilon(1e-15));
}

TEST_CASE("unknown mass: the gusts have the stated deviation", "[unit]") {
  UnknownMassProblem p;
  p.mass.velocity_noise = 0.3;
  UnknownMassDoubleIntegrator env(p);
  Rng rng(3);
  env.reset(Eigen::Vector3d(0.0, 0.0, 1.0), rng);
  double sum = 0.0, sum2 = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    env.step(Eigen::VectorXd::Zero(1));
    sum += env.last_noise();
    sum2 += env.last_noise() * env.last_noise();
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // Standard errors: 0.3 / sqrt(n) = 0.0021 for the mean, 0.3 / sqrt(2 n) = 0.0015 for the sd.
  CHECK(std::abs(mean) < 0.01);
  CHECK(sd == Approx(0.3).margin(0.0075));
}

TEST_CASE("unknown mass: the task draws the mass from the prior, or fixes it", "[unit]") {
  UnknownMassProblem p;
  p.mass.prior_light = 0.3;
  const UnknownMassTask task(p);
  Eigen::VectorXd x0(3);
  int light = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    Rng rng(static_cast<std::uint64_t>(i));
    task.initial_state(rng, x0);
    CHECK(x0.head<2>() == Eigen::Vector2d(0.5, 0.0));
    REQUIRE((x0(2) == 0.5 || x0(2) == 2.0));
    light += x0(2) == 0.5;
  }
  // Binomial(4000, 0.3): standard deviation 29.
  CHECK(std::abs(light - 0.3 * n) < 4 * 29);

  p.mass.prior = MassPrior::Gaussian;
  p.mass.inverse_mass_mean = 1.0;
  p.mass.inverse_mass_std = 0.2;
  const UnknownMassTask gaussian(p);
  double sum = 0.0, sum2 = 0.0, lo = INFINITY, hi = 0.0;
  for (int i = 0; i < n; ++i) {
    Rng rng(static_cast<std::uint64_t>(i));
    gaussian.initial_state(rng, x0);
    const double theta = 1.0 / x0(2);
    sum += theta, sum2 += theta * theta;
    lo = std::min(lo, theta), hi = std::max(hi, theta);
  }
  const double mean = sum / n;
  CHECK(mean == Approx(1.0).margin(4 * 0.2 / std::sqrt(n)));
  CHECK(std::sqrt(sum2 / n - mean * mean) == Approx(0.2).margin(0.01));
  CHECK(lo >= 1.0 - 4 * 0.2);
  CHECK(hi <= 1.0 + 4 * 0.2);

  // A fixed mass leaves the start where a drawn one puts it.
  p.mass.true_mass = 3.0;
  const UnknownMassTask fixed(p);
  Rng a(5), b(5);
  Eigen::VectorXd y0(3);
  fixed.initial_state(a, x0);
  gaussian.initial_state(b, y0);
  CHECK(x0(2) == 3.0);
  CHECK(a() == b());
}

TEST_CASE("unknown mass: bad parameters name the field", "[unit]") {
  UnknownMassProblem p;
  p.mass.heavy_mass = 0.4;
  CHECK_THROWS_WITH(UnknownMassDoubleIntegrator(p), Contains("heavy_mass must be above light_mass (0.5), got 0.4"));
  p = UnknownMassProblem();
  p.mass.inverse_mass_std = 0.5;
  CHECK_THROWS_WITH(UnknownMassTask(p), Contains("inverse_mass_std must be below inverse_mass_mean / 4"));
  p = UnknownMassProblem();
  p.mass.velocity_noise = 0.0;
  CHECK_THROWS_WITH(UnknownMassDoubleIntegrator(p), Contains("velocity_noise"));
  UnknownMassDoubleIntegrator env{UnknownMassProblem()};
  Rng rng(0);
  CHECK_THROWS_WITH(env.reset(Eigen::Vector2d(0.0, 0.0), rng), Contains("state"));
  CHECK_THROWS_WITH(env.reset(Eigen::Vector3d(0.0, 0.0, 0.0), rng), Contains("mass) must be positive"));
  env.reset(Eigen::Vector3d(0.0, 0.0, 1.0), rng);
  CHECK_THROWS_WITH(env.step(Eigen::VectorXd::Constant(1, NAN)), Contains("action"));
}

TEST_CASE("unknown mass: the registered problem and its presets", "[unit]") {
  Config doc = Config::parse_string("preset = \"unknown-parameter\"\ntrue_mass = 0.8\n", "inline");
  Scenario s = make_problem("double-integrator-unknown-mass", doc);
  const auto* p = s.find<UnknownMassProblem>();
  REQUIRE(p);
  CHECK(p->mass.prior == MassPrior::Gaussian);
  CHECK(p->mass.true_mass == 0.8);
  CHECK_FALSE(s.perfect_perception());
  CHECK(s.reference.empty());
  CHECK(preset_names("double-integrator-unknown-mass") ==
        std::vector<std::string>{"multiple-hypotheses", "unknown-parameter"});
}
