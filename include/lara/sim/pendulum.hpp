// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The pendulum swing-up (SPEC section 6; thesis ch. 4): a motor at the pivot must swing a
/// pendulum up and hold it upright. State x = (theta, theta_dot), theta = 0 upright, wrapped to
/// (-pi, pi]; dynamics I theta'' = m g l_c sin(theta) - mu theta' + tau.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/task.hpp"
#include "lara/sim/integrator.hpp"

namespace lara {

/// The reward of a preset.
enum class PendulumReward {
  QuadraticCost,  ///< -(theta^2 + action_weight tau^2) * Delta        (swingup)
  Gymnasium,      ///< -(theta^2 + 0.1 theta_dot^2 + 0.001 tau^2), pre-step state (gymnasium-v1)
  Cosine,         ///< cos(theta') per decision                        (doya)
};

template <>
struct EnumNames<PendulumReward> {
  static constexpr std::array<std::pair<PendulumReward, const char*>, 3> values{
      {{PendulumReward::QuadraticCost, "quadratic-cost"}, {PendulumReward::Gymnasium, "gymnasium"},
       {PendulumReward::Cosine, "cosine"}}};
};

/// Physical and task parameters; `preset()` gives the SPEC's three presets. Fields, units and
/// limits: the table below.
struct PendulumParams {
  double mass = 1.0;
  double length = 1.0;
  double inertia = 1.0;
  double com_distance = 1.0;
  double gravity = 9.81;
  double friction = 0.01;
  double max_torque = 3.0;
  double max_speed = 4.0 * 3.14159265358979323846;
  double decision_interval = 0.05;
  int substeps = 2;
  IntegratorKind integrator = IntegratorKind::RK4;
  PendulumReward reward = PendulumReward::QuadraticCost;
  double action_weight = 0.01;
  int time_limit = 400;
  bool random_start = false;
  bool trig_observation = false;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
  /// "swingup" (default), "gymnasium-v1" or "doya"; an unknown name throws naming the known ones.
  static PendulumParams preset(std::string_view name);
  static std::vector<std::string> preset_names();
};

template <>
struct ParamTraits<PendulumParams> {
  static constexpr const char* name = "pendulum";
  static auto fields() {
    using P = PendulumParams;
    return std::make_tuple(
        field("mass", &P::mass).above(0).unit("kg").doc("m"),
        field("length", &P::length).above(0).unit("m").doc("l"),
        field("inertia", &P::inertia).above(0).unit("kg m^2").doc("I about the pivot (point mass: m l^2; rod: m l^2 / 3)"),
        field("com_distance", &P::com_distance).above(0).unit("m").doc("l_c, pivot to centre of mass (point mass: l; rod: l / 2)"),
        field("gravity", &P::gravity).min(0).unit("m/s^2").doc("g"),
        field("friction", &P::friction).min(0).unit("N m s").doc("mu"),
        field("max_torque", &P::max_torque).above(0).unit("N m").doc("|tau| <= max_torque"),
        field("max_speed", &P::max_speed).above(0).unit("rad/s").doc("|theta_dot| is clipped to this"),
        field("decision_interval", &P::decision_interval).above(0).max(3600).unit("s").doc("Delta, time per decision"),
        field("substeps", &P::substeps).min(1).max(1000).doc("integrator sub-steps per decision"),
        field("integrator", &P::integrator).doc("integration scheme"),
        field("reward", &P::reward).doc("quadratic-cost: -(theta^2 + action_weight tau^2) Delta; gymnasium: -(theta^2 + 0.1 theta_dot^2 + 0.001 tau^2) on the pre-step state; cosine: cos(theta')"),
        field("action_weight", &P::action_weight).min(0).doc("tau^2 weight of the quadratic cost"),
        field("time_limit", &P::time_limit).min(1).max(100000000).doc("decisions per trial (truncation)"),
        field("random_start", &P::random_start).doc("start uniform in theta in (-pi, pi], theta_dot in [-1, 1]; else hanging at rest"),
        field("trig_observation", &P::trig_observation).doc("observe [cos theta, sin theta, theta_dot] (Gymnasium's) instead of (theta, theta_dot)"));
  }
};

/// theta wrapped to (-pi, pi].
double wrap_angle(double theta) noexcept;

/// Upright: |theta| < 0.2 and |theta_dot| < 1 (the thesis's success region, SPEC section 6).
bool pendulum_upright(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;

/// The pendulum environment. With the semi-implicit Euler integrator each sub-step updates and
/// clips theta_dot, then advances theta with the clipped speed (Gymnasium's order); with the
/// other integrators theta_dot is clipped after the decision.
class Pendulum final : public Environment {
 public:
  explicit Pendulum(const PendulumParams& params = {});
  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return observations_; }
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override;
  void observe(VectorRef z) override;
  double decision_interval() const override { return params_.decision_interval; }
  const PendulumParams& params() const noexcept { return params_; }
  /// theta'' at (theta, theta_dot) under torque tau.
  double acceleration(double theta, double theta_dot, double tau) const noexcept;

 private:
  PendulumParams params_;
  BoxSpace states_, actions_, observations_;
  Eigen::VectorXd x_ = Eigen::VectorXd::Zero(2);
};

/// The swing-up task of a preset: start state, reward, time limit (no terminal states).
class PendulumTask final : public Task {
 public:
  explicit PendulumTask(const PendulumParams& params = {});
  void initial_state(Rng& rng, VectorRef x0) const override;
  double reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& x_next) const override;
  bool is_terminal(const ConstVectorRef&) const override { return false; }
  int time_limit() const override { return params_.time_limit; }

 private:
  PendulumParams params_;
};

}  // namespace lara
