// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Save/load of the agents: a loaded agent continues learning bit for bit like the saved one, and
// bad bytes raise std::runtime_error naming the problem with the agent unchanged.
#include <catch2/catch.hpp>

#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/lookahead.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/learn/sarsa.hpp"
#include "lara/sim/double_integrator.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

using QFactory = std::function<std::unique_ptr<Approximator>(const BoxSpace&)>;

std::unique_ptr<Approximator> cmac(const BoxSpace& b, TileStorage storage = TileStorage::dense) {
  TileCoderParams p;
  p.tilings = 4;
  p.resolution = {6};
  p.storage = storage;
  p.hash_size = 512;  // collisions on purpose
  return std::make_unique<Cmac>(b, p);
}

SarsaParams exploring(CandidateKind candidates = CandidateKind::Grid) {
  SarsaParams p;
  p.alpha = 0.3;
  p.lambda = 0.8;
  p.search.candidates = candidates;
  p.search.count = 5;
  p.search.epsilon = 0.2;  // the generator decides actions, so its state must be restored
  return p;
}

SarsaAgent sarsa(const Scenario& s, const QFactory& q, const SarsaParams& p, std::uint64_t seed) {
  const BoxSpace& obs = s.environment->observation_space();
  const BoxSpace& act = s.environment->action_space();
  return SarsaAgent(q(product(obs, act)), obs, act, p, seed);
}

struct Trials {
  std::vector<int> steps;
  std::vector<double> rewards;
  bool operator==(const Trials& o) const { return steps == o.steps && rewards == o.rewards; }
};

// Trials first..last, trial t from Rng(11, t).
Trials run(Agent& agent, Scenario& s, int first, int last) {
  Trials out;
  for (int t = first; t <= last; ++t) {
    Rng rng(11, static_cast<std::uint64_t>(t));
    const EpisodeResult r = run_episode(*s.environment, *s.task, agent, rng);
    out.steps.push_back(r.steps);
    out.rewards.push_back(r.total_reward);
  }
  return out;
}

std::string temp_path(const char* name) { return std::string("lara_test_agent_io_") + name + ".bin"; }

LookaheadParams lookahead_params() {
  LookaheadParams p;
  p.alpha = 0.3;
  p.gamma = 0.98;
  p.horizon = 3;
  p.search.count = 5;
  p.search.epsilon = 0.1;
  return p;
}

LookaheadAgent learned_lookahead(const Scenario& s, std::uint64_t seed, LookaheadParams p = lookahead_params()) {
  const BoxSpace& obs = s.environment->observation_space();
  const BoxSpace& act = s.environment->action_space();
  return LookaheadAgent(cmac(obs), std::make_unique<LearnedTransitionModel>(obs, act), obs, act, p, seed);
}

}  // namespace

TEST_CASE("agent io: rng state round-trips through a sarsa agent's bytes", "[unit]") {
  // The most direct check of the generator: with pure exploration (epsilon = 1), every action
  // comes from the generator, so a wrong restore shows in the first decision.
  Scenario s = make_problem("double-integrator");
  SarsaParams p = exploring();
  p.search.epsilon = 1.0;
  SarsaAgent a = sarsa(s, [](const BoxSpace& b) { return cmac(b); }, p, 1);
  run(a, s, 1, 2);
  SarsaAgent b = sarsa(s, [](const BoxSpace& b) { return cmac(b); }, p, 2);
  CHECK_FALSE(run(a, s, 3, 3) == Trials{});
  b.from_bytes(a.to_bytes());
  CHECK(run(a, s, 4, 5) == run(b, s, 4, 5));
}

