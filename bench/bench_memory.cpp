// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The case memory against nanoflann (SPEC section 4: queries must stay fast while the memory
// grows). N uniform points in [0, 1]^d, d = 3 and 6, k = 8 nearest neighbours of uniform
// queries. Rows:
//   static nanoflann   KDTreeSingleIndexAdaptor built once over all N points (the baseline)
//   lara grown         CaseMemory grown from empty by N single inserts
//   lara rebuilt       the same memory after rebuild()
//   lara moved         the grown memory after N small moves (self-organising cases)
//   nanoflann dynamic  KDTreeSingleIndexDynamicAdaptor grown by N single addPoints
//   buffer, rebuild @  a static nanoflann tree plus a linearly scanned buffer of recent
//                      inserts, rebuilt when the buffer passes 2 sqrt(n) or n/8 points
//   brute force        a linear scan keeping the k best
// Times are per operation (wall clock; the worst single insert in thread CPU time); queries are
// timed in --repeats rounds (default 5, interleaved for the first two rows), and "x static" gives
// the ratios of the minima and of the medians of the rounds to the static tree's, measured in the
// same run.
//   build-memory/bench/bench_memory [--n N] [--queries Q] [--repeats R] [--sweep]
// nanoflann 1.4's dynamic adaptor copies sub-trees whose bounding box is not yet set, which GCC
// reports from inside the header; it is harmless there and not lara's code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <nanoflann.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <time.h>

