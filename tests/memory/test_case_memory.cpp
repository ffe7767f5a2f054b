// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The case memory against a brute-force oracle: randomised runs of interleaved inserts,
// removals, moves, re-inserts and queries, over many seeds, tuning parameters that cross every
// rebuild threshold, fixed and dynamic dimensions, continuous points and a coarse lattice (many
// duplicate points and distance ties).
#include <catch2/catch.hpp>

#include <ostream>
#include <vector>

#include "lara/core/rng.hpp"
#include "lara/memory/case_memory-inl.hpp"
#include "oracle.hpp"

// Every member of the class template compiles, in dimensions the library does not instantiate.
template class lara::CaseMemory<1>;
template class lara::CaseMemory<4>;

namespace lara {
std::ostream& operator<<(std::ostream& out, const Neighbor& n) {
  return out << "{id " << n.id << ", d2 " << n.squared_distance << "}";
}
}  // namespace lara

using lara::CaseId;
using lara::CaseMemoryParams;
using lara::CaseMemoryStats;
using lara::Neighbor;
using lara_test::BruteForceMemory;

namespace {

enum class Layout { Continuous, Lattice, Sorted };

CaseMemoryParams params_for(std::uint64_t seed) {
  CaseMemoryParams p;
  const std::size_t leaf_sizes[] = {2, 3, 4, 6, 16, 32};
  const double balances[] = {0.55, 0.75, 0.9};
  const double fractions[] = {0.05, 0.5, 3.0};
  p.leaf_size = leaf_sizes[seed % 6];
  p.balance = balances[seed % 3];
  p.rebuild_fraction = fractions[(seed / 3) % 3];
  return p;
}

class Driver {
 public:
  Driver(Eigen::Index dim, std::uint64_t seed, Layout layout)
      : dim_(dim), rng_(seed, lara::stream_id("case-memory-oracle")), layout_(layout) {}

  Eigen::VectorXd random_point() {
    Eigen::VectorXd p(dim_);
    for (Eigen::Index i = 0; i < dim_; ++i) {
      p(i) = layout_ == Layout::Lattice ? 0.25 * static_cast<double>(rng_.below(5)) : rng_.uniform(-1.0, 1.0);
    }
    return p;
  }
  // Queries sometimes fall far outside the data.
  Eigen::VectorXd random_query() {
    Eigen::VectorXd q = random_point();
    if (rng_.bernoulli(0.1)) q *= 10.0;
    return q;
  }
  // Unique (the low 20 bits count), small or spread over 64 bits.
  CaseId fresh_id() {
    const std::uint64_t n = counter_++;
    const std::uint64_t high = rng_.bernoulli(0.5) ? (lara::mix64(n) << 20) : 0;
    return high | n;
  }
  lara::Rng& rng() { return rng_; }
  Layout layout() const { return layout_; }

 private:
  Eigen::Index dim_;
  lara::Rng rng_;
  Layout layout_;
  std::uint64_t counter_ = 0;
};

template <class Memory>
void check_content(const Memory& memory, const BruteForceMemory& oracle) {
  REQUIRE(memory.size() == oracle.size());
  REQUIRE_NOTHROW(memory.verify_structure());
  std::size_t seen = 0;
  memory.for_each([&](CaseId id, const typename Memory::PointView& p) {
    ++seen;
    const auto it = oracle.points().find(id);
    REQUIRE(it != oracle.points().end());
    REQUIRE(Eigen::VectorXd(p) == it->second);
  });
  REQUIRE(seen == oracle.size());
  std::vector<CaseId> expected_ids;
  for (const auto& item : oracle.points()) {
    expected_ids.push_back(item.first);
    REQUIRE(memory.contains(item.first));
    REQUIRE(Eigen::VectorXd(memory.point(item.first)) == item.second);
  }
  REQUIRE(memory.ids() == expected_ids);
}

// Runs `ops` random operations on `memory` and the oracle, comparing every query.
template <class Memory>
void run_against_oracle(Memory& memory, Driver& driver, int ops) {
  BruteForceMemory oracle;
  std::vector<CaseId> live, removed;
  lara::Rng& rng = driver.rng();
  const auto pick = [&](std::vector<CaseId>& ids) -> std::size_t { return static_cast<std::size_t>(rng.below(ids.size())); };
  const auto drop = [](std::vector<CaseId>& ids, std::size_t i) {
    ids[i] = ids.back();
    ids.pop_back();
  };
  const auto add = [&](CaseId id, const Eigen::VectorXd& p) {
    memory.insert(id, p);
    oracle.insert(id, p);
    live.push_back(id);
  };

  if (driver.layout() == Layout::Sorted) {
    // Inserts in increasing order along axis 0: the worst case for balance.
    const int n = 150 + static_cast<int>(rng.below(100));
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd p = driver.random_point();
      p(0) = 0.001 * i;
      add(driver.fresh_id(), p);
    }
    check_content(memory, oracle);
  }

