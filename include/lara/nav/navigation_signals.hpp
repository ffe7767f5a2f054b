// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The four input signals of SINS (SPEC section 7; thesis ch. 5.3), computed from what the
/// rover senses (its range rays, its odometry and its goal vector), over the last `window`
/// decisions (fewer at the start of a trial):
/// * obstacle density D: the fraction of rays whose clearance (range - rover radius) is below
///   `density_radius`, in [0, 1];
/// * absolute motion A: net displacement |p_t - p_{t-n}| over n * decision_interval *
///   max_speed, in [0, 1] (1: straight at full speed; 0: not moving or back where it was);
/// * relative motion R: net displacement over the path driven in those decisions, in [0, 1]
///   (1: a straight path; near 0: circling or oscillating; 0 while the rover has not moved);
/// * motion towards the goal G: the decrease of the distance to the goal over n *
///   decision_interval * max_speed, in [-1, 1].
/// Positions and the goal distance are the odometry's estimates (z), never the true state.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/params.hpp"
#include "lara/core/space.hpp"
#include "lara/sim/rover_world.hpp"

namespace lara {

/// Parameters of the input signals. Fields, units and limits: the table below.
struct NavigationSignalParams {
  int window = 10;
  double density_radius = 2.0;
  /// Throws std::invalid_argument naming the first bad field and value.
  void validate() const;
};

template <>
struct ParamTraits<NavigationSignalParams> {
  static constexpr const char* name = "signals";
  static auto fields() {
    using P = NavigationSignalParams;
    return std::make_tuple(
        field("window", &P::window).min(1).max(100000).doc("decisions over which motion is measured"),
        field("density_radius", &P::density_radius).above(0).unit("m").doc("a ray with less clearance counts as blocked"));
  }
};

/// The signals as one vector.
struct NavigationSignals {
  double obstacle_density = 0.0;
  double absolute_motion = 0.0;
  double relative_motion = 0.0;
  double goal_motion = 0.0;
  /// (D, A, R, G).
  Eigen::Vector4d vector() const { return {obstacle_density, absolute_motion, relative_motion, goal_motion}; }
};

/// Computes the signals from a stream of rover sensations.
class NavigationSignalTracker {
 public:
  /// `decision_interval` in seconds (> 0).
  NavigationSignalTracker(const RoverObservationLayout& layout, double decision_interval,
                          const NavigationSignalParams& params = {});
  /// Starts a trial (forgets the motion history).
  void begin();
  /// Adds sensation z (the layout's size) and returns the signals over the window ending at it.
  const NavigationSignals& update(const ConstVectorRef& z);
  /// The signals of the last update.
  const NavigationSignals& signals() const noexcept { return signals_; }
  const NavigationSignalParams& params() const noexcept { return params_; }

 private:
  RoverObservationLayout layout_;
  double dt_;
  NavigationSignalParams params_;
  // The last window + 1 positions and goal distances, oldest first, and the window's step lengths.
  std::vector<Eigen::Vector2d> positions_;
  std::vector<double> goal_distance_, step_length_;
  NavigationSignals signals_;
};

}  // namespace lara
