// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The cost of a SINS decision against the world's own decision step (docs/results-chapter5.md,
// "Benchmark"). Baseline: RoverWorld::step + observe at clutter 0.2 (Box2D physics, 16 Box2D
// rays, noise, odometry) under the motor schemas' command. Contenders: SinsAgent::step on
// recorded sensations of that world with a full library of 100 cases, choosing every decision
// (period 1: signals, matching over the library's k-d tree, selection, case learning and the
// SARSA(lambda) update each time) and at the default period of 5 decisions; and the fixed
// motor-schema agent's step.
#include <benchmark/benchmark.h>

#include <vector>

#include "lara/core/episode.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/nav/sins.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/world.hpp"

#include "ratio_report.hpp"

namespace {

lara::WorldLayout bench_world() {
  lara::WorldGeneratorParams g;
  g.clutter = 0.2;
  return lara::generate_world(g, 3);
}

// Sensations and rewards of a few trials of the fixed schemas in the benchmark's world.
struct Recording {
  std::vector<Eigen::VectorXd> z;
  std::vector<double> reward;
};

const Recording& recording() {
  static const Recording r = [] {
    Recording out;
    lara::RoverWorld world(bench_world());
    lara::NavigationTask task(world);
    lara::SchemaAgent agent(world, lara::MotorSchemaParams{}, 1);
    for (int trial = 0; trial < 4; ++trial) {
      lara::Rng rng(7, static_cast<std::uint64_t>(trial));
      lara::TrajectoryRecorder rec;
      lara::EpisodeOptions options;
      options.recorder = &rec;
      lara::run_episode(world, task, agent, rng, options);
      for (int t = 0; t <= rec.steps(); ++t) {
        out.z.push_back(rec.observation(t));
        out.reward.push_back(t > 0 ? rec.reward(t - 1) : 0.0);
      }
    }
    return out;
  }();
  return r;
}

// A SINS agent whose library holds `cases` cases: low thresholds make it create one whenever the
// history is new, over the recorded sensations, until the library is full; then the thresholds
// SINS runs with are put back.
lara::SinsAgent full_agent(int cases, int period) {
  lara::RoverWorld world(bench_world());
  lara::SinsParams p;
  p.period = period;
  p.cases.max_cases = cases;
  const lara::CasePerceptionParams running = p.cases;
  p.cases.match_threshold = 1e-3;
  p.cases.keep_threshold = 1e-3;
  lara::SinsAgent agent(world.observation_layout(), world.decision_interval(), p, 3);
  const Recording& r = recording();
  Eigen::Vector2d u;
  agent.start(r.z[0], u);
  for (std::size_t i = 1; agent.perception().case_count() < cases; ++i) {
    agent.step(r.reward[i % r.z.size()], r.z[i % r.z.size()], u);
  }
  agent.perception().set_params(running);
  return agent;
}

void BM_WorldDecision(benchmark::State& state) {
  lara::RoverWorld world(bench_world());
  lara::NavigationTask task(world);
  lara::SchemaAgent agent(world, lara::MotorSchemaParams{}, 1);
  lara::Rng rng(11);
  Eigen::VectorXd x(lara::RoverStateIndex::size), z(world.observation_space().dim());
  Eigen::Vector2d u;
  task.initial_state(rng, x);
  world.reset(x, rng);
  world.observe(z);
  agent.start(z, u);
  int t = 0;
  for (auto _ : state) {
    world.step(u);
    world.observe(z);
    state.PauseTiming();
    agent.step(0.0, z, u);
    if (++t == 500 || task.is_terminal(world.state())) {
      t = 0;
      task.initial_state(rng, x);
      world.reset(x, rng);
      world.observe(z);
      agent.start(z, u);
    }
    state.ResumeTiming();
  }
}
BENCHMARK(BM_WorldDecision);

void sins_decision(benchmark::State& state, int period) {
  lara::SinsAgent agent = full_agent(static_cast<int>(state.range(0)), period);
  const Recording& r = recording();
  Eigen::Vector2d u;
  agent.start(r.z[0], u);
  std::size_t i = 1;
  for (auto _ : state) {
    agent.step(r.reward[i], r.z[i], u);
    benchmark::DoNotOptimize(u.data());
    if (++i == r.z.size()) i = 1;
  }
  state.counters["cases"] = agent.perception().case_count();
}

void BM_SinsDecisionEveryStep(benchmark::State& state) { sins_decision(state, 1); }
BENCHMARK(BM_SinsDecisionEveryStep)->Arg(100);

void BM_SinsDecisionPeriod5(benchmark::State& state) { sins_decision(state, 5); }
BENCHMARK(BM_SinsDecisionPeriod5)->Arg(100);

void BM_SchemaDecision(benchmark::State& state) {
  lara::RoverWorld world(bench_world());
  lara::SchemaAgent agent(world, lara::MotorSchemaParams{}, 1);
  const Recording& r = recording();
  Eigen::Vector2d u;
  agent.start(r.z[0], u);
  std::size_t i = 1;
  for (auto _ : state) {
    agent.step(r.reward[i], r.z[i], u);
    benchmark::DoNotOptimize(u.data());
    if (++i == r.z.size()) i = 1;
  }
}
BENCHMARK(BM_SchemaDecision);

}  // namespace

int main(int argc, char** argv) {
  lara::bench::Summary summary;
  summary.ratios("ratio to the world's decision step (baseline)", "BM_WorldDecision",
                 {"BM_SinsDecisionEveryStep/100", "BM_SinsDecisionPeriod5/100", "BM_SchemaDecision"});
  return lara::bench::run(argc, argv, summary);
}
