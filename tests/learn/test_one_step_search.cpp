// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "lara/learn/one_step_search.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

BoxSpace box2() { return BoxSpace(Eigen::Vector2d(-1.0, -2.0), Eigen::Vector2d(1.0, 2.0)); }

// A concave quadratic with its maximum at (0.23, -0.61), between grid points.
double concave(const Eigen::Ref<const Eigen::VectorXd>& u) {
  return -(u(0) - 0.23) * (u(0) - 0.23) - 2.0 * (u(1) + 0.61) * (u(1) + 0.61);
}

}  // namespace

TEST_CASE("search: the grid holds K values per dimension, bounds included", "[unit]") {
  ActionSearchParams p;
  p.count = 5;
  p.exploration = ExplorationKind::Greedy;
  OneStepSearch search(box2(), p);
  CHECK(search.candidate_count() == 25);
  std::vector<std::pair<double, double>> seen;
  Rng rng(0);
  Eigen::VectorXd u(2);
  search.select([&](const Eigen::Ref<const Eigen::VectorXd>& c) {
    seen.emplace_back(c(0), c(1));
    return 0.0;
  }, rng, u);
  REQUIRE(seen.size() == 25);
  CHECK(seen.front() == std::pair(-1.0, -2.0));
  CHECK(seen.back() == std::pair(1.0, 2.0));
  CHECK(seen[1] == std::pair(-0.5, -2.0));
}

TEST_CASE("search: finds the argmax of a concave Q, to the grid without and finely with refinement", "[unit]") {
  ActionSearchParams p;
  p.count = 9;  // spacing 0.25 and 0.5
  p.exploration = ExplorationKind::Greedy;
  Rng rng(1);
  Eigen::VectorXd u(2);
  OneStepSearch plain(box2(), p);
  plain.select(concave, rng, u);
  CHECK(u(0) == Approx(0.25));
  CHECK(u(1) == Approx(-0.5));
  p.refine_iterations = 12;
  OneStepSearch refined(box2(), p);
  const double best = refined.select(concave, rng, u);
  CHECK(std::abs(u(0) - 0.23) < 1e-3);
  CHECK(std::abs(u(1) + 0.61) < 1e-3);
  CHECK(best == Approx(concave(u)));
  CHECK(best > -1e-5);
}

TEST_CASE("search: random candidates find the argmax approximately", "[unit]") {
  ActionSearchParams p;
  p.candidates = CandidateKind::Random;
  p.count = 400;
  p.exploration = ExplorationKind::Greedy;
  OneStepSearch search(box2(), p);
  Rng rng(2);
  Eigen::VectorXd u(2);
  search.select(concave, rng, u);
  CHECK(std::abs(u(0) - 0.23) < 0.2);
  CHECK(std::abs(u(1) + 0.61) < 0.2);
  p.refine_iterations = 16;
  OneStepSearch refined(box2(), p);
  refined.select(concave, rng, u);
  CHECK(std::abs(u(0) - 0.23) < 1e-3);
  CHECK(std::abs(u(1) + 0.61) < 1e-3);
}

TEST_CASE("search: ties are broken at random, from the agent's generator", "[unit]") {
  ActionSearchParams p;
  p.count = 4;
  p.exploration = ExplorationKind::Greedy;
  OneStepSearch search(BoxSpace::cube(1, 0.0, 3.0), p);
  Rng rng(3);
  std::vector<int> counts(4, 0);
  Eigen::VectorXd u(1);
  for (int i = 0; i < 4000; ++i) {
    search.select([](const Eigen::Ref<const Eigen::VectorXd>&) { return 1.0; }, rng, u);
    ++counts[static_cast<int>(u(0))];
  }
  for (int c : counts) CHECK(c == Approx(1000).epsilon(0.1));
  // The same seed picks the same sequence.
  Rng a(9), b(9);
  Eigen::VectorXd ua(1), ub(1);
  for (int i = 0; i < 50; ++i) {
    search.select([](const Eigen::Ref<const Eigen::VectorXd>&) { return 0.0; }, a, ua);
    search.select([](const Eigen::Ref<const Eigen::VectorXd>&) { return 0.0; }, b, ub);
    REQUIRE(ua == ub);
  }
}

