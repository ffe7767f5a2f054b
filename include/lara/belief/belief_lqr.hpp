// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The non-dual controllers of the unknown-mass double integrator (SPEC section 8; thesis
/// ch. 6): linear-quadratic regulators that act on the current belief over theta = 1/m
/// (belief/belief.hpp) but never plan to learn.
///
/// With the belief's mean mu and variance s^2 of theta (for two hypotheses, mu = b theta_L +
/// (1 - b) theta_H and s^2 = b (1 - b) (theta_L - theta_H)^2), the input matrix is B = theta b0,
/// b0 = (Delta^2 / 2, Delta). A regulator re-solves the finite-horizon Riccati recursion over
/// the decisions left at every decision:
///
/// * **certainty equivalence** (`certainty-equivalence`): theta = mu, as if the mean were the
///   truth: K = mu b0' P A / (R + mu^2 b0' P b0);
/// * **cautious control** (`cautious`): the expected cost when every future decision draws
///   theta afresh from the current belief N(mu, s^2), which never updates (the reading under
///   which the recursion below holds): E[(A x + B u)' P (A x + B u)] = ... + (mu^2 + s^2) u^2 b0' P b0, so
///   K = mu b0' P A / (R + (mu^2 + s^2) b0' P b0) and
///   P <- Q + A' P A - mu^2 (A' P b0)(b0' P A) / (R + (mu^2 + s^2) b0' P b0).
///   The more uncertain, the gentler the push, which can starve the belief of information
///   (the turn-off of Astrom and Helmersson).
///
/// Options give the thesis's fixed non-learning policy (`learn = false`: the belief stays at
/// the prior), random-exploration learning (`exploration_noise`: Gaussian dither on the force,
/// which excites the system without regard to its value) and the known-mass references
/// optimal-light and optimal-heavy (`assumed_mass`: the LQR of that mass, belief ignored).
/// Additive Gaussian noise does not change LQR gains, so with the true mass assumed this is
/// the optimal controller of the linear-quadratic problem without the box.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/core/rng.hpp"
#include "lara/belief/belief.hpp"
#include "lara/learn/perception.hpp"

namespace lara {

/// How a belief LQR treats the uncertainty of theta.
enum class BeliefControl {
  CertaintyEquivalence,  ///< theta = its mean
  Cautious,              ///< the expected cost under the current variance
};

template <>
struct EnumNames<BeliefControl> {
  static constexpr std::array<std::pair<BeliefControl, const char*>, 2> values{
      {{BeliefControl::CertaintyEquivalence, "certainty-equivalence"}, {BeliefControl::Cautious, "cautious"}}};
};

/// The keys of a `certainty-equivalence` or `cautious` [agent] table. Fields and limits: the
/// table below.
struct BeliefLqrParams {
  bool learn = true;
  double exploration_noise = 0.0;
  double assumed_mass = 0.0;
};

template <>
struct ParamTraits<BeliefLqrParams> {
  static constexpr const char* name = "belief_lqr";
  static auto fields() {
    using P = BeliefLqrParams;
    return std::make_tuple(
        field("learn", &P::learn).doc("update the belief from each velocity change (false: it stays at the prior)"),
        field("exploration_noise", &P::exploration_noise).min(0).unit("N")
            .doc("standard deviation of a Gaussian dither added to the force (random exploration)"),
        field("assumed_mass", &P::assumed_mass).min(0).max(1e6).unit("kg")
            .doc("0: act on the belief; otherwise the LQR of this mass (optimal-light, optimal-heavy)"));
  }
};

/// The mean and variance of theta under a belief internal state (p, v, P(light)) or (p, v,
/// mean, std) of the problem's prior kind.
std::pair<double, double> theta_moments(const UnknownMassProblem& problem, const ConstVectorRef& belief_state);

/// A regulator acting on the belief (see the file comment). Its internal state is that of the
/// problem's belief (MassHypothesesPerception or InverseMassPerception).
class BeliefLqrAgent final : public Agent {
 public:
  BeliefLqrAgent(const UnknownMassProblem& problem, BeliefControl control, const BeliefLqrParams& params,
                 std::uint64_t seed);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "certainty-equivalence" or "cautious".
  std::string name() const override { return enum_name(control_); }
  /// Minus x' P_t x for the current belief (the cost the regulator expects, box ignored).
  std::optional<double> state_value(const ConstVectorRef& z) const override;

  /// The internal state (p, v, belief...).
  const Eigen::VectorXd& internal_state() const noexcept { return s_; }
  /// The gain (k_p, k_v) of the current decision: u = -(k_p p + k_v v) before the dither.
  Eigen::Vector2d gain() const;
  const BeliefLqrParams& params() const noexcept { return params_; }

 private:
  // Riccati recursion from the horizon back to decision t_ for theta ~ (mu, var); fills p_.
  void solve(double mu, double var);
  void act(VectorRef u);

  UnknownMassProblem problem_;
  BeliefControl control_;
  BeliefLqrParams params_;
  std::unique_ptr<Perception> belief_;
  Rng rng_;
  Eigen::VectorXd s_;
  double u_prev_ = 0.0;
  int t_ = 0;
  // P_{t+1} after solve(), row-major 2 x 2, and the gain of decision t.
  std::array<double, 4> p_next_{};
  double k_p_ = 0.0, k_v_ = 0.0;
  std::array<double, 4> p_now_{};
};

}  // namespace lara
