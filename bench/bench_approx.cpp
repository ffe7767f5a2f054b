// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The cost of the CMAC's two hot operations over a 3-D input with 8 tilings (10 tiles per
// dimension, asymmetric offsets, dense storage: 8 x 11^3 = 10 648 parameters):
//
// * predict — goal <= 30 ns — through the fixed-dimension fast path TileCoder<3>, the
//   Eigen::Dynamic one, and the virtual Approximator interface (Cmac); baseline: a 10x10x10
//   lookup table's predict through the same interface;
// * update over a replacing-trace set of 100-800 live (index, trace) entries — goal <= 3 ns per
//   live trace — through TileCoder<3>::update and Approximator::update (both validate the set);
//   baseline: the bare loop theta[i] += alpha_delta * trace over the same arrays.
//
//   build-approx/bench/bench_approx            (see docs/benchmarks-approx.md)
#include <benchmark/benchmark.h>

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "lara/approx/cmac.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/approx/tile_coder.hpp"
#include "lara/core/rng.hpp"
#include "ratio_report.hpp"

namespace {

const lara::BoxSpace& box() {
  static const lara::BoxSpace b(Eigen::Vector3d(-1.0, -2.0, 0.0), Eigen::Vector3d(1.0, 2.0, 5.0));
  return b;
}

lara::TileCoderParams cmac_params(lara::TileStorage storage = lara::TileStorage::dense) {
  lara::TileCoderParams p;
  p.tilings = 8;
  p.resolution = {10};
  p.offsets = lara::TileOffsets::asymmetric;
  p.storage = storage;
  p.hash_size = 4096;
  return p;
}

// 1024 random inputs, cycled so that neither the branch predictor nor the compiler sees a
// constant input.
const std::vector<Eigen::Vector3d>& inputs() {
  static const std::vector<Eigen::Vector3d> qs = [] {
    lara::Rng rng(42);
    std::vector<Eigen::Vector3d> v;
    for (int i = 0; i < 1024; ++i) v.emplace_back(box().sample(rng));
    return v;
  }();
  return qs;
}

template <class Predict>
void run_predict(benchmark::State& state, Predict&& predict) {
  const std::vector<Eigen::Vector3d>& qs = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    double f = predict(qs[i]);
    benchmark::DoNotOptimize(f);
    i = (i + 1) & 1023;
  }
}

void BM_LookupTablePredict(benchmark::State& state) {
  lara::LookupTableParams p;
  p.resolution = {10};
  const lara::LookupTable table(box(), p);
  const lara::Approximator& a = table;
  run_predict(state, [&](const Eigen::Vector3d& q) { return a.predict(q); });
}
BENCHMARK(BM_LookupTablePredict);

void BM_TileCoder3Predict(benchmark::State& state) {
  const lara::TileCoder<3> coder(box(), cmac_params());
  run_predict(state, [&](const Eigen::Vector3d& q) { return coder.predict(q); });
}
BENCHMARK(BM_TileCoder3Predict);

void BM_TileCoderDynamicPredict(benchmark::State& state) {
  const lara::TileCoder<Eigen::Dynamic> coder(box(), cmac_params());
  run_predict(state, [&](const Eigen::Vector3d& q) { return coder.predict(q); });
}
BENCHMARK(BM_TileCoderDynamicPredict);

void BM_CmacPredict(benchmark::State& state) {
  const lara::Cmac cmac(box(), cmac_params());
  const lara::Approximator& a = cmac;
  run_predict(state, [&](const Eigen::Vector3d& q) { return a.predict(q); });
}
BENCHMARK(BM_CmacPredict);

void BM_CmacHashedPredict(benchmark::State& state) {
  const lara::Cmac cmac(box(), cmac_params(lara::TileStorage::hashed));
  const lara::Approximator& a = cmac;
  run_predict(state, [&](const Eigen::Vector3d& q) { return a.predict(q); });
}
BENCHMARK(BM_CmacHashedPredict);

void BM_CmacActiveSet(benchmark::State& state) {
  const lara::Cmac cmac(box(), cmac_params());
  const lara::Approximator& a = cmac;
  lara::ActiveSet set;
  const std::vector<Eigen::Vector3d>& qs = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    a.active_set(qs[i], set);
    benchmark::DoNotOptimize(set.index.data());
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_CmacActiveSet);

// What a learner calls at each step: the active set and f(q) with one input mapping.
void BM_CmacEvaluate(benchmark::State& state) {
  const lara::Cmac cmac(box(), cmac_params());
  const lara::Approximator& a = cmac;
  lara::ActiveSet set;
  const std::vector<Eigen::Vector3d>& qs = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    double f = a.evaluate(qs[i], set);
    benchmark::DoNotOptimize(f);
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_CmacEvaluate);

