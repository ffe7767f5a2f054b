// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <memory>

#include "../approx/alloc_counter.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/sarsa.hpp"

using namespace lara;

namespace {

// x' = x + 0.5 whatever the action; the trial ends at x >= 1.5; reward -1 per step.
class HalfStepper final : public Environment {
 public:
  const BoxSpace& state_space() const override { return space_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return space_; }
  void reset(const ConstVectorRef& x, Rng&) override { x_ = x; }
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef&) override { x_(0) += 0.5; }
  double decision_interval() const override { return 1.0; }

 private:
  BoxSpace space_ = BoxSpace::cube(1, 0.0, 2.0);
  BoxSpace actions_ = BoxSpace::cube(1, 0.0, 1.0);
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(1);
};

// A chain of positions 0..4: u > 0 moves right, otherwise left (0 stays); terminal at 4.
class Chain final : public Environment {
 public:
  const BoxSpace& state_space() const override { return space_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return space_; }
  void reset(const ConstVectorRef& x, Rng&) override { x_ = x; }
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override { x_(0) = u(0) > 0 ? x_(0) + 1 : std::max(0.0, x_(0) - 1); }
  double decision_interval() const override { return 1.0; }

 private:
  BoxSpace space_ = BoxSpace::cube(1, -0.5, 4.5);
  BoxSpace actions_ = BoxSpace::cube(1, -1.0, 1.0);
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(1);
};

class MinusOne final : public Task {
 public:
  explicit MinusOne(double goal, int limit = 1000) : goal_(goal), limit_(limit) {}
  void initial_state(Rng&, VectorRef x0) const override { x0.setZero(); }
  double reward(const ConstVectorRef&, const ConstVectorRef&, const ConstVectorRef&) const override { return -1.0; }
  bool is_terminal(const ConstVectorRef& x) const override { return x(0) >= goal_; }
  int time_limit() const override { return limit_; }

 private:
  double goal_;
  int limit_;
};

SarsaAgent table_agent(const Environment& env, std::vector<int> resolution, SarsaParams p, std::uint64_t seed = 0) {
  LookupTableParams lp;
  lp.resolution = std::move(resolution);
  const BoxSpace joint = product(env.observation_space(), env.action_space());
  return SarsaAgent(std::make_unique<LookupTable>(joint, lp), env.observation_space(), env.action_space(), p, seed);
}

double cell(const SarsaAgent& a, double x, double u) {
  return a.q().predict(Eigen::Vector2d(x, u));
}

}  // namespace

TEST_CASE("sarsa: replacing and accumulating traces match a hand-computed three-step episode", "[unit]") {
  // Cells: x in [0, 1) -> 0, [1, 2] -> 1; one action cell. The walk 0 -> 0.5 -> 1 -> 1.5
  // visits cell 0 twice. alpha = 0.5, gamma = 1, lambda = 0.5 (see the derivation in
  // docs/design.md, "SARSA(lambda) hand check").
  HalfStepper env;
  MinusOne task(1.5);
  SarsaParams p;
  p.alpha = 0.5;
  p.gamma = 1.0;
  p.lambda = 0.5;
  p.search.count = 2;
  p.search.exploration = ExplorationKind::Greedy;
  for (auto [kind, theta0] : {std::pair{TraceKind::Replacing, -1.0}, std::pair{TraceKind::Accumulating, -1.25}}) {
    p.traces = kind;
    SarsaAgent agent = table_agent(env, {2, 1}, p);
    Rng rng(0);
    const EpisodeResult r = run_episode(env, task, agent, rng);
    REQUIRE(r.steps == 3);
    REQUIRE(r.outcome == Outcome::Terminated);
    INFO(to_string(kind));
    CHECK(cell(agent, 0.25, 0.5) == Approx(theta0).margin(1e-12));
    CHECK(cell(agent, 1.25, 0.5) == Approx(-0.5).margin(1e-12));
    CHECK(agent.traces().size() == 0);  // cleared at the end of the trial
  }
}

