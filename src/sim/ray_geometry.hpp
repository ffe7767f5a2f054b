// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The single-precision ray segment shared by the Box2D range sensor and the analytic caster,
// so that both cast exactly the same segment (private to src/).
#pragma once

namespace lara::detail {

/// A ray as a single-precision segment p1 -> p2, the form b2World::RayCast takes.
struct RaySegment2f {
  float x1, y1, x2, y2;
};

/// The segment from `origin` (rounded to float) over max_range along the unit direction
/// (dx, dy); the end point is computed in float as Box2D's b2Vec2 arithmetic would.
inline RaySegment2f ray_segment(double ox, double oy, double dx, double dy, double max_range) {
  RaySegment2f s;
  s.x1 = static_cast<float>(ox);
  s.y1 = static_cast<float>(oy);
  const float range = static_cast<float>(max_range);
  const float ux = static_cast<float>(dx), uy = static_cast<float>(dy);
  s.x2 = s.x1 + range * ux;
  s.y2 = s.y1 + range * uy;
  return s;
}

}  // namespace lara::detail
