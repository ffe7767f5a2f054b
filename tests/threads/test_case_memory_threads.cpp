// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Threads sharing one CaseMemory (docs/concurrency.md): writers insert, remove, move and
// rebuild under the exclusive AccessLock while readers query under the shared one, and every
// query equals a brute-force scan of the state it saw; the final content is exactly what the
// writers did. Readers on a memory nobody modifies need no lock at all. ./setup.sh tsan runs
// these under ThreadSanitizer, which also checks that const queries write nothing shared.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "lara/core/rng.hpp"
#include "lara/memory/case_memory.hpp"

namespace {

using lara::CaseId;
using lara::Neighbor;

// Catch2's assertions are not thread-safe: worker threads record what went wrong, the main
// thread checks it after joining.
class Failures {
 public:
  void add(const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++count_;
    if (messages_.size() < 5) messages_.push_back(message);
  }
  std::size_t count() const { return count_; }
  std::string summary() const {
    std::string s;
    for (const auto& m : messages_) s += m + "\n";
    return s;
  }

 private:
  std::mutex mutex_;
  std::size_t count_ = 0;
  std::vector<std::string> messages_;
};

template <class M>
M make_memory(Eigen::Index dim) {
  lara::CaseMemoryParams params;
  params.leaf_size = 4;  // small leaves: many splits and partial rebuilds while readers wait
  if constexpr (M::Point::RowsAtCompileTime == Eigen::Dynamic) {
    return M(dim, params);
  } else {
    return M(params);
  }
}

template <class M>
constexpr Eigen::Index dim_of() {
  return M::Point::RowsAtCompileTime == Eigen::Dynamic ? 4 : M::Point::RowsAtCompileTime;
}

Eigen::VectorXd random_point(lara::Rng& rng, Eigen::Index dim) {
  Eigen::VectorXd p(dim);
  for (Eigen::Index i = 0; i < dim; ++i) p(i) = rng.uniform();
  return p;
}

// Every stored point sorted by (squared distance to q, id), by a linear scan: the oracle of a
// query, taken under the same lock as the query so that both see the same state.
template <class M>
std::vector<Neighbor> scan(const M& memory, const Eigen::VectorXd& q) {
  std::vector<Neighbor> all;
  memory.for_each([&](CaseId id, const typename M::PointView& p) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < q.size(); ++i) sum += (q(i) - p(i)) * (q(i) - p(i));
    all.push_back({id, sum});
  });
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance < b.squared_distance || (a.squared_distance == b.squared_distance && a.id < b.id);
  });
  return all;
}

// What one writer thread did: its own ids (disjoint from the other writers') and their points.
using Content = std::map<CaseId, Eigen::VectorXd>;

template <class M>
void write(M& memory, int writer, int operations, Content& mine, Failures& failures) {
  lara::Rng rng(static_cast<std::uint64_t>(writer) + 1, 7);
  const Eigen::Index d = memory.dim();
  CaseId next = (static_cast<CaseId>(writer) + 1) << 32;
  std::vector<CaseId> ids;  // == the keys of `mine`, for drawing one at random
  try {
    for (int op = 0; op < operations; ++op) {
      const double r = rng.uniform();
      if (ids.empty() || r < 0.55) {
        const Eigen::VectorXd p = random_point(rng, d);
        {
          std::unique_lock<lara::AccessLock> lock(memory.access_lock());
          memory.insert(next, p);
        }
        mine[next] = p;
        ids.push_back(next++);
      } else if (r < 0.85) {
        const std::size_t at = rng.below(ids.size());
        {
          std::unique_lock<lara::AccessLock> lock(memory.access_lock());
          memory.remove(ids[at]);
        }
        mine.erase(ids[at]);
        ids[at] = ids.back();
        ids.pop_back();
      } else if (r < 0.995) {
        const CaseId id = ids[rng.below(ids.size())];
        const Eigen::VectorXd p = random_point(rng, d);
        {
          std::unique_lock<lara::AccessLock> lock(memory.access_lock());
          memory.move(id, p);
        }
        mine[id] = p;
      } else {
        std::unique_lock<lara::AccessLock> lock(memory.access_lock());
        memory.rebuild();
      }
    }
  } catch (const std::exception& e) {
    failures.add(std::string("writer: ") + e.what());
  }
}