#include "lara/core/rng.hpp"
#include "lara/memory/case_memory.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kK = 8;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Thread CPU time, microseconds: the worst single insert is timed with it, so that the scheduler
// preempting the benchmark on a busy machine is not counted as insert cost.
double cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Row-major points as nanoflann's dataset adaptor.
struct Cloud {
  std::vector<double> coords;
  std::size_t dim = 0;
  std::size_t kdtree_get_point_count() const { return coords.size() / dim; }
  double kdtree_get_pt(std::size_t i, std::size_t j) const { return coords[i * dim + j]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
  const double* row(std::size_t i) const { return coords.data() + i * dim; }
};

template <int D>
using StaticTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, D, std::uint32_t>;
template <int D>
using DynamicTree =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, D, std::uint32_t>;

struct Row {
  std::string name;
  std::string build;  // build or growth figure, formatted
  std::vector<double> query_us;  // one mean time per query for each round
  std::string note;
};

struct InsertCost {
  double mean_us = 0, worst_us = 0;
};

std::string fmt(const char* f, double a, double b = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// The mean time per call of `run_queries` in each of `repeats` rounds, microseconds.
std::vector<double> time_queries(const std::function<void()>& run_queries, std::size_t queries, int repeats) {
  std::vector<double> us;
  for (int r = 0; r < repeats; ++r) {
    const Clock::time_point t0 = Clock::now();
    run_queries();
    us.push_back(seconds_since(t0) * 1e6 / static_cast<double>(queries));
  }
  return us;
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A static nanoflann tree plus a buffer of recent inserts scanned linearly; the whole tree is
// rebuilt when the buffer passes threshold(n). The design the brief sketched, for comparison.
template <int D>
class BufferedStatic {
 public:
  explicit BufferedStatic(std::function<std::size_t(std::size_t)> threshold) : threshold_(std::move(threshold)) {
    tree_points_.dim = D;
  }
  void insert(const double* p) {
    buffer_.insert(buffer_.end(), p, p + D);
    const std::size_t n = tree_points_.kdtree_get_point_count() + buffer_.size() / D;
    if (buffer_.size() / D > threshold_(n)) {
      tree_points_.coords.insert(tree_points_.coords.end(), buffer_.begin(), buffer_.end());
      buffer_.clear();
      tree_ = std::make_unique<StaticTree<D>>(D, tree_points_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    }
  }
  void knn(const double* q, std::uint32_t* ids, double* d2) const {
    nanoflann::KNNResultSet<double, std::uint32_t> result(kK);
    result.init(ids, d2);
    if (tree_) tree_->findNeighbors(result, q, nanoflann::SearchParams());
    const auto base = static_cast<std::uint32_t>(tree_points_.kdtree_get_point_count());
    for (std::size_t i = 0; i < buffer_.size() / D; ++i) {
      double s = 0;
      for (int j = 0; j < D; ++j) {
        const double diff = q[j] - buffer_[i * D + static_cast<std::size_t>(j)];
        s += diff * diff;
      }
      if (s < result.worstDist()) result.addPoint(s, base + static_cast<std::uint32_t>(i));
    }
  }
  std::size_t buffered() const { return buffer_.size() / D; }

 private:
  std::function<std::size_t(std::size_t)> threshold_;
  Cloud tree_points_;
  std::unique_ptr<StaticTree<D>> tree_;
  std::vector<double> buffer_;
};

template <int D>
std::vector<Row> run_dimension(std::size_t n, std::size_t queries, int repeats, const lara::CaseMemoryParams& params,
                               bool sweep_only) {
  lara::Rng rng(2024, static_cast<std::uint64_t>(D));
  Cloud cloud;
  cloud.dim = D;
  cloud.coords.resize(n * D);
  for (double& x : cloud.coords) x = rng.uniform();
  std::vector<double> qs(queries * D);
  for (double& x : qs) x = rng.uniform();
  std::vector<Row> rows;
  std::vector<std::uint32_t> ids(kK);
  std::vector<double> d2(kK);
  double sink = 0;

  // Static nanoflann: the baseline.
  double build_s = 1e300;
  std::unique_ptr<StaticTree<D>> tree;
  for (int r = 0; r < 3; ++r) {
    const Clock::time_point t0 = Clock::now();
    tree = std::make_unique<StaticTree<D>>(D, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    build_s = std::min(build_s, seconds_since(t0));
  }
  const auto static_queries = [&] {
    for (std::size_t i = 0; i < queries; ++i) {
      tree->knnSearch(&qs[i * D], kK, ids.data(), d2.data());
      sink += d2[0];
    }
  };

  // lara, grown by single inserts: once untimed per insert (mean), once timing each (worst).
  lara::CaseMemory<D> grown(params);
  InsertCost lara_insert;
  {
    const Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) grown.insert(i, Eigen::Map<const Eigen::Matrix<double, D, 1>>(cloud.row(i)));
    lara_insert.mean_us = seconds_since(t0) * 1e6 / static_cast<double>(n);
    lara::CaseMemory<D> timed(params);
    for (std::size_t i = 0; i < n; ++i) {
      const double t1 = cpu_us();
      timed.insert(i, Eigen::Map<const Eigen::Matrix<double, D, 1>>(cloud.row(i)));
      lara_insert.worst_us = std::max(lara_insert.worst_us, cpu_us() - t1);
    }
  }
  std::vector<lara::Neighbor> out;
  const auto lara_queries = [&](const lara::CaseMemory<D>& memory) {
    return [&] {
      for (std::size_t i = 0; i < queries; ++i) {
        memory.k_nearest(Eigen::Map<const Eigen::Matrix<double, D, 1>>(&qs[i * D]), kK, out);
        sink += out[0].squared_distance;
      }
    };
  };
  // The grown memory answers exactly as the static tree does.
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(queries, 2000); ++i) {
    tree->knnSearch(&qs[i * D], kK, ids.data(), d2.data());
    grown.k_nearest(Eigen::Map<const Eigen::Matrix<double, D, 1>>(&qs[i * D]), kK, out);
    for (std::size_t j = 0; j < kK; ++j) mismatches += out[j].id != ids[j] || out[j].squared_distance != d2[j];
  }
  const lara::CaseMemoryStats grown_stats = grown.stats();

  std::vector<double> static_us, grown_us;
  for (int r = 0; r < repeats; ++r) {  // interleaved, so that load on the machine hits both
    static_us.push_back(time_queries(static_queries, queries, 1).front());
    grown_us.push_back(time_queries(lara_queries(grown), queries, 1).front());
  }
  rows.push_back({"static nanoflann", fmt("build %.1f ms", build_s * 1e3), static_us, "baseline"});
  rows.push_back({"lara grown", fmt("insert %.2f us mean, %.0f us worst", lara_insert.mean_us, lara_insert.worst_us),
                  grown_us,
                  fmt("depth %.0f, %.0f partial rebuilds", static_cast<double>(grown_stats.depth),
                      static_cast<double>(grown_stats.partial_rebuilds)) +
                      (mismatches ? fmt(", %.0f MISMATCHES", static_cast<double>(mismatches)) : ", = static results")});
  if (sweep_only) return rows;

  lara::CaseMemory<D> rebuilt = grown;
  const Clock::time_point t_rebuild = Clock::now();
  rebuilt.rebuild();
  const double rebuild_s = seconds_since(t_rebuild);
  rows.push_back({"lara rebuilt", fmt("rebuild() %.1f ms", rebuild_s * 1e3),
                  time_queries(lara_queries(rebuilt), queries, repeats), ""});

  // Small moves of random cases, as the self-organising case-based approximator makes them.
  lara::CaseMemory<D> moved = grown;
  {
    lara::Rng move_rng(7);
    std::vector<double> current(cloud.coords);
    Eigen::Matrix<double, D, 1> p;
    const Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t id = static_cast<std::size_t>(move_rng.below(n));
      for (int j = 0; j < D; ++j) {
        double& x = current[id * D + static_cast<std::size_t>(j)];
        x = std::clamp(x + move_rng.uniform(-0.01, 0.01), 0.0, 1.0);
        p(j) = x;
      }
      moved.move(id, p);
    }
    const double move_us = seconds_since(t0) * 1e6 / static_cast<double>(n);
    rows.push_back({"lara moved", fmt("move %.2f us mean", move_us), time_queries(lara_queries(moved), queries, repeats),
                    fmt("%.0f full rebuilds", static_cast<double>(moved.stats().full_rebuilds))});
  }

  // nanoflann's dynamic adaptor, grown by single inserts.
  {
    Cloud dyn_cloud;
    dyn_cloud.dim = D;
    dyn_cloud.coords.reserve(n * D);
    DynamicTree<D> dynamic(D, dyn_cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    InsertCost cost;
    const Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      dyn_cloud.coords.insert(dyn_cloud.coords.end(), cloud.row(i), cloud.row(i) + D);
      const double t1 = cpu_us();
      dynamic.addPoints(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i));
      cost.worst_us = std::max(cost.worst_us, cpu_us() - t1);
    }
    cost.mean_us = seconds_since(t0) * 1e6 / static_cast<double>(n);
    const auto dynamic_queries = [&] {
      for (std::size_t i = 0; i < queries; ++i) {
        nanoflann::KNNResultSet<double, std::uint32_t> result(kK);
        result.init(ids.data(), d2.data());
        dynamic.findNeighbors(result, &qs[i * D], nanoflann::SearchParams());
        sink += d2[0];
      }
    };
    rows.push_back({"nanoflann dynamic", fmt("insert %.2f us mean, %.0f us worst", cost.mean_us, cost.worst_us),
                    time_queries(dynamic_queries, queries, repeats), ""});
  }

  // Static tree + linear buffer, at two rebuild thresholds.
  const std::pair<const char*, std::function<std::size_t(std::size_t)>> policies[] = {
      {"buffer, rebuild @ 2 sqrt(n)", [](std::size_t m) { return static_cast<std::size_t>(2 * std::sqrt(double(m))); }},
      {"buffer, rebuild @ n/8", [](std::size_t m) { return std::max<std::size_t>(m / 8, 32); }},
  };
  for (const auto& [name, threshold] : policies) {
    BufferedStatic<D> buffered(threshold);
    InsertCost cost;
    const Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      const double t1 = cpu_us();
      buffered.insert(cloud.row(i));
      cost.worst_us = std::max(cost.worst_us, cpu_us() - t1);
    }
    cost.mean_us = seconds_since(t0) * 1e6 / static_cast<double>(n);
    const auto buffered_queries = [&] {
      for (std::size_t i = 0; i < queries; ++i) {
        buffered.knn(&qs[i * D], ids.data(), d2.data());
        sink += d2[0];
      }
    };
    rows.push_back({name, fmt("insert %.2f us mean, %.0f us worst", cost.mean_us, cost.worst_us),
                    time_queries(buffered_queries, queries, repeats),
                    fmt("%.0f points in the buffer", static_cast<double>(buffered.buffered()))});
  }