  std::vector<Neighbor> got;
  for (int op = 0; op < ops; ++op) {
    INFO("operation " << op << ", size " << oracle.size());
    const double u = rng.uniform();
    if (u < 0.33 || live.empty()) {
      add(driver.fresh_id(), driver.random_point());
    } else if (u < 0.40) {
      if (!removed.empty()) {  // re-insert a removed id, at a new point
        const std::size_t i = pick(removed);
        add(removed[i], driver.random_point());
        drop(removed, i);
      }
    } else if (u < 0.43) {  // a duplicate point under a new id
      const CaseId other = live[pick(live)];
      add(driver.fresh_id(), oracle.points().at(other));
    } else if (u < 0.45) {  // duplicate id: rejected, nothing changes
      const CaseId id = live[pick(live)];
      REQUIRE_THROWS_AS(memory.insert(id, driver.random_point()), std::invalid_argument);
      REQUIRE(memory.size() == oracle.size());
      REQUIRE(Eigen::VectorXd(memory.point(id)) == oracle.points().at(id));
    } else if (u < 0.57) {
      const std::size_t i = pick(live);
      memory.remove(live[i]);
      oracle.remove(live[i]);
      REQUIRE_FALSE(memory.contains(live[i]));
      removed.push_back(live[i]);
      drop(live, i);
    } else if (u < 0.72) {
      const CaseId id = live[pick(live)];
      Eigen::VectorXd p;
      const double how = rng.uniform();
      if (how < 0.4) {
        p = driver.random_point();
      } else if (how < 0.8) {  // a small step, as the self-organising cases take
        p = oracle.points().at(id);
        for (Eigen::Index j = 0; j < p.size(); ++j) p(j) += rng.uniform(-0.01, 0.01);
      } else {  // onto another stored point
        p = oracle.points().at(live[pick(live)]);
      }
      memory.move(id, p);
      oracle.insert(id, p);
    } else if (u < 0.92) {
      const std::size_t n = oracle.size();
      const std::size_t ks[] = {0, 1, 2, 3, 8, n > 0 ? n - 1 : 0, n, n + 5};
      const std::size_t k = ks[rng.below(8)];
      const Eigen::VectorXd q =
          rng.bernoulli(0.3) && !live.empty() ? oracle.points().at(live[pick(live)]) : driver.random_query();
      INFO("k = " << k);
      memory.k_nearest(q, k, got);
      REQUIRE(got == oracle.k_nearest(q, k));
    } else if (u < 0.995) {
      const double radii[] = {0.0, 0.05, 0.25, 0.5, 1.0, 4.0};
      const double r = radii[rng.below(6)];
      const Eigen::VectorXd q =
          rng.bernoulli(0.4) && !live.empty() ? oracle.points().at(live[pick(live)]) : driver.random_query();
      INFO("radius = " << r);
      REQUIRE(memory.radius_search(q, r) == oracle.radius_search(q, r));
    } else if (u < 0.998) {
      memory.rebuild();
    } else {
      memory.clear();
      for (const CaseId id : live) oracle.remove(id);
      removed.insert(removed.end(), live.begin(), live.end());
      live.clear();
    }
    if (op % 97 == 0) check_content(memory, oracle);
  }
  check_content(memory, oracle);
}

void accumulate(CaseMemoryStats& total, const CaseMemoryStats& s) {
  total.leaf_splits += s.leaf_splits;
  total.partial_rebuilds += s.partial_rebuilds;
  total.full_rebuilds += s.full_rebuilds;
}

template <int Dim>
CaseMemoryStats run_fixed(std::uint64_t seeds, int ops) {
  CaseMemoryStats total;
  for (std::uint64_t seed = 0; seed < seeds; ++seed) {
    const Layout layout = static_cast<Layout>(seed % 3);
    INFO("d = " << Dim << ", seed " << seed << ", layout " << static_cast<int>(layout));
    lara::CaseMemory<Dim> memory(params_for(seed));
    Driver driver(Dim, seed, layout);
    run_against_oracle(memory, driver, ops);
    accumulate(total, memory.stats());
  }
  return total;
}

}  // namespace

