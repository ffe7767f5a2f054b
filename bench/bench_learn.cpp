// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The full agent-environment step of a learning agent (issue 4): double integrator, SARSA(lambda)
// with a CMAC of 8 tilings over (p, v, u), K = 9 grid candidates, replacing traces; with the
// breakdown into its parts, each measured in the same run:
//   search        scoring the 9 candidates and choosing (BM_Search)
//   environment   run_episode with an agent that does nothing: one RK4 decision, the reward
//                 and the loop's own work (BM_EpisodeLoop)
//   update        the rest: the TD update over the live traces, their decay, marking the pair
// and the same full step for SARSA over instance- and case-based memories holding 10k cases,
// with their ratio to the CMAC's step.
//   build/release/bench/bench_learn
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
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

lara::SarsaParams memory_agent_params() {
  lara::SarsaParams p;
  p.lambda = 0.9;
  p.search.count = 9;
  p.search.exploration = lara::ExplorationKind::Greedy;
  return p;
}

constexpr std::size_t kMemoryCases = 10000;

// Instance-based Q holding kMemoryCases instances: filled by visits at random inputs with a
// density radius of 0.02 (in the unit box: room for ~10^5), then kept full by LRU eviction.
std::unique_ptr<lara::SarsaAgent> make_instance_agent(const lara::Environment& env) {
  const lara::BoxSpace joint = lara::product(env.observation_space(), env.action_space());
  lara::InstanceBasedParams ip;
  ip.k = 8;
  ip.sigma = 0.1;
  ip.rho = 0.02;
  ip.max_cases = kMemoryCases;
  auto q = std::make_unique<lara::InstanceBased>(joint, ip);
  lara::Rng rng(7);
  while (q->size() < kMemoryCases) q->visit(joint.sample(rng));
  return std::make_unique<lara::SarsaAgent>(std::move(q), env.observation_space(), env.action_space(),
                                            memory_agent_params(), 1);
}

// Case-based Q with a budget of kMemoryCases self-organising cases.
std::unique_ptr<lara::SarsaAgent> make_case_agent(const lara::Environment& env) {
  const lara::BoxSpace joint = lara::product(env.observation_space(), env.action_space());
  lara::CaseBasedParams cp;
  cp.cases = kMemoryCases;
  cp.k = 8;
  cp.sigma = 0.1;
  return std::make_unique<lara::SarsaAgent>(std::make_unique<lara::CaseBased>(joint, cp),
                                            env.observation_space(), env.action_space(), memory_agent_params(), 1);
}

using AgentFactory = std::unique_ptr<lara::SarsaAgent> (*)(const lara::Environment&);

// Whole learning trials; reports ns per decision.
void full_step(benchmark::State& state, AgentFactory make) {
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = make(*s.environment);
  long long steps = 0;
  std::uint64_t trial = 0;
  for (auto _ : state) {
    // A fresh agent every 1000 trials: with gamma = 1 and bootstrapped truncation, a greedy
    // agent whose policy leaves a residual cost sees its values drift down without bound and,
    // after some 10^4 trials, prefers leaving the box in one step (docs/design.md, open
    // problems) -- one-decision trials would measure the per-trial overhead, not the step.
    if (trial % 1000 == 999) {
      state.PauseTiming();
      agent = make(*s.environment);
      state.ResumeTiming();
    }
    lara::Rng rng(0, ++trial);
    steps += lara::run_episode(*s.environment, *s.task, *agent, rng).steps;
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["steps_per_trial"] = static_cast<double>(steps) / static_cast<double>(trial);
}
BENCHMARK_CAPTURE(full_step, cmac, make_cmac_agent)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_step, instance_10k, make_instance_agent)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_step, case_10k, make_case_agent)->Unit(benchmark::kMicrosecond);

void search(benchmark::State& state, AgentFactory make) {
  lara::Scenario s = lara::make_problem("double-integrator");
  auto agent = make(*s.environment);
  Eigen::VectorXd z(2), u(1);
  z << 0.3, -0.2;
  for (auto _ : state) {
    z(0) = -z(0);
    benchmark::DoNotOptimize(agent->greedy_action(z, u));
  }
}
BENCHMARK_CAPTURE(search, cmac, make_cmac_agent);
BENCHMARK_CAPTURE(search, instance_10k, make_instance_agent);
BENCHMARK_CAPTURE(search, case_10k, make_case_agent);

// An agent that always applies u = 0: run_episode with it costs the environment, the reward
// and the loop, and nothing of a learner.
class IdleAgent final : public lara::Agent {
 public:
  void start(const lara::ConstVectorRef&, lara::VectorRef u) override { u.setZero(); }
  void step(double, const lara::ConstVectorRef&, lara::VectorRef u) override { u.setZero(); }
  void end(double, const lara::ConstVectorRef&, lara::Outcome) override {}
  std::string name() const override { return "idle"; }
  std::size_t memory_size() const override { return 0; }
};

void BM_EpisodeLoop(benchmark::State& state) {
  lara::Scenario s = lara::make_problem("double-integrator");
  IdleAgent agent;
  long long steps = 0;
  std::uint64_t trial = 0;
  for (auto _ : state) {
    lara::Rng rng(0, ++trial);
    steps += lara::run_episode(*s.environment, *s.task, agent, rng).steps;
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_EpisodeLoop)->Unit(benchmark::kMicrosecond);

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
    const double full = ns_["full_step/cmac"], search = ns_["search/cmac"], env = ns_["BM_EpisodeLoop"];
    std::printf("\nCPU time per decision, CMAC agent (goal: full step <= 400 ns):\n");
    std::printf("  full step (in run_episode)     %8.1f ns  %s\n", full, full <= 400.0 ? "meets the goal" : "above the goal");
    std::printf("  search (9 candidates)          %8.1f ns  %5.1f%%\n", search, 100 * search / full);
    std::printf("  update (the rest)              %8.1f ns  %5.1f%%\n", full - search - env, 100 * (full - search - env) / full);
    std::printf("  environment, reward and loop   %8.1f ns  %5.1f%%\n", env, 100 * env / full);
    for (const char* kind : {"instance_10k", "case_10k"}) {
      if (ns_.count(std::string("full_step/") + kind) == 0) continue;  // filtered out
      const double f = ns_[std::string("full_step/") + kind], sr = ns_[std::string("search/") + kind];
      std::printf("SARSA with %-13s full step %9.1f ns (%5.1fx the CMAC's), search %9.1f ns\n", kind, f, f / full, sr);
    }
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
