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
// with their ratio to the CMAC's step. The headlines are lara's CMAC steps on the double
// integrator and on the pendulum swing-up (8 tilings of 10 x 10 x 4, 5 torques) against the
// same trials written as hand-fused functions (fused_cmac_sarsa.hpp), whose rewards are first
// checked to equal lara's to the last bit.
//   build/release/bench/bench_learn
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/core/episode.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/sarsa.hpp"
#include "fused_cmac_sarsa.hpp"
#include "ratio_report.hpp"

namespace {

// 8 tilings of `resolution` tiles over (x0, x1, u), `forces` grid candidates, greedy: the
// learners the fused loops (fused_cmac_sarsa.hpp) spell out.
std::unique_ptr<lara::SarsaAgent> make_cmac_agent(const lara::Environment& env, std::vector<int> resolution,
                                                  int forces) {
  lara::TileCoderParams cp;
  cp.tilings = 8;
  cp.resolution = std::move(resolution);
  lara::SarsaParams p;
  p.search.count = forces;
  p.search.exploration = lara::ExplorationKind::Greedy;
  const lara::BoxSpace joint = lara::product(env.observation_space(), env.action_space());
  return std::make_unique<lara::SarsaAgent>(std::make_unique<lara::Cmac>(joint, cp), env.observation_space(),
                                            env.action_space(), p, 1);
}

std::unique_ptr<lara::SarsaAgent> make_cmac_agent(const lara::Environment& env) {
  return make_cmac_agent(env, {8, 8, 4}, lara::bench::DoubleIntegratorPlant::kForces);
}

std::unique_ptr<lara::SarsaAgent> make_pendulum_cmac_agent(const lara::Environment& env) {
  return make_cmac_agent(env, {10, 10, 4}, lara::bench::PendulumPlant::kForces);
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

// Whole learning trials of `problem`; reports ns per decision.
void full_step(benchmark::State& state, const char* problem, AgentFactory make) {
  lara::Scenario s = lara::make_problem(problem);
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
BENCHMARK_CAPTURE(full_step, cmac, "double-integrator", make_cmac_agent)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_step, instance_10k, "double-integrator", make_instance_agent)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_step, case_10k, "double-integrator", make_case_agent)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_step, pendulum_cmac, "pendulum", make_pendulum_cmac_agent)->Unit(benchmark::kMicrosecond);