TEST_CASE("sarsa: a lookup table learns the exact Q-values of the policy it follows", "[unit]") {
  // Under the uniformly random policy (epsilon = 1), SARSA estimates Q^pi, which dynamic
  // programming gives exactly: Q(x, R) = -1 + V(x + 1), Q(x, L) = -1 + V(max(x - 1, 0)),
  // V(x) = (Q(x, L) + Q(x, R)) / 2, V(4) = 0.
  double V[5] = {0, 0, 0, 0, 0}, QL[4], QR[4];
  for (int sweep = 0; sweep < 20000; ++sweep) {
    for (int x = 0; x < 4; ++x) {
      QR[x] = -1 + V[x + 1];
      QL[x] = -1 + V[std::max(x - 1, 0)];
      V[x] = 0.5 * (QL[x] + QR[x]);
    }
  }
  CHECK(V[0] == Approx(-20.0).epsilon(1e-9));  // random walk with a reflecting start: 4 * 5
  Chain env;
  MinusOne task(4.0);
  SarsaParams p;
  p.alpha = 0.005;
  p.gamma = 1.0;
  p.lambda = 0.5;
  p.search.count = 2;  // candidates -1 and +1
  p.search.epsilon = 1.0;
  SarsaAgent agent = table_agent(env, {5, 2}, p, 42);
  Rng rng(1);
  // A constant step size leaves the estimate wandering around Q^pi (about +-0.5 here), so the
  // check averages snapshots taken every 50 trials over the last 40000 of 60000 trials.
  double mean_r[4] = {0, 0, 0, 0}, mean_l[4] = {0, 0, 0, 0};
  int snapshots = 0;
  for (int trial = 1; trial <= 60000; ++trial) {
    run_episode(env, task, agent, rng);
    if (trial > 20000 && trial % 50 == 0) {
      ++snapshots;
      for (int x = 0; x < 4; ++x) {
        mean_r[x] += cell(agent, x, 1.0);
        mean_l[x] += cell(agent, x, -1.0);
      }
    }
  }
  for (int x = 0; x < 4; ++x) {
    INFO("x = " << x);
    CHECK(mean_r[x] / snapshots == Approx(QR[x]).margin(0.3));
    CHECK(mean_l[x] / snapshots == Approx(QL[x]).margin(0.3));
  }
}

TEST_CASE("sarsa: a CMAC agent learns the double integrator below the do-nothing cost", "[unit][slow]") {
  // Fixed seeds: the numbers are the same on every run, so the bound cannot flake. Measured:
  // see the INFO line; the bound sits below it with room for compiler differences.
  Scenario s = make_problem("double-integrator");
  const Environment& env = *s.environment;
  TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = {8, 8, 4};
  SarsaParams p;
  p.alpha = 0.5;
  p.lambda = 0.9;
  p.search.count = 9;
  p.search.exploration = ExplorationKind::Greedy;
  const BoxSpace joint = product(env.observation_space(), env.action_space());
  SarsaAgent agent(std::make_unique<Cmac>(joint, cp), env.observation_space(), env.action_space(), p, 7);
  EpisodeResult last;
  int in_box = 0;
  for (int trial = 1; trial <= 50; ++trial) {
    Rng rng(3, static_cast<std::uint64_t>(trial));
    last = run_episode(*s.environment, *s.task, agent, rng);
    if (trial > 20) in_box += last.outcome == Outcome::Truncated;
  }
  INFO("last cost " << last.cost() << ", trials 21-50 in the box: " << in_box);
  CHECK(last.outcome == Outcome::Truncated);
  CHECK(last.cost() < 10.0);
  CHECK(in_box >= 25);
}

TEST_CASE("sarsa: alpha decays as alpha tau / (tau + t) and exploration halves every half-life", "[unit]") {
  HalfStepper env;
  MinusOne task(1.5);
  SarsaParams p;
  p.alpha = 0.5;
  p.lambda = 0.0;
  p.alpha_decay = 1.0;
  p.exploration_half_life = 2.0;
  p.search.count = 2;
  p.search.epsilon = 0.5;
  SarsaAgent agent = table_agent(env, {4, 1}, p);
  // x = 0, 0.5, 1.0 and the terminal 1.5: the pair at x = 1.0 is updated toward -1 alone,
  // with the trial's step size: -0.5 after the first trial (alpha 0.5), then -0.5 + 0.25 * (-1
  // + 0.5) after the second (alpha 0.5 * 1 / (1 + 1)).
  const double expected[] = {-0.5, -0.625, -0.625 + (0.5 / 3.0) * (-1.0 + 0.625)};
  for (int t = 0; t < 3; ++t) {
    CHECK(agent.learning_trials() == t);
    CHECK(agent.current_alpha() == 0.5 * 1.0 / (1.0 + t));
    Rng rng(1, static_cast<std::uint64_t>(t));
    run_episode(env, task, agent, rng);
    CHECK(agent.exploration_scale() == std::exp2(-static_cast<double>(t) / 2.0));
    CHECK(cell(agent, 1.0, 0.5) == expected[t]);
  }
  // Without the schedules alpha stays and the scale is 1.
  SarsaParams constant = p;
  constant.alpha_decay = 0.0;
  constant.exploration_half_life = 0.0;
  SarsaAgent plain = table_agent(env, {4, 1}, constant);
  for (int t = 0; t < 3; ++t) {
    Rng rng(1, static_cast<std::uint64_t>(t));
    run_episode(env, task, plain, rng);
  }
  CHECK(plain.current_alpha() == 0.5);
  CHECK(plain.exploration_scale() == 1.0);
  CHECK(cell(plain, 1.0, 0.5) == -0.875);  // -0.5, -0.75, -0.875
  // A learning-off trial does not advance the schedules.
  agent.set_learning(false);
  Rng rng(1, 9);
  run_episode(env, task, agent, rng);
  CHECK(agent.learning_trials() == 3);
}