TEST_CASE("agent io: a loaded sarsa agent continues learning bit for bit", "[unit]") {
  struct Case {
    const char* name;
    QFactory q;
    CandidateKind candidates;
  };
  const std::vector<Case> cases = {
      {"lookup table",
       [](const BoxSpace& b) {
         LookupTableParams p;
         p.resolution = {8};
         return std::make_unique<LookupTable>(b, p);
       },
       CandidateKind::Grid},
      {"dense cmac", [](const BoxSpace& b) { return cmac(b); }, CandidateKind::Grid},
      {"dense cmac, random candidates", [](const BoxSpace& b) { return cmac(b); }, CandidateKind::Random},
      {"hashed cmac", [](const BoxSpace& b) { return cmac(b, TileStorage::hashed); }, CandidateKind::Grid},
      {"instance-based, evicting",
       [](const BoxSpace& b) {
         InstanceBasedParams p;
         p.k = 4;
         p.rho = 0.1;
         p.max_cases = 60;  // full within the first trial: eviction is part of what is saved
         return std::make_unique<InstanceBased>(b, p);
       },
       CandidateKind::Grid},
      {"case-based",
       [](const BoxSpace& b) {
         CaseBasedParams p;
         p.cases = 64;
         p.k = 4;
         return std::make_unique<CaseBased>(b, p);
       },
       CandidateKind::Grid},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      Scenario s = make_problem("double-integrator");
      const SarsaParams p = exploring(c.candidates);
      SarsaAgent original = sarsa(s, c.q, p, 7);
      run(original, s, 1, 3);
      const std::string bytes = original.to_bytes();

      // A fresh agent of the same shape with another seed: everything must come from the bytes.
      SarsaAgent loaded = sarsa(s, c.q, p, 99);
      loaded.from_bytes(bytes);
      CHECK(loaded.to_bytes() == bytes);
      CHECK(loaded.q().to_bytes() == original.q().to_bytes());

      // The control: the fresh agent without the bytes behaves differently (the check can fail).
      SarsaAgent fresh = sarsa(s, c.q, p, 99);
      const Trials fresh_trials = run(fresh, s, 4, 6);

      const Trials a = run(original, s, 4, 6), b = run(loaded, s, 4, 6);
      CHECK(a == b);
      CHECK_FALSE(a == fresh_trials);
      CHECK(original.q().to_bytes() == loaded.q().to_bytes());
      CHECK(original.to_bytes() == loaded.to_bytes());
      CHECK(original.memory_size() == loaded.memory_size());
    }
  }
}

TEST_CASE("agent io: sarsa save and load through a file, with the learning flag", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const QFactory q = [](const BoxSpace& b) { return cmac(b); };
  SarsaAgent original = sarsa(s, q, exploring(), 3);
  run(original, s, 1, 2);
  original.set_learning(false);
  const std::string path = temp_path("sarsa");
  original.save(path);
  SarsaAgent loaded = sarsa(s, q, exploring(), 4);
  CHECK(loaded.learning());
  loaded.load(path);
  std::remove(path.c_str());
  CHECK_FALSE(loaded.learning());
  CHECK(run(original, s, 3, 4) == run(loaded, s, 3, 4));
  CHECK(original.q().to_bytes() == loaded.q().to_bytes());
  CHECK_THROWS_WITH(loaded.load(path), Contains(path));
}

TEST_CASE("agent io: sarsa refuses to save during a trial", "[unit]") {
  Scenario s = make_problem("double-integrator");
  SarsaAgent a = sarsa(s, [](const BoxSpace& b) { return cmac(b); }, exploring(), 3);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2), u(1);
  a.start(z, u);
  CHECK(a.in_trial());
  CHECK_THROWS_AS(a.to_bytes(), std::invalid_argument);
  CHECK_THROWS_WITH(a.to_bytes(), Contains("during a trial"));
  a.step(-1.0, z, u);
  a.end(-1.0, z, Outcome::Truncated);
  CHECK_FALSE(a.in_trial());
  CHECK_NOTHROW(a.to_bytes());
}

