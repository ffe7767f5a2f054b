// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// SINS and the adaptive baselines (thesis ch. 5): candidates, the hand-written cases, learning
// momentum's steps, freezing, deterministic reduced runs of every agent through the runner,
// and a measured level of SINS after training.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "lara/core/binary_io.hpp"
#include "lara/core/episode.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/nav/adaptive_schemas.hpp"
#include "lara/nav/sins.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/world.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

// A reduced chapter-5 experiment: `trials` over the world sequence, no output folder.
ExperimentSpec navigation_spec(const std::string& agent, const std::string& agent_keys, const std::string& sequence,
                               int trials, int replications, double clutter = 0.1) {
  const std::string text = "[experiment]\ntrials = " + std::to_string(trials) +
                           "\nreplications = " + std::to_string(replications) +
                           "\nseed = 3\n[problem]\nname = \"rover-navigation\"\nclutter = " + std::to_string(clutter) +
                           "\nworld_sequence = " + sequence + "\n[agent]\nname = \"" + agent + "\"\n" + agent_keys;
  return load_experiment(Config::parse_string(text, "reduced.toml"));
}

double solved(const std::vector<TrialRecord>& rows, int first_trial) {
  double n = 0, s = 0;
  for (const TrialRecord& r : rows) {
    if (r.trial < first_trial) continue;
    ++n;
    s += r.metrics.at(0);
  }
  return s / n;
}

// A sensation of a rover at p with the goal at g and every ray at `range`.
Eigen::VectorXd sensation(const RoverObservationLayout& l, Eigen::Vector2d p, Eigen::Vector2d g, double range) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(l.size);
  z.segment(l.position, 2) = p;
  z.segment(l.goal, 2) = g - p;
  z.segment(l.rays, l.ray_count).setConstant(range);
  return z;
}

}  // namespace

TEST_CASE("sins: the candidates are the product of the level lists", "[unit]") {
  SinsParams p;
  p.goal_levels = {0.5, 1.0};
  p.obstacle_levels = {0.3};
  p.sphere_levels = {1.0, 1.5, 2.0};
  p.noise_levels = {0.2, 0.4};
  p.noise_persistence = 7;
  const std::vector<MotorSchemaParams> c = sins_candidates(p);
  REQUIRE(c.size() == 12u);
  CHECK(c[0].goal_gain == 0.5);
  CHECK(c[0].sphere_of_influence == 1.0);
  CHECK(c[0].noise_gain == 0.2);
  CHECK(c[1].noise_gain == 0.4);
  CHECK(c[2].sphere_of_influence == 1.5);
  CHECK(c[6].goal_gain == 1.0);
  CHECK(c[11].goal_gain == 1.0);
  CHECK(c[11].sphere_of_influence == 2.0);
  CHECK(c[11].noise_gain == 0.4);
  for (const MotorSchemaParams& m : c) CHECK(m.noise_persistence == 7);
  CHECK(sins_candidates(SinsParams{}).size() == 16u);
}

TEST_CASE("sins: bad parameters are refused naming the field", "[unit]") {
  SinsParams p;
  p.goal_levels = {};
  CHECK_THROWS_WITH(p.validate(), Contains("goal_levels") && Contains("1 to 16"));
  p = SinsParams{};
  p.noise_levels = {0.0, 0.0};
  CHECK_THROWS_WITH(p.validate(), Contains("noise_levels"));
  p = SinsParams{};
  p.period = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("period"));
  p = SinsParams{};
  p.cases.window = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("window"));
}