TEST_CASE("sarsa: a decision allocates nothing in steady state", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const Environment& env = *s.environment;
  TileCoderParams cp;
  cp.resolution = {8, 8, 4};
  SarsaParams p;
  p.search.count = 9;
  const BoxSpace joint = product(env.observation_space(), env.action_space());
  SarsaAgent agent(std::make_unique<Cmac>(joint, cp), env.observation_space(), env.action_space(), p, 1);
  Eigen::VectorXd z(2), u(1);
  z << 0.5, 0.1;
  agent.start(z, u);
  for (int i = 0; i < 100; ++i) agent.step(-0.01, z, u);  // warm up: traces reach their size
  const std::size_t before = lara::test::allocation_count();
  for (int i = 0; i < 1000; ++i) {
    z(0) = 0.5 - 0.0005 * i;
    agent.step(-0.01, z, u);
  }
  CHECK(lara::test::allocation_count() == before);
}

TEST_CASE("sarsa: bad parameters and a mismatched approximator are rejected", "[unit]") {
  HalfStepper env;
  SarsaParams p;
  p.alpha = 0.0;
  CHECK_THROWS_WITH(table_agent(env, {2, 1}, p), Catch::Matchers::Contains("sarsa.alpha must be in (0, 1], got 0"));
  p = {};
  p.lambda = 1.5;
  CHECK_THROWS_WITH(table_agent(env, {2, 1}, p), Catch::Matchers::Contains("sarsa.lambda"));
  LookupTableParams lp;
  CHECK_THROWS_WITH(SarsaAgent(std::make_unique<LookupTable>(BoxSpace::cube(3, 0, 1), lp), env.observation_space(),
                               env.action_space(), SarsaParams{}, 0),
                    Catch::Matchers::Contains("the approximator takes 3 inputs"));
}

namespace {

// One configuration run by two agents, one per loop: per-trial rewards and lengths, and the
// agents' saved states (Q, the generator, the counters) after every trial, must agree bit for bit.
void expect_same_loops(const char* problem, const TileCoderParams& cp, const SarsaParams& p, const Skewing& skew,
                       SarsaAgent::Loop expected_loop) {
  Scenario s = make_problem(problem);
  const Environment& env = *s.environment;
  const BoxSpace joint = product(env.observation_space(), env.action_space());
  SarsaAgent compiled(std::make_unique<Cmac>(joint, cp, skew), env.observation_space(), env.action_space(), p, 11);
  SarsaAgent generic(std::make_unique<Cmac>(joint, cp, skew), env.observation_space(), env.action_space(), p, 11,
                     SarsaAgent::Loop::Generic);
  REQUIRE(compiled.loop() == expected_loop);
  REQUIRE(generic.loop() == SarsaAgent::Loop::Generic);
  EpisodeOptions options;
  options.max_steps = 60;  // many truncated trials: the bootstrapped last update
  for (std::uint64_t trial = 1; trial <= 40; ++trial) {
    const bool learn = trial < 25 || trial > 30;  // a frozen stretch in the middle
    compiled.set_learning(learn);
    generic.set_learning(learn);
    Rng rng_a(5, trial), rng_b(5, trial);
    const EpisodeResult a = run_episode(*s.environment, *s.task, compiled, rng_a, options);
    const EpisodeResult b = run_episode(*s.environment, *s.task, generic, rng_b, options);
    INFO(problem << " trial " << trial);
    REQUIRE(a.steps == b.steps);
    REQUIRE(std::memcmp(&a.total_reward, &b.total_reward, sizeof(double)) == 0);
    REQUIRE(compiled.to_bytes() == generic.to_bytes());
  }
  Eigen::VectorXd z = 0.5 * (env.observation_space().low() + env.observation_space().high()), u_a(env.action_space().dim()), u_b(u_a.size());
  CHECK(compiled.greedy_action(z, u_a) == generic.greedy_action(z, u_b));
  CHECK(u_a == u_b);
}

}  // namespace

