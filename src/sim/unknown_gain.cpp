// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/unknown_gain.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/registry.hpp"

namespace lara {

namespace {

// Gains are drawn within the prior's mean +- 6 std (rejection; accepts with probability
// 1 - 2e-9), so the state box holds every gain a trial can meet.
constexpr double kGainSpread = 6.0;

std::pair<double, double> gain_range(const UnknownGainProblem& p) {
  double lo = p.gain_mean - kGainSpread * p.gain_std, hi = p.gain_mean + kGainSpread * p.gain_std;
  if (p.fix_gain) lo = std::min(lo, p.true_gain), hi = std::max(hi, p.true_gain);
  return {lo, hi};
}

}  // namespace

void ParamTraits<UnknownGainProblem>::check(const UnknownGainProblem& p) {
  LARA_CHECK(std::abs(p.start) <= p.output_bound, "unknown_gain.start must be within output_bound (",
             p.output_bound, "), got ", p.start);
}

std::vector<std::pair<std::string, UnknownGainProblem>> UnknownGainProblem::presets() {
  UnknownGainProblem standard;
  UnknownGainProblem uncertain;
  uncertain.gain_mean = 0.5;
  return {{"default", standard}, {"uncertain", uncertain}};
}

UnknownGainIntegrator::UnknownGainIntegrator(const UnknownGainProblem& params) : params_(params) {
  validate_params(params_);
  const auto [b_lo, b_hi] = gain_range(params_);
  const double yb = params_.output_bound;
  states_ = BoxSpace(Eigen::Vector2d(-yb, b_lo), Eigen::Vector2d(yb, b_hi), {"y", "b"});
  observations_ = BoxSpace(Eigen::VectorXd::Constant(1, -yb), Eigen::VectorXd::Constant(1, yb), {"y"});
  actions_ = BoxSpace(Eigen::VectorXd::Constant(1, -params_.control_bound),
                      Eigen::VectorXd::Constant(1, params_.control_bound), {"u"});
}

void UnknownGainIntegrator::reset(const ConstVectorRef& x, Rng& rng) {
  states_.validate(x, "state");
  x_ = x;
  noise_ = rng.split("output-noise");
}

void UnknownGainIntegrator::step(const ConstVectorRef& u) {
  actions_.validate(u, "action");
  const double control = std::clamp(u(0), -params_.control_bound, params_.control_bound);
  Eigen::Vector2d next(x_(0) + x_(1) * control + params_.noise * noise_.normal(), x_(1));
  check_finite_result(next, x_, "UnknownGainIntegrator.step", "the state (y, b)");
  x_ = next;
}

UnknownGainTask::UnknownGainTask(const UnknownGainProblem& params) : params_(params) { validate_params(params_); }

void UnknownGainTask::initial_state(Rng& rng, VectorRef x0) const {
  double b;
  do {
    b = params_.gain_mean + params_.gain_std * rng.normal();
  } while (std::abs(b - params_.gain_mean) > kGainSpread * params_.gain_std);
  // Drawn even when fixed, so a fixed gain leaves the rest of the stream as a drawn one does.
  x0(0) = params_.start;
  x0(1) = params_.fix_gain ? params_.true_gain : b;
}

}  // namespace lara

namespace lara {
namespace {

// gain: the trial's true gain b (constant along the trial).
std::vector<double> gain_metrics(const TrajectoryRecorder& trajectory, const EpisodeResult&) {
  return {trajectory.state(0)(1)};
}

}  // namespace
}  // namespace lara

LARA_REGISTRATION(problem_integrator_unknown_gain) {
  lara::ProblemEntry entry = lara::ProblemEntry::of<lara::UnknownGainProblem>(
      "integrator-unknown-gain",
      "the integrator y' = y + b u + e whose gain b the agent must learn while it controls (Astrom and Helmersson 1986)",
      [](const lara::UnknownGainProblem& p, std::uint64_t, lara::Scenario& s) {
        s.provide(p);
        // The output noise is Gaussian: no finite bound holds for the sensation.
        s.observation_low = Eigen::VectorXd::Constant(1, -INFINITY);
        s.observation_high = Eigen::VectorXd::Constant(1, INFINITY);
        s.environment = std::make_unique<lara::UnknownGainIntegrator>(p);
        s.task = std::make_unique<lara::UnknownGainTask>(p);
      },
      lara::UnknownGainProblem::presets());
  entry.metric_names = {"gain"};
  entry.metrics = lara::gain_metrics;
  lara::register_problem(std::move(entry));
}