TEST_CASE("hand cases: a dozen named cases, tried in order, the last always applies", "[unit]") {
  const std::vector<HandCase>& cases = hand_cases();
  REQUIRE(cases.size() == 12u);
  const auto pick = [&](NavigationSignals s, double goal_distance) {
    for (const HandCase& c : cases) {
      if (c.applies(s, goal_distance)) return c.name;
    }
    return std::string("none");
  };
  CHECK(pick({0.5, 0.05, 0.0, 0.0}, 10.0) == "box-canyon");
  CHECK(pick({0.1, 0.05, 0.0, 0.0}, 10.0) == "no-movement");
  CHECK(pick({0.5, 0.05, 0.0, 0.0}, 1.0) == "goal-near");
  CHECK(pick({0.0, 0.9, 0.9, 0.9}, 10.0) == "clear-to-goal");
  CHECK(pick({0.15, 0.9, 0.9, 0.2}, 10.0) == "clear-field");
  CHECK(pick({0.5, 0.6, 0.9, 0.2}, 10.0) == "squeezing");
  CHECK(pick({0.3, 0.6, 0.9, 0.0}, 10.0) == "hugging");
  CHECK(pick({0.3, 0.6, 0.2, 0.0}, 10.0) == "wandering");
  CHECK(pick({0.3, 0.9, 0.9, -0.5}, 10.0) == "retreating");
  CHECK(pick({0.25, 0.9, 0.9, 0.5}, 10.0) == "cluttered-progress");
  CHECK(pick({0.22, 0.9, 0.9, 0.15}, 10.0) == "ballooning");
  CHECK(cases.back().name == "default");
  CHECK(cases.back().applies({0.9, 0.9, 0.9, 0.9}, 0.0));
}

TEST_CASE("learning momentum: each situation nudges the parameters by its step, within the bounds", "[unit]") {
  RoverObservationLayout l;
  l.ray_count = 4;
  l.rays = 9;
  l.detections = 13;
  l.size = 13;
  l.ray_offsets = {0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469};
  LearningMomentumParams p;
  p.period = 1;
  p.signals.window = 1;
  LearningMomentumAgent agent(l, 0.1, p, 1);
  Eigen::Vector2d u;
  const Eigen::Vector2d goal(100.0, 0.0);
  agent.start(sensation(l, {0.0, 0.0}, goal, 5.0), u);
  const MotorSchemaParams first = agent.schema_params();
  CHECK(first.goal_gain == MotorSchemaParams{}.goal_gain);
  // Not moving: NoMovement.
  agent.step(0.0, sensation(l, {0.0, 0.0}, goal, 5.0), u);
  CHECK(agent.situation() == MomentumSituation::NoMovement);
  const Eigen::Vector4d s = momentum_step(MomentumSituation::NoMovement);
  CHECK(agent.schema_params().goal_gain == Approx(first.goal_gain + s(0)));
  CHECK(agent.schema_params().obstacle_gain == Approx(first.obstacle_gain + s(1)));
  CHECK(agent.schema_params().sphere_of_influence == Approx(first.sphere_of_influence + s(2)));
  CHECK(agent.schema_params().noise_gain == Approx(first.noise_gain + s(3)));
  // Full speed towards the goal (0.1 m per 0.1 s): Progress, many times: gains reach the bounds.
  for (int t = 1; t <= 40; ++t) agent.step(0.0, sensation(l, {0.1 * t, 0.0}, goal, 5.0), u);
  CHECK(agent.situation() == MomentumSituation::Progress);
  CHECK(agent.schema_params().goal_gain == p.upper(0));
  CHECK(agent.schema_params().obstacle_gain == p.lower(1));
  CHECK(agent.schema_params().noise_gain == p.lower(3));
  // Moving sideways among obstacles: BlockedByObstacles.
  agent.step(0.0, sensation(l, {4.0, 0.1}, goal, 0.5), u);
  CHECK(agent.situation() == MomentumSituation::BlockedByObstacles);
}

TEST_CASE("sins: after learning_trials the library and its values stay as they are", "[unit][box2d]") {
  WorldGeneratorParams g;
  g.clutter = 0.1;
  RoverWorld world(generate_world(g, 11));
  NavigationTask task(world);
  SinsParams p;
  p.learning_trials = 2;
  SinsAgent agent(world.observation_layout(), world.decision_interval(), p, 5);
  for (int t = 1; t <= 2; ++t) {
    Rng rng(9, static_cast<std::uint64_t>(t));
    run_episode(world, task, agent, rng);
    CHECK(agent.learning());
  }
  const CasePerception& cp = agent.perception();
  REQUIRE(cp.case_count() > 0);
  std::vector<Eigen::VectorXd> values, inputs;
  for (int c = 0; c < cp.case_count(); ++c) {
    values.push_back(cp.values(c, 0));
    inputs.push_back(cp.input(c, 0));
  }
  const std::size_t positions = cp.positions();
  for (int t = 3; t <= 4; ++t) {
    Rng rng(9, static_cast<std::uint64_t>(t));
    run_episode(world, task, agent, rng);
    CHECK_FALSE(agent.learning());
  }
  CHECK(cp.positions() == positions);
  for (int c = 0; c < cp.case_count(); ++c) {
    CHECK(cp.values(c, 0) == values[static_cast<std::size_t>(c)]);
    CHECK(cp.input(c, 0) == inputs[static_cast<std::size_t>(c)]);
  }
  CHECK(agent.trials() == 4);
}

