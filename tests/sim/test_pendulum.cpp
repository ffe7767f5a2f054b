// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/core/episode.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/sim/pendulum.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {
constexpr double kPi = 3.14159265358979323846;

double energy(const PendulumParams& p, const Eigen::VectorXd& x) {
  return 0.5 * p.inertia * x(1) * x(1) + p.mass * p.gravity * p.com_distance * std::cos(x(0));
}
}  // namespace

TEST_CASE("pendulum: angles wrap to (-pi, pi]", "[unit]") {
  CHECK(wrap_angle(0.0) == 0.0);
  CHECK(wrap_angle(kPi) == Approx(kPi));
  CHECK(wrap_angle(-kPi) == Approx(kPi));
  CHECK(wrap_angle(3 * kPi / 2) == Approx(-kPi / 2));
  CHECK(wrap_angle(-7.0) == Approx(-7.0 + 2 * kPi));
  CHECK(pendulum_upright(Eigen::Vector2d(0.1, -0.5)));
  CHECK_FALSE(pendulum_upright(Eigen::Vector2d(0.3, 0.0)));
}

TEST_CASE("pendulum: presets carry the SPEC's numbers", "[unit]") {
  const PendulumParams s = PendulumParams::preset("swingup");
  CHECK(s.max_torque == 3.0);
  CHECK(s.gravity == 9.81);
  CHECK(s.time_limit == 400);
  CHECK(s.integrator == IntegratorKind::RK4);
  const PendulumParams g = PendulumParams::preset("gymnasium-v1");
  CHECK(g.inertia == Approx(1.0 / 3));
  CHECK(g.com_distance == 0.5);
  CHECK(g.max_speed == 8.0);
  CHECK(g.trig_observation);
  const PendulumParams d = PendulumParams::preset("doya");
  CHECK(d.max_torque == 5.0);
  CHECK(d.decision_interval == 0.01);
  CHECK_THROWS_WITH(PendulumParams::preset("acrobot"), Contains("must be one of swingup, gymnasium-v1, doya"));
}

TEST_CASE("pendulum: RK4 conserves energy without friction and torque", "[unit]") {
  PendulumParams p;
  p.friction = 0.0;
  p.max_speed = 100.0;
  Pendulum env(p);
  Rng rng(0);
  env.reset(Eigen::Vector2d(2.0, 0.0), rng);
  const double e0 = energy(p, env.state());
  for (int t = 0; t < 400; ++t) env.step(Eigen::VectorXd::Zero(1));
  CHECK(energy(p, env.state()) == Approx(e0).epsilon(1e-4));
}

TEST_CASE("pendulum: the hanging pendulum cannot be lifted directly and stays down unpushed", "[unit]") {
  // |tau| <= 3 against m g l = 9.81: pushing one way only cannot pass horizontal.
  Pendulum env;
  PendulumTask task;
  ReactiveAgent push("push", [](const ConstVectorRef&, VectorRef u) { u(0) = 3.0; });
  Rng rng(0);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult r = run_episode(env, task, push, rng, options);
  CHECK(r.steps == 400);
  double closest = kPi;
  for (int t = 0; t <= r.steps; ++t) closest = std::min(closest, std::abs(rec.state(t)(0)));
  CHECK(closest > kPi / 2);
  ReactiveAgent zero = ReactiveAgent::zero();
  const EpisodeResult still = run_episode(env, task, zero, rng);
  // Hanging still costs pi^2 * 20 s.
  CHECK(still.cost() == Approx(kPi * kPi * 20.0).epsilon(1e-9));
}

TEST_CASE("pendulum: the semi-implicit step matches Gymnasium's formula", "[unit]") {
  Pendulum env(PendulumParams::preset("gymnasium-v1"));
  PendulumTask task(PendulumParams::preset("gymnasium-v1"));
  Rng rng(0);
  const double th = 0.7, thdot = -1.3, u = 1.5;
  env.reset(Eigen::Vector2d(th, thdot), rng);
  env.step(Eigen::VectorXd::Constant(1, u));
  const double newthdot = thdot + (3 * 10.0 / 2 * std::sin(th) + 3.0 * u) * 0.05;
  CHECK(env.state()(1) == Approx(newthdot).epsilon(1e-14));
  CHECK(env.state()(0) == Approx(th + newthdot * 0.05).epsilon(1e-14));
  CHECK(task.reward(Eigen::Vector2d(th, thdot), Eigen::VectorXd::Constant(1, u), env.state()) ==
        Approx(-(th * th + 0.1 * thdot * thdot + 0.001 * u * u)));
  Eigen::VectorXd z(3);
  env.observe(z);
  CHECK(z(0) == Approx(std::cos(env.state()(0))));
  CHECK(z(2) == env.state()(1));
  // Speed is clipped at 8 rad/s.
  env.reset(Eigen::Vector2d(1.0, 7.9), rng);
  env.step(Eigen::VectorXd::Constant(1, 2.0));
  CHECK(env.state()(1) == 8.0);
}

TEST_CASE("pendulum: bad parameters and inputs are rejected naming the field", "[unit]") {
  PendulumParams p;
  p.inertia = -1;
  CHECK_THROWS_WITH(Pendulum(p), Contains("pendulum.inertia must be > 0, got -1"));
  p = {};
  p.substeps = 0;
  CHECK_THROWS_WITH(Pendulum(p), Contains("pendulum.substeps"));
  Pendulum env;
  Rng rng(0);
  CHECK_THROWS_WITH(env.reset(Eigen::Vector2d(std::nan(""), 0.0), rng), Contains("state[0] must be finite"));
  CHECK_THROWS_WITH(env.step(Eigen::Vector2d(0, 0)), Contains("action must have 1 entries"));
}
