// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The double integrator with an unknown mass (SPEC section 8; thesis ch. 6): the chapter-4
/// car, whose mass the agent does not know, pushed by a bounded force and shaken by a known
/// random acceleration. The problem `double-integrator-unknown-mass` has two presets:
///
/// * `multiple-hypotheses`: the mass is `light_mass` or `heavy_mass`, light with probability
///   `prior_light`;
/// * `unknown-parameter`: the inverse mass theta = 1/m is Gaussian, N(inverse_mass_mean,
///   inverse_mass_std^2), redrawn outside mean +- 4 std (probability 6e-5; the rules keep
///   4 std below the mean, so theta > 0).
///
/// **Dynamics.** Over one decision of length Delta the acceleration is u theta + w / Delta,
/// with u the force (clamped into the box) and w ~ N(0, velocity_noise^2) drawn once per
/// decision: a gust the car cannot feel coming, independent of its mass. The motion is the
/// exact solution for that constant acceleration:
///
///     v' = v + Delta theta u + w,     p' = p + Delta (v + v') / 2.
///
/// So the velocity change dv = v' - v = (Delta u) theta + w is a linear observation of theta
/// with known Gaussian noise, and the position adds nothing to it (p' follows from v and v').
/// That is what makes Bayes' rule for two masses and a scalar Kalman step for a Gaussian
/// theta exact (belief/belief.hpp). Without the noise one push would reveal the mass.
///
/// **State and sensation.** The state is (p, v, m): the mass is a state variable that never
/// changes and is never sensed; the sensation is (p, v). The task draws m with the start
/// state (from the trial's initial-state stream), or fixes it (`true_mass`), so trials with the
/// same seed meet the same mass whichever agent runs, and the per-trial metric `mass` records
/// it. Agents that read the sensation as the state refuse the problem (the mass is missing);
/// the agents of belief/ keep a belief over it (belief/belief.hpp, belief/dual_agent.hpp).
///
/// **Noise level and defaults.** Identification must take many decisions for the value of
/// information to matter: with masses 0.5 and 2, a force bound of 1 and a noise of 0.02, one
/// full push tells the masses apart (its velocity changes differ by 3.75 noise deviations) and
/// the Bayes-optimal cost equals the mean of the known-mass optima. More noise makes the
/// heavy car's trials end at the box, which swamps the rest. The defaults (noise 0.1, force
/// bound 2, start (0.5, 0), 60 decisions) are where the exact solver (belief/belief_dp.hpp)
/// found the largest value of information in a first scan; docs/results-chapter6.md gives the
/// figures and says what is still open.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/params.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/task.hpp"
#include "lara/sim/double_integrator.hpp"

namespace lara {

/// What the agent is told about the mass before the first trial.
enum class MassPrior {
  Hypotheses,  ///< one of two masses, with a prior probability of the light one
  Gaussian,    ///< a Gaussian over the inverse mass theta = 1/m
};

template <>
struct EnumNames<MassPrior> {
  static constexpr std::array<std::pair<MassPrior, const char*>, 2> values{
      {{MassPrior::Hypotheses, "hypotheses"}, {MassPrior::Gaussian, "gaussian"}}};
};

/// The mass, its prior and the noise. Fields, units and limits: the table below.
struct MassUncertainty {
  MassPrior prior = MassPrior::Hypotheses;
  double light_mass = 0.5;
  double heavy_mass = 2.0;
  double prior_light = 0.5;
  double inverse_mass_mean = 1.25;
  double inverse_mass_std = 0.3;
  /// 0: drawn per trial from the prior; otherwise this mass in every trial.
  double true_mass = 0.0;
  double velocity_noise = 0.1;
};

template <>
struct ParamTraits<MassUncertainty> {
  static constexpr const char* name = "mass_uncertainty";
  static auto fields() {
    using P = MassUncertainty;
    return std::make_tuple(
        field("prior", &P::prior).doc("two mass hypotheses, or a Gaussian over 1/m"),
        field("light_mass", &P::light_mass).above(0).max(1e6).unit("kg").doc("hypotheses: the light mass"),
        field("heavy_mass", &P::heavy_mass).above(0).max(1e6).unit("kg").doc("hypotheses: the heavy mass (> light_mass)"),
        field("prior_light", &P::prior_light).above(0).below(1).doc("hypotheses: P(light) before the first decision"),
        field("inverse_mass_mean", &P::inverse_mass_mean).above(0).max(1e6).unit("1/kg")
            .doc("gaussian: the prior mean of theta = 1/m"),
        field("inverse_mass_std", &P::inverse_mass_std).above(0).unit("1/kg")
            .doc("gaussian: the prior standard deviation of theta (below mean / 4)"),
        field("true_mass", &P::true_mass).min(0).max(1e6).unit("kg")
            .doc("0: drawn per trial from the prior; otherwise the mass of every trial (any mass: one outside the prior tests a misspecified belief)"),
        field("velocity_noise", &P::velocity_noise).min(1e-9).max(1e3).unit("m/s")
            .doc("standard deviation of the random velocity change w per decision"));
  }
  static void check(const MassUncertainty& p);
};

/// The range of theta = 1/m under a Gaussian prior: mean +- 4 std, where draws are restricted.
std::pair<double, double> inverse_mass_range(const MassUncertainty& mass);

/// The keys of the `double-integrator-unknown-mass` problem's [problem] table. The dynamics'
/// `mass`, `substeps` and `integrator` are not read: the mass is the unknown, and the motion
/// is integrated exactly.
struct UnknownMassProblem {
  double position_bound = 1.0;
  double velocity_bound = 1.0;
  double force_bound = 2.0;
  double decision_interval = 0.05;
  MassUncertainty mass;
  DoubleIntegratorTaskParams task = default_task();