TEST_CASE("agent io: bad sarsa bytes raise runtime_error naming the problem, agent unchanged", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const QFactory q = [](const BoxSpace& b) { return cmac(b); };
  SarsaAgent source = sarsa(s, q, exploring(), 3);
  run(source, s, 1, 1);
  const std::string good = source.to_bytes();

  SarsaAgent target = sarsa(s, q, exploring(), 5);
  run(target, s, 1, 2);
  const std::string before = target.to_bytes();
  const auto rejects = [&](SarsaAgent& agent, const std::string& bytes, const std::string& needle) {
    const std::string was = agent.to_bytes();
    CHECK_THROWS_AS(agent.from_bytes(bytes), std::runtime_error);
    CHECK_THROWS_WITH(agent.from_bytes(bytes), Contains(needle));
    CHECK(agent.to_bytes() == was);
  };

  SECTION("truncated") {
    for (std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{30}, good.size() / 2, good.size() - 1}) {
      rejects(target, good.substr(0, n), "bytes");
    }
  }
  SECTION("corrupted") {
    std::string bad = good;
    bad[bad.size() / 2] ^= 0x10;
    rejects(target, bad, "checksum");
  }
  SECTION("foreign: an approximator's bytes") { rejects(target, source.q().to_bytes(), "sarsa-agent"); }
  SECTION("other parameters") {
    SarsaParams p = exploring();
    p.alpha = 0.25;
    SarsaAgent other = sarsa(s, q, p, 5);
    rejects(other, good, "sarsa.alpha");
    p = exploring();
    p.search.count = 7;
    SarsaAgent other_search = sarsa(s, q, p, 5);
    rejects(other_search, good, "sarsa.search.count");
  }
  SECTION("another approximator shape or kind") {
    SarsaAgent finer = sarsa(s, [](const BoxSpace& b) {
      TileCoderParams p;
      p.tilings = 4;
      p.resolution = {7};
      return std::make_unique<Cmac>(b, p);
    }, exploring(), 5);
    rejects(finer, good, "Q approximator");
    SarsaAgent table = sarsa(s, [](const BoxSpace& b) { return std::make_unique<LookupTable>(b); }, exploring(), 5);
    rejects(table, good, "Q approximator");
  }
  SECTION("other observation bounds") {
    Scenario wide = make_problem("double-integrator");
    const BoxSpace obs = BoxSpace::cube(2, -3.0, 3.0), &act = wide.environment->action_space();
    SarsaAgent other(cmac(product(obs, act)), obs, act, exploring(), 5);
    rejects(other, good, "observations");
  }
  SECTION("a newer format version") {
    BinaryWriter empty;
    rejects(target, pack_binary(SarsaAgent::kKind, SarsaAgent::kFormatVersion + 1, empty), "version");
  }
  SECTION("a valid container with a corrupt payload") {
    BinaryWriter w;
    w.u64(2);
    rejects(target, pack_binary(SarsaAgent::kKind, SarsaAgent::kFormatVersion, w), "observations");
  }
  CHECK(target.to_bytes() == before);
}

TEST_CASE("agent io: a loaded lookahead agent with a learned model continues bit for bit", "[unit]") {
  Scenario s = make_problem("double-integrator");
  LookaheadAgent original = learned_lookahead(s, 2);
  run(original, s, 1, 4);
  REQUIRE(original.model().size() > 50);
  const std::string bytes = original.to_bytes();

  LookaheadAgent loaded = learned_lookahead(s, 9);
  loaded.from_bytes(bytes);
  CHECK(loaded.model().size() == original.model().size());
  CHECK(loaded.to_bytes() == bytes);

  LookaheadAgent fresh = learned_lookahead(s, 9);
  const Trials fresh_trials = run(fresh, s, 5, 7);
  const Trials a = run(original, s, 5, 7), b = run(loaded, s, 5, 7);
  CHECK(a == b);
  CHECK_FALSE(a == fresh_trials);
  CHECK(original.value_function().to_bytes() == loaded.value_function().to_bytes());
  CHECK(original.to_bytes() == loaded.to_bytes());

  const std::string path = temp_path("lookahead");
  original.save(path);
  LookaheadAgent from_file = learned_lookahead(s, 1);
  from_file.load(path);
  std::remove(path.c_str());
  CHECK(from_file.to_bytes() == original.to_bytes());
}

TEST_CASE("agent io: the learned model round-trips and predicts the same", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const BoxSpace& obs = s.environment->observation_space();
  const BoxSpace& act = s.environment->action_space();
  LearnedTransitionModel model(obs, act);
  Rng rng(4);
  Eigen::VectorXd x(2), u(1), xn(2);
  for (int i = 0; i < 300; ++i) {
    x = obs.sample(rng);
    u = act.sample(rng);
    xn = x + 0.01 * Eigen::Vector2d(rng.normal(), rng.normal());
    model.observe(x, u, -x.squaredNorm(), xn, i % 17 == 0);
  }
  LearnedTransitionModel copy(obs, act);
  copy.from_bytes(model.to_bytes());
  CHECK(copy.size() == model.size());
  CHECK(copy.to_bytes() == model.to_bytes());
  Eigen::VectorXd p1(2), p2(2);
  int predicted = 0;
  for (int i = 0; i < 200; ++i) {
    x = obs.sample(rng);
    u = act.sample(rng);
    ModelOutcome o1, o2;
    const bool k1 = model.predict(x, u, p1, o1), k2 = copy.predict(x, u, p2, o2);
    REQUIRE(k1 == k2);
    if (!k1) continue;
    ++predicted;
    REQUIRE(p1 == p2);
    REQUIRE(o1.reward == o2.reward);
    REQUIRE(o1.terminal == o2.terminal);
  }
  CHECK(predicted > 20);

  // Other parameters, truncation: runtime_error naming it, the model unchanged.
  LearnedModelParams other;
  other.k = 3;
  LearnedTransitionModel other_model(obs, act, other);
  CHECK_THROWS_WITH(other_model.from_bytes(model.to_bytes()), Contains("learned_model.k"));
  CHECK(other_model.size() == 0);
  const std::string bytes = model.to_bytes();
  CHECK_THROWS_AS(copy.from_bytes(bytes.substr(0, bytes.size() - 9)), std::runtime_error);
  CHECK(copy.to_bytes() == bytes);
}