// Batches of queries under one shared lock (as the Python binding answers a batch), each checked
// against the scan of the same state. Returns the number of batches answered.
template <class M>
int read(const M& memory, int reader, const std::atomic<int>& writers_left, Failures& failures) {
  lara::Rng rng(100 + static_cast<std::uint64_t>(reader), 7);
  const Eigen::Index d = memory.dim();
  std::vector<Neighbor> found, within;
  int batches = 0;
  try {
    // At least 20 batches; then as long as a writer runs, up to a bound.
    while (batches < 20 || (writers_left.load() > 0 && batches < 3000)) {
      std::shared_lock<lara::AccessLock> lock(memory.access_lock());
      for (int i = 0; i < 4; ++i) {
        const Eigen::VectorXd q = random_point(rng, d);
        const std::vector<Neighbor> all = scan(memory, q);
        const std::size_t k = 5;
        memory.k_nearest(q, k, found);
        const std::vector<Neighbor> expect_k(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(std::min(k, all.size())));
        if (found != expect_k) failures.add("k_nearest differs from the scan at size " + std::to_string(all.size()));
        const double radius = 0.2;
        memory.radius_search(q, radius, within);
        std::vector<Neighbor> expect_r;
        for (const Neighbor& n : all) {
          if (n.squared_distance <= radius * radius) expect_r.push_back(n);
        }
        if (within != expect_r) failures.add("radius_search differs from the scan at size " + std::to_string(all.size()));
        if (memory.size() != all.size()) failures.add("size() differs from the points for_each visits");
      }
      ++batches;
    }
  } catch (const std::exception& e) {
    failures.add(std::string("reader: ") + e.what());
  }
  return batches;
}

}  // namespace

TEMPLATE_TEST_CASE("case memory: writers and readers share one memory through its lock", "[threads]",
                   lara::CaseMemory<2>, lara::CaseMemory<3>, lara::CaseMemory<6>, lara::DynamicCaseMemory) {
  TestType memory = make_memory<TestType>(dim_of<TestType>());
  constexpr int kWriters = 2, kReaders = 2, kOperations = 1500;
  std::vector<Content> content(kWriters);
  std::atomic<int> writers_left{kWriters};
  std::vector<int> batches(kReaders, 0);
  Failures failures;
  {
    std::vector<std::thread> threads;
    for (int w = 0; w < kWriters; ++w) {
      threads.emplace_back([&, w] {
        write(memory, w, kOperations, content[static_cast<std::size_t>(w)], failures);
        --writers_left;
      });
    }
    for (int r = 0; r < kReaders; ++r) {
      threads.emplace_back([&, r] { batches[static_cast<std::size_t>(r)] = read(memory, r, writers_left, failures); });
    }
    for (auto& t : threads) t.join();
  }
  INFO(failures.summary());
  REQUIRE(failures.count() == 0);
  for (int b : batches) CHECK(b >= 20);

  // The memory holds exactly what the writers left, at the points they last gave.
  std::vector<CaseId> expected;
  for (const Content& c : content) {
    for (const auto& [id, p] : c) expected.push_back(id);
  }
  std::sort(expected.begin(), expected.end());
  REQUIRE(memory.ids() == expected);
  REQUIRE(!expected.empty());
  for (const Content& c : content) {
    for (const auto& [id, p] : c) REQUIRE(Eigen::VectorXd(memory.point(id)) == p);
  }
  memory.verify_structure();
}

TEMPLATE_TEST_CASE("case memory: readers of an unchanging memory need no lock", "[threads]", lara::CaseMemory<3>,
                   lara::DynamicCaseMemory) {
  TestType memory = make_memory<TestType>(dim_of<TestType>());
  lara::Rng rng(3, 1);
  const Eigen::Index d = memory.dim();
  for (CaseId id = 0; id < 2000; ++id) memory.insert(id, random_point(rng, d));
  std::vector<Eigen::VectorXd> queries;
  for (int i = 0; i < 200; ++i) queries.push_back(random_point(rng, d));
  // The answers of one thread alone...
  std::vector<std::vector<Neighbor>> alone;
  for (const auto& q : queries) alone.push_back(memory.k_nearest(q, 7));

  // ...and of four threads at once, each through all queries from a different start.
  constexpr int kThreads = 4;
  std::vector<int> differing(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::vector<Neighbor> found;
      for (std::size_t i = 0; i < queries.size(); ++i) {
        const std::size_t j = (i + static_cast<std::size_t>(t) * 50) % queries.size();
        memory.k_nearest(queries[j], 7, found);
        if (found != alone[j]) ++differing[static_cast<std::size_t>(t)];
        memory.radius_search(queries[j], 0.05, found);
        if (!found.empty() && found.front() != alone[j].front()) ++differing[static_cast<std::size_t>(t)];
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int n : differing) CHECK(n == 0);
}

TEST_CASE("case memory: a copy has a lock of its own, and assignment keeps the lock", "[threads]") {
  lara::CaseMemory<2> a;
  a.insert(1, Eigen::Vector2d(0.5, 0.5));
  std::unique_lock<lara::AccessLock> hold(a.access_lock());
  lara::CaseMemory<2> b = a;  // copying reads a: allowed while this thread holds a's lock
  CHECK(&b.access_lock() != &a.access_lock());
  CHECK(b.access_lock().try_lock());  // b's lock is free although a's is held
  b.access_lock().unlock();
  lara::AccessLock* const before = &a.access_lock();
  a = lara::CaseMemory<2>();  // the holder of a's lock still holds it after the assignment
  CHECK(&a.access_lock() == before);
  CHECK_FALSE(a.access_lock().try_lock_shared());
  hold.unlock();
  CHECK(a.access_lock().try_lock_shared());
  a.access_lock().unlock_shared();
  CHECK(a.empty());
}