  // Brute force over fewer queries.
  {
    const std::size_t bq = std::min<std::size_t>(queries, 200);
    const auto brute = [&] {
      for (std::size_t i = 0; i < bq; ++i) {
        nanoflann::KNNResultSet<double, std::uint32_t> result(kK);
        result.init(ids.data(), d2.data());
        for (std::size_t p = 0; p < n; ++p) {
          double s = 0;
          for (int j = 0; j < D; ++j) {
            const double diff = qs[i * D + static_cast<std::size_t>(j)] - cloud.coords[p * D + static_cast<std::size_t>(j)];
            s += diff * diff;
          }
          if (s < result.worstDist()) result.addPoint(s, static_cast<std::uint32_t>(p));
        }
        sink += d2[0];
      }
    };
    rows.push_back({"brute force", "-", time_queries(brute, bq, 1), ""});
  }
  if (sink == 42.0) std::printf(" ");  // keeps the queries from being optimised away
  return rows;
}

void print(int dim, std::size_t n, const std::vector<Row>& rows) {
  std::printf("\nd = %d, N = %zu, k = %zu\n", dim, n, kK);
  std::printf("  %-28s %-38s %20s %18s\n", "", "", "query us", "x static");
  std::printf("  %-28s %-38s %9s %10s %8s %9s\n", "structure", "build / growth", "min", "median", "min/min", "med/med");
  const double base_min = min_of(rows.front().query_us), base_median = median_of(rows.front().query_us);
  for (const Row& r : rows) {
    const double lo = min_of(r.query_us), mid = median_of(r.query_us);
    std::printf("  %-28s %-38s %9.3f %10.3f %7.2fx %8.2fx  %s\n", r.name.c_str(), r.build.c_str(), lo, mid,
                lo / base_min, mid / base_median, r.note.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 100000, queries = 20000;
  int repeats = 5;
  bool sweep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--n" && i + 1 < argc) {
      n = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--queries" && i + 1 < argc) {
      queries = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (arg == "--sweep") {
      sweep = true;
    } else {
      std::fprintf(stderr, "usage: %s [--n N] [--queries Q] [--repeats R] [--sweep]\n", argv[0]);
      return 2;
    }
  }
  if (n < 16 || queries < 1 || repeats < 1) {
    std::fprintf(stderr, "bench_memory: need --n >= 16, --queries >= 1, --repeats >= 1\n");
    return 2;
  }
  if (!sweep) {
    const lara::CaseMemoryParams defaults;
    std::printf("lara::CaseMemory defaults: leaf_size %zu, balance %.2f, rebuild_fraction %.2f\n", defaults.leaf_size,
                defaults.balance, defaults.rebuild_fraction);
    std::printf("query times over %d rounds (brute force: 1); x static: the ratios of the minima and of the medians\n"
                "to the static tree's (quote med/med)\n",
                repeats);
    print(3, n, run_dimension<3>(n, queries, repeats, defaults, false));
    print(6, n, run_dimension<6>(n, queries, repeats, defaults, false));
    return 0;
  }
  // --sweep: the tuning behind the defaults (grown memory only).
  for (const std::size_t leaf : {12, 16, 24, 32, 48, 64}) {
    for (const double balance : {0.65, 0.75, 0.9}) {
      const lara::CaseMemoryParams p{leaf, balance, 0.5};
      const std::vector<Row> r3 = run_dimension<3>(n, queries, repeats, p, true);
      const std::vector<Row> r6 = run_dimension<6>(n, queries, repeats, p, true);
      std::printf("leaf %2zu balance %.2f | d=3 %s, query %.2fx | d=6 %s, query %.2fx (medians)\n", leaf, balance,
                  r3[1].build.c_str(), median_of(r3[1].query_us) / median_of(r3[0].query_us), r6[1].build.c_str(),
                  median_of(r6[1].query_us) / median_of(r6[0].query_us));
    }
  }
  return 0;
}
