// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The cost of one double-integrator decision (RK4, 4 sub-steps, through the type-erased
// Environment) against its baseline, the exact discretisation x' = A x + B u in fixed-size Eigen.
//   build/release/bench/bench_sim
#include <benchmark/benchmark.h>

#include <cstdio>

#include "lara/sim/double_integrator.hpp"

namespace {

void BM_DoubleIntegratorStep(benchmark::State& state) {
  lara::DoubleIntegrator env;
  lara::Environment& e = env;
  lara::Rng rng(0);
  Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.5);
  for (auto _ : state) {
    e.reset(Eigen::Vector2d(0.1, 0.2), rng);
    e.step(u);
    benchmark::DoNotOptimize(e.state().data());
  }
}
BENCHMARK(BM_DoubleIntegratorStep);

void BM_ExactDiscreteStep(benchmark::State& state) {
  const lara::DiscreteLinearModel m = lara::DoubleIntegrator().discrete_model();
  const Eigen::Matrix2d A = m.A;
  const Eigen::Vector2d B = m.B;
  Eigen::Vector2d x(0.1, 0.2);
  double u = 0.5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(u);
    Eigen::Vector2d next = A * Eigen::Vector2d(0.1, 0.2) + B * u;
    benchmark::DoNotOptimize(next.data());
    x = next;
  }
}
BENCHMARK(BM_ExactDiscreteStep);

// Prints each benchmark's time as a ratio of the baseline's after the usual table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) times_.emplace_back(run.benchmark_name(), run.GetAdjustedRealTime());
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    double baseline = 0;
    for (const auto& [name, t] : times_) if (name == "BM_ExactDiscreteStep") baseline = t;
    if (baseline <= 0) return;
    std::printf("\nratio to the exact discrete step (baseline):\n");
    for (const auto& [name, t] : times_) std::printf("  %-28s %8.2fx\n", name.c_str(), t / baseline);
  }

 private:
  std::vector<std::pair<std::string, double>> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
