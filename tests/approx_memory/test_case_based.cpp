// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The case-based approximator (SPEC section 4, "Case-based"): the conformance battery with
// identity and non-identity skewing, with and without gradients, then its own properties —
// placement, the local-linear kernel average against brute force, self-organisation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "../approx/conformance.hpp"
#include "fixtures.hpp"
#include "lara/approx/case_based.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/rng.hpp"

using namespace lara;
using namespace lara::test;

namespace {

CaseBasedParams params(std::size_t cases, std::size_t k, double sigma, double eta, bool gradient,
                       CasePlacement placement = CasePlacement::random) {
  CaseBasedParams p;
  p.cases = cases;
  p.k = k;
  p.sigma = sigma;
  p.eta = eta;
  p.learn_gradient = gradient;
  p.placement = placement;
  return p;
}

// sum_i w_i (v_i + g_i^T (u - c_i)) over the k nearest cases, by brute force.
double brute_predict(const CaseBased& a, const Eigen::VectorXd& q) {
  const Eigen::VectorXd u = to_unit(a, q);
  std::vector<std::pair<double, std::uint32_t>> all = nearest_first(u, unit_positions(a));
  all.resize(a.params().k);
  const double s2 = a.params().sigma * a.params().sigma;
  double wsum = 0.0, f = 0.0;
  for (const auto& item : all) wsum += std::exp(-item.first / s2);
  for (const auto& item : all) {
    const Eigen::VectorXd c = a.unit_position(item.second);
    const double local = a.value(item.second) + a.gradient(item.second).dot(u - c);
    f += std::exp(-item.first / s2) / wsum * local;
  }
  return f;
}

// A smooth target over the first three inputs (fewer when the input has fewer).
double target(const Eigen::VectorXd& q) {
  const double weights[] = {0.0, 0.05, -0.1};
  double f = std::sin(q(0));
  for (Eigen::Index d = 1; d < std::min<Eigen::Index>(q.size(), 3); ++d) f += weights[d] * q(d);
  return f;
}

void train(Approximator& a, Rng& rng, int steps, double alpha = 0.3) {
  ActiveSet set;
  for (int i = 0; i < steps; ++i) {
    const Eigen::VectorXd q = a.bounds().sample(rng);
    a.visit(q);
    const double f = a.evaluate(q, set);
    a.update(set, alpha * a.step_size_scale() * (target(q) - f));
  }
}

}  // namespace

// The battery with eta = 0: visit() leaves everything unchanged (tolerance 0), so the
// battery's allocation check, which puts visit() in its steady-state loop, applies in full.
// Self-organising configurations (eta > 0) follow below: their visit() moves cases through
// CaseMemory::move, whose occasional rebuilds allocate (see case_based.hpp).
TEST_CASE("conformance: case-based, gradients", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "case-based-gradients";
  spec.make = [] { return std::make_unique<CaseBased>(box3(), params(300, 6, 0.15, 0.0, true)); };
  spec.make_other_shape = [] { return std::make_unique<CaseBased>(box3(), params(301, 6, 0.15, 0.0, true)); };
  spec.nonnegative_weights = false;  // the gradient weights w_i (u - c_i)_j / sigma
  spec.visit_tolerance = 0.0;
  spec.make_fit = [] {
    return std::make_unique<CaseBased>(square(), params(400, 8, 0.06, 0.0, true, CasePlacement::grid));
  };
  spec.fit_rmse_bound = 0.016;  // measured 0.0124
  conformance::run(spec);
}

TEST_CASE("conformance: case-based, constants, skewed", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "case-based-constants-skewed";
  spec.make = [] { return std::make_unique<CaseBased>(box3(), params(300, 6, 0.15, 0.0, false), mixed_skew()); };
  spec.make_other_shape = [] { return std::make_unique<CaseBased>(box3(), params(300, 6, 0.15, 0.0, false)); };
  spec.weight_sum = 1.0;
  spec.visit_tolerance = 0.0;
  spec.make_fit = [] {
    return std::make_unique<CaseBased>(square(), params(400, 8, 0.06, 0.0, false, CasePlacement::grid),
                                       Skewing::uniform(2, SkewMap::sigmoid(0.5, 2.0)));
  };
  spec.fit_rmse_bound = 0.030;  // measured 0.0240
  conformance::run(spec);
}

TEST_CASE("conformance: case-based, gradients, skewed, grid", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "case-based-gradients-skewed-grid";
  spec.make = [] {
    return std::make_unique<CaseBased>(box3(), params(343, 6, 0.15, 0.0, true, CasePlacement::grid), mixed_skew());
  };
  spec.make_other_shape = [] {
    return std::make_unique<CaseBased>(box3(), params(343, 6, 0.15, 0.0, false, CasePlacement::grid), mixed_skew());
  };
  spec.nonnegative_weights = false;
  spec.visit_tolerance = 0.0;
  conformance::run(spec);
}

