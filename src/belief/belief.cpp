// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/belief/belief.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"

namespace lara {

namespace {

void check_observation(double h, double dv, double noise) {
  LARA_CHECK(std::isfinite(h) && std::isfinite(dv), "belief update: h and dv must be finite, got h = ", h, ", dv = ",
             dv);
  LARA_CHECK(noise > 0.0 && std::isfinite(noise), "belief update: noise must be positive and finite, got ", noise);
}

}  // namespace

double posterior_light(double prior_light, double h, double dv, double light_mass, double heavy_mass, double noise) {
  check_observation(h, dv, noise);
  LARA_CHECK(prior_light >= 0.0 && prior_light <= 1.0, "belief update: prior_light must be in [0, 1], got ",
             prior_light);
  LARA_CHECK(light_mass > 0.0 && heavy_mass > 0.0 && std::isfinite(light_mass) && std::isfinite(heavy_mass),
             "belief update: the masses must be positive and finite, got ", light_mass, " and ", heavy_mass);
  // Certainty stays certainty: the odds form below would divide by zero. No push, no evidence.
  if (prior_light <= 0.0) return 0.0;
  if (prior_light >= 1.0) return 1.0;
  if (h == 0.0) return prior_light;
  const double theta_l = 1.0 / light_mass, theta_h = 1.0 / heavy_mass;
  // Divided by the noise twice rather than by its square, which underflows for tiny noises.
  const double log_ratio = (h / noise) * ((theta_l - theta_h) / noise) * (dv - 0.5 * h * (theta_l + theta_h));
  // P(light) = 1 / (1 + odds(heavy) exp(-log_ratio)), in log space so no factor overflows.
  const double log_heavy_odds = std::log1p(-prior_light) - std::log(prior_light) - log_ratio;
  return log_heavy_odds > 0.0 ? std::exp(-log_heavy_odds) / (1.0 + std::exp(-log_heavy_odds))
                              : 1.0 / (1.0 + std::exp(log_heavy_odds));
}

InverseMassBelief posterior_inverse_mass(const InverseMassBelief& prior, double h, double dv, double noise) {
  check_observation(h, dv, noise);
  LARA_CHECK(std::isfinite(prior.mean) && prior.std >= 0.0 && std::isfinite(prior.std),
             "belief update: the prior must have a finite mean and a finite std >= 0, got N(", prior.mean, ", ",
             prior.std, "^2)");
  if (h == 0.0) return prior;
  const double s2 = prior.std * prior.std, n2 = noise * noise;
  const double denom = h * h * s2 + n2;
  const double gain = s2 * h / denom;
  return {prior.mean + gain * (dv - h * prior.mean), std::sqrt(s2 * n2 / denom)};
}

std::pair<double, double> mass_moments(const InverseMassBelief& belief, double theta_low, double theta_high) {
  LARA_CHECK(theta_low > 0.0 && theta_high > theta_low && std::isfinite(theta_high),
             "mass_moments: the range of theta must satisfy 0 < low < high < inf, got [", theta_low, ", ", theta_high, "]");
  LARA_CHECK(belief.std > 0.0 && std::isfinite(belief.std) && std::isfinite(belief.mean),
             "mass_moments: the belief must have a finite mean and a positive std, got N(", belief.mean, ", ",
             belief.std, "^2)");
  const double lo = std::max(theta_low, belief.mean - 10.0 * belief.std);
  const double hi = std::min(theta_high, belief.mean + 10.0 * belief.std);
  // A belief narrower than rounding, or lying wholly beyond a bound: the point mass at its
  // mean, clamped into the range.
  if (!(hi > lo)) return {1.0 / std::clamp(belief.mean, theta_low, theta_high), 0.0};
  constexpr int kIntervals = 2048;
  const double step = (hi - lo) / kIntervals;
  // Moments of m - c with c = 1 / (the middle of the range), so that a narrow belief's variance
  // is not the difference of two nearly equal numbers.
  const double c = 2.0 / (lo + hi);
  double z = 0.0, m1 = 0.0, m2 = 0.0;
  for (int i = 0; i <= kIntervals; ++i) {
    const double theta = lo + step * i;
    const double simpson = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double d = (theta - belief.mean) / belief.std;
    const double w = simpson * std::exp(-0.5 * d * d);
    const double e = 1.0 / theta - c;
    z += w;
    m1 += w * e;
    m2 += w * e * e;
  }
  const double shift = m1 / z;
  return {c + shift, std::sqrt(std::max(0.0, m2 / z - shift * shift))};
}

namespace {

// The sensed box (p, v) of the problem followed by the belief's own bounds.
BoxSpace belief_box(const UnknownMassProblem& p, const Eigen::VectorXd& low_tail, const Eigen::VectorXd& high_tail,
                    std::vector<std::string> tail_names) {
  Eigen::VectorXd low(2 + low_tail.size()), high(2 + high_tail.size());
  low << -p.position_bound, -p.velocity_bound, low_tail;
  high << p.position_bound, p.velocity_bound, high_tail;
  std::vector<std::string> names{"p", "v"};
  names.insert(names.end(), tail_names.begin(), tail_names.end());
  return BoxSpace(low, high, std::move(names));
}

// Delta u with u clamped into the force box: what the environment applied.
double regressor(const UnknownMassProblem& p, const ConstVectorRef& u) {
  LARA_CHECK(u.size() == 1 && std::isfinite(u(0)), "belief update: the action must be one finite force, got ",
             format_vector(u));
  return p.decision_interval * std::clamp(u(0), -p.force_bound, p.force_bound);
}

void check_sensation(const ConstVectorRef& z) {
  LARA_CHECK(z.size() == 2 && z.allFinite(), "belief update: the sensation must be a finite (p, v), got ",
             format_vector(z));
}

}  // namespace

MassHypothesesPerception::MassHypothesesPerception(const UnknownMassProblem& problem) : problem_(problem) {
  validate_params(problem_);
  LARA_CHECK(problem_.mass.prior == MassPrior::Hypotheses,
             "mass-hypotheses needs the problem's prior = \"hypotheses\", got \"", enum_name(problem_.mass.prior), "\"");
  states_ = belief_box(problem_, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), {"P(light)"});
}

