// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/ray_caster.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "lara/core/check.hpp"
#include "ray_geometry.hpp"

namespace lara {
namespace {

// Candidates of one fan: the circles that can be reached from the origin.
constexpr int kInlineCandidates = 64;

// The nearest hit fraction of one segment (1 when nothing is hit), over the m circles
// (cx, cy, r2) and the four walls. Each test repeats, in float and in the
// same order, the operations of Box2D 2.4's b2CircleShape::RayCast (s = p1 - c,
// b = s.s - r^2, c = s.r, sigma = c^2 - rr b, a = -(c + sqrt sigma), hit when sigma >= 0 and
// 0 <= a <= rr, fraction a / rr) and b2EdgeShape::RayCast for a two-sided edge on a body at
// the origin (numerator n.(v1 - p1), denominator n.d, t = numerator / denominator in [0, 1],
// then the hit point's parameter along the edge in [0, 1]). Correctly rounded division is
// monotone, so min(a_i) / rr == min(a_i / rr): one division serves all circles; the minimum of
// the same fractions does not depend on the order Box2D's broad phase reports them in. On SSE2
// (every x86-64) the circles go four at a time and the walls in one vector; elsewhere a scalar
// loop with early exits does the same arithmetic.
// Box2D's circle test on circles [begin, m): the smallest accepted a (rr when none is).
float circles_min_a(const detail::RaySegment2f& s, float rx, float ry, float rr, const float* cx,
                    const float* cy, const float* r2, int begin, int m, bool& any) {
  float best_a = rr;  // Box2D accepts a <= maxFraction * rr with maxFraction 1
  for (int i = begin; i < m; ++i) {
    const float sx = s.x1 - cx[i], sy = s.y1 - cy[i];
    const float c = sx * rx + sy * ry;
    if (c > 0.0f) continue;  // then a = -(c + sqrt(sigma)) < 0: no hit
    const float b = (sx * sx + sy * sy) - r2[i];
    const float sigma = c * c - rr * b;
    if (sigma < 0.0f) continue;
    const float a = -(c + std::sqrt(sigma));
    if (0.0f <= a && a <= best_a) {
      best_a = a;
      any = true;
    }
  }
  return best_a;
}

float nearest_fraction(const detail::RaySegment2f& s, const float* cx, const float* cy,
                       const float* r2, int m, const float* wall_v1x, const float* wall_v1y,
                       const float* wall_ex, const float* wall_ey, const float* wall_nx,
                       const float* wall_ny, const float* wall_rr) {
  const float rx = s.x2 - s.x1, ry = s.y2 - s.y1;
  const float rr = rx * rx + ry * ry;
  float best = 1.0f;
#if defined(__SSE2__)
  // Four circles, then the four walls, per SSE operation: the same IEEE operations per lane,
  // masks instead of branches, and the minimum over lanes (order-free).
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), inf = _mm_set1_ps(INFINITY);
  const __m128 sign = _mm_set1_ps(-0.0f);
  const __m128 x1 = _mm_set1_ps(s.x1), y1 = _mm_set1_ps(s.y1);
  const __m128 vrx = _mm_set1_ps(rx), vry = _mm_set1_ps(ry), vrr = _mm_set1_ps(rr);
  auto hmin = [](__m128 v) {
    v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
    v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm_cvtss_f32(v);
  };
  auto blend = [](__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  };
  if (!(rr < FLT_EPSILON)) {
    __m128 best_a4 = inf;
    int i = 0;
    for (; i + 4 <= m; i += 4) {
      const __m128 sx = _mm_sub_ps(x1, _mm_loadu_ps(cx + i));
      const __m128 sy = _mm_sub_ps(y1, _mm_loadu_ps(cy + i));
      const __m128 b = _mm_sub_ps(_mm_add_ps(_mm_mul_ps(sx, sx), _mm_mul_ps(sy, sy)),
                                  _mm_loadu_ps(r2 + i));
      const __m128 c = _mm_add_ps(_mm_mul_ps(sx, vrx), _mm_mul_ps(sy, vry));
      const __m128 sigma = _mm_sub_ps(_mm_mul_ps(c, c), _mm_mul_ps(vrr, b));
      const __m128 real = _mm_cmpge_ps(sigma, zero);
      const __m128 a = _mm_xor_ps(_mm_add_ps(c, _mm_sqrt_ps(_mm_max_ps(sigma, zero))), sign);
      const __m128 hit = _mm_and_ps(real, _mm_and_ps(_mm_cmple_ps(zero, a), _mm_cmple_ps(a, vrr)));
      best_a4 = _mm_min_ps(best_a4, blend(hit, a, inf));
    }
    bool any = false;
    float best_a = circles_min_a(s, rx, ry, rr, cx, cy, r2, i, m, any);
    const float vector_a = hmin(best_a4);
    if (vector_a <= rr) {
      best_a = std::min(best_a, vector_a);
      any = true;
    }
    if (any) best = best_a / rr;
  }
  const __m128 v1x = _mm_loadu_ps(wall_v1x), v1y = _mm_loadu_ps(wall_v1y);
  const __m128 nx = _mm_loadu_ps(wall_nx), ny = _mm_loadu_ps(wall_ny);
  const __m128 ex = _mm_loadu_ps(wall_ex), ey = _mm_loadu_ps(wall_ey);
  const __m128 wrr = _mm_loadu_ps(wall_rr);
  const __m128 numerator = _mm_add_ps(_mm_mul_ps(nx, _mm_sub_ps(v1x, x1)),
                                      _mm_mul_ps(ny, _mm_sub_ps(v1y, y1)));
  const __m128 denominator = _mm_add_ps(_mm_mul_ps(nx, vrx), _mm_mul_ps(ny, vry));
  const __m128 den_ok = _mm_cmpneq_ps(denominator, zero);
  const __m128 rr_ok = _mm_cmpneq_ps(wrr, zero);
  const __m128 t = _mm_div_ps(numerator, blend(den_ok, denominator, one));
  const __m128 qx = _mm_add_ps(x1, _mm_mul_ps(t, vrx));
  const __m128 qy = _mm_add_ps(y1, _mm_mul_ps(t, vry));
  const __m128 u = _mm_div_ps(_mm_add_ps(_mm_mul_ps(_mm_sub_ps(qx, v1x), ex),
                                         _mm_mul_ps(_mm_sub_ps(qy, v1y), ey)),
                              blend(rr_ok, wrr, one));
  // Box2D rejects t < 0 or 1 < t, and u < 0 or 1 < u: "not less than" keeps its NaN behaviour.
  const __m128 hit = _mm_and_ps(
      _mm_and_ps(den_ok, rr_ok),
      _mm_and_ps(_mm_and_ps(_mm_cmpnlt_ps(t, zero), _mm_cmpnlt_ps(one, t)),
                 _mm_and_ps(_mm_cmpnlt_ps(u, zero), _mm_cmpnlt_ps(one, u))));
  best = std::min(best, hmin(blend(hit, t, inf)));
#else
  if (!(rr < FLT_EPSILON)) {
    bool any = false;
    const float best_a = circles_min_a(s, rx, ry, rr, cx, cy, r2, 0, m, any);
    if (any) best = best_a / rr;
  }
  for (int w = 0; w < 4; ++w) {
    const float numerator = wall_nx[w] * (wall_v1x[w] - s.x1) + wall_ny[w] * (wall_v1y[w] - s.y1);
    const float denominator = wall_nx[w] * rx + wall_ny[w] * ry;
    if (denominator == 0.0f) continue;
    // |numerator| > 2 |denominator| means |t| >= 2 after rounding: rejected without dividing.
    if (std::abs(numerator) > 2.0f * std::abs(denominator)) continue;
    const float t = numerator / denominator;
    if (t < 0.0f || 1.0f < t || !(t < best)) continue;
    const float qx = s.x1 + t * rx, qy = s.y1 + t * ry;
    if (wall_rr[w] == 0.0f) continue;
    const float u = ((qx - wall_v1x[w]) * wall_ex[w] + (qy - wall_v1y[w]) * wall_ey[w]) / wall_rr[w];
    if (u < 0.0f || 1.0f < u) continue;
    best = t;
  }
#endif
  return best;
}

}  // namespace

