// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/nav/navigation_signals.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"

namespace lara {

void NavigationSignalParams::validate() const { validate_params(*this); }

NavigationSignalTracker::NavigationSignalTracker(const RoverObservationLayout& layout, double decision_interval,
                                                 const NavigationSignalParams& params)
    : layout_(layout), dt_(decision_interval), params_(params) {
  params_.validate();
  LARA_CHECK(std::isfinite(decision_interval) && decision_interval > 0,
             "navigation signals: decision_interval must be positive and finite, got ", decision_interval);
}

void NavigationSignalTracker::begin() {
  positions_.clear();
  goal_distance_.clear();
  step_length_.clear();
  signals_ = NavigationSignals{};
}

const NavigationSignals& NavigationSignalTracker::update(const ConstVectorRef& z) {
  LARA_CHECK(z.size() == layout_.size, "navigation signals: the sensation must have ", layout_.size, " entries, got ",
             z.size());
  const Eigen::Vector2d p(z(layout_.position), z(layout_.position + 1));
  const double d = Eigen::Vector2d(z(layout_.goal), z(layout_.goal + 1)).norm();
  if (!positions_.empty()) step_length_.push_back((p - positions_.back()).norm());
  positions_.push_back(p);
  goal_distance_.push_back(d);
  const std::size_t capacity = static_cast<std::size_t>(params_.window) + 1;
  if (positions_.size() > capacity) {
    positions_.erase(positions_.begin());
    goal_distance_.erase(goal_distance_.begin());
    step_length_.erase(step_length_.begin());
  }

  int blocked = 0;
  for (Eigen::Index i = 0; i < layout_.ray_count; ++i) {
    if (z(layout_.rays + i) - layout_.rover_radius < params_.density_radius) ++blocked;
  }
  signals_.obstacle_density = layout_.ray_count > 0 ? static_cast<double>(blocked) / static_cast<double>(layout_.ray_count) : 0.0;

  const auto steps = static_cast<double>(step_length_.size());
  if (steps == 0) {
    signals_.absolute_motion = signals_.relative_motion = signals_.goal_motion = 0.0;
    return signals_;
  }
  const double reach = steps * dt_ * layout_.max_speed;
  const double net = (positions_.back() - positions_.front()).norm();
  double path = 0.0;
  for (const double s : step_length_) path += s;
  signals_.absolute_motion = std::clamp(net / reach, 0.0, 1.0);
  // Below a thousandth of the reach the rover has not moved: no direction to judge.
  signals_.relative_motion = path > 1e-3 * reach ? std::clamp(net / path, 0.0, 1.0) : 0.0;
  signals_.goal_motion = std::clamp((goal_distance_.front() - goal_distance_.back()) / reach, -1.0, 1.0);
  return signals_;
}

}  // namespace lara
