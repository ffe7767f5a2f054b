// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The adaptive baselines of SINS (SPEC section 7; thesis ch. 5.4): motor schemas whose
/// parameters change on line by hand-written rules over the navigation signals
/// (navigation_signals.hpp) — no learning across trials.
/// * `HandCaseAgent`, agent `hand-cases`: case selection in the style of ACBARR (Ram, Arkin,
///   Moorman and Clark): a fixed library of a dozen named cases, each a condition on the signals
///   and a set of schema parameters; every `period` decisions the first case whose condition
///   holds is taken, and kept at least `min_hold` periods (table in `hand_cases()`).
/// * `LearningMomentumAgent`, agent `learning-momentum` (after Clark, Arkin and Ram 1992):
///   every `period` decisions the situation is classified from the signals, and each schema
///   parameter is nudged by that situation's step (times `momentum`), within its bounds; the
///   parameters start each trial at the defaults of `MotorSchemaParams`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lara/core/agent.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/nav/navigation_signals.hpp"

namespace lara {

/// One hand-written case: a condition over the signals (and the distance to the goal) and the
/// schema parameters it sets. Bounds are inclusive below, exclusive above.
struct HandCase {
  std::string name;
  double density_low = 0, density_high = 2;    ///< D in [low, high)
  double motion_low = 0, motion_high = 2;      ///< A in [low, high)
  double relative_low = 0, relative_high = 2;  ///< R in [low, high)
  double goal_low = -2, goal_high = 2;         ///< G in [low, high)
  double goal_distance_high = 1e300;           ///< distance to the goal below this (metres)
  MotorSchemaParams schemas;
  /// True when every condition holds.
  bool applies(const NavigationSignals& s, double goal_distance) const;
};

/// The library of `HandCaseAgent`, in the order the conditions are tried (the last always holds).
const std::vector<HandCase>& hand_cases();

/// Parameters of the hand-case agent. Fields, units and limits: the table below.
struct HandCaseParams {
  int period = 5;
  int min_hold = 2;
  NavigationSignalParams signals;
  void validate() const;
};

template <>
struct ParamTraits<HandCaseParams> {
  static constexpr const char* name = "hand_cases";
  static auto fields() {
    using P = HandCaseParams;
    return std::make_tuple(field("period", &P::period).min(1).max(100000).doc("decisions between case choices"),
                           field("min_hold", &P::min_hold).min(1).max(100000).doc("periods a chosen case is kept at least"),
                           field("signals", &P::signals).doc("input signals"));
  }
};

/// ACBARR-style case selection over `hand_cases()`.
class HandCaseAgent final : public Agent {
 public:
  HandCaseAgent(const RoverObservationLayout& layout, double decision_interval, const HandCaseParams& params = {},
                std::uint64_t seed = 0);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "hand-cases".
  std::string name() const override { return "hand-cases"; }
  /// Index into hand_cases() of the case in force.
  int current_case() const noexcept { return case_; }
  /// The schema parameters in force.
  const MotorSchemaParams& schema_params() const noexcept { return controller_.params(); }

 private:
  void choose(const ConstVectorRef& z);
  HandCaseParams params_;
  RoverObservationLayout layout_;
  MotorSchemaController controller_;
  NavigationSignalTracker signals_;
  int case_ = -1, held_ = 0, age_ = 0;
};

/// Parameters of learning momentum. Fields, units and limits: the table below.
struct LearningMomentumParams {
  int period = 5;
  double momentum = 1.0;
  Eigen::Vector4d lower{0.1, 0.1, 0.3, 0.0};  ///< bounds of (goal, obstacle, sphere, noise)
  Eigen::Vector4d upper{1.5, 2.0, 2.5, 1.0};
  double progress_threshold = 0.3;
  double motion_threshold = 0.1;
  double density_threshold = 0.2;
  NavigationSignalParams signals;
  void validate() const;
};

template <>
struct ParamTraits<LearningMomentumParams> {
  static constexpr const char* name = "learning_momentum";
  static auto fields() {
    using P = LearningMomentumParams;
    return std::make_tuple(
        field("period", &P::period).min(1).max(100000).doc("decisions between adjustments"),
        field("momentum", &P::momentum).min(0).max(100).doc("scale of every adjustment step"),
        field("lower", &P::lower).min(0).doc("lower bounds of goal gain, obstacle gain, sphere (m), noise gain"),
        field("upper", &P::upper).min(0).doc("upper bounds (each above its lower bound)"),
        field("progress_threshold", &P::progress_threshold).min(-1).max(1).doc("G above this is progress"),
        field("motion_threshold", &P::motion_threshold).min(0).max(1).doc("A below this is no movement"),
        field("density_threshold", &P::density_threshold).min(0).max(1).doc("D at or above this means obstacles around"),
        field("signals", &P::signals).doc("input signals"));
  }
  static void check(const LearningMomentumParams& p);
};

/// The situations of learning momentum, in the order they are tested.
enum class MomentumSituation { NoMovement, Progress, BlockedByObstacles, NoProgress };

/// The step of (goal gain, obstacle gain, sphere, noise gain) per period in each situation.
Eigen::Vector4d momentum_step(MomentumSituation situation);

/// Learning momentum over the motor schemas.
class LearningMomentumAgent final : public Agent {
 public:
  LearningMomentumAgent(const RoverObservationLayout& layout, double decision_interval,
                        const LearningMomentumParams& params = {}, std::uint64_t seed = 0);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "learning-momentum".
  std::string name() const override { return "learning-momentum"; }
  /// The schema parameters in force.
  const MotorSchemaParams& schema_params() const noexcept { return controller_.params(); }
  /// The situation of the last adjustment.
  MomentumSituation situation() const noexcept { return situation_; }

 private:
  void adjust();
  LearningMomentumParams params_;
  MotorSchemaController controller_;
  NavigationSignalTracker signals_;
  MomentumSituation situation_ = MomentumSituation::Progress;
  int age_ = 0;
};

}  // namespace lara
