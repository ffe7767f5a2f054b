// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Beliefs over the unknown mass of `double-integrator-unknown-mass` (SPEC section 8; thesis
/// ch. 6) as perception functions: the agent's internal state is the sensed (p, v) plus the
/// sufficient statistics of its belief, updated from every observed velocity change.
///
/// The observation of one decision is dv = v' - v = h theta + w with h = Delta u (u clamped
/// into the force box), theta = 1/m and w ~ N(0, sigma^2) (sim/unknown_mass.hpp explains why
/// this is the whole evidence). Both updates below are exact for that model:
///
/// * two hypotheses theta_L = 1/light, theta_H = 1/heavy: Bayes' rule on the likelihood ratio,
///   odds' = odds * exp(h (dv - h (theta_L + theta_H) / 2) (theta_L - theta_H) / sigma^2);
/// * a Gaussian theta ~ N(mu, s^2): the conjugate (scalar Kalman) step
///   k = s^2 h / (h^2 s^2 + sigma^2), mu' = mu + k (dv - h mu), s'^2 = s^2 sigma^2 / (h^2 s^2 + sigma^2).
///
/// A step with h = 0 (no push) leaves either belief as it is: the gust alone says nothing
/// about the mass. The belief over the mass m = 1/theta that reports show is derived from the
/// Gaussian over theta (`mass_moments`).
#pragma once

#include <string>

#include "lara/learn/perception.hpp"
#include "lara/sim/unknown_mass.hpp"

namespace lara {

/// The Gaussian belief N(mean, std^2) over theta = 1/m.
struct InverseMassBelief {
  double mean = 1.0;
  double std = 1.0;
};

/// One Bayes step of P(light) for the observation dv after the regressor h = Delta u.
double posterior_light(double prior_light, double h, double dv, double light_mass, double heavy_mass, double noise);

/// One conjugate step of the Gaussian belief over theta for the observation dv after h.
InverseMassBelief posterior_inverse_mass(const InverseMassBelief& prior, double h, double dv, double noise);

/// The mean and standard deviation of the mass m = 1/theta when theta follows the Gaussian
/// `belief` restricted to [theta_low, theta_high] (0 < theta_low < theta_high). The problem
/// draws theta from its prior restricted to mean +- 4 std, and Bayes' rule keeps a restriction
/// as it is, so with the prior's bounds this is the exact belief over the mass: the Kalman
/// step gives the posterior over theta, and the restriction only renormalises it. (An
/// unrestricted Gaussian has no moments of 1/theta: it puts density at theta = 0.) By
/// composite Simpson quadrature on 2048 intervals over the part of the range within 10 std of
/// the mean: relative error below 1e-9 where that part spans more than 0.01 std.
/// std::invalid_argument for bounds out of order or a non-positive std.
std::pair<double, double> mass_moments(const InverseMassBelief& belief, double theta_low, double theta_high);

/// The internal state (p, v, P(light)) of the two-hypothesis belief.
class MassHypothesesPerception final : public Perception {
 public:
  /// From the problem's parameters (its `mass` fields must hold the hypotheses); the state
  /// box is the sensed box times [0, 1].
  explicit MassHypothesesPerception(const UnknownMassProblem& problem);
  const BoxSpace& state_space() const override { return states_; }
  /// s_0 = (z, prior_light).
  void start(const ConstVectorRef& z, VectorRef s) override;
  /// s = (z, posterior_light(s(2), Delta u, z(1) - s(1), ...)).
  void update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) override;
  std::string name() const override { return "mass-hypotheses"; }

 private:
  UnknownMassProblem problem_;
  BoxSpace states_;
};

/// The internal state (p, v, mean, std) of the Gaussian belief over theta = 1/m.
class InverseMassPerception final : public Perception {
 public:
  /// From the problem's parameters (its prior over theta); the state box is the sensed box
  /// times the prior's mean +- 4 std and [0, prior std] (the std only shrinks).
  explicit InverseMassPerception(const UnknownMassProblem& problem);
  const BoxSpace& state_space() const override { return states_; }
  /// s_0 = (z, inverse_mass_mean, inverse_mass_std).
  void start(const ConstVectorRef& z, VectorRef s) override;
  /// s = (z, posterior_inverse_mass((s(2), s(3)), Delta u, z(1) - s(1), noise)).
  void update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) override;
  std::string name() const override { return "inverse-mass"; }
  /// The mean and standard deviation of the mass under the belief of internal state s (the
  /// exact posterior of the problem's prior, restricted to its mean +- 4 std: mass_moments).
  std::pair<double, double> mass_belief(const ConstVectorRef& s) const;

 private:
  UnknownMassProblem problem_;
  BoxSpace states_;
};

/// The requirement of the agents that keep a belief over the mass: "" when the scenario is a
/// double integrator with an unknown mass sensed exactly, else why not (a `sensor` table would
/// make the velocity change a noisy witness, and the updates would no longer be exact).
std::string needs_unknown_mass(const Scenario& scenario);

/// The belief of the problem's prior kind: MassHypothesesPerception or InverseMassPerception.
std::unique_ptr<Perception> make_mass_belief(const UnknownMassProblem& problem);

}  // namespace lara