TEST_CASE("case memory: equals brute force, fixed dimensions", "[unit]") {
  CaseMemoryStats total;
  accumulate(total, run_fixed<1>(12, 600));
  accumulate(total, run_fixed<2>(30, 900));
  accumulate(total, run_fixed<3>(30, 900));
  accumulate(total, run_fixed<4>(12, 600));
  accumulate(total, run_fixed<6>(20, 900));
  // The runs crossed every rebuild threshold.
  CHECK(total.leaf_splits > 1000);
  CHECK(total.partial_rebuilds > 50);
  CHECK(total.full_rebuilds > 50);
}

TEST_CASE("case memory: equals brute force, dynamic dimension", "[unit]") {
  CaseMemoryStats total;
  for (std::uint64_t seed = 0; seed < 24; ++seed) {
    const Eigen::Index dims[] = {1, 2, 3, 5, 7};
    const Eigen::Index dim = dims[seed % 5];
    const Layout layout = static_cast<Layout>((seed / 5) % 3);
    INFO("d = " << dim << " (dynamic), seed " << seed);
    lara::DynamicCaseMemory memory(dim, params_for(seed + 7));
    REQUIRE(memory.dim() == dim);
    Driver driver(dim, seed + 1000, layout);
    run_against_oracle(memory, driver, 700);
    accumulate(total, memory.stats());
  }
  CHECK(total.leaf_splits > 100);
  CHECK(total.partial_rebuilds > 5);
  CHECK(total.full_rebuilds > 10);
}

TEST_CASE("case memory: many equal points under different ids come out in id order", "[unit]") {
  lara::CaseMemory<3> memory(CaseMemoryParams{2, 0.75, 0.5});
  const Eigen::Vector3d p(0.5, -0.25, 1.0);
  for (CaseId id = 200; id > 0; --id) memory.insert(id * 7919 % 1000, p);  // 200 distinct ids
  memory.insert(5000, Eigen::Vector3d(0.5, -0.25, 1.5));
  REQUIRE_NOTHROW(memory.verify_structure());
  const std::vector<Neighbor> near = memory.k_nearest(p, 10);
  REQUIRE(near.size() == 10);
  for (std::size_t i = 0; i < near.size(); ++i) CHECK(near[i].squared_distance == 0.0);
  for (std::size_t i = 1; i < near.size(); ++i) CHECK(near[i - 1].id < near[i].id);
  const std::vector<Neighbor> all = memory.radius_search(p, 0.0);
  CHECK(all.size() == 200);
  CHECK(memory.k_nearest(Eigen::Vector3d(0.5, -0.25, 2.0), 1).front().id == 5000);
  const std::vector<Neighbor> everything = memory.k_nearest(p, 1000);
  REQUIRE(everything.size() == 201);
  CHECK(everything.back().id == 5000);
  CHECK(everything.back().squared_distance == 0.25);
}

TEST_CASE("case memory: growth by single inserts keeps the tree shallow", "[unit]") {
  // Uniform and sorted insertion orders both stay within a few levels of nanoflann's build of
  // the same points (2000 points in leaves of 4 to 8: 9 levels when perfectly balanced; sorted
  // inserts without the balance rule would chain about 500 leaves).
  for (const bool sorted : {false, true}) {
    lara::CaseMemory<2> memory(CaseMemoryParams{8, 0.75, 0.5});
    lara::Rng rng(3);
    for (int i = 0; i < 2000; ++i) {
      memory.insert(static_cast<CaseId>(i), Eigen::Vector2d(sorted ? i * 1e-3 : rng.uniform(), rng.uniform()));
    }
    const CaseMemoryStats s = memory.stats();
    INFO("sorted = " << sorted << ", depth " << s.depth << ", partial rebuilds " << s.partial_rebuilds);
    CHECK(s.depth <= 16);
    if (sorted) CHECK(s.partial_rebuilds > 0);
    memory.rebuild();
    CHECK(memory.stats().depth <= 14);
    CHECK(memory.stats().depth + 4 >= s.depth);
    CHECK(memory.stats().full_rebuilds == 1);
    CHECK_NOTHROW(memory.verify_structure());
  }
}

TEST_CASE("case memory: points that no split separates do not rebuild at every insert", "[unit]") {
  // 20000 inserts at three nearly equal points (an agent resting at its goal, with no density
  // radius). Without the quarter-of-the-size rule each insert rebuilt the subtree it unbalanced
  // (13415 partial rebuilds, ~130 us per insert); with it, 699.
  lara::CaseMemory<3> memory;
  for (int i = 0; i < 20000; ++i) {
    memory.insert(static_cast<CaseId>(i), Eigen::Vector3d(0.5, 0.5, 0.5 + 1e-12 * (i % 3)));
  }
  const CaseMemoryStats s = memory.stats();
  INFO("partial rebuilds " << s.partial_rebuilds << ", depth " << s.depth);
  CHECK(s.partial_rebuilds < 1000);
  CHECK_NOTHROW(memory.verify_structure());
  const std::vector<Neighbor> near = memory.k_nearest(Eigen::Vector3d(0.5, 0.5, 0.5), 4);
  REQUIRE(near.size() == 4);
  for (std::size_t i = 0; i < near.size(); ++i) CHECK(near[i].id == 3 * i);  // i % 3 == 0: distance 0, id order
}