  /// The chapter-4 task from (0.5, 0) over 60 decisions (3 s): inside the box, so that the first
  /// gust cannot end the trial, and short, so that the noise's running cost does not swamp the
  /// cost of not knowing the mass (see the file comment).
  static DoubleIntegratorTaskParams default_task();

  /// The chapter-4 dynamics with mass m (the exact discrete model of the mean motion).
  DoubleIntegratorParams dynamics(double m) const;
  /// The presets "multiple-hypotheses" and "unknown-parameter".
  static std::vector<std::pair<std::string, UnknownMassProblem>> presets();
};

template <>
struct ParamTraits<UnknownMassProblem> {
  static constexpr const char* name = "unknown_mass";
  static auto fields() {
    using P = UnknownMassProblem;
    return std::make_tuple(
        field("position_bound", &P::position_bound).above(0).unit("m").doc("the box is |p| <= position_bound"),
        field("velocity_bound", &P::velocity_bound).above(0).unit("m/s").doc("and |v| <= velocity_bound"),
        field("force_bound", &P::force_bound).above(0).unit("N").doc("|u| <= force_bound"),
        field("decision_interval", &P::decision_interval).above(0).max(3600).unit("s").doc("Delta, time per decision"),
        field("mass", &P::mass).flatten(), field("task", &P::task).flatten());
  }
};

/// The environment: state (p, v, m), sensation (p, v), see the file comment.
class UnknownMassDoubleIntegrator final : public Environment {
 public:
  explicit UnknownMassDoubleIntegrator(const UnknownMassProblem& params);

  /// (p, v, m): the box in p and v, m within the problem's range of masses.
  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  /// (p, v): the box.
  const BoxSpace& observation_space() const override { return observations_; }
  /// Starts at x = (p, v, m) with m > 0; the noise comes from `rng`'s sub-stream "velocity-noise".
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override;
  void observe(VectorRef z) override { z = x_.head<2>(); }
  double decision_interval() const override { return params_.decision_interval; }

  const UnknownMassProblem& params() const noexcept { return params_; }
  /// The velocity change of the last step's noise (0 before the first step): for tests.
  double last_noise() const noexcept { return last_noise_; }

 private:
  UnknownMassProblem params_;
  BoxSpace states_, actions_, observations_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(3);
  Rng noise_;
  double last_noise_ = 0.0;
};

/// The chapter-4 regulation task on (p, v) (DoubleIntegratorTask: the same rewards, box and
/// time limit), whose initial state also draws the mass (see the file comment).
class UnknownMassTask final : public Task {
 public:
  explicit UnknownMassTask(const UnknownMassProblem& params);

  void initial_state(Rng& rng, VectorRef x0) const override;
  double reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& x_next) const override {
    return task_.reward(x, u, x_next);
  }
  bool is_terminal(const ConstVectorRef& x_next) const override { return task_.is_terminal(x_next); }
  int time_limit() const override { return task_.time_limit(); }

  /// A mass drawn from the prior (the initial state's draw after the start state's).
  double draw_mass(Rng& rng) const;
  const DoubleIntegratorTask& regulation() const noexcept { return task_; }

 private:
  UnknownMassProblem params_;
  DoubleIntegratorTask task_;
};

}  // namespace lara
