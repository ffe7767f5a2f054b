// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The integrator with an unknown gain (SPEC section 8's classic benchmark; Astrom and
/// Helmersson 1986): the smallest problem in which dual control matters, with a numerically
/// solvable optimum (belief/gain_dual.hpp).
///
///     y' = y + b u + sigma e,     e ~ N(0, 1),     cost = sum over the trial of y'^2.
///
/// The gain b is constant within a trial and never sensed; the agent is told its Gaussian prior
/// N(gain_mean, gain_std^2). Since y' - y = b u + sigma e is a linear observation of b with known
/// Gaussian noise, the Kalman step of belief/gain_dual.hpp is the exact posterior. With b known
/// the best control is u = -y / b and every decision costs sigma^2 in expectation, so
/// N sigma^2 is the known-gain cost of a trial of N decisions (the problem's floor).
///
/// **State and sensation.** The state is (y, b), the sensation y. The task draws b from the
/// prior with the start state (the trial's initial-state stream), or fixes it (`fix_gain`), so
/// agents run at one seed meet the same gains and noises trial by trial, and the per-trial
/// metric `gain` records it. The reward is -y'^2. There is no box: a trial ends at its time
/// limit, or when |y| exceeds `output_bound` (a divergence guard, far outside anything a
/// controller of this problem does, that charges no penalty of its own).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/params.hpp"
#include "lara/core/task.hpp"

namespace lara {

/// The keys of the `integrator-unknown-gain` problem's [problem] table.
struct UnknownGainProblem {
  double gain_mean = 1.0;
  double gain_std = 1.0;
  double noise = 1.0;
  double start = 0.0;
  bool fix_gain = false;
  double true_gain = 1.0;
  double control_bound = 1e3;
  double output_bound = 1e6;
  int time_limit = 30;

  /// The presets "default" (prior N(1, 1): the gain is a little better known than its sign)
  /// and "uncertain" (prior N(0.5, 1): the start of Astrom and Helmersson's turn-off).
  static std::vector<std::pair<std::string, UnknownGainProblem>> presets();
};

template <>
struct ParamTraits<UnknownGainProblem> {
  static constexpr const char* name = "unknown_gain";
  static auto fields() {
    using P = UnknownGainProblem;
    return std::make_tuple(
        field("gain_mean", &P::gain_mean).min(-1e6).max(1e6).doc("the prior mean of the gain b"),
        field("gain_std", &P::gain_std).above(0).max(1e6).doc("the prior standard deviation of b"),
        field("noise", &P::noise).above(0).max(1e6).doc("sigma, the standard deviation of the output noise per decision"),
        field("start", &P::start).min(-1e6).max(1e6).doc("y at the start of a trial"),
        field("fix_gain", &P::fix_gain).doc("use true_gain in every trial instead of drawing b from the prior"),
        field("true_gain", &P::true_gain).min(-1e6).max(1e6).doc("the gain of every trial when fix_gain is set"),
        field("control_bound", &P::control_bound).above(0).max(1e12).doc("|u| <= control_bound"),
        field("output_bound", &P::output_bound).above(0).max(1e12)
            .doc("a trial ends when |y| exceeds it (a divergence guard, no penalty)"),
        field("time_limit", &P::time_limit).min(1).max(100000).doc("decisions per trial, N"));
  }
  static void check(const UnknownGainProblem& p);
};

/// The environment: state (y, b), sensation y.
class UnknownGainIntegrator final : public Environment {
 public:
  explicit UnknownGainIntegrator(const UnknownGainProblem& params);

  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return observations_; }
  /// Starts at x = (y, b); the noise comes from `rng`'s sub-stream "output-noise".
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override;
  void observe(VectorRef z) override { z(0) = x_(0); }
  double decision_interval() const override { return 1.0; }

  const UnknownGainProblem& params() const noexcept { return params_; }

 private:
  UnknownGainProblem params_;
  BoxSpace states_, actions_, observations_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(2);
  Rng noise_;
};

/// The regulation task: reward -y'^2, the gain drawn with the start (see the file comment).
class UnknownGainTask final : public Task {
 public:
  explicit UnknownGainTask(const UnknownGainProblem& params);
  void initial_state(Rng& rng, VectorRef x0) const override;
  double reward(const ConstVectorRef&, const ConstVectorRef&, const ConstVectorRef& x_next) const override {
    return -x_next(0) * x_next(0);
  }
  bool is_terminal(const ConstVectorRef& x_next) const override {
    return std::abs(x_next(0)) > params_.output_bound;
  }
  int time_limit() const override { return params_.time_limit; }

 private:
  UnknownGainProblem params_;
};

}  // namespace lara
