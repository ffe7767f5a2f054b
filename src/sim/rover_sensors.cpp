// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world's sensor models: the range rays (Box2D or analytic), the target detector,
// odometry, and the observation layout and space they fill.
#include <algorithm>
#include <cmath>
#include <string>

#include "lara/core/check.hpp"
#include "ray_geometry.hpp"
#include "rover_world_impl.hpp"

namespace lara {
namespace {

using detail::kPi;
using detail::kTwoPi;

// The closest non-sensor fixture other than the rover along a ray.
class ClosestHit final : public b2RayCastCallback {
 public:
  explicit ClosestHit(const b2Fixture* ignore) : ignore_(ignore) {}
  float ReportFixture(b2Fixture* fixture, const b2Vec2& /*point*/, const b2Vec2& /*normal*/,
                      float fraction) override {
    if (fixture == ignore_ || fixture->IsSensor()) return -1.0f;  // pass through
    if (fraction < fraction_) fraction_ = fraction;
    return fraction_;  // clip the ray: only nearer hits are reported from now on
  }
  float fraction() const noexcept { return fraction_; }

 private:
  const b2Fixture* ignore_;
  float fraction_ = 1.0f;
};

}  // namespace

double detection_probability(const TargetDetectorParams& params, double distance) noexcept {
  if (!(distance >= 0) || distance >= params.horizon) return 0.0;
  if (params.curve == DetectionCurve::RockSample) return 0.5 * (1.0 + std::exp2(-distance / params.d_half));
  const double q = distance / params.horizon;
  return params.p0 * (1.0 - q * q);
}

double false_report_probability(const TargetDetectorParams& params, double distance) noexcept {
  if (!(distance >= 0) || distance >= params.horizon) return 0.0;
  if (params.curve == DetectionCurve::RockSample) return 0.5 * (1.0 - std::exp2(-distance / params.d_half));
  return params.false_positive;
}

std::vector<double> ray_offsets(const RaySensorParams& params) {
  std::vector<double> offsets(static_cast<std::size_t>(std::max(params.count, 0)));
  const int n = params.count;
  const bool full_circle = params.field_of_view >= kTwoPi - 1e-12;
  for (int i = 0; i < n; ++i) {
    if (full_circle)
      offsets[i] = kTwoPi * i / n;
    else if (n == 1)
      offsets[i] = 0.0;
    else
      offsets[i] = -0.5 * params.field_of_view + params.field_of_view * i / (n - 1);
  }
  return offsets;
}

void RoverWorld::Impl::init_sensors() {
  const RoverParams& r = params.rover;
  const double lo_v = -2.0 * r.max_speed, hi_v = 2.0 * r.max_speed;
  obs.ray_count = params.rays.count;
  obs.site_count = static_cast<Eigen::Index>(layout.sites.size());
  obs.detections = obs.rays + obs.ray_count;
  obs.size = obs.detections + obs.site_count;
  obs.ray_offsets = ray_offsets(params.rays);
  obs.max_range = params.rays.max_range;
  obs.rover_radius = r.radius;
  obs.max_speed = r.max_speed;
  obs.max_turn_rate = r.max_turn_rate;
  obs.drive = r.drive;
  ray_units.resize(2, obs.ray_count);
  for (Eigen::Index i = 0; i < obs.ray_count; ++i) {
    ray_units(0, i) = std::cos(obs.ray_offsets[i]);
    ray_units(1, i) = std::sin(obs.ray_offsets[i]);
  }
  directions.resize(2, obs.ray_count);
  ranges.resize(obs.ray_count);

  const Eigen::Vector2d extent = layout.upper - layout.lower;
  const double reach = extent.norm();
  Eigen::VectorXd zlo(obs.size), zhi(obs.size);
  std::vector<std::string> names = {"x_est", "y_est", "heading_est", "vx_est", "vy_est",
                                    "goal_dx", "goal_dy", "bump", "carrying"};
  zlo.head(9) << layout.lower.x(), layout.lower.y(), -4 * kPi, lo_v, lo_v, -reach, -reach, 0.0,
      0.0;
  zhi.head(9) << layout.upper.x(), layout.upper.y(), 4 * kPi, hi_v, hi_v, reach, reach,
      static_cast<double>(params.physics.substeps) * 4.0, 1.0;
  for (Eigen::Index i = 0; i < obs.ray_count; ++i) {
    zlo(obs.rays + i) = 0.0;
    zhi(obs.rays + i) = params.rays.max_range;
    names.push_back("range_" + std::to_string(i));
  }
  for (Eigen::Index k = 0; k < obs.site_count; ++k) {
    zlo(obs.detections + k) = 0.0;
    zhi(obs.detections + k) = 1.0;
    names.push_back("seen_" + std::to_string(k));
  }
  observations = BoxSpace(zlo, zhi, names);
}

void RoverWorld::Impl::update_odometry(double dx, double dy) {
  const OdometryParams& o = params.odometry;
  const double scale = 1.0 + (o.scale_stddev > 0 ? o.scale_stddev * odometry_rng.normal() : 0.0);
  if (o.heading_drift_stddev > 0) heading_error += o.heading_drift_stddev * odometry_rng.normal();
  const double c = std::cos(heading_error), s = std::sin(heading_error);
  const double mx = scale * (c * dx - s * dy), my = scale * (s * dx + c * dy);
  odometry.x() += mx;
  odometry.y() += my;
  odometry.z() = x(RoverStateIndex::heading) + heading_error;
  odometry_velocity << mx / params.physics.decision_interval, my / params.physics.decision_interval;
}

void RoverWorld::Impl::fan_directions(double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  for (Eigen::Index i = 0; i < directions.cols(); ++i) {
    directions(0, i) = c * ray_units(0, i) - s * ray_units(1, i);
    directions(1, i) = s * ray_units(0, i) + c * ray_units(1, i);
  }
}

double RoverWorld::Impl::box2d_ray(const Eigen::Vector2d& origin, double dx, double dy,
                                   double max_range) const {
  const detail::RaySegment2f seg = detail::ray_segment(origin.x(), origin.y(), dx, dy, max_range);
  ClosestHit hit(rover_fixture);
  world->RayCast(&hit, b2Vec2(seg.x1, seg.y1), b2Vec2(seg.x2, seg.y2));
  return static_cast<double>(hit.fraction()) * max_range;
}

void RoverWorld::Impl::true_ranges(const Eigen::Matrix2Xd& dirs,
                                   Eigen::Ref<Eigen::VectorXd> out) const {
  const Eigen::Vector2d origin(x(RoverStateIndex::x), x(RoverStateIndex::y));
  const double range = params.rays.max_range;
  if (params.rays.backend == RayBackend::Analytic) {
    caster.cast_fan(origin, dirs, range, out);
  } else {
    for (Eigen::Index i = 0; i < dirs.cols(); ++i)
      out(i) = box2d_ray(origin, dirs(0, i), dirs(1, i), range);
  }
}

void RoverWorld::Impl::observe(VectorRef z) {
  LARA_CHECK(z.size() == obs.size, "observation must have ", obs.size, " entries, got ",
             z.size());
  z(obs.position) = odometry.x();
  z(obs.position + 1) = odometry.y();
  z(obs.heading) = odometry.z();
  z.segment<2>(obs.velocity) = odometry_velocity;
  z(obs.goal) = layout.goal.x() - odometry.x();
  z(obs.goal + 1) = layout.goal.y() - odometry.y();
  z(obs.bump) = static_cast<double>(events.size() - events_before_step);
  z(obs.carrying) = rock == RockState::Carried ? 1.0 : 0.0;

  fan_directions(x(RoverStateIndex::heading));
  true_ranges(directions, ranges);
  const double sd = params.rays.noise_stddev, range = params.rays.max_range;
  for (Eigen::Index i = 0; i < obs.ray_count; ++i) {
    double r = ranges(i);
    if (sd > 0) r = std::clamp(r + sd * ray_rng.normal(), 0.0, range);
    z(obs.rays + i) = r;
  }

  const Eigen::Vector2d p(x(RoverStateIndex::x), x(RoverStateIndex::y));
  for (Eigen::Index k = 0; k < obs.site_count; ++k) {
    const double d = (p - layout.sites[static_cast<std::size_t>(k)].center).norm();
    const double prob = rock == RockState::OnSite && k == rock_site
                            ? lara::detection_probability(params.detector, d)
                            : lara::false_report_probability(params.detector, d);
    // One draw per site and observation, so the stream never depends on the geometry.
    z(obs.detections + k) = detector_rng.uniform() < prob ? 1.0 : 0.0;
  }
}

Eigen::Vector3d RoverWorld::odometry() const noexcept { return impl_->odometry; }
double RoverWorld::detection_probability(double distance) const noexcept {
  return lara::detection_probability(impl_->params.detector, distance);
}

void RoverWorld::true_ranges(Eigen::Ref<Eigen::VectorXd> ranges) const {
  LARA_CHECK(ranges.size() == impl_->obs.ray_count, "ranges must have ", impl_->obs.ray_count,
             " entries, got ", ranges.size());
  const Eigen::Matrix2Xd dirs = ray_directions();
  impl_->true_ranges(dirs, ranges);
}

double RoverWorld::cast_ray(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                            double max_range) const {
  LARA_CHECK(origin.allFinite(), "origin must be finite, got ", format_vector(origin));
  LARA_CHECK(direction.allFinite() && std::abs(direction.norm() - 1.0) < 1e-6,
             "direction must be a unit vector, got ", format_vector(direction));
  LARA_CHECK(std::isfinite(max_range) && max_range >= 0, "max_range must be non-negative, got ",
             max_range);
  const double range = max_range > 0 ? max_range : impl_->params.rays.max_range;
  return impl_->box2d_ray(origin, direction.x(), direction.y(), range);
}

Eigen::Matrix2Xd RoverWorld::ray_directions() const {
  const double heading = impl_->x(RoverStateIndex::heading);
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::Matrix2Xd& u = impl_->ray_units;
  Eigen::Matrix2Xd d(2, u.cols());
  for (Eigen::Index i = 0; i < u.cols(); ++i) {
    d(0, i) = c * u(0, i) - s * u(1, i);
    d(1, i) = s * u(0, i) + c * u(1, i);
  }
  return d;
}

std::vector<RaySegment> RoverWorld::ray_segments() const {
  const Eigen::Matrix2Xd dirs = ray_directions();
  Eigen::VectorXd r(dirs.cols());
  impl_->true_ranges(dirs, r);
  const Eigen::Vector2d origin(impl_->x(RoverStateIndex::x), impl_->x(RoverStateIndex::y));
  std::vector<RaySegment> out;
  out.reserve(static_cast<std::size_t>(dirs.cols()));
  for (Eigen::Index i = 0; i < dirs.cols(); ++i) {
    RaySegment seg;
    seg.from = origin;
    seg.to = origin + r(i) * dirs.col(i);
    seg.hit = r(i) < impl_->params.rays.max_range;
    out.push_back(seg);
  }
  return out;
}

}  // namespace lara
