// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The instance-based approximator (SPEC section 4, "Instance-based"): the conformance battery
// with identity and non-identity skewing, then its own properties against brute force — the
// density radius, the kernel average, the value of a new instance, LRU eviction.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "../approx/conformance.hpp"
#include "fixtures.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/core/rng.hpp"

using namespace lara;
using namespace lara::test;

namespace {

InstanceBasedParams params(std::size_t k, double sigma, double rho, std::size_t max_cases) {
  InstanceBasedParams p;
  p.k = k;
  p.sigma = sigma;
  p.rho = rho;
  p.max_cases = max_cases;
  return p;
}

// The kernel average over every instance by brute force: the k nearest by (distance, slot),
// raw weights exp(-d^2 / sigma^2), normalised.
double brute_predict(const InstanceBased& a, const Eigen::VectorXd& q, ActiveSet* set = nullptr) {
  const Eigen::VectorXd u = to_unit(a, q);
  std::vector<std::pair<double, std::uint32_t>> all = nearest_first(u, unit_positions(a));
  all.resize(std::min(all.size(), a.params().k));
  if (all.empty()) return a.params().initial_value;
  double wsum = 0.0, f = 0.0;
  const double s2 = a.params().sigma * a.params().sigma;
  for (const auto& item : all) wsum += std::exp(-item.first / s2);
  for (const auto& item : all) {
    const double w = std::exp(-item.first / s2) / wsum;
    f += w * a.value(item.second);
    if (set) set->push_back(item.second, w);
  }
  return f;
}

}  // namespace

TEST_CASE("conformance: instance-based", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "instance-based";
  spec.make = [] { return std::make_unique<InstanceBased>(box3(), params(4, 0.15, 0.1, 3000)); };
  spec.make_other_shape = [] { return std::make_unique<InstanceBased>(box3(), params(5, 0.15, 0.1, 3000)); };
  spec.weight_sum = 1.0;
  // A new instance takes the current prediction; f(q) then moves only by the neighbour it
  // displaces from the k nearest: measured at most 0.12 here (targets of size ~3).
  spec.visit_tolerance = 0.2;
  spec.make_fit = [] { return std::make_unique<InstanceBased>(square(), params(8, 0.035, 0.035, 5000)); };
  spec.fit_rmse_bound = 0.026;  // measured 0.0210
  conformance::run(spec);
}

TEST_CASE("conformance: instance-based, skewed", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "instance-based-skewed";
  spec.make = [] { return std::make_unique<InstanceBased>(box3(), params(4, 0.15, 0.1, 3000), mixed_skew()); };
  spec.make_other_shape = [] { return std::make_unique<InstanceBased>(box3(), params(4, 0.15, 0.1, 3000)); };
  spec.weight_sum = 1.0;
  spec.visit_tolerance = 0.2;  // measured 0.12
  spec.make_fit = [] {
    return std::make_unique<InstanceBased>(square(), params(8, 0.035, 0.035, 5000),
                                           Skewing::uniform(2, SkewMap::sigmoid(0.5, 2.0)));
  };
  spec.fit_rmse_bound = 0.034;  // measured 0.0268
  conformance::run(spec);
}

TEST_CASE("instance-based: parameters are validated, naming the field", "[unit]") {
  const auto rejects = [](InstanceBasedParams p, const char* field) {
    CHECK_THROWS_WITH(InstanceBased(square(), p), Catch::Matchers::Contains(field));
  };
  InstanceBasedParams p;
  p.k = 0;
  rejects(p, "instance_based.k");
  p = {};
  p.k = 65;
  rejects(p, "instance_based.k");
  p = {};
  p.sigma = 0.0;
  rejects(p, "instance_based.sigma");
  p = {};
  p.sigma = std::numeric_limits<double>::infinity();
  rejects(p, "instance_based.sigma");
  p = {};
  p.rho = -0.1;
  rejects(p, "instance_based.rho");
  p = {};
  p.rho = std::numeric_limits<double>::quiet_NaN();
  rejects(p, "instance_based.rho");
  p = {};
  p.max_cases = 0;
  rejects(p, "instance_based.max_cases");
  p = {};
  p.initial_value = std::numeric_limits<double>::quiet_NaN();
  rejects(p, "instance_based.initial_value");
  CHECK_NOTHROW(InstanceBased(square(), InstanceBasedParams{}));
}

