// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/pendulum.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"

namespace lara {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

double wrap_angle(double theta) noexcept {
  double t = std::fmod(theta + kPi, 2.0 * kPi);
  if (t <= 0.0) t += 2.0 * kPi;  // fmod keeps the sign; map into (0, 2 pi]
  return t - kPi;
}

bool pendulum_upright(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  return std::abs(wrap_angle(x(0))) < 0.2 && std::abs(x(1)) < 1.0;
}

void PendulumParams::validate() const { validate_params(*this); }

std::vector<std::string> PendulumParams::preset_names() { return {"swingup", "gymnasium-v1", "doya"}; }

PendulumParams PendulumParams::preset(std::string_view name) {
  PendulumParams p;  // swingup: point mass, the thesis-style problem
  if (name == "swingup") return p;
  if (name == "gymnasium-v1") {
    // Gymnasium's Pendulum-v1: a uniform rod, g = 10, no friction, semi-implicit Euler.
    p.inertia = p.mass * p.length * p.length / 3.0;
    p.com_distance = p.length / 2.0;
    p.gravity = 10.0;
    p.friction = 0.0;
    p.max_torque = 2.0;
    p.max_speed = 8.0;
    p.decision_interval = 0.05;
    p.substeps = 1;
    p.integrator = IntegratorKind::SemiImplicitEuler;
    p.reward = PendulumReward::Gymnasium;
    p.time_limit = 200;
    p.random_start = true;
    p.trig_observation = true;
    return p;
  }
  if (name == "doya") {
    // Doya (2000) / MushroomRL's InvertedPendulum: stronger motor, finer time step, cos reward.
    p.gravity = 9.8;
    p.max_torque = 5.0;
    p.decision_interval = 0.01;
    p.substeps = 1;
    p.reward = PendulumReward::Cosine;
    p.time_limit = 2000;
    return p;
  }
  LARA_CHECK(false, "pendulum preset must be one of swingup, gymnasium-v1, doya; got '", name, "'");
  return p;
}

Pendulum::Pendulum(const PendulumParams& params) : params_(params) {
  params_.validate();
  states_ = BoxSpace(Eigen::Vector2d(-kPi, -params_.max_speed), Eigen::Vector2d(kPi, params_.max_speed),
                     {"theta", "theta_dot"});
  actions_ = BoxSpace(Eigen::VectorXd::Constant(1, -params_.max_torque),
                      Eigen::VectorXd::Constant(1, params_.max_torque), {"tau"});
  if (params_.trig_observation) {
    observations_ = BoxSpace(Eigen::Vector3d(-1, -1, -params_.max_speed), Eigen::Vector3d(1, 1, params_.max_speed),
                             {"cos_theta", "sin_theta", "theta_dot"});
  } else {
    observations_ = states_;
  }
}

double Pendulum::acceleration(double theta, double theta_dot, double tau) const noexcept {
  return (params_.mass * params_.gravity * params_.com_distance * std::sin(theta) - params_.friction * theta_dot +
          tau) / params_.inertia;
}

void Pendulum::reset(const ConstVectorRef& x, Rng&) {
  states_.validate(x, "state");
  x_(0) = wrap_angle(x(0));
  x_(1) = std::clamp(x(1), -params_.max_speed, params_.max_speed);
}

void Pendulum::step(const ConstVectorRef& u) {
  actions_.validate(u, "action");
  const double tau = std::clamp(u(0), -params_.max_torque, params_.max_torque);
  const double h = params_.decision_interval / params_.substeps;
  double theta = x_(0), omega = x_(1);
  if (params_.integrator == IntegratorKind::SemiImplicitEuler) {
    for (int s = 0; s < params_.substeps; ++s) {
      omega = std::clamp(omega + acceleration(theta, omega, tau) * h, -params_.max_speed, params_.max_speed);
      theta += omega * h;
    }
  } else if (params_.integrator == IntegratorKind::RK4) {
    // integrate()'s RK4 written out in scalars: the same operations in the same order (so the
    // same bits) without the Eigen temporaries.
    for (int s = 0; s < params_.substeps; ++s) {
      const double k1t = omega, k1o = acceleration(theta, omega, tau);
      const double t2t = theta + (0.5 * h) * k1t, t2o = omega + (0.5 * h) * k1o;
      const double k2t = t2o, k2o = acceleration(t2t, t2o, tau);
      const double t3t = theta + (0.5 * h) * k2t, t3o = omega + (0.5 * h) * k2o;
      const double k3t = t3o, k3o = acceleration(t3t, t3o, tau);
      const double t4t = theta + h * k3t, t4o = omega + h * k3o;
      const double k4t = t4o, k4o = acceleration(t4t, t4o, tau);
      theta += (h / 6.0) * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
      omega += (h / 6.0) * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
    }
    omega = std::clamp(omega, -params_.max_speed, params_.max_speed);
  } else {
    Eigen::Vector2d x(theta, omega);
    integrate(
        [this, tau](const Eigen::Vector2d& s, Eigen::Vector2d& ds) {
          ds(0) = s(1);
          ds(1) = acceleration(s(0), s(1), tau);
        },
        x, params_.decision_interval, params_.substeps, params_.integrator);
    theta = x(0);
    omega = std::clamp(x(1), -params_.max_speed, params_.max_speed);
  }
  const Eigen::Vector2d before = x_;
  x_(0) = wrap_angle(theta);
  x_(1) = omega;
  if (!x_.allFinite()) {
    const Eigen::Vector2d after = x_;
    x_ = before;
    check_finite_result(after, before, "Pendulum.step", "the state (theta, omega)");
  }
}

void Pendulum::observe(VectorRef z) {
  if (params_.trig_observation) {
    z(0) = std::cos(x_(0));
    z(1) = std::sin(x_(0));
    z(2) = x_(1);
  } else {
    z = x_;
  }
}

PendulumTask::PendulumTask(const PendulumParams& params) : params_(params) { params_.validate(); }

void PendulumTask::initial_state(Rng& rng, VectorRef x0) const {
  if (params_.random_start) {
    x0(0) = rng.uniform(-kPi, kPi);
    x0(1) = rng.uniform(-1.0, 1.0);
  } else {
    x0(0) = kPi;  // hanging down at rest
    x0(1) = 0.0;
  }
}

double PendulumTask::reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& x_next) const {
  const double theta = wrap_angle(x(0)), tau = u(0);
  switch (params_.reward) {
    case PendulumReward::QuadraticCost:
      return -(theta * theta + params_.action_weight * tau * tau) * params_.decision_interval;
    case PendulumReward::Gymnasium:
      return -(theta * theta + 0.1 * x(1) * x(1) + 0.001 * tau * tau);
    case PendulumReward::Cosine:
      return std::cos(x_next(0));
  }
  return 0.0;
}

}  // namespace lara