TEST_CASE("conformance: case-based, self-organising", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "case-based-self-organising";
  spec.make = [] { return std::make_unique<CaseBased>(box3(), params(300, 6, 0.15, 0.05, true)); };
  spec.make_other_shape = [] { return std::make_unique<CaseBased>(box3(), params(300, 6, 0.15, 0.1, true)); };
  spec.nonnegative_weights = false;
  // Moving cases keeps each case's local model but changes the kernel weights, so visit()
  // may change f(q); its exact motion is checked by the eta test below.
  spec.visit_tolerance = std::numeric_limits<double>::infinity();
  spec.visit_may_allocate = true;
  conformance::run(spec);
}

TEST_CASE("case-based: parameters are validated, naming the field", "[unit]") {
  const auto rejects = [](CaseBasedParams p, const char* field) {
    CHECK_THROWS_WITH(CaseBased(square(), p), Catch::Matchers::Contains(field));
  };
  CaseBasedParams p;
  p.cases = 0;
  rejects(p, "case_based.cases");
  p = {};
  p.k = 0;
  rejects(p, "case_based.k");
  p = {};
  p.cases = 5;
  p.k = 6;
  rejects(p, "case_based.k");
  p = {};
  p.sigma = -1.0;
  rejects(p, "case_based.sigma");
  p = {};
  p.eta = 1.5;
  rejects(p, "case_based.eta");
  p = {};
  p.eta = std::numeric_limits<double>::quiet_NaN();
  rejects(p, "case_based.eta");
  p = {};
  p.placement = CasePlacement::grid;
  p.cases = 1000;  // not a square
  rejects(p, "case_based.cases");
  p = {};
  p.placement = static_cast<CasePlacement>(7);
  rejects(p, "case_based.placement");
  p = {};
  p.initial_value = std::numeric_limits<double>::infinity();
  rejects(p, "case_based.initial_value");
  p = {};
  p.placement = CasePlacement::grid;
  p.cases = 900;
  CHECK_NOTHROW(CaseBased(square(), p));
}

TEST_CASE("case-based: placement is a seeded uniform draw or a grid of cell centres", "[unit]") {
  const CaseBased a(box3(), params(200, 4, 0.1, 0.0, true));
  const CaseBased b(box3(), params(200, 4, 0.1, 0.0, true));
  CaseBasedParams other = params(200, 4, 0.1, 0.0, true);
  other.seed = 2;
  const CaseBased c(box3(), other);
  int differ = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::uint32_t i = 0; i < a.size(); ++i) {
    CHECK(a.unit_position(i) == b.unit_position(i));
    if (a.unit_position(i) != c.unit_position(i)) ++differ;
    CHECK(a.unit_position(i).minCoeff() >= 0.0);
    CHECK(a.unit_position(i).maxCoeff() <= 1.0);
    mean += a.unit_position(i);
  }
  CHECK(differ == 200);
  mean /= 200.0;
  CHECK((mean.array() - 0.5).abs().maxCoeff() < 0.07);  // 3.5 standard errors of 0.29 / sqrt(200)

  const CaseBased g(square(), params(16, 4, 0.1, 0.0, true, CasePlacement::grid));
  std::vector<std::pair<double, double>> got;
  for (std::uint32_t i = 0; i < g.size(); ++i) got.emplace_back(g.unit_position(i)(0), g.unit_position(i)(1));
  std::sort(got.begin(), got.end());
  std::vector<std::pair<double, double>> want;
  for (int x = 0; x < 4; ++x) {
    for (int y = 0; y < 4; ++y) want.emplace_back((x + 0.5) / 4.0, (y + 0.5) / 4.0);
  }
  CHECK(got == want);
  // Uniform in the skewed space: a power-law skewing around 0.3 gathers cases near 0.3 in the
  // input space.
  const CaseBased s(BoxSpace::cube(1, 0.0, 1.0), params(100, 4, 0.1, 0.0, true, CasePlacement::grid),
                    Skewing::uniform(1, SkewMap::power(0.3, 3.0)));
  int near_centre = 0;
  for (std::uint32_t i = 0; i < s.size(); ++i) near_centre += std::abs(s.position(i)(0) - 0.3) < 0.1 ? 1 : 0;
  CHECK(near_centre > 50);  // an unskewed grid puts 20 there
}

