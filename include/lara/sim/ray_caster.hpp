// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// An analytic ray caster for worlds of circles and axis-aligned walls (a `WorldLayout`), the
/// fast path of the rover's range sensor (SPEC section 6).
///
/// It evaluates the ray-circle and ray-segment intersections in single precision with the same
/// operations, in the same order, as Box2D 2.4's `b2CircleShape::RayCast` and
/// `b2EdgeShape::RayCast`, and takes the nearest hit. Given the same single-precision origin it
/// therefore returns the same reading, bit for bit, as a `b2World::RayCast` through the Box2D
/// world that `RoverWorld` builds from the same layout (tests/world checks this on thousands of
/// rays), at a few tens of nanoseconds per ray instead of a broad-phase traversal.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "lara/sim/world.hpp"

namespace lara {

/// The nearest obstacle or wall along rays through a layout. Keeps copies of the obstacle
/// discs and walls (no reference to the layout). Immutable; const queries are thread-safe.
class AnalyticRayCaster {
 public:
  /// Builds the caster for the layout's obstacles and its four walls (sites and base are
  /// sensor regions: rays pass through them). The layout is validated.
  explicit AnalyticRayCaster(const WorldLayout& layout);

  /// Distance, metres, from `origin` along the unit vector `direction` to the first obstacle
  /// surface or wall, or `max_range` (> 0) when nothing is hit within it. The origin is
  /// rounded to single precision (Box2D's), the segment end is origin + max_range * direction
  /// in single precision, and the result is the hit fraction times max_range. A ray starting
  /// inside an obstacle does not see that obstacle (as in Box2D).
  double cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
              double max_range) const;

  /// One reading per direction in `directions` (a 2 x n matrix of unit vectors) from the same
  /// origin into `ranges` (n entries). Obstacles out of reach are culled once for the fan.
  void cast_fan(const Eigen::Vector2d& origin, const Eigen::Ref<const Eigen::Matrix2Xd>& directions,
                double max_range, Eigen::Ref<Eigen::VectorXd> ranges) const;

  /// Number of obstacles (circles) in the caster.
  int obstacle_count() const noexcept { return static_cast<int>(cx_.size()); }

 private:
  // Structure-of-arrays in single precision, so the per-ray loop over circles vectorises
  // without changing any rounding (IEEE sqrt and division are exact per lane).
  std::vector<float> cx_, cy_, r_, r2_;
  // The four walls: first vertex, edge vector, unit normal and squared length.
  float wall_v1x_[4], wall_v1y_[4], wall_ex_[4], wall_ey_[4], wall_nx_[4], wall_ny_[4],
      wall_rr_[4];
};

}  // namespace lara
