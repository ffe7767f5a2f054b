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

/// Physical and task parameters; `preset()` gives the SPEC's three presets.
struct PendulumParams {
  double mass = 1.0;                   ///< m, kg; > 0
  double length = 1.0;                 ///< l, m; > 0
  double inertia = 1.0;                ///< I about the pivot, kg m^2 (point mass: m l^2; rod: m l^2 / 3); > 0
  double com_distance = 1.0;           ///< l_c, pivot to centre of mass, m (point mass: l; rod: l / 2); > 0
  double gravity = 9.81;               ///< g, m/s^2; >= 0
  double friction = 0.01;              ///< mu, N m s; >= 0
  double max_torque = 3.0;             ///< |tau| <= max_torque, N m; > 0
  double max_speed = 4.0 * 3.14159265358979323846;  ///< |theta_dot| clipped to this, rad/s; > 0
  double decision_interval = 0.05;     ///< Delta, s; > 0
  int substeps = 2;                    ///< integrator sub-steps per decision; >= 1
  IntegratorKind integrator = IntegratorKind::RK4;
  PendulumReward reward = PendulumReward::QuadraticCost;
  double action_weight = 0.01;         ///< tau^2 weight of the quadratic cost; >= 0
  int time_limit = 400;                ///< decisions per trial; >= 1
  bool random_start = false;           ///< start uniform in theta in (-pi, pi], theta_dot in [-1, 1]; else hanging at rest
  /// Observation [cos theta, sin theta, theta_dot] (Gymnasium's) instead of (theta, theta_dot).
  bool trig_observation = false;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
  /// "swingup" (default), "gymnasium-v1" or "doya"; an unknown name throws naming the known ones.
  static PendulumParams preset(std::string_view name);
  static std::vector<std::string> preset_names();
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