TEST_CASE("case-based: seed 0 places with the owner's seed, so every replication places its own", "[unit]") {
  ApproximatorSpec spec;
  spec.kind = "case-based";
  spec.params = params(200, 4, 0.1, 0.0, true);  // seed 0
  const auto a = make_approximator(spec, box3(), 11);
  const auto b = make_approximator(spec, box3(), 11);
  const auto c = make_approximator(spec, box3(), 12);
  const auto& ca = dynamic_cast<const CaseBased&>(*a);
  const auto& cb = dynamic_cast<const CaseBased&>(*b);
  const auto& cc = dynamic_cast<const CaseBased&>(*c);
  int differ = 0;
  for (std::uint32_t i = 0; i < ca.size(); ++i) {
    CHECK(ca.unit_position(i) == cb.unit_position(i));
    differ += ca.unit_position(i) != cc.unit_position(i) ? 1 : 0;
  }
  CHECK(differ == 200);
  CHECK(ca.params().seed == 11 >> 1);
  // A seed in the parameters wins over the owner's.
  CaseBasedParams fixed = params(200, 4, 0.1, 0.0, true);
  fixed.seed = 5;
  spec.params = fixed;
  const auto fixed11 = make_approximator(spec, box3(), 11);
  const auto& f11 = dynamic_cast<const CaseBased&>(*fixed11);
  const CaseBased alone(box3(), fixed);
  CHECK(f11.params().seed == 5);
  for (std::uint32_t i = 0; i < alone.size(); ++i) CHECK(f11.unit_position(i) == alone.unit_position(i));
  // The seed only made the first placement: a saved memory loads into one of another seed and
  // predicts as the saved one did.
  CaseBased other(box3(), params(200, 4, 0.1, 0.0, true));
  other.from_bytes(cc.to_bytes());
  CHECK(other.params().seed == cc.params().seed);
  Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = box3().sample(rng);
    CHECK(other.predict(q) == cc.predict(q));
  }
}

TEST_CASE("case-based: predictions equal a brute-force local-linear kernel average", "[unit]") {
  const bool gradient = GENERATE(false, true);
  CaseBased a(box3(), params(250, 5, 0.12, 0.1, gradient), mixed_skew());
  Rng rng(12);
  train(a, rng, 1500);
  double worst = 0.0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = box3().sample(rng);
    worst = std::max(worst, std::abs(a.predict(q) - brute_predict(a, q)));
  }
  CHECK(worst < 1e-12);
  if (gradient) {
    double largest = 0.0;
    for (std::uint32_t i = 0; i < a.size(); ++i) largest = std::max(largest, a.gradient(i).norm());
    CHECK(largest > 0.0);  // the gradients did learn
  }
}

TEST_CASE("case-based: visit moves the nearest cases toward the input by eta * w_i", "[unit]") {
  CaseBased a(square(), params(100, 4, 0.1, 0.2, true));
  Rng rng(6);
  train(a, rng, 300);
  const Eigen::Vector2d q(0.2, -0.4);
  const Eigen::VectorXd u = to_unit(a, q);
  std::vector<Eigen::VectorXd> before;
  std::vector<double> v_before;
  std::vector<Eigen::VectorXd> g_before;
  for (std::uint32_t i = 0; i < a.size(); ++i) {
    before.push_back(a.unit_position(i));
    v_before.push_back(a.value(i));
    g_before.push_back(a.gradient(i));
  }
  // The 4 nearest and their normalised weights, by brute force.
  const std::vector<std::pair<double, std::uint32_t>> all = nearest_first(u, before);
  double wsum = 0.0;
  for (int j = 0; j < 4; ++j) wsum += std::exp(-all[j].first / 0.01);
  a.visit(q);
  std::vector<char> moved(a.size(), 0);
  for (int j = 0; j < 4; ++j) {
    const std::uint32_t i = all[j].second;
    moved[i] = 1;
    const double w = std::exp(-all[j].first / 0.01) / wsum;
    const Eigen::VectorXd expected = before[i] + 0.2 * w * (u - before[i]);
    CHECK((a.unit_position(i) - expected).norm() < 1e-14);
    CHECK(squared_distance(a.unit_position(i), u) < all[j].first);
    // The local model v + g^T (x - c) is unchanged as a function of x.
    for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.1, 0.9), Eigen::Vector2d(0.7, 0.3)}) {
      const double was = v_before[i] + g_before[i].dot(x - before[i]);
      const double now = a.value(i) + a.gradient(i).dot(x - a.unit_position(i));
      CHECK(now == Approx(was).epsilon(1e-12).margin(1e-12));
    }
  }
  int others_moved = 0;
  for (std::uint32_t i = 0; i < a.size(); ++i) {
    if (!moved[i] && (a.unit_position(i) != before[i] || a.value(i) != v_before[i])) ++others_moved;
  }
  CHECK(others_moved == 0);
}

