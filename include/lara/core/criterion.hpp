// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Performance criteria (SPEC section 1; thesis ch. 2): the rule that turns a trial's reward
/// stream r_1, r_2, ... into one number.
#pragma once

#include <string>

namespace lara {

/// The three criteria of the thesis.
enum class CriterionKind {
  FiniteHorizonSum,  ///< sum_t r_t over the trial
  Discounted,        ///< sum_t gamma^t r_t
  AverageReward,     ///< (1/T) sum_t r_t
};

/// A criterion with its parameter; validated on construction.
class PerformanceCriterion {
 public:
  /// The finite-horizon sum.
  PerformanceCriterion() = default;
  /// `gamma` is used by Discounted only and must lie in [0, 1].
  explicit PerformanceCriterion(CriterionKind kind, double gamma = 1.0);

  static PerformanceCriterion finite_horizon() { return {}; }
  static PerformanceCriterion discounted(double gamma) {
    return PerformanceCriterion(CriterionKind::Discounted, gamma);
  }
  static PerformanceCriterion average_reward() {
    return PerformanceCriterion(CriterionKind::AverageReward);
  }

  CriterionKind kind() const noexcept { return kind_; }
  double gamma() const noexcept { return gamma_; }
  std::string name() const;

 private:
  CriterionKind kind_ = CriterionKind::FiniteHorizonSum;
  double gamma_ = 1.0;
};

/// Accumulates a reward stream under a criterion, one reward at a time, without storing it.
class CriterionAccumulator {
 public:
  explicit CriterionAccumulator(PerformanceCriterion criterion = {}) : criterion_(criterion) {}
  void add(double reward) noexcept;
  /// The criterion's value of the rewards added so far (0 when none).
  double value() const noexcept;
  int count() const noexcept { return count_; }

 private:
  PerformanceCriterion criterion_;
  double sum_ = 0.0;
  double discount_ = 1.0;
  int count_ = 0;
};

}  // namespace lara