// A hand-fused trial, renewed as full_step renews lara's agent.
template <class Plant>
void full_step_fused(benchmark::State& state) {
  using Fused = lara::bench::FusedCmacSarsa<Plant>;
  auto agent = std::make_unique<Fused>(1);
  long long steps = 0;
  std::uint64_t trial = 0;
  for (auto _ : state) {
    if (trial % 1000 == 999) {
      state.PauseTiming();
      agent = std::make_unique<Fused>(1);
      state.ResumeTiming();
    }
    ++trial;
    benchmark::DoNotOptimize(agent->trial(&steps));
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["steps_per_trial"] = static_cast<double>(steps) / static_cast<double>(trial);
}
BENCHMARK_TEMPLATE(full_step_fused, lara::bench::DoubleIntegratorPlant)->Name("full_step/fused")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(full_step_fused, lara::bench::PendulumPlant)->Name("full_step/pendulum_fused")
    ->Unit(benchmark::kMicrosecond);

// A fused loop must be the same computation: the sum of the rewards of 300 learning trials
// (and their decisions), equal bit for bit to lara's agent's.
template <class Plant>
bool fused_matches_lara(const char* problem, AgentFactory make) {
  constexpr int kTrials = 300;
  lara::Scenario s = lara::make_problem(problem);
  auto agent = make(*s.environment);
  double lara_sum = 0.0;
  long long lara_steps = 0;
  for (std::uint64_t trial = 1; trial <= kTrials; ++trial) {
    lara::Rng rng(0, trial);
    const lara::EpisodeResult r = lara::run_episode(*s.environment, *s.task, *agent, rng);
    lara_sum += r.total_reward;
    lara_steps += r.steps;
  }
  lara::bench::FusedCmacSarsa<Plant> fused(1);
  double fused_sum = 0.0;
  long long fused_steps = 0;
  for (int trial = 1; trial <= kTrials; ++trial) fused_sum += fused.trial(&fused_steps);
  const bool equal = std::memcmp(&lara_sum, &fused_sum, sizeof(double)) == 0 && lara_steps == fused_steps;
  std::printf("%s: reward checksum over %d trials: lara %.17g (%lld decisions), fused loop %.17g (%lld decisions): %s\n",
              problem, kTrials, lara_sum, lara_steps, fused_sum, fused_steps, equal ? "equal" : "DIFFERENT");
  return equal;
}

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

// CPU time per decision, ns: per iteration divided by the decisions of an iteration (the "steps"
// counter of the whole-trial benchmarks; search has none and decides once per iteration).
double cpu_ns_per_decision(const benchmark::BenchmarkReporter::Run& run) {
  const auto it = run.counters.find("steps");
  if (it == run.counters.end()) return lara::bench::cpu_ns(run);
  return lara::bench::cpu_ns(run) * static_cast<double>(run.iterations) / it->second.value;
}

// The CMAC agent's full step split into search, environment and the rest (the update).
void print_breakdown(const lara::bench::Times& t, std::ostream& out) {
  using lara::bench::duration;
  using lara::bench::format;
  if (!t.has("full_step/cmac") || !t.has("search/cmac") || !t.has("BM_EpisodeLoop")) return;
  const double full = t.median("full_step/cmac"), search = t.median("search/cmac"), env = t.median("BM_EpisodeLoop");
  const double full_min = t.min("full_step/cmac"), search_min = t.min("search/cmac"), env_min = t.min("BM_EpisodeLoop");
  out << "\nCMAC agent, CPU time per decision (goal: median full step <= 400 ns):\n";
  out << format("  %-30s %10s %10s  %s\n", "", "min", "median", "share of the median");
  const auto row = [&](const char* part, double lo, double mid, const std::string& note) {
    out << format("  %-30s %10s %10s  %s\n", part, duration(lo).c_str(), duration(mid).c_str(), note.c_str());
  };
  row("full step (in run_episode)", full_min, full, full <= 400.0 ? "goal met" : "above the goal");
  row("search (9 candidates)", search_min, search, format("%.1f%%", 100 * search / full));
  row("update (the rest)", full_min - search_min - env_min, full - search - env,
      format("%.1f%%", 100 * (full - search - env) / full));
  row("environment, reward and loop", env_min, env, format("%.1f%%", 100 * env / full));
}

}  // namespace

int main(int argc, char** argv) {
  const bool di = fused_matches_lara<lara::bench::DoubleIntegratorPlant>("double-integrator", make_cmac_agent);
  const bool pendulum = fused_matches_lara<lara::bench::PendulumPlant>("pendulum", make_pendulum_cmac_agent);
  if (!di || !pendulum) {
    std::fprintf(stderr, "bench_learn: the fused loop is not lara's computation; its ratio would mean nothing\n");
    return 1;
  }
  lara::bench::Summary summary;
  summary.measure(cpu_ns_per_decision, "CPU time per decision");
  summary.ratios("CMAC SARSA(lambda) step, lara against the hand-fused loop (baseline; goal: med/med <= 1.2x)",
                 "full_step/fused", {"full_step/cmac"});
  summary.ratios("pendulum CMAC SARSA(lambda) step, lara against the hand-fused loop (baseline; goal: med/med <= 1.3x)",
                 "full_step/pendulum_fused", {"full_step/pendulum_cmac"});
  summary.ratios("SARSA's full step, ratio to the CMAC agent's (baseline)", "full_step/cmac",
                 {"full_step/instance_10k", "full_step/case_10k"});
  summary.ratios("search (9 candidates), ratio to the CMAC agent's (baseline)", "search/cmac",
                 {"search/instance_10k", "search/case_10k"});
  summary.lines(print_breakdown);
  return lara::bench::run(argc, argv, summary);
}