void MassHypothesesPerception::start(const ConstVectorRef& z, VectorRef s) {
  check_sensation(z);
  s << z(0), z(1), problem_.mass.prior_light;
}

void MassHypothesesPerception::update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) {
  check_sensation(z);
  const MassUncertainty& m = problem_.mass;
  const double b = posterior_light(s(2), regressor(problem_, u), z(1) - s(1), m.light_mass, m.heavy_mass,
                                   m.velocity_noise);
  s << z(0), z(1), b;
}

InverseMassPerception::InverseMassPerception(const UnknownMassProblem& problem) : problem_(problem) {
  validate_params(problem_);
  LARA_CHECK(problem_.mass.prior == MassPrior::Gaussian,
             "inverse-mass needs the problem's prior = \"gaussian\", got \"", enum_name(problem_.mass.prior), "\"");
  const auto [theta_low, theta_high] = inverse_mass_range(problem_.mass);
  states_ = belief_box(problem_, Eigen::Vector2d(theta_low, 0.0), Eigen::Vector2d(theta_high, problem_.mass.inverse_mass_std),
                       {"theta mean", "theta std"});
}

void InverseMassPerception::start(const ConstVectorRef& z, VectorRef s) {
  check_sensation(z);
  s << z(0), z(1), problem_.mass.inverse_mass_mean, problem_.mass.inverse_mass_std;
}

void InverseMassPerception::update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) {
  check_sensation(z);
  const InverseMassBelief next = posterior_inverse_mass({s(2), s(3)}, regressor(problem_, u), z(1) - s(1),
                                                        problem_.mass.velocity_noise);
  s << z(0), z(1), next.mean, next.std;
}

std::pair<double, double> InverseMassPerception::mass_belief(const ConstVectorRef& s) const {
  const auto [theta_low, theta_high] = inverse_mass_range(problem_.mass);
  return mass_moments({s(2), s(3)}, theta_low, theta_high);
}

std::string needs_unknown_mass(const Scenario& s) {
  if (!s.find<UnknownMassProblem>()) return "needs a double integrator with an unknown mass";
  if (s.config && !s.config->sensor.keep.empty()) {
    return "needs the exact sensation (p, v): its belief updates assume it (remove the problem's sensor table)";
  }
  return "";
}

std::unique_ptr<Perception> make_mass_belief(const UnknownMassProblem& problem) {
  if (problem.mass.prior == MassPrior::Hypotheses) return std::make_unique<MassHypothesesPerception>(problem);
  return std::make_unique<InverseMassPerception>(problem);
}

}  // namespace lara