TEST_CASE("instance-based: an empty memory predicts the initial value; the first visit stores it", "[unit]") {
  InstanceBasedParams p;
  p.initial_value = 2.5;
  InstanceBased a(square(), p);
  ActiveSet set;
  const Eigen::Vector2d q(0.3, -0.2);
  CHECK(a.size() == 0);
  CHECK(a.predict(q) == 2.5);
  a.active_set(q, set);
  CHECK(set.empty());
  CHECK(a.parameter(0) == 2.5);
  a.visit(q);
  REQUIRE(a.size() == 1);
  CHECK(a.value(0) == 2.5);
  CHECK(a.position(0).isApprox(Eigen::VectorXd(q), 1e-15));
  a.active_set(q, set);
  REQUIRE(set.size() == 1);
  CHECK(set.index[0] == 0);
  CHECK(set.weight[0] == 1.0);
}

TEST_CASE("instance-based: no two instances are within rho, and every visited input is covered", "[unit]") {
  const bool skewed = GENERATE(false, true);
  const double rho = 0.08;
  const InstanceBased proto(box3(), params(6, 0.1, rho, 100000), skewed ? mixed_skew() : Skewing());
  InstanceBased a = proto;
  Rng rng(5, stream_id(skewed ? "rho-skewed" : "rho"));
  std::vector<Eigen::VectorXd> visited;
  for (int i = 0; i < 3000; ++i) {
    // Half uniform, half clustered around one point, where the rule matters most.
    Eigen::VectorXd q = rng.bernoulli(0.5) ? box3().sample(rng)
                                           : box3().clamped(Eigen::Vector3d(0.5 + rng.normal(0.0, 0.1),
                                                                            20.0 + rng.normal(0.0, 2.0),
                                                                            rng.normal(0.0, 0.5)));
    a.visit(q);
    visited.push_back(q);
  }
  REQUIRE(a.size() > 100);
  std::size_t too_close = 0;
  for (std::uint32_t i = 0; i < a.size(); ++i) {
    for (std::uint32_t j = i + 1; j < a.size(); ++j) {
      if (squared_distance(a.unit_position(i), a.unit_position(j)) <= rho * rho) ++too_close;
    }
  }
  CHECK(too_close == 0);
  std::size_t uncovered = 0;
  for (const Eigen::VectorXd& q : visited) {
    if (nearest_squared_distance(a, to_unit(a, q)) > rho * rho) ++uncovered;
  }
  CHECK(uncovered == 0);
}

TEST_CASE("instance-based: predictions and active sets equal a brute-force kernel average", "[unit]") {
  InstanceBased a(box3(), params(5, 0.12, 0.06, 100000), mixed_skew());
  Rng rng(11);
  ActiveSet set;
  for (int i = 0; i < 800; ++i) {
    const Eigen::VectorXd q = box3().sample(rng);
    a.visit(q);
    a.active_set(q, set);
    a.update(set, 0.5 * (std::sin(q(0)) + q(2) * 0.1 - a.predict(q)));
  }
  ActiveSet expected;
  double worst = 0.0;
  int set_mismatch = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = box3().sample(rng);
    expected.clear();
    const double f = brute_predict(a, q, &expected);
    worst = std::max(worst, std::abs(a.predict(q) - f));
    a.active_set(q, set);
    if (set.index != expected.index) ++set_mismatch;
    for (std::size_t k = 0; k < set.size() && k < expected.size(); ++k) {
      worst = std::max(worst, std::abs(set.weight[k] - expected.weight[k]));
    }
  }
  CHECK(set_mismatch == 0);
  CHECK(worst < 1e-12);
}

TEST_CASE("instance-based: a new instance's value is the prediction before the visit", "[unit]") {
  InstanceBased a(square(), params(4, 0.2, 0.1, 100000));
  Rng rng(3);
  ActiveSet set;
  int created = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::VectorXd q = square().sample(rng);
    const double before = a.predict(q);
    const std::size_t n = a.size();
    a.visit(q);
    if (a.size() > n) {
      ++created;
      CHECK(a.value(static_cast<std::uint32_t>(n)) == before);
      CHECK(a.usage_order().front() == n);
    }
    a.active_set(q, set);
    a.update(set, 0.5 * (q(0) * q(1) - a.predict(q)));
  }
  CHECK(created > 50);
}

