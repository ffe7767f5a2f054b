// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Threads sharing one approximator (docs/concurrency.md): a learner visits and updates it under
// the exclusive AccessLock while readers predict under the shared one. Every reader's batch is
// consistent (predict, evaluate, predict_tails and a clone taken under the same lock agree bit
// for bit), and the learner ends exactly where it ends alone: readers change nothing.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/core/rng.hpp"

namespace {

using Factory = std::function<std::unique_ptr<lara::Approximator>()>;

lara::BoxSpace box() { return lara::BoxSpace::cube(3, -1.0, 1.0); }

Eigen::VectorXd random_input(lara::Rng& rng) {
  Eigen::VectorXd q(3);
  for (Eigen::Index i = 0; i < 3; ++i) q(i) = rng.uniform(-1.0, 1.0);
  return q;
}

// The learner's protocol (approximator.hpp) toward a smooth target, `steps` times; with
// `lock`, each step holds the approximator's lock alone.
void learn(lara::Approximator& a, int steps, bool lock) {
  lara::Rng rng(11, 3);
  lara::ActiveSet set;
  std::vector<double> traces;
  for (int s = 0; s < steps; ++s) {
    const Eigen::VectorXd q = random_input(rng);
    const double target = std::sin(2.0 * q(0)) + q(1) * q(2);
    std::unique_lock<lara::AccessLock> hold(a.access_lock(), std::defer_lock);
    if (lock) hold.lock();
    a.visit(q);
    const double f = a.evaluate(q, set);
    const double alpha_delta = 0.3 * a.step_size_scale() * (target - f);
    if (s % 2 == 0) {
      a.update(set, alpha_delta);
    } else {
      // A learner's traced step: the update over its own arrays, then their decay.
      traces.assign(set.weight.begin(), set.weight.end());
      a.update(set.index.data(), traces.data(), set.size(), alpha_delta);
      for (double& e : traces) e *= 0.9;
    }
  }
}

struct Outcome {
  std::size_t bad = 0;
  std::string first;
  int batches = 0;
};

// Batches of 8 predictions under one shared lock, each checked against evaluate, predict_tails
// and a clone taken under the same lock.
Outcome read(const lara::Approximator& a, int reader, const std::atomic<bool>& learning) {
  Outcome out;
  lara::Rng rng(50 + static_cast<std::uint64_t>(reader), 3);
  lara::ActiveSet set;
  auto note = [&](const std::string& what) {
    if (out.bad++ == 0) out.first = what;
  };
  try {
    while (out.batches < 10 || (learning.load() && out.batches < 2000)) {
      std::shared_lock<lara::AccessLock> hold(a.access_lock());
      const std::unique_ptr<lara::Approximator> copy = a.clone();
      for (int i = 0; i < 8; ++i) {
        const Eigen::VectorXd q = random_input(rng);
        const double v = a.predict(q);
        if (a.evaluate(q, set) != v) note("evaluate differs from predict");
        double tail = 0.0;
        a.predict_tails(q.head(2), q.tail(1), &tail);
        if (tail != v) note("predict_tails differs from predict");
        if (copy->predict(q) != v) note("a clone taken under the same lock predicts otherwise");
      }
      ++out.batches;
    }
  } catch (const std::exception& e) {
    note(std::string("reader: ") + e.what());
  }
  return out;
}

void run_shared(const Factory& make) {
  constexpr int kSteps = 3000, kReaders = 2;
  const std::unique_ptr<lara::Approximator> shared = make();
  std::atomic<bool> learning{true};
  std::vector<Outcome> outcomes(kReaders);
  {
    std::vector<std::thread> threads;
    threads.emplace_back([&] {
      learn(*shared, kSteps, true);
      learning = false;
    });
    for (int r = 0; r < kReaders; ++r) {
      threads.emplace_back([&, r] { outcomes[static_cast<std::size_t>(r)] = read(*shared, r, learning); });
    }
    for (auto& t : threads) t.join();
  }
  for (const Outcome& o : outcomes) {
    INFO(o.first);
    CHECK(o.bad == 0);
    CHECK(o.batches >= 10);
  }
  // The same learning alone gives the same bytes: the readers changed nothing.
  const std::unique_ptr<lara::Approximator> alone = make();
  learn(*alone, kSteps, false);
  CHECK(shared->to_bytes() == alone->to_bytes());
  CHECK(shared->to_bytes() != make()->to_bytes());  // and it did learn
}

}  // namespace

TEST_CASE("approximators: a learner and readers share one approximator through its lock", "[threads]") {
  SECTION("lookup table") {
    lara::LookupTableParams p;
    p.resolution = {8};
    run_shared([p] { return std::make_unique<lara::LookupTable>(box(), p); });
  }
  SECTION("cmac, dense") {
    run_shared([] { return std::make_unique<lara::Cmac>(box()); });
  }
  SECTION("cmac, hashed") {
    lara::TileCoderParams p;
    p.storage = lara::TileStorage::hashed;
    p.hash_size = 512;  // collisions: the hashed slots are claimed while readers predict
    run_shared([p] { return std::make_unique<lara::Cmac>(box(), p); });
  }
  SECTION("instance-based") {
    lara::InstanceBasedParams p;
    p.k = 4;
    p.max_cases = 300;  // the memory fills up and then recycles its least recently used cases
    run_shared([p] { return std::make_unique<lara::InstanceBased>(box(), p); });
  }
  SECTION("case-based") {
    lara::CaseBasedParams p;
    p.cases = 200;
    p.k = 4;
    run_shared([p] { return std::make_unique<lara::CaseBased>(box(), p); });
  }
}

TEST_CASE("approximators: a clone has a lock of its own", "[threads]") {
  const lara::Cmac a(box());
  std::unique_lock<lara::AccessLock> hold(a.access_lock());
  const std::unique_ptr<lara::Approximator> b = a.clone();
  CHECK(&b->access_lock() != &a.access_lock());
  CHECK(b->access_lock().try_lock());
  b->access_lock().unlock();
}