TEST_CASE("sarsa: learning switched off and on during a trial values the current pair as both loops do", "[unit]") {
  // The generic loop takes Q(s, u) from the evaluation made when the pair began, but a pair
  // begun while frozen has none: its TD error, which the traces of the earlier pairs still
  // receive, must value it afresh. The compiled loop always sums the pair's parameters, so it
  // is the reference.
  Scenario s = make_problem("double-integrator");
  const Environment& env = *s.environment;
  const BoxSpace joint = product(env.observation_space(), env.action_space());
  TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = {8, 8, 4};
  SarsaParams p;
  p.search.count = 9;
  SarsaAgent compiled(std::make_unique<Cmac>(joint, cp), env.observation_space(), env.action_space(), p, 3);
  SarsaAgent generic(std::make_unique<Cmac>(joint, cp), env.observation_space(), env.action_space(), p, 3,
                     SarsaAgent::Loop::Generic);
  REQUIRE(compiled.loop() == SarsaAgent::Loop::Compiled);
  for (SarsaAgent* agent : {&compiled, &generic}) {
    Rng rng(4, 1);
    run_episode(*s.environment, *s.task, *agent, rng);  // Q away from 0, so the values matter
  }
  REQUIRE(compiled.to_bytes() == generic.to_bytes());
  const std::string before = compiled.to_bytes();
  Eigen::VectorXd z = 0.5 * (env.observation_space().low() + env.observation_space().high());
  Eigen::VectorXd u_a(env.action_space().dim()), u_b(u_a.size());
  compiled.start(z, u_a);
  generic.start(z, u_b);
  for (int t = 0; t < 8; ++t) {
    const bool learn = t != 3;  // the pair begun at step 3 is begun frozen
    compiled.set_learning(learn);
    generic.set_learning(learn);
    z(0) += 0.05;
    compiled.step(-0.1, z, u_a);
    generic.step(-0.1, z, u_b);
    REQUIRE(u_a == u_b);
  }
  compiled.end(-0.1, z, Outcome::Terminated);
  generic.end(-0.1, z, Outcome::Terminated);
  CHECK(compiled.to_bytes() != before);
  CHECK(compiled.to_bytes() == generic.to_bytes());
}

TEST_CASE("sarsa: the compiled CMAC loop gives the generic loop's numbers bit for bit", "[unit]") {
  using Loop = SarsaAgent::Loop;
  TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = {8, 8, 4};
  SarsaParams p;
  p.search.count = 9;
  SECTION("greedy, replacing traces") {
    p.search.exploration = ExplorationKind::Greedy;
    expect_same_loops("double-integrator", cp, p, {}, Loop::Compiled);
    expect_same_loops("pendulum", cp, p, {}, Loop::Compiled);
  }
  SECTION("epsilon-greedy, accumulating traces, discounting, both schedules, skewed inputs") {
    p.search.exploration = ExplorationKind::EpsilonGreedy;
    p.search.epsilon = 0.2;
    p.traces = TraceKind::Accumulating;
    p.gamma = 0.95;
    p.alpha_decay = 10.0;
    p.exploration_half_life = 8.0;
    const Skewing skew({SkewMap::power(0.5, 2.0), SkewMap::power(0.5, 2.0), SkewMap()});
    expect_same_loops("double-integrator", cp, p, skew, Loop::Compiled);
    expect_same_loops("pendulum", cp, p, skew, Loop::Compiled);
  }
  SECTION("Boltzmann, uniform offsets, more candidates") {
    p.search.exploration = ExplorationKind::Boltzmann;
    p.search.temperature = 0.05;
    p.search.count = 40;
    cp.offsets = TileOffsets::uniform;
    cp.tilings = 5;
    expect_same_loops("double-integrator", cp, p, {}, Loop::Compiled);
  }
  SECTION("configurations without a compiled path run the generic loop") {
    TileCoderParams hashed = cp;
    hashed.storage = TileStorage::hashed;
    hashed.hash_size = 4096;
    expect_same_loops("double-integrator", hashed, p, {}, Loop::Generic);
    SarsaParams refined = p;
    refined.search.refine_iterations = 2;
    expect_same_loops("double-integrator", cp, refined, {}, Loop::Generic);
    SarsaParams random = p;
    random.search.candidates = CandidateKind::Random;
    expect_same_loops("double-integrator", cp, random, {}, Loop::Generic);
  }
}