TEST_CASE("agent io: a known model is stored as a marker and must be present when loading", "[unit]") {
  Scenario s = make_problem("double-integrator");
  Scenario scratch = make_problem("double-integrator");
  const BoxSpace& obs = s.environment->observation_space();
  const BoxSpace& act = s.environment->action_space();
  const auto known = [&](std::uint64_t seed) {
    return LookaheadAgent(cmac(obs), std::make_unique<KnownTransitionModel>(*scratch.environment, *scratch.task), obs,
                          act, lookahead_params(), seed);
  };
  LookaheadAgent original = known(1);
  run(original, s, 1, 2);
  LookaheadAgent loaded = known(5);
  loaded.from_bytes(original.to_bytes());
  CHECK(run(original, s, 3, 4) == run(loaded, s, 3, 4));
  CHECK(original.value_function().to_bytes() == loaded.value_function().to_bytes());

  // Known bytes into a learned-model agent and the other way round: clear errors, unchanged.
  LookaheadAgent learned = learned_lookahead(s, 1);
  run(learned, s, 1, 1);
  const std::string learned_before = learned.to_bytes();
  CHECK_THROWS_AS(learned.from_bytes(original.to_bytes()), std::runtime_error);
  CHECK_THROWS_WITH(learned.from_bytes(original.to_bytes()), Contains("KnownTransitionModel"));
  CHECK(learned.to_bytes() == learned_before);
  const std::string known_before = loaded.to_bytes();
  CHECK_THROWS_WITH(loaded.from_bytes(learned_before), Contains("LearnedTransitionModel"));
  CHECK(loaded.to_bytes() == known_before);
  // Another horizon is another shape.
  LookaheadParams p = lookahead_params();
  p.horizon = 2;
  LookaheadAgent other = learned_lookahead(s, 1, p);
  CHECK_THROWS_WITH(other.from_bytes(learned_before), Contains("lookahead.horizon"));
  // A lookahead agent refuses to save during a trial.
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2), u(1);
  other.start(z, u);
  CHECK_THROWS_AS(other.to_bytes(), std::invalid_argument);
  other.end(0.0, z, Outcome::Truncated);
  CHECK_NOTHROW(other.to_bytes());
}

TEST_CASE("agent io: an lqr agent saves its problem and decision counter, in a trial too", "[unit]") {
  Scenario s = make_problem("double-integrator");
  const FiniteHorizonLqr lqr(lqr_problem(*s.find<LinearQuadratic>()));
  LqrAgent original(lqr);
  Eigen::VectorXd z(2), u(1), u2(1);
  z << 0.5, -0.2;
  original.start(z, u);
  for (int i = 0; i < 5; ++i) original.step(0.0, z, u);
  REQUIRE(original.decisions() == 6);

  // Into an agent of another problem with the same dimensions: the problem and counter follow.
  LqrProblem p = lqr.problem();
  p.horizon = 3;
  p.R *= 10.0;
  LqrAgent loaded{FiniteHorizonLqr(p)};
  loaded.from_bytes(original.to_bytes());
  CHECK(loaded.decisions() == 6);
  CHECK(loaded.lqr().horizon() == lqr.horizon());
  CHECK(loaded.to_bytes() == original.to_bytes());
  for (int i = 0; i < 5; ++i) {
    original.step(0.0, z, u);
    loaded.step(0.0, z, u2);
    REQUIRE(u == u2);
  }

  // Other dimensions, corruption: runtime_error, unchanged.
  LqrProblem small;
  small.A = Eigen::MatrixXd::Identity(1, 1);
  small.B = Eigen::MatrixXd::Identity(1, 1);
  small.Q = Eigen::MatrixXd::Identity(1, 1);
  small.R = Eigen::MatrixXd::Identity(1, 1);
  LqrAgent tiny{FiniteHorizonLqr(small)};
  const std::string tiny_before = tiny.to_bytes();
  CHECK_THROWS_WITH(tiny.from_bytes(original.to_bytes()), Contains("shape mismatch"));
  CHECK(tiny.to_bytes() == tiny_before);
  std::string bad = original.to_bytes();
  bad[bad.size() - 20] ^= 1;
  CHECK_THROWS_WITH(loaded.from_bytes(bad), Contains("checksum"));
  // A problem the recursion rejects (R = -I) inside a valid container.
  LqrProblem neg = lqr.problem();
  LqrAgent holder(lqr);
  std::string bytes = holder.to_bytes();
  neg.R = -neg.R;
  BinaryWriter w;
  w.u64(2);
  w.u64(1);
  for (const Eigen::MatrixXd* m : {&neg.A, &neg.B, &neg.Q, &neg.R, &neg.Qf}) {
    w.u64(static_cast<std::uint64_t>(m->rows()));
    w.u64(static_cast<std::uint64_t>(m->cols()));
    w.f64s(m->data(), static_cast<std::size_t>(m->size()));
  }
  w.i64(neg.horizon);
  w.i64(0);
  CHECK_THROWS_WITH(holder.from_bytes(pack_binary(LqrAgent::kKind, LqrAgent::kFormatVersion, w)),
                    Contains("positive definite"));
  CHECK(holder.to_bytes() == bytes);
  // A horizon beyond lqr.horizon's limit (10^8) is refused before the recursion, which would
  // allocate two matrices per step (up to 2^31 - 1 steps was accepted; seen triaging a fuzz run).
  std::string long_horizon = holder.to_bytes();
  BinaryReader payload = unpack_binary(long_horizon, LqrAgent::kKind, LqrAgent::kFormatVersion);
  std::string raw(payload.remaining(), '\0');
  for (char& c : raw) c = static_cast<char>(payload.u8("byte"));
  BinaryWriter over;
  for (std::size_t i = 0; i + 16 < raw.size(); ++i) over.u8(static_cast<std::uint8_t>(raw[i]));
  over.i64(2147483647);
  over.i64(0);
  CHECK_THROWS_WITH(holder.from_bytes(pack_binary(LqrAgent::kKind, LqrAgent::kFormatVersion, over)),
                    Contains("lqr.horizon is 2147483647, not in [1, 100000000]"));
  CHECK(holder.to_bytes() == bytes);
}

