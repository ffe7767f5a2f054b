// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Why the DP solver precomputes a transition table: the cost of one backup from the table
// against its baseline, one step of the known model (the double integrator through the
// type-erased Environment and Task), plus one greedy-agent decision (21 candidates and a
// 30-iteration golden-section refinement) on a 101 x 101 finite-horizon solution.
//   build/release/bench/bench_dp
#include <benchmark/benchmark.h>

#include "lara/learn/registry.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "ratio_report.hpp"

namespace {

// The double integrator's model on a 101 x 101 state grid with 21 candidate forces.
struct Fixture {
  lara::Scenario problem = lara::make_problem("double-integrator");
  lara::KnownModel model{*problem.environment, *problem.task};
  lara::TransitionTable table{model, lara::RegularGrid(model.state_space(), 101),
                              lara::RegularGrid(model.action_space(), 21)};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ModelTransition(benchmark::State& state) {
  lara::KnownModel& model = fixture().model;
  const Eigen::Vector2d x(0.1, 0.2);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.5);
  Eigen::VectorXd x_next(2);
  for (auto _ : state) {
    const lara::ModelOutcome out = model.transition(x, u, x_next);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(x_next.data());
  }
}
BENCHMARK(BM_ModelTransition);

void BM_TableBackup(benchmark::State& state) {
  const lara::TransitionTable& table = fixture().table;
  const Eigen::VectorXd values = Eigen::VectorXd::Constant(table.state_count(), -1.0);
  Eigen::Index s = 0, a = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(table.backup(s, a, values, 1.0));
    if (++a == table.action_count()) {
      a = 0;
      if (++s == table.state_count()) s = 0;
    }
  }
}
BENCHMARK(BM_TableBackup);

void BM_GreedyDecision(benchmark::State& state) {
  Fixture& f = fixture();
  static const lara::DpSolution solution = lara::finite_horizon_value_iteration(f.table, {});
  lara::ValueGreedyAgent agent(f.model, solution);
  const Eigen::Vector2d x(0.43, -0.17);
  Eigen::VectorXd u(1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent.greedy_action(x, 0, u));
  }
}
BENCHMARK(BM_GreedyDecision);

}  // namespace

int main(int argc, char** argv) {
  lara::bench::Summary summary;
  summary.ratios("ratio to one model step (baseline)", "BM_ModelTransition", {"BM_TableBackup", "BM_GreedyDecision"});
  return lara::bench::run(argc, argv, summary);
}