TEST_CASE("case memory: small moves stay in their leaf and do not count towards a rebuild", "[unit]") {
  lara::Rng rng(23);
  lara::CaseMemory<3> memory;
  BruteForceMemory oracle;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) {
    points.emplace_back(rng.uniform(), rng.uniform(), rng.uniform());
    memory.insert(static_cast<CaseId>(i), points.back());
  }
  memory.rebuild();
  const std::size_t rebuilds = memory.stats().full_rebuilds;
  // Steps of 1e-4 towards the centre of the box: almost all stay within their leaf's bounds.
  // 20,000 moves, ten times the size: counted as remove + insert they would rebuild ~20 times.
  for (int step = 0; step < 20000; ++step) {
    const auto i = static_cast<std::size_t>(rng.below(points.size()));
    points[i] += 1e-4 * (Eigen::Vector3d::Constant(0.5) - points[i]).normalized();
    memory.move(static_cast<CaseId>(i), points[i]);
  }
  CHECK(memory.stats().full_rebuilds - rebuilds <= 2);
  // A move far across the box leaves its leaf, as before.
  points[0] = Eigen::Vector3d(1.0, 1.0, 1.0) - points[0];
  memory.move(0, points[0]);
  for (int i = 0; i < 2000; ++i) oracle.insert(static_cast<CaseId>(i), points[static_cast<std::size_t>(i)]);
  check_content(memory, oracle);
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query(rng.uniform(), rng.uniform(), rng.uniform());
    REQUIRE(memory.k_nearest(query, 8) == oracle.k_nearest(query, 8));
  }
}

TEST_CASE("case memory: copies are independent and queries do not depend on history", "[unit]") {
  lara::Rng rng(11);
  lara::CaseMemory<3> a, b(CaseMemoryParams{2, 0.6, 0.1});
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 300; ++i) points.emplace_back(rng.uniform(), rng.uniform(), rng.uniform());
  for (int i = 0; i < 300; ++i) a.insert(static_cast<CaseId>(i), points[static_cast<std::size_t>(i)]);
  // b reaches the same content through another history: reverse order, detours, removals.
  for (int i = 299; i >= 0; --i) b.insert(static_cast<CaseId>(i), -points[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 300; ++i) b.move(static_cast<CaseId>(i), points[static_cast<std::size_t>(i)]);
  b.insert(1000, Eigen::Vector3d(0.5, 0.5, 0.5));
  b.remove(1000);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d query(rng.uniform(), rng.uniform(), rng.uniform());
    REQUIRE(a.k_nearest(query, 7) == b.k_nearest(query, 7));
    REQUIRE(a.radius_search(query, 0.2) == b.radius_search(query, 0.2));
  }
  CHECK(a.to_bytes() != b.to_bytes());  // the parameters differ
  lara::CaseMemory<3> c = a;
  c.move(0, Eigen::Vector3d(9, 9, 9));
  c.remove(1);
  CHECK(a.size() == 300);
  CHECK(a.point(0) == points[0]);
  CHECK(c.size() == 299);
  REQUIRE_NOTHROW(a.verify_structure());
  REQUIRE_NOTHROW(c.verify_structure());
}

TEST_CASE("case memory: empty memory and edge queries", "[unit]") {
  lara::DynamicCaseMemory memory(2);
  const Eigen::Vector2d q(0.0, 0.0);
  CHECK(memory.empty());
  CHECK(memory.k_nearest(q, 5).empty());
  CHECK(memory.radius_search(q, 10.0).empty());
  CHECK(memory.ids().empty());
  memory.insert(42, Eigen::Vector2d(3.0, 4.0));
  CHECK(memory.k_nearest(q, 0).empty());
  const std::vector<Neighbor> one = memory.k_nearest(q, 3);
  REQUIRE(one.size() == 1);
  CHECK(one[0] == Neighbor{42, 25.0});
  CHECK(memory.radius_search(q, 5.0).size() == 1);  // the boundary is included
  CHECK(memory.radius_search(q, std::nextafter(5.0, 0.0)).empty());
  memory.remove(42);
  CHECK(memory.empty());
  memory.insert(42, Eigen::Vector2d(1.0, 0.0));  // a removed id can come back
  CHECK(memory.k_nearest(q, 1).front() == Neighbor{42, 1.0});
}
