// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The cost of the memory-based approximators (instance- and case-based, SPEC section 4) over a
// 3-D input with k = 8 neighbours, at 10 000 and 100 000 cases:
//
// * predict — one k-nearest query in the case memory and the kernel average;
// * update — Approximator::update over an active set (8 entries for the instance-based, 32 for
//   the case-based with gradients), validated;
// * step — what a learner does per input: visit, evaluate, update. For the instance-based the
//   inputs are already stored (no new instance); for the case-based visit moves the 8 nearest
//   cases (eta = 0.05).
//
// Also the bare k-nearest query of a CaseMemory<3> of the same size, for the share of predict
// spent in the case memory. Baseline, measured in the same run: the CMAC predict of bench_approx.cpp (8 tilings, 10 tiles
// per dimension, asymmetric offsets, dense), through the Approximator interface.
//
//   build-approx-memory/bench/bench_approx_memory --benchmark_min_time=0.3
//   (see docs/benchmarks-approx-memory.md)
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/core/rng.hpp"
#include "lara/memory/case_memory.hpp"
#include "ratio_report.hpp"

namespace {

const lara::BoxSpace& box() {
  static const lara::BoxSpace b(Eigen::Vector3d(-1.0, -2.0, 0.0), Eigen::Vector3d(1.0, 2.0, 5.0));
  return b;
}

// 1024 random inputs, cycled.
const std::vector<Eigen::Vector3d>& inputs() {
  static const std::vector<Eigen::Vector3d> qs = [] {
    lara::Rng rng(42);
    std::vector<Eigen::Vector3d> v;
    for (int i = 0; i < 1024; ++i) v.emplace_back(box().sample(rng));
    return v;
  }();
  return qs;
}

double target(const Eigen::Vector3d& q) { return std::sin(q(0)) * std::cos(q(1)) + 0.1 * q(2); }

// An instance-based memory of exactly n instances: rho = 0 stores every distinct input, the
// 1024 benchmark inputs among them (so the step benchmark creates none).
const lara::InstanceBased& instance_memory(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<lara::InstanceBased>> cache;
  std::unique_ptr<lara::InstanceBased>& a = cache[n];
  if (!a) {
    lara::InstanceBasedParams p;
    p.k = 8;
    p.sigma = 0.05;
    p.rho = 0.0;
    p.max_cases = n;
    a = std::make_unique<lara::InstanceBased>(box(), p);
    lara::Rng rng(7);
    lara::ActiveSet set;
    for (const Eigen::Vector3d& q : inputs()) a->visit(q);
    while (a->size() < n) {
      const Eigen::VectorXd q = box().sample(rng);
      a->visit(q);
      a->active_set(q, set);
      a->update(set, 0.5 * (target(q) - a->predict(q)));
    }
  }
  return *a;
}

const lara::CaseBased& case_memory(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<lara::CaseBased>> cache;
  std::unique_ptr<lara::CaseBased>& a = cache[n];
  if (!a) {
    lara::CaseBasedParams p;
    p.cases = n;
    p.k = 8;
    p.sigma = 0.05;
    p.eta = 0.05;
    p.learn_gradient = true;
    a = std::make_unique<lara::CaseBased>(box(), p);
  }
  return *a;
}

template <class A>
void run_predict(benchmark::State& state, const A& a) {
  const std::vector<Eigen::Vector3d>& qs = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    double f = a.predict(qs[i]);
    benchmark::DoNotOptimize(f);
    i = (i + 1) & 1023;
  }
}

template <class A>
void run_update(benchmark::State& state, A a) {
  std::vector<lara::ActiveSet> sets(1024);
  for (std::size_t i = 0; i < 1024; ++i) a.active_set(inputs()[i], sets[i]);
  lara::Approximator& base = a;
  std::size_t i = 0;
  double alpha_delta = 1e-6;
  for (auto _ : state) {
    base.update(sets[i], alpha_delta);
    benchmark::ClobberMemory();
    alpha_delta = -alpha_delta;
    i = (i + 1) & 1023;
  }
}