TEST_CASE("agent io: the schedules' trial count is saved, and a loaded agent continues them bit for bit",
          "[unit]") {
  Scenario s = make_problem("double-integrator");
  SarsaParams p = exploring();
  p.alpha_decay = 3.0;
  p.exploration_half_life = 2.0;
  const QFactory q = [](const BoxSpace& b) { return cmac(b); };
  SarsaAgent original = sarsa(s, q, p, 7);
  run(original, s, 1, 3);
  CHECK(original.learning_trials() == 3);
  SarsaAgent loaded = sarsa(s, q, p, 99);
  loaded.from_bytes(original.to_bytes());
  CHECK(loaded.learning_trials() == 3);
  CHECK(loaded.current_alpha() == original.current_alpha());
  CHECK(run(original, s, 4, 8) == run(loaded, s, 4, 8));
  // Another schedule is another agent.
  SarsaParams other = p;
  other.alpha_decay = 4.0;
  SarsaAgent different = sarsa(s, q, other, 7);
  CHECK_THROWS_WITH(different.from_bytes(original.to_bytes()), Contains("sarsa.alpha_decay"));
}

TEST_CASE("agent io: a version-1 sarsa file (before the schedules) still loads, with no trials counted",
          "[unit]") {
  // tests/fuzz/corpus/binary/sarsa-1: the fuzz seed of a sarsa agent after 3 trials, written by
  // version 1 (tests/fuzz/binary_targets.cpp: kSarsa on the double integrator, agent seed 1).
  const std::string path = std::string(LARA_TEST_DATA_DIR) + "/../fuzz/corpus/binary/sarsa-1";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  REQUIRE(f != nullptr);
  std::string bytes;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) bytes.append(buffer, n);
  std::fclose(f);
  // A fuzz input's first byte picks the target; the file proper follows.
  bytes.erase(0, 1);
  REQUIRE(bytes.compare(0, 7, "LARAbin") == 0);
  REQUIRE(bytes.find("sarsa-agent") != std::string::npos);
  Scenario s = make_problem("double-integrator");
  std::unique_ptr<Agent> a = make_agent("sarsa", s,
                                        Config::parse_string("alpha = 0.3\n[search]\ncount = 3\nepsilon = 0.2\n"
                                                             "[approximator]\nkind = \"cmac\"\ntilings = 4\n"
                                                             "resolution = [6]\n",
                                                             ""),
                                        1);
  auto& agent = dynamic_cast<SarsaAgent&>(*a);
  agent.from_bytes(bytes);
  CHECK(agent.learning_trials() == 0);
  CHECK(agent.current_alpha() == 0.3);
  run(agent, s, 1, 2);
  CHECK(agent.learning_trials() == 2);
}