TEST_CASE("chapter-5 agents: reduced runs through the runner repeat bit for bit", "[unit][box2d]") {
  for (const std::string agent : {"sins", "hand-cases", "learning-momentum", "motor-schemas"}) {
    INFO(agent);
    const ExperimentSpec spec = navigation_spec(agent, "", "[[0, 3], [1000, 2]]", 5, 2);
    for (int replication = 0; replication < 2; ++replication) {
      const std::vector<TrialRecord> a = run_replication(spec, replication);
      const std::vector<TrialRecord> b = run_replication(spec, replication);
      REQUIRE(a.size() == 5u);
      REQUIRE(b.size() == 5u);
      for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].steps == b[i].steps);
        CHECK(a[i].total_reward == b[i].total_reward);
        CHECK(a[i].metrics == b[i].metrics);
        CHECK(a[i].memory == b[i].memory);
      }
    }
  }
  // Different agent seeds (replications) give different trials for the learner.
  const ExperimentSpec spec = navigation_spec("sins", "", "[[0, 3]]", 3, 2);
  const std::vector<TrialRecord> r0 = run_replication(spec, 0), r1 = run_replication(spec, 1);
  bool differ = false;
  for (std::size_t i = 0; i < r0.size(); ++i) differ = differ || r0[i].total_reward != r1[i].total_reward;
  CHECK(differ);
}

TEST_CASE("sins: the case library levels off and the frozen learner solves most held-out worlds", "[integration][box2d]") {
  // Two passes over 30 training worlds at clutter 0.1, then 30 held-out worlds frozen.
  const ExperimentSpec spec =
      navigation_spec("sins", "learning_trials = 60\n", "[[0, 30], [0, 30], [1000, 30]]", 90, 1, 0.1);
  const std::vector<TrialRecord> rows = run_replication(spec, 0);
  REQUIRE(rows.size() == 90u);
  // Measured: 28 of 30 (0.933) at this seed; the fixed default schemas solve 25 of these 30
  // trials (0.833).
  CHECK(solved(rows, 61) >= 0.9);
  // Measured: 70 positions after the first pass, 85 after the second, 85 at the end (frozen);
  // at most 20 cases of 5 positions.
  CHECK(rows[29].memory >= 40u);
  CHECK(rows[59].memory - rows[29].memory < rows[29].memory);
  CHECK(rows[59].memory == rows[89].memory);
  CHECK(rows[89].memory <= 20u * 5u);
}

TEST_CASE("sins: settling cases stop the library's growth that a constant rate keeps up", "[integration][box2d]") {
  // Four passes over 30 training worlds at clutter 0.3 with room for 200 cases: the defaults'
  // constant adaptation rate, and the [agent] table of experiments/rover-sins-levelling.toml
  // (half-life 2, room for 200).
  ExperimentSpec spec =
      navigation_spec("sins", "[agent.cases]\nmax_cases = 200\n", "[[0, 30], [0, 30], [0, 30], [0, 30]]", 120, 1, 0.3);
  const auto positions_after_passes = [&spec] {
    const std::vector<TrialRecord> rows = run_replication(spec, 0);
    REQUIRE(rows.size() == 120u);
    return std::vector<std::size_t>{rows[29].memory, rows[59].memory, rows[89].memory, rows[119].memory};
  };
  // Measured: 100, 110, 140, 155 positions.
  const std::vector<std::size_t> constant = positions_after_passes();
  const std::string file = std::string(LARA_TEST_DATA_DIR) + "/../../experiments/rover-sins-levelling.toml";
  spec.agent = load_experiment_file(file).agent;
  // Measured: 89, 99, 104, 105 positions.
  const std::vector<std::size_t> settling = positions_after_passes();
  CHECK(constant[3] - constant[1] >= 30);
  CHECK(settling[3] - settling[1] <= 15);
  CHECK(settling[3] < constant[3]);
}

