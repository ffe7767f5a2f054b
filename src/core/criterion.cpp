// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/criterion.hpp"

#include "lara/core/check.hpp"

namespace lara {

PerformanceCriterion::PerformanceCriterion(CriterionKind kind, double gamma)
    : kind_(kind), gamma_(gamma) {
  LARA_CHECK(gamma >= 0.0 && gamma <= 1.0, "criterion.gamma must lie in [0, 1], got ", gamma);
}

std::string PerformanceCriterion::name() const {
  switch (kind_) {
    case CriterionKind::FiniteHorizonSum: return "finite-horizon";
    case CriterionKind::Discounted: return "discounted";
    case CriterionKind::AverageReward: return "average";
  }
  return "unknown";
}

void CriterionAccumulator::add(double reward) noexcept {
  if (criterion_.kind() == CriterionKind::Discounted) {
    sum_ += discount_ * reward;
    discount_ *= criterion_.gamma();
  } else {
    sum_ += reward;
  }
  ++count_;
}

double CriterionAccumulator::value() const noexcept {
  if (criterion_.kind() == CriterionKind::AverageReward) return count_ ? sum_ / count_ : 0.0;
  return sum_;
}

}  // namespace lara
