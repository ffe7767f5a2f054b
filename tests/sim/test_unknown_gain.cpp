// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/core/scenario.hpp"
#include "lara/sim/unknown_gain.hpp"

using namespace lara;
using Catch::Matchers::Contains;

TEST_CASE("unknown gain: one step is y + b u + sigma e, with the noise from its own stream", "[unit]") {
  UnknownGainProblem p;
  p.noise = 0.7;
  p.control_bound = 5.0;
  UnknownGainIntegrator env(p);
  CHECK(env.state_space().dim() == 2);
  CHECK(env.observation_space().dim() == 1);
  Rng rng(9);
  Rng noise = rng.split("output-noise");
  env.reset(Eigen::Vector2d(0.4, -1.5), rng);
  env.step(Eigen::VectorXd::Constant(1, 2.0));
  const double e1 = noise.normal();
  CHECK(env.state()(0) == 0.4 + (-1.5) * 2.0 + 0.7 * e1);
  CHECK(env.state()(1) == -1.5);
  // The control is clamped to its bound.
  const double y = env.state()(0);
  env.step(Eigen::VectorXd::Constant(1, 100.0));
  CHECK(env.state()(0) == y + (-1.5) * 5.0 + 0.7 * noise.normal());
  Eigen::VectorXd z(1);
  env.observe(z);
  CHECK(z(0) == env.state()(0));
  CHECK_THROWS_WITH(env.step(Eigen::VectorXd::Constant(1, NAN)), Contains("action"));
}

TEST_CASE("unknown gain: the task draws the gain from the prior, or fixes it, and charges y'^2", "[unit]") {
  UnknownGainProblem p;
  p.gain_mean = 0.5;
  p.gain_std = 2.0;
  p.start = 1.25;
  UnknownGainTask task(p);
  double sum = 0.0, sum2 = 0.0;
  const int n = 20000;
  Rng rng(4);
  Eigen::VectorXd x(2);
  for (int i = 0; i < n; ++i) {
    task.initial_state(rng, x);
    CHECK(x(0) == 1.25);
    sum += x(1), sum2 += x(1) * x(1);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(std::abs(mean - 0.5) < 4.0 * 2.0 / std::sqrt(n));
  CHECK(sd == Approx(2.0).epsilon(0.03));

  UnknownGainProblem fixed = p;
  fixed.fix_gain = true;
  fixed.true_gain = -3.0;
  UnknownGainTask fixed_task(fixed);
  Rng a(5), b(5);
  Eigen::VectorXd xa(2), xb(2);
  task.initial_state(a, xa);
  fixed_task.initial_state(b, xb);
  CHECK(xb(1) == -3.0);
  // The fixed gain consumes the same draws, so the rest of the stream is the drawn one's.
  CHECK(a() == b());

  CHECK(task.reward(x, Eigen::VectorXd::Zero(1), Eigen::Vector2d(-2.0, 0.5)) == -4.0);
  CHECK(task.time_limit() == 30);
  CHECK_FALSE(task.is_terminal(Eigen::Vector2d(1e5, 0.5)));
  CHECK(task.is_terminal(Eigen::Vector2d(-2e6, 0.5)));
}

TEST_CASE("unknown gain: the registered problem reads its presets and names bad keys", "[unit]") {
  Scenario s = make_problem("integrator-unknown-gain", Config::parse_string("preset = \"uncertain\"", "inline"));
  const auto* problem = s.find<UnknownGainProblem>();
  REQUIRE(problem);
  CHECK(problem->gain_mean == 0.5);
  CHECK_THROWS_WITH(make_problem("integrator-unknown-gain", Config::parse_string("gain_std = 0", "inline")),
                    Contains("gain_std"));
  CHECK_THROWS_WITH(make_problem("integrator-unknown-gain", Config::parse_string("noise = nan", "inline")),
                    Contains("noise"));
  CHECK_THROWS_WITH(make_problem("integrator-unknown-gain", Config::parse_string("start = 20\noutput_bound = 10", "inline")),
                    Contains("start must be within output_bound"));
  CHECK_THROWS_WITH(make_problem("integrator-unknown-gain", Config::parse_string("time_limit = 0", "inline")),
                    Contains("time_limit"));
}