TEST_CASE("sins: the trap configuration escapes held-out box canyons that the defaults do not", "[integration][box2d]") {
  // Two passes over 20 training canyons, then 20 held-out canyons (150 s each), still learning:
  // SINS with its defaults, and with the [agent] table of experiments/rover-box-canyon-sins.toml.
  const std::string text =
      "[experiment]\ntrials = 60\nreplications = 1\nseed = 3\n[problem]\nname = \"rover-navigation\"\n"
      "scenery = \"box-canyon\"\nclutter = 0.05\ntime_limit = 1500\n"
      "world_sequence = [[0, 20], [0, 20], [1000, 20]]\n[agent]\nname = \"sins\"\n";
  ExperimentSpec spec = load_experiment(Config::parse_string(text, "trap.toml"));
  const auto held_out = [&spec] {
    const std::vector<TrialRecord> rows = run_replication(spec, 0);
    REQUIRE(rows.size() == 60u);
    return solved(rows, 41);
  };
  // Measured: 2 of 20 with the defaults.
  CHECK(held_out() <= 0.2);
  const std::string file = std::string(LARA_TEST_DATA_DIR) + "/../../experiments/rover-box-canyon-sins.toml";
  spec.agent = load_experiment_file(file).agent;
  // Measured: 19 of 20 with the trap configuration.
  CHECK(held_out() >= 0.85);
}

TEST_CASE("case perception: a saved library loads back to the same bytes and the same behaviour", "[unit]") {
  CasePerceptionParams p;
  p.window = 3;
  p.max_case_length = 6;
  p.max_cases = 12;
  p.match_threshold = 0.3;
  p.keep_threshold = 0.3;
  CasePerception a(2, 1, 3, p);
  Rng rng(4, 0);
  const auto walk = [&](CasePerception& cp, int steps, Rng& r) {
    std::vector<CaseMatch> matches;
    cp.begin();
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    for (int t = 0; t < steps; ++t) {
      x += Eigen::Vector2d(r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3));
      matches.push_back(cp.observe(x));
      cp.learn(Eigen::VectorXd::Constant(1, static_cast<double>(t)));
      if (cp.match().case_index >= 0) cp.values(cp.match().case_index, cp.match().position)(t % 3) += 0.5;
    }
    return matches;
  };
  walk(a, 200, rng);
  REQUIRE(a.case_count() > 3);
  const std::string bytes = a.to_bytes();
  CasePerception b = CasePerception::from_bytes(bytes);
  CHECK(b.to_bytes() == bytes);
  CHECK(b.case_count() == a.case_count());
  CHECK(b.positions() == a.positions());
  // After begin() both match, learn and write the same.
  Rng r1(9, 1), r2(9, 1);
  const std::vector<CaseMatch> ma = walk(a, 100, r1), mb = walk(b, 100, r2);
  for (std::size_t t = 0; t < ma.size(); ++t) {
    CHECK(ma[t].case_index == mb[t].case_index);
    CHECK(ma[t].position == mb[t].position);
    CHECK(ma[t].distance == mb[t].distance);
  }
  CHECK(a.to_bytes() == b.to_bytes());

  SECTION("every truncation and damaged checksums are refused") {
    for (std::size_t n = 0; n < bytes.size(); n += 7) {
      CHECK_THROWS_AS(CasePerception::from_bytes(bytes.substr(0, n)), std::runtime_error);
    }
    for (std::size_t i = 20; i < bytes.size(); i += 53) {
      std::string damaged = bytes;
      damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
      CHECK_THROWS_AS(CasePerception::from_bytes(damaged), std::runtime_error);
    }
  }
  SECTION("well-formed containers with broken contents name what is wrong") {
    // Format 1 has no half-life and no adaptation counts; format 2 has both (`counts` of them
    // per case, its length when right).
    const auto payload = [](std::uint32_t version, std::uint32_t length, std::size_t inputs, double value,
                            double half_life = 2.0, std::size_t counts = 2) {
      BinaryWriter w;
      w.u64(1);
      w.u64(1);
      w.u32(1);
      w.u32(2);    // window
      w.u32(4);    // max_case_length
      w.u32(3);    // max_cases
      w.f64(0.2);
      w.f64(0.2);
      w.f64(0.1);
      if (version >= 2) w.f64(half_life);
      w.u8(1);
      w.f64(0.0);
      w.u8(0);
      w.u32(1);    // one case
      w.u32(length);
      w.f64s(std::vector<double>(inputs, value));
      w.f64s(std::vector<double>(length, 0.0));
      w.f64s(std::vector<double>(length, 0.0));
      if (version >= 2) {
        for (std::size_t i = 0; i < counts; ++i) w.u32(7);
      }
      return pack_binary(CasePerception::kKind, version, w);
    };
    for (const std::uint32_t version : {1u, 2u}) {
      CAPTURE(version);
      CHECK_NOTHROW(CasePerception::from_bytes(payload(version, 2, 2, 0.5)));
      CHECK_THROWS_WITH(CasePerception::from_bytes(payload(version, 5, 5, 0.5)), Contains("case 0 has length 5"));
      CHECK_THROWS_WITH(CasePerception::from_bytes(payload(version, 2, 3, 0.5)), Contains("case 0 has 3 inputs"));
      CHECK_THROWS_WITH(CasePerception::from_bytes(payload(version, 2, 2, NAN)), Contains("non-finite"));
    }
    // A version-1 library adapted at its constant rate: it loads with half-life 0.
    CHECK(CasePerception::from_bytes(payload(1, 2, 2, 0.5)).params().adaptation_half_life == 0.0);
    CHECK(CasePerception::from_bytes(payload(2, 2, 2, 0.5)).params().adaptation_half_life == 2.0);
    CHECK_THROWS_WITH(CasePerception::from_bytes(payload(2, 2, 2, 0.5, -1.0)), Contains("adaptation_half_life"));
    CHECK_THROWS_WITH(CasePerception::from_bytes(payload(2, 2, 2, 0.5, 2.0, 1)), Contains("adaptation count"));
    CHECK_THROWS_WITH(CasePerception::from_bytes(payload(2, 2, 2, 0.5, 2.0, 3)), Contains("trailing bytes"));
    CHECK_THROWS_WITH(CasePerception::from_bytes(payload(3, 2, 2, 0.5)), Contains("version"));
  }
}

