// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/rover_tasks.hpp"

#include <cmath>

#include "lara/core/check.hpp"

namespace lara {
namespace {

using S = RoverStateIndex;

void check_non_negative(double v, const char* field) {
  LARA_CHECK(std::isfinite(v) && v >= 0, field, " must be non-negative, got ", v);
}

Eigen::Vector2d position(const ConstVectorRef& x) { return {x(S::x), x(S::y)}; }

double collisions_between(const ConstVectorRef& x, const ConstVectorRef& x_next) {
  return x_next(S::collisions) - x(S::collisions);
}

}  // namespace

void NavigationTaskParams::validate() const {
  LARA_CHECK(std::isfinite(goal_radius) && goal_radius > 0,
             "navigation_task.goal_radius must be positive, got ", goal_radius);
  check_non_negative(progress_weight, "navigation_task.progress_weight");
  check_non_negative(time_penalty, "navigation_task.time_penalty");
  check_non_negative(collision_penalty, "navigation_task.collision_penalty");
  LARA_CHECK(std::isfinite(goal_reward), "navigation_task.goal_reward must be finite, got ",
             goal_reward);
  LARA_CHECK(time_limit >= 1, "navigation_task.time_limit must be at least 1, got ", time_limit);
  LARA_CHECK(std::isfinite(start_heading), "navigation_task.start_heading must be finite, got ",
             start_heading);
}

NavigationTask::NavigationTask(const RoverWorld& world, const NavigationTaskParams& params)
    : params_(params), goal_(world.layout().goal),
      start_(world.start_state(params.start_heading, -1)), dt_(world.decision_interval()) {
  params_.validate();
}

void NavigationTask::initial_state(Rng& /*rng: fixed start*/, VectorRef x0) const {
  x0 = start_;
}

double NavigationTask::distance_to_goal(const ConstVectorRef& x) const {
  return (position(x) - goal_).norm();
}

double NavigationTask::reward(const ConstVectorRef& x, const ConstVectorRef& /*u*/,
                              const ConstVectorRef& x_next) const {
  double r = params_.progress_weight * (distance_to_goal(x) - distance_to_goal(x_next)) -
             params_.time_penalty * dt_ - params_.collision_penalty * collisions_between(x, x_next);
  if (is_terminal(x_next)) r += params_.goal_reward;
  return r;
}

bool NavigationTask::is_terminal(const ConstVectorRef& x_next) const {
  return distance_to_goal(x_next) <= params_.goal_radius;
}

void RoverMissionTaskParams::validate() const {
  LARA_CHECK(rock_site >= -1, "mission_task.rock_site must be -1 or a site index, got ",
             rock_site);
  check_non_negative(time_penalty, "mission_task.time_penalty");
  check_non_negative(energy_weight, "mission_task.energy_weight");
  check_non_negative(collision_penalty, "mission_task.collision_penalty");
  LARA_CHECK(std::isfinite(pickup_reward), "mission_task.pickup_reward must be finite, got ",
             pickup_reward);
  LARA_CHECK(std::isfinite(delivery_reward), "mission_task.delivery_reward must be finite, got ",
             delivery_reward);
  LARA_CHECK(time_limit >= 1, "mission_task.time_limit must be at least 1, got ", time_limit);
  LARA_CHECK(std::isfinite(start_heading), "mission_task.start_heading must be finite, got ",
             start_heading);
}

RoverMissionTask::RoverMissionTask(const RoverWorld& world, const RoverMissionTaskParams& params)
    : params_(params), dt_(world.decision_interval()) {
  params_.validate();
  const std::vector<TargetSite>& sites = world.layout().sites;
  LARA_CHECK(!sites.empty(), "mission_task needs a world with at least one target site");
  LARA_CHECK(params_.rock_site < static_cast<int>(sites.size()), "mission_task.rock_site ",
             params_.rock_site, " is not a site index below ", sites.size());
  double total = 0.0;
  for (const TargetSite& s : sites) total += s.prior;
  LARA_CHECK(total > 0, "mission_task needs site priors with a positive sum, got ", total);
  for (const TargetSite& s : sites) priors_.push_back(s.prior / total);
  start_ = world.start_state(params_.start_heading, 0);
}

void RoverMissionTask::initial_state(Rng& rng, VectorRef x0) const {
  x0 = start_;
  int site = params_.rock_site;
  if (site < 0) {
    // Inverse-CDF draw over the priors; the last site with a positive prior takes any
    // rounding remainder.
    const double u = rng.uniform();
    double cumulative = 0.0;
    site = -1;
    for (std::size_t k = 0; k < priors_.size(); ++k) {
      if (priors_[k] <= 0) continue;
      site = static_cast<int>(k);
      cumulative += priors_[k];
      if (u < cumulative) break;
    }
  }
  x0(S::rock_site) = site;
}

double RoverMissionTask::reward(const ConstVectorRef& x, const ConstVectorRef& /*u*/,
                                const ConstVectorRef& x_next) const {
  double r = -params_.time_penalty * dt_ -
             params_.energy_weight * (position(x_next) - position(x)).norm() -
             params_.collision_penalty * collisions_between(x, x_next);
  const double before = x(S::rock_state), after = x_next(S::rock_state);
  const double carried = static_cast<double>(RockState::Carried);
  const double delivered = static_cast<double>(RockState::Delivered);
  if (before < carried && after >= carried) r += params_.pickup_reward;
  if (before < delivered && after >= delivered) r += params_.delivery_reward;
  return r;
}

bool RoverMissionTask::is_terminal(const ConstVectorRef& x_next) const {
  return x_next(S::rock_state) == static_cast<double>(RockState::Delivered);
}

}  // namespace lara
