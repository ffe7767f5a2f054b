// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The cost of one double-integrator decision (RK4, 4 sub-steps, through the type-erased
// Environment) against its baseline, the exact discretisation x' = A x + B u in fixed-size Eigen.
//   build/release/bench/bench_sim
#include <benchmark/benchmark.h>

#include "lara/sim/double_integrator.hpp"
#include "ratio_report.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  lara::bench::Summary summary;
  summary.ratios("ratio to the exact discrete step (baseline)", "BM_ExactDiscreteStep", {"BM_DoubleIntegratorStep"});
  return lara::bench::run(argc, argv, summary);
}
