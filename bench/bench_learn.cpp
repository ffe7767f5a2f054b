// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The full agent-environment step of a learning agent (issue 4): double integrator, SARSA(lambda)
// with a CMAC of 8 tilings over (p, v, u), K = 9 grid candidates, replacing traces; with the
// breakdown into its parts, each measured in the same run:
//   search      scoring the 9 candidates (9 predictions) and choosing
//   update      the TD update over the live traces, their decay, and marking the new pair
//   environment one RK4 decision of the simulator with the task's reward
//   build/release/bench/bench_learn
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>

#include "lara/approx/cmac.hpp"
#include "lara/core/episode.hpp"
#include "lara/experiment/scenarios.hpp"
#include "lara/learn/sarsa.hpp"

namespace {

std::unique_ptr<lara::SarsaAgent> make_cmac_agent(const lara::Environment& env) {
  lara::TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = {8, 8, 4};
  lara::SarsaParams p;
  p.search.count = 9;
  p.search.exploration = lara::ExplorationKind::Greedy;
  const lara::BoxSpace joint = lara::product(env.observation_space(), env.action_space());
  return std::make_unique<lara::SarsaAgent>(std::make_unique<lara::Cmac>(joint, cp), env.observation_space(),
                                            env.action_space(), p, 1);
}

// Whole learning trials; reports ns per decision.
void BM_FullStep(benchmark::State& state) {
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = make_cmac_agent(*s.environment);
  long long steps = 0;
  std::uint64_t trial = 0;
  for (auto _ : state) {
    // A fresh agent every 1000 trials: with gamma = 1 and bootstrapped truncation, a greedy
    // agent whose policy leaves a residual cost sees its values drift down without bound and,
    // after some 10^4 trials, prefers leaving the box in one step (docs/design.md, open
    // problems) -- one-decision trials would measure the per-trial overhead, not the step.
    if (trial % 1000 == 999) {
      state.PauseTiming();
      agent = make_cmac_agent(*s.environment);
      state.ResumeTiming();
    }
    lara::Rng rng(0, ++trial);
    steps += lara::run_episode(*s.environment, *s.task, *agent, rng).steps;
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["steps_per_trial"] = static_cast<double>(steps) / static_cast<double>(trial);
}
BENCHMARK(BM_FullStep)->Unit(benchmark::kMicrosecond);

void BM_Search(benchmark::State& state) {
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = make_cmac_agent(*s.environment);
  Eigen::VectorXd z(2), u(1);
  z << 0.3, -0.2;
  for (auto _ : state) {
    z(0) = -z(0);
    benchmark::DoNotOptimize(agent->greedy_action(z, u));
  }
}
BENCHMARK(BM_Search);

void BM_AgentStep(benchmark::State& state) {
  // search + update: the agent's whole share of a decision.
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = make_cmac_agent(*s.environment);
  Eigen::VectorXd z(2), u(1);
  z << 0.3, -0.2;
  agent->start(z, u);
  double p = 0.3;
  for (auto _ : state) {
    p = p > 0.9 ? -0.9 : p + 0.0137;
    z(0) = p;
    agent->step(-0.01, z, u);
  }
}
BENCHMARK(BM_AgentStep);

void BM_Environment(benchmark::State& state) {
  lara::Scenario s = lara::make_problem("double-integrator");
  lara::Environment& env = *s.environment;
  const lara::Task& task = *s.task;
  lara::Rng rng(0);
  Eigen::VectorXd x(2), u = Eigen::VectorXd::Constant(1, 0.1), prev(2);
  x << 0.1, 0.0;
  env.reset(x, rng);
  for (auto _ : state) {
    prev = env.state();
    env.step(u);
    benchmark::DoNotOptimize(task.reward(prev, u, env.state()));
    if (task.is_terminal(env.state())) env.reset(x, rng);
  }
}
BENCHMARK(BM_Environment);

class BreakdownReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    // CPU time, so that other processes on the machine do not inflate the figures.
    for (const auto& run : runs) {
      const double cpu_ns = run.GetAdjustedCPUTime() * (run.time_unit == benchmark::kMicrosecond ? 1e3 : 1.0);
      const auto it = run.counters.find("steps");
      const double per_iteration_steps = it != run.counters.end() ? it->second.value / run.iterations : 1.0;
      ns_[run.benchmark_name()] = cpu_ns / per_iteration_steps;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const double full = ns_["BM_FullStep"], search = ns_["BM_Search"], agent = ns_["BM_AgentStep"],
                 env = ns_["BM_Environment"];
    std::printf("\nCPU time per decision (goal: full step <= 400 ns):\n");
    std::printf("  full step (in run_episode)  %8.1f ns\n", full);
    std::printf("  search (9 candidates)       %8.1f ns  %5.1f%%\n", search, 100 * search / full);
    std::printf("  update (agent - search)     %8.1f ns  %5.1f%%\n", agent - search, 100 * (agent - search) / full);
    std::printf("  environment + reward        %8.1f ns  %5.1f%%\n", env, 100 * env / full);
    std::printf("  loop overhead (rest)        %8.1f ns  %5.1f%%\n", full - agent - env, 100 * (full - agent - env) / full);
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  BreakdownReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
