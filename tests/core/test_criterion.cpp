// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include "lara/core/criterion.hpp"

using lara::CriterionAccumulator;
using lara::PerformanceCriterion;

TEST_CASE("criteria: finite-horizon, discounted and average reward of a known stream", "[unit]") {
  const double rewards[] = {1.0, 2.0, 3.0, 4.0};
  CriterionAccumulator sum(PerformanceCriterion::finite_horizon());
  CriterionAccumulator disc(PerformanceCriterion::discounted(0.5));
  CriterionAccumulator avg(PerformanceCriterion::average_reward());
  CHECK(avg.value() == 0.0);
  for (double r : rewards) {
    sum.add(r);
    disc.add(r);
    avg.add(r);
  }
  CHECK(sum.value() == 10.0);
  CHECK(disc.value() == 1.0 + 0.5 * 2.0 + 0.25 * 3.0 + 0.125 * 4.0);
  CHECK(avg.value() == 2.5);
  CHECK(avg.count() == 4);
  CHECK(PerformanceCriterion::discounted(0.9).name() == "discounted");
}

TEST_CASE("criteria: gamma outside [0, 1] is rejected", "[unit]") {
  CHECK_THROWS_WITH(PerformanceCriterion::discounted(1.5),
                    Catch::Matchers::Contains("criterion.gamma must lie in [0, 1], got 1.5"));
  CHECK_THROWS(PerformanceCriterion::discounted(-0.1));
}