TEST_CASE("instance-based: eviction keeps size <= max_cases and reuses the least recently used slot", "[unit]") {
  const std::size_t max_cases = 40;
  InstanceBased a(square(), params(3, 0.1, 0.05, max_cases));
  Rng rng(8);
  int evictions = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::VectorXd q = square().sample(rng);
    const std::size_t n = a.size();
    const std::vector<std::uint32_t> order = a.usage_order();
    const std::vector<Eigen::VectorXd> before = unit_positions(a);
    a.visit(q);
    CHECK(a.size() <= max_cases);
    CHECK(a.usage_order().size() == a.size());
    if (n == max_cases) {
      // The moved slot, if any, must be the previous tail; every other slot is untouched.
      std::vector<std::uint32_t> changed;
      for (std::uint32_t s = 0; s < n; ++s) {
        if (a.unit_position(s) != before[s]) changed.push_back(s);
      }
      REQUIRE(changed.size() <= 1);
      if (!changed.empty()) {
        ++evictions;
        // The neighbours of q count as used first, so the victim is the least recently used
        // slot among the others.
        const Eigen::VectorXd u = to_unit(a, q);
        const std::vector<std::pair<double, std::uint32_t>> all = nearest_first(u, before);
        std::uint32_t victim = 0;
        for (auto it = order.rbegin(); it != order.rend(); ++it) {
          bool neighbour = false;
          for (std::size_t j = 0; j < a.params().k; ++j) neighbour = neighbour || all[j].second == *it;
          if (!neighbour) {
            victim = *it;
            break;
          }
        }
        CHECK(changed[0] == victim);
        CHECK(a.usage_order().front() == changed[0]);
        CHECK(a.unit_position(changed[0]).isApprox(to_unit(a, q), 1e-15));
      }
    }
  }
  CHECK(a.size() == max_cases);
  CHECK(evictions > 100);
  // The memory still answers like brute force after many evictions (moves in the k-d tree).
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = square().sample(rng);
    worst = std::max(worst, std::abs(a.predict(q) - brute_predict(a, q)));
  }
  CHECK(worst < 1e-12);
}

TEST_CASE("instance-based: the usage order puts the visited neighbours first", "[unit]") {
  InstanceBased a(square(), params(2, 0.1, 0.0, 100));
  for (double x : {-0.9, -0.5, 0.0, 0.5, 0.9}) a.visit(Eigen::Vector2d(x, 0.0));
  CHECK(a.usage_order() == std::vector<std::uint32_t>{4, 3, 2, 1, 0});
  a.visit(Eigen::Vector2d(-0.6, 0.0));  // slots 1 (at -0.5, nearest) and 0 (at -0.9)
  CHECK(a.size() == 6);                  // rho = 0: a new instance at -0.6 as well
  CHECK(a.usage_order() == std::vector<std::uint32_t>{5, 1, 0, 4, 3, 2});
}

TEST_CASE("instance-based: predict, active_set and update allocate nothing once the memory is full", "[unit]") {
  InstanceBased a(box3(), params(8, 0.1, 0.05, 500));
  Rng rng(4);
  for (int i = 0; i < 3000; ++i) a.visit(box3().sample(rng));
  REQUIRE(a.size() == 500);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 64; ++i) qs.push_back(box3().sample(rng));
  ActiveSet set;
  double sink = 0.0;
  const auto pass = [&] {
    for (const Eigen::VectorXd& q : qs) {
      a.active_set(q, set);
      sink += a.predict(q);
      const double f = a.evaluate(q, set);
      a.update(set, 0.1 * (q(0) - f));
    }
  };
  pass();
  const std::size_t before = test::allocation_count();
  pass();
  CHECK(test::allocation_count() - before == 0);
  CHECK(std::isfinite(sink));
}

TEST_CASE("instance-based: the fused visit and evaluation equal the two calls while growing and evicting", "[unit]") {
  // max_cases above k (the visit knows the neighbours after a store) and at most k (it queries
  // again: the instance it evicts may be one of them); rho large enough that some visits only
  // mark their neighbours.
  const std::size_t shapes[][2] = {{3, 40}, {8, 200}, {8, 5}, {4, 4}};
  for (const auto& shape : shapes) {
    INFO("k = " << shape[0] << ", max_cases = " << shape[1]);
    InstanceBased a(square(), params(shape[0], 0.1, 0.08, shape[1]));
    InstanceBased b = a;
    Rng rng(31);
    ActiveSet expected, got;
    int stores = 0, marks = 0;
    for (int i = 0; i < 1500; ++i) {
      const Eigen::VectorXd q = square().sample(rng);
      UnitPoint u;
      b.map_input(q, u);
      const std::vector<std::pair<double, std::uint32_t>> nearest = nearest_first(to_unit(a, q), unit_positions(a));
      ++(nearest.empty() || nearest.front().first > 0.08 * 0.08 ? stores : marks);
      a.visit(q);
      const double f = a.evaluate(q, expected);
      const double g = b.visit_evaluate_mapped(u, got);
      REQUIRE(std::memcmp(&f, &g, sizeof f) == 0);
      REQUIRE(got.index == expected.index);
      REQUIRE(got.weight == expected.weight);
    }
    CHECK(a.to_bytes() == b.to_bytes());
    CHECK(stores > 50);
    CHECK(marks > 10);
  }
}
