// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "lara/approx/cmac.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/lookahead.hpp"

using namespace lara;

namespace {

std::unique_ptr<Approximator> state_cmac(const BoxSpace& states) {
  TileCoderParams p;
  p.tilings = 8;
  p.resolution = {10, 10};
  return std::make_unique<Cmac>(states, p);
}

LookaheadParams greedy_params() {
  LookaheadParams p;
  p.alpha = 0.5;
  p.search.count = 9;
  p.search.exploration = ExplorationKind::Greedy;
  return p;
}

// Runs `trials` seeded trials and returns the last one; counts trials in the box after `from`.
EpisodeResult learn(Agent& agent, Scenario& s, int trials, int from, int& in_box) {
  EpisodeResult last;
  in_box = 0;
  for (int t = 1; t <= trials; ++t) {
    Rng rng(5, static_cast<std::uint64_t>(t));
    last = run_episode(*s.environment, *s.task, agent, rng);
    if (t > from) in_box += last.outcome == Outcome::Truncated;
  }
  return last;
}

}  // namespace

TEST_CASE("lookahead: with the known model it learns V and keeps the car in the box", "[unit]") {
  Scenario s = make_problem("double-integrator");
  Scenario scratch = make_problem("double-integrator");  // the model's own simulator
  const BoxSpace& states = s.environment->observation_space();
  LookaheadAgent agent(state_cmac(states),
                       std::make_unique<KnownTransitionModel>(*scratch.environment, *scratch.task), states,
                       s.environment->action_space(), greedy_params(), 3);
  int in_box = 0;
  const EpisodeResult last = learn(agent, s, 30, 10, in_box);
  INFO("last cost " << last.cost() << ", in the box in trials 11-30: " << in_box);
  CHECK(last.outcome == Outcome::Truncated);
  CHECK(last.cost() < 2.5);  // measured 2.02; LQR optimum 1.44, doing nothing 10
  CHECK(in_box >= 10);       // measured 12: it still leaves the box while V is being learned
}

TEST_CASE("lookahead: holding candidates for several decisions removes the one-step myopia", "[unit]") {
  // One decision moves the car 0.05 s: through a V of 10x10 tiles, one-step lookahead sees
  // almost no difference between forces. Holding each candidate for 5 decisions does.
  Scenario s = make_problem("double-integrator");
  Scenario scratch = make_problem("double-integrator");
  const BoxSpace& states = s.environment->observation_space();
  LookaheadParams p = greedy_params();
  p.alpha = 0.2;
  p.gamma = 0.98;
  p.horizon = 5;
  LookaheadAgent agent(state_cmac(states),
                       std::make_unique<KnownTransitionModel>(*scratch.environment, *scratch.task), states,
                       s.environment->action_space(), p, 3);
  int in_box = 0;
  const EpisodeResult last = learn(agent, s, 40, 25, in_box);
  INFO("last cost " << last.cost() << ", in the box in trials 26-40: " << in_box);
  CHECK(last.cost() < 1.8);  // measured 1.59; LQR optimum 1.44
  CHECK(in_box == 15);
}

TEST_CASE("lookahead: with a learned model and horizon 10 it learns to bring the car to rest", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const BoxSpace& states = s.environment->observation_space();
  LookaheadParams p = greedy_params();
  p.alpha = 0.2;
  p.gamma = 0.98;
  p.horizon = 10;
  LookaheadAgent agent(state_cmac(states),
                       std::make_unique<LearnedTransitionModel>(states, s.environment->action_space()), states,
                       s.environment->action_space(), p, 3);
  int in_box = 0;
  const EpisodeResult last = learn(agent, s, 50, 40, in_box);
  INFO("last cost " << last.cost() << ", in the box in trials 41-50: " << in_box << ", model size "
                    << agent.model().size());
  CHECK(last.outcome == Outcome::Truncated);
  CHECK(last.cost() < 2.0);  // measured 1.61 (model of 1798 transitions); doing nothing costs 10
  CHECK(in_box >= 9);        // measured 10
}