namespace {

// first_upright: decisions until the state is first upright, counting the one that reaches it
// (0 when the start is upright, -1 when it never gets there); upright_steps: the decisions
// after which the state is upright (time upright = upright_steps * Delta).
std::vector<double> upright_metrics(const lara::TrajectoryRecorder& trajectory, const lara::EpisodeResult&) {
  int first = -1, upright = 0;
  if (lara::pendulum_upright(trajectory.state(0))) first = 0;
  for (int t = 1; t <= trajectory.steps(); ++t) {
    if (!lara::pendulum_upright(trajectory.state(t))) continue;
    ++upright;
    if (first < 0) first = t;
  }
  return {static_cast<double>(first), static_cast<double>(upright)};
}

}  // namespace

LARA_REGISTRATION(problem_pendulum) {
  std::vector<std::pair<std::string, PendulumParams>> presets;
  for (const auto& name : PendulumParams::preset_names()) presets.emplace_back(name, PendulumParams::preset(name));
  ProblemEntry entry = ProblemEntry::of<PendulumParams>(
      "pendulum", "swing a pendulum up with a weak motor and hold it upright (SPEC section 6; thesis ch. 4)",
      [](const PendulumParams& p, std::uint64_t, Scenario& s) {
        s.environment = std::make_unique<Pendulum>(p);
        s.task = std::make_unique<PendulumTask>(p);
        // Value iteration is the reference where the start is fixed and the reward a cost.
        if (p.reward == PendulumReward::QuadraticCost && !p.random_start && !p.trig_observation) {
          s.reference = "value-iteration";
        }
      },
      std::move(presets));
  entry.metric_names = {"first_upright", "upright_steps"};
  entry.metrics = upright_metrics;
  register_problem(std::move(entry));
}