// A replacing-trace set: `live` distinct parameter indices of a 3-D, 8-tiling CMAC, built from
// the active sets of consecutive inputs as a learner would, with traces (gamma lambda)^k.
lara::ActiveSet trace_set(std::size_t live) {
  const lara::Cmac cmac(box(), cmac_params());
  lara::ActiveSet traces, set;
  std::map<std::uint32_t, std::size_t> where;
  lara::Rng rng(7);
  Eigen::Vector3d q = box().sample(rng);
  double trace = 1.0;
  while (traces.size() < live) {
    q = box().clamped(q + Eigen::Vector3d(rng.normal(0.0, 0.1), rng.normal(0.0, 0.2), rng.normal(0.0, 0.25)));
    cmac.active_set(q, set);
    for (std::uint32_t index : set.index) {
      if (traces.size() == live) break;
      const auto it = where.find(index);
      if (it != where.end()) {
        traces.weight[it->second] = 1.0;  // replacing trace
      } else {
        where.emplace(index, traces.size());
        traces.push_back(index, trace);
      }
    }
    trace = trace * 0.95 > 0.01 ? trace * 0.95 : 1.0;
  }
  return traces;
}

void set_trace_counters(benchmark::State& state, std::size_t live) {
  state.counters["traces"] = static_cast<double>(live);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(live));
}

void BM_RawTraceLoop(benchmark::State& state) {
  const auto live = static_cast<std::size_t>(state.range(0));
  const lara::ActiveSet traces = trace_set(live);
  std::vector<double> theta(8 * 11 * 11 * 11, 0.0);
  double alpha_delta = 1e-6;
  for (auto _ : state) {
    double* t = theta.data();
    const std::uint32_t* index = traces.index.data();
    const double* weight = traces.weight.data();
    for (std::size_t i = 0; i < live; ++i) t[index[i]] += alpha_delta * weight[i];
    benchmark::ClobberMemory();
    alpha_delta = -alpha_delta;
  }
  set_trace_counters(state, live);
}
BENCHMARK(BM_RawTraceLoop)->Arg(100)->Arg(200)->Arg(400)->Arg(800);

void BM_TileCoder3UpdateTraces(benchmark::State& state) {
  const auto live = static_cast<std::size_t>(state.range(0));
  const lara::ActiveSet traces = trace_set(live);
  lara::TileCoder<3> coder(box(), cmac_params());
  double alpha_delta = 1e-6;
  for (auto _ : state) {
    coder.update(traces, alpha_delta);
    benchmark::ClobberMemory();
    alpha_delta = -alpha_delta;
  }
  set_trace_counters(state, live);
}
BENCHMARK(BM_TileCoder3UpdateTraces)->Arg(100)->Arg(200)->Arg(400)->Arg(800);

void BM_CmacUpdateTraces(benchmark::State& state) {
  const auto live = static_cast<std::size_t>(state.range(0));
  const lara::ActiveSet traces = trace_set(live);
  lara::Cmac cmac(box(), cmac_params());
  lara::Approximator& a = cmac;
  double alpha_delta = 1e-6;
  for (auto _ : state) {
    a.update(traces, alpha_delta);
    benchmark::ClobberMemory();
    alpha_delta = -alpha_delta;
  }
  set_trace_counters(state, live);
}
BENCHMARK(BM_CmacUpdateTraces)->Arg(100)->Arg(200)->Arg(400)->Arg(800);

// The paths with the 30 ns predict goal, and the trace counts of the update benchmarks.
constexpr const char* kGoalPredicts[] = {"BM_TileCoder3Predict", "BM_TileCoderDynamicPredict", "BM_CmacPredict"};
constexpr const char* kLiveTraces[] = {"100", "200", "400", "800"};

// The medians against the goals of the header comment.
void print_goals(const lara::bench::Times& t, std::ostream& out) {
  using lara::bench::duration;
  std::string above;
  for (const char* name : kGoalPredicts) {
    if (t.has(name) && t.median(name) > 30.0) above += "  " + std::string(name) + ": " + duration(t.median(name)) + "\n";
  }
  for (const char* live : kLiveTraces) {
    for (const char* update : {"BM_TileCoder3UpdateTraces/", "BM_CmacUpdateTraces/"}) {
      const std::string name = update + std::string(live);
      const double per_trace = t.median(name) / std::stod(live);
      if (t.has(name) && per_trace > 3.0) above += "  " + name + ": " + duration(per_trace) + " per trace\n";
    }
  }
  out << "\ngoals (medians): predict <= 30 ns, update <= 3 ns per live trace: "
      << (above.empty() ? "met\n" : "above the goal:\n" + above);
}

}  // namespace

int main(int argc, char** argv) {
  lara::bench::Summary summary;
  summary.ratios("predict, ratio to the lookup table (baseline)", "BM_LookupTablePredict",
                 {"BM_TileCoder3Predict", "BM_TileCoderDynamicPredict", "BM_CmacPredict", "BM_CmacHashedPredict",
                  "BM_CmacActiveSet", "BM_CmacEvaluate"});
  for (const char* live : kLiveTraces) {
    summary.ratios("update over " + std::string(live) + " live traces: time per trace, ratio to the bare loop (baseline)",
                   "BM_RawTraceLoop/" + std::string(live),
                   {"BM_TileCoder3UpdateTraces/" + std::string(live), "BM_CmacUpdateTraces/" + std::string(live)},
                   std::stod(live));
  }
  summary.lines(print_goals);
  return lara::bench::run(argc, argv, summary);
}