TEST_CASE("sins: an agent saved between trials continues bit for bit after loading", "[unit][box2d]") {
  WorldGeneratorParams g;
  g.clutter = 0.15;
  RoverWorld world(generate_world(g, 21));
  NavigationTask task(world);
  SinsParams p;
  SinsAgent a(world.observation_layout(), world.decision_interval(), p, 8);
  for (int t = 1; t <= 3; ++t) {
    Rng rng(2, static_cast<std::uint64_t>(t));
    run_episode(world, task, a, rng);
  }
  const std::string bytes = a.to_bytes();
  SinsAgent b(world.observation_layout(), world.decision_interval(), p, 99);  // another seed: streams come from the bytes
  b.from_bytes(bytes);
  CHECK(b.to_bytes() == bytes);
  CHECK(b.trials() == 3);
  for (int t = 4; t <= 5; ++t) {
    Rng r1(2, static_cast<std::uint64_t>(t)), r2(2, static_cast<std::uint64_t>(t));
    const EpisodeResult ra = run_episode(world, task, a, r1);
    const EpisodeResult rb = run_episode(world, task, b, r2);
    CHECK(ra.steps == rb.steps);
    CHECK(ra.total_reward == rb.total_reward);
  }
  CHECK(a.to_bytes() == b.to_bytes());

  // Another candidate set: refused, and the agent keeps its state.
  SinsParams other = p;
  other.noise_levels = {0.3};
  SinsAgent c(world.observation_layout(), world.decision_interval(), other, 8);
  const std::string before = c.to_bytes();
  CHECK_THROWS_WITH(c.from_bytes(bytes), Contains("candidate count"));
  CHECK(c.to_bytes() == before);
  // Not during a trial.
  Eigen::Vector2d u;
  Eigen::VectorXd z(world.observation_space().dim());
  Rng rng(5);
  Eigen::VectorXd x(RoverStateIndex::size);
  task.initial_state(rng, x);
  world.reset(x, rng);
  world.observe(z);
  a.start(z, u);
  CHECK_THROWS_WITH(a.to_bytes(), Contains("between trials"));
  a.end(0.0, z, Outcome::Truncated);
  CHECK_NOTHROW(a.to_bytes());
}