TEST_CASE("lookahead: with learning off it acts greedily and leaves V and the model alone", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const BoxSpace& states = s.environment->observation_space();
  LookaheadParams p = greedy_params();
  p.horizon = 5;
  p.search.exploration = ExplorationKind::EpsilonGreedy;
  p.search.epsilon = 0.5;
  LookaheadAgent agent(state_cmac(states),
                       std::make_unique<LearnedTransitionModel>(states, s.environment->action_space()), states,
                       s.environment->action_space(), p, 3);
  int in_box = 0;
  learn(agent, s, 5, 0, in_box);
  const std::string learnt = agent.to_bytes();
  REQUIRE(agent.set_learning(false));
  CHECK_FALSE(agent.learning());
  // Greedy and frozen: the same start gives the same episode twice, and nothing is learnt.
  Rng a(8, 1), b(8, 1);
  const EpisodeResult first = run_episode(*s.environment, *s.task, agent, a);
  const EpisodeResult second = run_episode(*s.environment, *s.task, agent, b);
  CHECK(first.cost() == second.cost());
  CHECK(first.steps == second.steps);
  CHECK(agent.to_bytes() == learnt);
  REQUIRE(agent.set_learning(true));
  Rng c(8, 1);
  run_episode(*s.environment, *s.task, agent, c);
  CHECK(agent.to_bytes() != learnt);
}

TEST_CASE("lookahead: the learned model predicts the double integrator from experience", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const BoxSpace& states = s.environment->state_space();
  const BoxSpace& actions = s.environment->action_space();
  LearnedModelParams mp;
  mp.k = 4;
  mp.sigma = 0.05;
  mp.rho = 0.005;
  LearnedTransitionModel model(states, actions, mp);
  Eigen::VectorXd x_next(2), predicted(2);
  ModelOutcome out;
  CHECK_FALSE(model.predict(Eigen::Vector2d(0, 0), Eigen::VectorXd::Zero(1), predicted, out));
  Rng rng(1);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::VectorXd x = states.sample(rng), u = actions.sample(rng);
    s.environment->reset(x, rng);
    s.environment->step(u);
    const Eigen::VectorXd& xn = s.environment->state();
    model.observe(x, u, s.task->reward(x, u, xn), xn, s.task->is_terminal(xn));
  }
  CHECK(model.size() > 1000);
  double worst = 0.0, reward_error = 0.0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::VectorXd x = 0.8 * states.sample(rng), u = actions.sample(rng);
    s.environment->reset(x, rng);
    s.environment->step(u);
    REQUIRE(model.predict(x, u, predicted, out));
    worst = std::max(worst, (predicted - s.environment->state()).cwiseAbs().maxCoeff());
    reward_error = std::max(reward_error, std::abs(out.reward - s.task->reward(x, u, s.environment->state())));
    CHECK_FALSE(out.terminal);  // well inside the box
  }
  INFO("largest state error " << worst << ", reward error " << reward_error);
  // The state changes by at most ~0.05 per decision; the local average errs a small part of it.
  CHECK(worst < 0.01);
  CHECK(reward_error < 0.01);
}

TEST_CASE("lookahead: bad parameters are rejected naming the field", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const BoxSpace& states = s.environment->observation_space();
  LearnedModelParams mp;
  mp.sigma = 0.0;
  CHECK_THROWS_WITH(LearnedTransitionModel(states, s.environment->action_space(), mp),
                    Catch::Matchers::Contains("learned_model.sigma must be > 0"));
  LookaheadParams p = greedy_params();
  p.alpha = 2.0;
  CHECK_THROWS_WITH(LookaheadAgent(state_cmac(states),
                                   std::make_unique<LearnedTransitionModel>(states, s.environment->action_space()),
                                   states, s.environment->action_space(), p, 0),
                    Catch::Matchers::Contains("lookahead.alpha must be in (0, 1], got 2"));
  p = greedy_params();
  p.horizon = 0;
  CHECK_THROWS_WITH(LookaheadAgent(state_cmac(states),
                                   std::make_unique<LearnedTransitionModel>(states, s.environment->action_space()),
                                   states, s.environment->action_space(), p, 0),
                    Catch::Matchers::Contains("lookahead.horizon must be in [1, 1000], got 0"));
  LearnedTransitionModel model(states, s.environment->action_space());
  CHECK_THROWS_WITH(model.observe(Eigen::Vector2d(0, 0), Eigen::VectorXd::Zero(1), std::nan(""), Eigen::Vector2d(0, 0), false),
                    Catch::Matchers::Contains("model reward must be finite"));
}