TEST_CASE("case-based: cases concentrate where the inputs are dense", "[unit]") {
  CaseBased a(square(), params(400, 6, 0.08, 0.3, true));
  const Eigen::Vector2d centre(0.25, 0.25);  // (0.5, 0.5) in the input space
  const auto near_centre = [&] {
    int count = 0;
    for (std::uint32_t i = 0; i < a.size(); ++i) count += (a.unit_position(i) - centre).norm() < 0.1 ? 1 : 0;
    return count;
  };
  const int before = near_centre();
  double spread_before = 0.0;
  Rng rng(21);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 4000; ++i) {
    Eigen::VectorXd q = rng.bernoulli(0.8) ? Eigen::VectorXd(Eigen::Vector2d(-0.5 + rng.normal(0.0, 0.1),
                                                                             -0.5 + rng.normal(0.0, 0.1)))
                                           : square().sample(rng);
    qs.push_back(square().clamped(q));
  }
  // The mean distance from the dense inputs to their nearest case shrinks.
  const auto mean_nearest = [&] {
    double s = 0.0;
    for (int i = 0; i < 4000; i += 10) {
      s += std::sqrt(nearest_squared_distance(a, to_unit(a, qs[static_cast<std::size_t>(i)])));
    }
    return s / 400.0;
  };
  spread_before = mean_nearest();
  for (const Eigen::VectorXd& q : qs) a.visit(q);
  const int after = near_centre();
  CAPTURE(before, after);
  CHECK(after >= 2 * before + 10);
  CHECK(mean_nearest() < 0.7 * spread_before);
  for (std::uint32_t i = 0; i < a.size(); ++i) {
    CHECK(a.unit_position(i).minCoeff() >= 0.0);
    CHECK(a.unit_position(i).maxCoeff() <= 1.0);
  }
}

TEST_CASE("case-based, self-organising: save/load, bytes and clone round-trip bit for bit", "[unit]") {
  CaseBased a(box3(), params(300, 6, 0.15, 0.1, true), mixed_skew());
  Rng rng(31);
  train(a, rng, 1200);
  CaseBased b(box3(), params(300, 6, 0.15, 0.1, true), mixed_skew());
  b.from_bytes(a.to_bytes());
  CHECK(b.to_bytes() == a.to_bytes());
  std::unique_ptr<Approximator> c = a.clone();
  CHECK(c->to_bytes() == a.to_bytes());
  int differing = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = box3().sample(rng);
    const double f = a.predict(q);
    if (!conformance::detail::same_bits(f, b.predict(q)) || !conformance::detail::same_bits(f, c->predict(q))) {
      ++differing;
    }
  }
  CHECK(differing == 0);
  Rng r1(5), r2(5);
  train(a, r1, 500);
  train(b, r2, 500);
  CHECK(b.to_bytes() == a.to_bytes());
  CHECK(c->to_bytes() != a.to_bytes());
}

TEST_CASE("case-based, self-organising: predict, active_set and update allocate nothing", "[unit]") {
  CaseBased a(box3(), params(500, 8, 0.12, 0.1, true));
  Rng rng(41);
  train(a, rng, 2000);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 64; ++i) qs.push_back(box3().sample(rng));
  ActiveSet set;
  double sink = 0.0;
  const auto pass = [&] {
    for (const Eigen::VectorXd& q : qs) {
      a.active_set(q, set);
      sink += a.predict(q);
      const double f = a.evaluate(q, set);
      a.update(set, 0.1 * (target(q) - f));
    }
  };
  pass();
  const std::size_t before = test::allocation_count();
  pass();
  CHECK(test::allocation_count() - before == 0);
  CHECK(std::isfinite(sink));
}

TEST_CASE("case-based: gradients lower the fitting error over constants", "[unit]") {
  // The same cases and schedule as the conformance fits; only learn_gradient differs.
  const auto rmse = [](bool gradient) {
    conformance::Spec spec;
    spec.make_fit = [gradient] {
      return std::make_unique<CaseBased>(square(), params(400, 8, 0.06, 0.0, gradient, CasePlacement::grid));
    };
    return conformance::detail::fit_rmse(spec);
  };
  const double with = rmse(true), without = rmse(false);
  CAPTURE(with, without);
  CHECK(with < without);
}

TEST_CASE("case-based, self-organising: fits sin(pi x) cos(pi y) on [-1, 1]^2 to the stated RMSE", "[unit]") {
  // The battery's fit (2000 seeded samples, 20 epochs, alpha 0.3) with random placement and
  // eta = 0.05; the bound is the measured RMSE plus ~25%.
  conformance::Spec spec;
  spec.make_fit = [] { return std::make_unique<CaseBased>(square(), params(400, 8, 0.06, 0.05, true)); };
  const double rmse = conformance::detail::fit_rmse(spec);
  CAPTURE(rmse);
  CHECK(rmse <= 0.017);  // measured 0.0136
}