TEST_CASE("search: epsilon-greedy explores with probability epsilon", "[unit]") {
  ActionSearchParams p;
  p.count = 5;
  p.epsilon = 0.3;
  OneStepSearch search(BoxSpace::cube(1, 0.0, 4.0), p);
  Rng rng(4);
  Eigen::VectorXd u(1);
  int best = 0;
  const int n = 20000;
  auto score = [](const Eigen::Ref<const Eigen::VectorXd>& c) { return c(0) == 2.0 ? 1.0 : 0.0; };
  for (int i = 0; i < n; ++i) {
    search.select(score, rng, u);
    best += u(0) == 2.0;
  }
  // P(best) = 1 - epsilon + epsilon / K = 0.76.
  CHECK(best / double(n) == Approx(0.76).margin(0.015));
  // explore = false is greedy.
  for (int i = 0; i < 100; ++i) {
    search.select(score, rng, u, false);
    REQUIRE(u(0) == 2.0);
  }
}

TEST_CASE("search: Boltzmann selection follows the softmax of the scores", "[unit]") {
  ActionSearchParams p;
  p.count = 3;
  p.exploration = ExplorationKind::Boltzmann;
  p.temperature = 0.5;
  OneStepSearch search(BoxSpace::cube(1, 0.0, 2.0), p);
  Rng rng(5);
  Eigen::VectorXd u(1);
  std::vector<int> counts(3, 0);
  const int n = 30000;
  for (int i = 0; i < n; ++i) {
    search.select([](const Eigen::Ref<const Eigen::VectorXd>& c) { return c(0) * 0.5; }, rng, u);
    ++counts[static_cast<int>(u(0))];
  }
  const double z = 1.0 + std::exp(1.0) + std::exp(2.0);
  CHECK(counts[0] / double(n) == Approx(1.0 / z).margin(0.01));
  CHECK(counts[2] / double(n) == Approx(std::exp(2.0) / z).margin(0.01));
}

TEST_CASE("search: the exploration scale multiplies epsilon and the temperature", "[unit]") {
  auto score = [](const Eigen::Ref<const Eigen::VectorXd>& c) { return c(0) == 2.0 ? 1.0 : 0.0; };
  const auto best_fraction = [&](ActionSearchParams p, double scale) {
    OneStepSearch search(BoxSpace::cube(1, 0.0, 4.0), p);
    search.set_exploration_scale(scale);
    CHECK(search.exploration_scale() == scale);
    Rng rng(6);
    Eigen::VectorXd u(1);
    int best = 0;
    for (int i = 0; i < 20000; ++i) {
      search.select(score, rng, u);
      best += u(0) == 2.0;
    }
    return best / 20000.0;
  };
  ActionSearchParams eps;
  eps.count = 5;
  eps.epsilon = 0.8;
  // P(best) = 1 - epsilon s + epsilon s / K.
  CHECK(best_fraction(eps, 1.0) == Approx(1 - 0.8 + 0.8 / 5).margin(0.015));
  CHECK(best_fraction(eps, 0.25) == Approx(1 - 0.2 + 0.2 / 5).margin(0.015));
  CHECK(best_fraction(eps, 0.0) == 1.0);
  ActionSearchParams boltzmann = eps;
  boltzmann.exploration = ExplorationKind::Boltzmann;
  boltzmann.temperature = 1.0;
  // exp(1 / T s) / (exp(1 / T s) + 4).
  CHECK(best_fraction(boltzmann, 1.0) == Approx(std::exp(1.0) / (std::exp(1.0) + 4)).margin(0.015));
  CHECK(best_fraction(boltzmann, 0.5) == Approx(std::exp(2.0) / (std::exp(2.0) + 4)).margin(0.015));
  CHECK(best_fraction(boltzmann, 0.0) == 1.0);  // a vanishing temperature is greedy
  OneStepSearch search(BoxSpace::cube(1, 0.0, 4.0), eps);
  CHECK_THROWS_WITH(search.set_exploration_scale(-1.0), Contains("exploration scale"));
  CHECK_THROWS_WITH(search.set_exploration_scale(NAN), Contains("exploration scale"));
}

TEST_CASE("search: bad parameters are rejected naming the field", "[unit]") {
  ActionSearchParams p;
  p.count = 1;
  CHECK_THROWS_WITH(OneStepSearch(box2(), p), Contains("search.count must be at least 2"));
  p = {};
  p.epsilon = 1.5;
  CHECK_THROWS_WITH(OneStepSearch(box2(), p), Contains("search.epsilon must be in [0, 1], got 1.5"));
  p = {};
  p.temperature = 0.0;
  CHECK_THROWS_WITH(OneStepSearch(box2(), p), Contains("search.temperature must be in (0, 1e+12]"));
  CHECK_THROWS_WITH(parse_exploration_kind("softmax"), Contains("'softmax'"));
}