template <class A>
void run_step(benchmark::State& state, A a) {
  const std::vector<Eigen::Vector3d>& qs = inputs();
  lara::Approximator& base = a;
  lara::ActiveSet set;
  std::size_t i = 0;
  for (auto _ : state) {
    base.visit(qs[i]);
    const double f = base.evaluate(qs[i], set);
    base.update(set, 0.1 * (target(qs[i]) - f));
    i = (i + 1) & 1023;
  }
}

void BM_CmacPredict(benchmark::State& state) {
  lara::TileCoderParams p;
  p.tilings = 8;
  p.resolution = {10};
  p.offsets = lara::TileOffsets::asymmetric;
  const lara::Cmac cmac(box(), p);
  const lara::Approximator& a = cmac;
  run_predict(state, a);
}
BENCHMARK(BM_CmacPredict);

// The bare k-nearest query (k = 8) in a CaseMemory<3> of n uniform points of the unit box:
// the part of every predict that the case memory does.
void BM_MemoryKnn(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  lara::CaseMemory<3> memory;
  lara::Rng rng(9);
  for (std::size_t i = 0; i < n; ++i) memory.insert(i, Eigen::Vector3d(rng.uniform(), rng.uniform(), rng.uniform()));
  std::vector<Eigen::Vector3d> us;
  for (const Eigen::Vector3d& q : inputs()) us.emplace_back((q - box().low()).cwiseQuotient(box().width()));
  std::vector<lara::Neighbor> out;
  std::size_t i = 0;
  for (auto _ : state) {
    memory.k_nearest(us[i], 8, out);
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_MemoryKnn)->Arg(10000)->Arg(100000);

void BM_InstancePredict(benchmark::State& state) {
  const lara::Approximator& a = instance_memory(static_cast<std::size_t>(state.range(0)));
  run_predict(state, a);
}
BENCHMARK(BM_InstancePredict)->Arg(10000)->Arg(100000);

void BM_InstanceUpdate(benchmark::State& state) {
  run_update(state, instance_memory(static_cast<std::size_t>(state.range(0))));
}
BENCHMARK(BM_InstanceUpdate)->Arg(10000)->Arg(100000);

void BM_InstanceStep(benchmark::State& state) {
  run_step(state, instance_memory(static_cast<std::size_t>(state.range(0))));
}
BENCHMARK(BM_InstanceStep)->Arg(10000)->Arg(100000);

void BM_CasePredict(benchmark::State& state) {
  const lara::Approximator& a = case_memory(static_cast<std::size_t>(state.range(0)));
  run_predict(state, a);
}
BENCHMARK(BM_CasePredict)->Arg(10000)->Arg(100000);

void BM_CaseUpdate(benchmark::State& state) { run_update(state, case_memory(static_cast<std::size_t>(state.range(0)))); }
BENCHMARK(BM_CaseUpdate)->Arg(10000)->Arg(100000);

void BM_CaseStep(benchmark::State& state) { run_step(state, case_memory(static_cast<std::size_t>(state.range(0)))); }
BENCHMARK(BM_CaseStep)->Arg(10000)->Arg(100000);

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> contenders;
  for (const char* name : {"BM_MemoryKnn", "BM_InstancePredict", "BM_InstanceUpdate", "BM_InstanceStep", "BM_CasePredict",
                           "BM_CaseUpdate", "BM_CaseStep"}) {
    for (const char* cases : {"/10000", "/100000"}) contenders.push_back(std::string(name) + cases);
  }
  lara::bench::Summary summary;
  summary.ratios("ratio to the CMAC predict (baseline); /N: N cases in the memory", "BM_CmacPredict",
                 contenders);
  return lara::bench::run(argc, argv, summary);
}