AnalyticRayCaster::AnalyticRayCaster(const WorldLayout& layout) {
  layout.validate(0.0);
  const std::size_t n = layout.obstacles.size();
  cx_.reserve(n);
  cy_.reserve(n);
  r_.reserve(n);
  r2_.reserve(n);
  for (const Disc& o : layout.obstacles) {
    const float r = static_cast<float>(o.radius);
    cx_.push_back(static_cast<float>(o.center.x()));
    cy_.push_back(static_cast<float>(o.center.y()));
    r_.push_back(r);
    r2_.push_back(r * r);
  }
  // Walls bottom, right, top, left, as RoverWorld builds them; the normal is normalised as
  // b2EdgeShape::RayCast does it (it depends on the edge only, so it is computed once).
  const float x0 = static_cast<float>(layout.lower.x()), y0 = static_cast<float>(layout.lower.y());
  const float x1 = static_cast<float>(layout.upper.x()), y1 = static_cast<float>(layout.upper.y());
  const float vx[5] = {x0, x1, x1, x0, x0}, vy[5] = {y0, y0, y1, y1, y0};
  for (int w = 0; w < 4; ++w) {
    wall_v1x_[w] = vx[w];
    wall_v1y_[w] = vy[w];
    wall_ex_[w] = vx[w + 1] - vx[w];
    wall_ey_[w] = vy[w + 1] - vy[w];
    float nx = wall_ey_[w], ny = -wall_ex_[w];
    const float length = std::sqrt(nx * nx + ny * ny);
    if (length >= FLT_EPSILON) {
      const float inv = 1.0f / length;
      nx *= inv;
      ny *= inv;
    }
    wall_nx_[w] = nx;
    wall_ny_[w] = ny;
    wall_rr_[w] = wall_ex_[w] * wall_ex_[w] + wall_ey_[w] * wall_ey_[w];
  }
}

