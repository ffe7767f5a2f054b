// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Perception functions and the agent kinds of thesis table 2 as compositions: a linear observer
// in front of a fixed policy (a learning agent) and in front of SARSA (learning-adaptive), on
// the double integrator seen through a noisy position-only sensor.
#include <catch2/catch.hpp>

#include <memory>

#include "lara/approx/cmac.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/learn/perception.hpp"
#include "lara/learn/sarsa.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/core/sensor.hpp"

using namespace lara;

namespace {

struct Setup {
  Scenario s = make_problem("double-integrator");
  DoubleIntegrator& di = dynamic_cast<DoubleIntegrator&>(*s.environment);
  PartialSensor sensor{di, {0}, {0.005}};  // position only, 5 mm of noise
};

// Error dynamics (I - L C) A with eigenvalues of modulus sqrt(0.5) for the 0.05 s integrator.
std::unique_ptr<LinearObserver> position_observer(const DoubleIntegrator& di) {
  const DiscreteLinearModel m = di.discrete_model();
  Eigen::MatrixXd C(1, 2), L(2, 1);
  C << 1.0, 0.0;
  L << 0.5, 5.0;
  return std::make_unique<LinearObserver>(m.A, m.B, C, L, di.state_space());
}

}  // namespace

TEST_CASE("perception: the linear observer recovers the velocity from positions", "[unit]") {
  Setup w;
  auto observer = position_observer(w.di);
  CHECK(observer->error_decay() == Approx(std::sqrt(0.5)).epsilon(1e-9));
  PartialSensor exact(w.di, {0});
  Rng rng(1);
  w.di.reset(Eigen::Vector2d(0.5, -0.4), rng);
  Eigen::VectorXd z(1), s(2), u = Eigen::VectorXd::Constant(1, 0.3);
  exact.observe(z);
  observer->start(z, s);
  CHECK(s(1) == 0.0);  // nothing is known of the velocity yet
  for (int t = 0; t < 40; ++t) {
    exact.step(u);
    exact.observe(z);
    observer->update(u, z, s);
  }
  CHECK((s - w.di.state()).cwiseAbs().maxCoeff() < 1e-5);  // 0.4 * 0.707^40 ~ 4e-7
}

TEST_CASE("perception: bad observers and sensors are rejected naming the field", "[unit]") {
  Setup w;
  const DiscreteLinearModel m = w.di.discrete_model();
  Eigen::MatrixXd C(1, 2), L(2, 1);
  C << 1.0, 0.0;
  L << 0.0, 0.0;  // no correction: the error does not decay
  CHECK_THROWS_WITH(LinearObserver(m.A, m.B, C, L, w.di.state_space()),
                    Catch::Matchers::Contains("observer.L does not make the estimation error decay"));
  CHECK_THROWS_WITH(LinearObserver(m.A, m.B, C, Eigen::MatrixXd::Zero(3, 1), w.di.state_space()),
                    Catch::Matchers::Contains("observer.L must be 2x1"));
  CHECK_THROWS_WITH(PartialSensor(w.di, {2}), Catch::Matchers::Contains("sensor.keep[0] must be in [0, 2), got 2"));
  CHECK_THROWS_WITH(PartialSensor(w.di, {0, 0}), Catch::Matchers::Contains("sensor.keep[1] repeats entry 0"));
  CHECK_THROWS_WITH(PartialSensor(w.di, {0}, {-1.0}), Catch::Matchers::Contains("sensor.noise[0] must be finite and >= 0"));
}

TEST_CASE("perception: a learning agent (observer + LQR) nearly matches LQR with perfect perception", "[unit]") {
  Setup w;
  DoubleIntegratorTask& task = dynamic_cast<DoubleIntegratorTask&>(*w.s.task);
  const FiniteHorizonLqr lqr(lqr_problem(linear_quadratic(w.di, task)));
  PerceivingAgent agent(position_observer(w.di), std::make_unique<LqrAgent>(lqr));
  CHECK(agent.name() == "lqr+observer");
  double total = 0.0;
  for (int t = 1; t <= 20; ++t) {
    Rng rng(11, static_cast<std::uint64_t>(t));
    const EpisodeResult r = run_episode(w.sensor, task, agent, rng);
    REQUIRE(r.outcome == Outcome::Truncated);
    total += r.cost();
  }
  // LQR on the true state costs 1.4394: starting with v = 0 known exactly (s_0 = (p, 0)) and
  // 5 mm noise add little; measured 1.456 on average.
  INFO("mean cost " << total / 20);
  CHECK(total / 20 < 1.47);
  CHECK(total / 20 > 1.4394);
}

TEST_CASE("perception: a learning-adaptive agent (observer + SARSA) learns from positions alone", "[unit]") {
  Setup w;
  const BoxSpace& states = w.di.state_space();
  TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = {8, 8, 4};
  SarsaParams p;
  p.alpha = 0.3;
  p.lambda = 0.98;
  p.search.count = 5;
  p.search.exploration = ExplorationKind::Greedy;
  auto sarsa = std::make_unique<SarsaAgent>(std::make_unique<Cmac>(product(states, w.di.action_space()), cp), states,
                                            w.di.action_space(), p, 1);
  PerceivingAgent agent(position_observer(w.di), std::move(sarsa));
  EpisodeResult first, last;
  int in_box = 0;
  for (int t = 1; t <= 50; ++t) {
    Rng rng(3, static_cast<std::uint64_t>(t));
    last = run_episode(w.sensor, *w.s.task, agent, rng);
    if (t == 1) first = last;
    if (t > 40) in_box += last.outcome == Outcome::Truncated;
  }
  INFO("first " << first.cost() << ", last " << last.cost() << ", in box in trials 41-50: " << in_box);
  CHECK(first.cost() > 45.0);  // leaves the box while untrained
  CHECK(last.cost() < 10.0);   // below doing nothing; measured 4.09
  CHECK(in_box >= 8);
  CHECK(agent.memory_size() == agent.inner().memory_size());
}
