// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/unknown_mass.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"

namespace lara {

void ParamTraits<MassUncertainty>::check(const MassUncertainty& p) {
  LARA_CHECK(p.heavy_mass > p.light_mass, "mass_uncertainty.heavy_mass must be above light_mass (", p.light_mass,
             "), got ", p.heavy_mass);
  LARA_CHECK(4.0 * p.inverse_mass_std < p.inverse_mass_mean, "mass_uncertainty.inverse_mass_std must be below ",
             "inverse_mass_mean / 4 (", p.inverse_mass_mean / 4.0, ") so that theta = 1/m stays positive, got ",
             p.inverse_mass_std);
}

std::pair<double, double> inverse_mass_range(const MassUncertainty& mass) {
  return {mass.inverse_mass_mean - 4.0 * mass.inverse_mass_std, mass.inverse_mass_mean + 4.0 * mass.inverse_mass_std};
}

namespace {

// The range of masses a trial can meet: the state box's last dimension.
std::pair<double, double> mass_range(const MassUncertainty& p) {
  double lo = p.light_mass, hi = p.heavy_mass;
  if (p.prior == MassPrior::Gaussian) {
    const auto [theta_low, theta_high] = inverse_mass_range(p);
    lo = 1.0 / theta_high;
    hi = 1.0 / theta_low;
  }
  if (p.true_mass > 0.0) lo = std::min(lo, p.true_mass), hi = std::max(hi, p.true_mass);
  return {lo, hi};
}

}  // namespace

DoubleIntegratorParams UnknownMassProblem::dynamics(double m) const {
  DoubleIntegratorParams d;
  d.mass = m;
  d.position_bound = position_bound;
  d.velocity_bound = velocity_bound;
  d.force_bound = force_bound;
  d.decision_interval = decision_interval;
  return d;
}

DoubleIntegratorTaskParams UnknownMassProblem::default_task() {
  DoubleIntegratorTaskParams task;
  task.start = Eigen::Vector2d(0.5, 0.0);
  task.time_limit = 60;
  return task;
}

std::vector<std::pair<std::string, UnknownMassProblem>> UnknownMassProblem::presets() {
  UnknownMassProblem hypotheses;
  UnknownMassProblem gaussian;
  gaussian.mass.prior = MassPrior::Gaussian;
  return {{"multiple-hypotheses", hypotheses}, {"unknown-parameter", gaussian}};
}

UnknownMassDoubleIntegrator::UnknownMassDoubleIntegrator(const UnknownMassProblem& params) : params_(params) {
  validate_params(params_);
  const auto [m_lo, m_hi] = mass_range(params_.mass);
  const double pb = params_.position_bound, vb = params_.velocity_bound;
  states_ = BoxSpace(Eigen::Vector3d(-pb, -vb, m_lo), Eigen::Vector3d(pb, vb, m_hi), {"p", "v", "m"});
  observations_ = BoxSpace(Eigen::Vector2d(-pb, -vb), Eigen::Vector2d(pb, vb), {"p", "v"});
  actions_ = BoxSpace(Eigen::VectorXd::Constant(1, -params_.force_bound),
                      Eigen::VectorXd::Constant(1, params_.force_bound), {"u"});
}

void UnknownMassDoubleIntegrator::reset(const ConstVectorRef& x, Rng& rng) {
  states_.validate(x, "state");
  LARA_CHECK(x(2) > 0.0, "state m (the mass) must be positive, got ", x(2));
  x_ = x;
  noise_ = rng.split("velocity-noise");
  last_noise_ = 0.0;
}

void UnknownMassDoubleIntegrator::step(const ConstVectorRef& u) {
  actions_.validate(u, "action");
  const double force = std::clamp(u(0), -params_.force_bound, params_.force_bound);
  const double dt = params_.decision_interval;
  const double w = params_.mass.velocity_noise * noise_.normal();
  const double v_next = x_(1) + dt * force / x_(2) + w;
  Eigen::Vector3d next(x_(0) + dt * 0.5 * (x_(1) + v_next), v_next, x_(2));
  check_finite_result(next, x_, "UnknownMassDoubleIntegrator.step", "the state (p, v, m)");
  x_ = next;
  last_noise_ = w;
}

UnknownMassTask::UnknownMassTask(const UnknownMassProblem& params)
    : params_(params), task_(params.dynamics(1.0), params.task) {
  validate_params(params_);
}

double UnknownMassTask::draw_mass(Rng& rng) const {
  const MassUncertainty& p = params_.mass;
  if (p.prior == MassPrior::Hypotheses) return rng.bernoulli(p.prior_light) ? p.light_mass : p.heavy_mass;
  // Restricted to inverse_mass_range by rejection (accepts with probability 1 - 6e-5).
  const auto [theta_low, theta_high] = inverse_mass_range(p);
  for (;;) {
    const double theta = p.inverse_mass_mean + p.inverse_mass_std * rng.normal();
    if (theta >= theta_low && theta <= theta_high) return 1.0 / theta;
  }
}

void UnknownMassTask::initial_state(Rng& rng, VectorRef x0) const {
  task_.initial_state(rng, x0.head<2>());
  // Drawn even when fixed, so a fixed mass leaves the rest of the stream as a drawn one does.
  const double drawn = draw_mass(rng);
  x0(2) = params_.mass.true_mass > 0.0 ? params_.mass.true_mass : drawn;
}

}  // namespace lara

namespace lara {
namespace {

// mass: the trial's true mass (constant along the trial).
std::vector<double> mass_metrics(const TrajectoryRecorder& trajectory, const EpisodeResult&) {
  return {trajectory.state(0)(2)};
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(problem_double_integrator_unknown_mass) {
  ProblemEntry entry = ProblemEntry::of<UnknownMassProblem>(
      "double-integrator-unknown-mass",
      "the double integrator whose mass the agent must learn while it controls (SPEC section 8; thesis ch. 6)",
      [](const UnknownMassProblem& p, std::uint64_t, Scenario& s) {
        auto env = std::make_unique<UnknownMassDoubleIntegrator>(p);
        auto task = std::make_unique<UnknownMassTask>(p);
        s.provide(p);
        // The velocity noise is Gaussian, so no finite bound holds for the exit step.
        s.observation_low = Eigen::Vector2d::Constant(-INFINITY);
        s.observation_high = Eigen::Vector2d::Constant(INFINITY);
        s.environment = std::move(env);
        s.task = std::move(task);
      },
      lara::UnknownMassProblem::presets());
  entry.metric_names = {"mass"};
  entry.metrics = lara::mass_metrics;
  lara::register_problem(std::move(entry));
}