double AnalyticRayCaster::cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                               double max_range) const {
  LARA_CHECK(std::isfinite(max_range) && max_range > 0, "max_range must be positive, got ",
             max_range);
  LARA_CHECK(origin.allFinite() && direction.allFinite(),
             "ray origin and direction must be finite, got origin ", format_vector(origin),
             ", direction ", format_vector(direction));
  const detail::RaySegment2f s =
      detail::ray_segment(origin.x(), origin.y(), direction.x(), direction.y(), max_range);
  const float f = nearest_fraction(s, cx_.data(), cy_.data(), r2_.data(),
                                   static_cast<int>(cx_.size()), wall_v1x_, wall_v1y_, wall_ex_,
                                   wall_ey_, wall_nx_, wall_ny_, wall_rr_);
  return static_cast<double>(f) * max_range;
}

void AnalyticRayCaster::cast_fan(const Eigen::Vector2d& origin,
                                 const Eigen::Ref<const Eigen::Matrix2Xd>& directions,
                                 double max_range, Eigen::Ref<Eigen::VectorXd> ranges) const {
  LARA_CHECK(std::isfinite(max_range) && max_range > 0, "max_range must be positive, got ",
             max_range);
  LARA_CHECK(ranges.size() == directions.cols(), "ranges must have ", directions.cols(),
             " entries, got ", ranges.size());
  LARA_CHECK(origin.allFinite() && directions.allFinite(),
             "ray origin and directions must be finite, got origin ", format_vector(origin));

  // Cull once per fan: a circle further than max_range + radius (plus a safety margin far
  // above float rounding) cannot be hit by any ray of the fan. The candidates are copied into
  // contiguous arrays so the per-ray loop streams through them.
  float inline_buffer[3 * kInlineCandidates];
  std::vector<float> heap_buffer;
  float* buffer = inline_buffer;
  if (cx_.size() > static_cast<std::size_t>(kInlineCandidates)) {
    heap_buffer.resize(3 * cx_.size());
    buffer = heap_buffer.data();
  }
  const std::size_t stride = std::max<std::size_t>(cx_.size(), kInlineCandidates);
  float* cx = buffer;
  float* cy = buffer + stride;
  float* r2 = buffer + 2 * stride;
  int m = 0;
  for (std::size_t i = 0; i < cx_.size(); ++i) {
    const double dx = origin.x() - cx_[i], dy = origin.y() - cy_[i];
    const double reach = max_range + r_[i] + 1e-3 * (1.0 + max_range);
    if (dx * dx + dy * dy <= reach * reach) {
      cx[m] = cx_[i];
      cy[m] = cy_[i];
      r2[m] = r2_[i];
      ++m;
    }
  }

  for (Eigen::Index k = 0; k < directions.cols(); ++k) {
    const detail::RaySegment2f s = detail::ray_segment(origin.x(), origin.y(), directions(0, k),
                                                       directions(1, k), max_range);
    const float f = nearest_fraction(s, cx, cy, r2, m, wall_v1x_, wall_v1y_, wall_ex_, wall_ey_,
                                     wall_nx_, wall_ny_, wall_rr_);
    ranges(k) = static_cast<double>(f) * max_range;
  }
}

}  // namespace lara
