// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Box2D rover world. Box2D is included here only: RoverWorld's header shows none of it.
#include "lara/sim/rover_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include <box2d/box2d.h>

#include "lara/core/check.hpp"
#include "lara/sim/ray_caster.hpp"
#include "ray_geometry.hpp"

namespace lara {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kMaxCollisions = 1e6;

// Fixture tags (b2FixtureUserData::pointer): kind in the high bits, index in the low ones.
enum class Tag : std::uintptr_t { Rover = 1, Wall = 2, Obstacle = 3, Site = 4, Base = 5 };
constexpr std::uintptr_t kIndexBits = 24;

std::uintptr_t make_tag(Tag kind, std::size_t index = 0) {
  return (static_cast<std::uintptr_t>(kind) << kIndexBits) | static_cast<std::uintptr_t>(index);
}
Tag tag_kind(const b2Fixture* f) {
  return static_cast<Tag>(const_cast<b2Fixture*>(f)->GetUserData().pointer >> kIndexBits);
}
int tag_index(const b2Fixture* f) {
  return static_cast<int>(const_cast<b2Fixture*>(f)->GetUserData().pointer &
                          ((std::uintptr_t{1} << kIndexBits) - 1));
}

b2Vec2 to_b2(const Eigen::Vector2d& p) {
  return b2Vec2(static_cast<float>(p.x()), static_cast<float>(p.y()));
}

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

void check_positive(double v, const char* field) {
  LARA_CHECK(std::isfinite(v) && v > 0, field, " must be positive, got ", v);
}
void check_non_negative(double v, const char* field) {
  LARA_CHECK(std::isfinite(v) && v >= 0, field, " must be non-negative, got ", v);
}
void check_probability(double v, const char* field) {
  LARA_CHECK(std::isfinite(v) && v >= 0 && v <= 1, field, " must be in [0, 1], got ", v);
}

}  // namespace

void RoverWorldParams::validate() const {
  check_positive(rover.radius, "rover.radius");
  check_positive(rover.mass, "rover.mass");
  check_positive(rover.max_speed, "rover.max_speed");
  check_positive(rover.max_acceleration, "rover.max_acceleration");
  check_positive(rover.max_turn_rate, "rover.max_turn_rate");
  check_positive(rover.max_angular_acceleration, "rover.max_angular_acceleration");
  check_non_negative(rover.friction, "rover.friction");
  LARA_CHECK(rover.drive == DriveKind::Holonomic || rover.drive == DriveKind::DifferentialDrive,
             "rover.drive is not a DriveKind: ", static_cast<int>(rover.drive));
  check_positive(physics.decision_interval, "physics.decision_interval");
  LARA_CHECK(physics.substeps >= 1, "physics.substeps must be at least 1, got ", physics.substeps);
  LARA_CHECK(physics.velocity_iterations >= 1,
             "physics.velocity_iterations must be at least 1, got ", physics.velocity_iterations);
  LARA_CHECK(physics.position_iterations >= 1,
             "physics.position_iterations must be at least 1, got ", physics.position_iterations);
  // Box2D moves a body at most 2 m per step (b2_maxTranslation).
  LARA_CHECK(rover.max_speed * physics.decision_interval / physics.substeps < 2.0,
             "rover.max_speed ", rover.max_speed, " moves more than 2 m per physics step of ",
             physics.decision_interval / physics.substeps, " s");
  LARA_CHECK(rays.count >= 1, "rays.count must be at least 1, got ", rays.count);
  LARA_CHECK(std::isfinite(rays.field_of_view) && rays.field_of_view > 0 &&
                 rays.field_of_view <= kTwoPi + 1e-12,
             "rays.field_of_view must be in (0, 2 pi], got ", rays.field_of_view);
  check_positive(rays.max_range, "rays.max_range");
  check_non_negative(rays.noise_stddev, "rays.noise_stddev");
  LARA_CHECK(rays.backend == RayBackend::Box2D || rays.backend == RayBackend::Analytic,
             "rays.backend is not a RayBackend: ", static_cast<int>(rays.backend));
  check_positive(detector.horizon, "detector.horizon");
  check_probability(detector.p0, "detector.p0");
  check_probability(detector.false_positive, "detector.false_positive");
  check_non_negative(odometry.scale_stddev, "odometry.scale_stddev");
  check_non_negative(odometry.heading_drift_stddev, "odometry.heading_drift_stddev");
}

double detection_probability(const TargetDetectorParams& params, double distance) noexcept {
  if (!(distance >= 0) || distance >= params.horizon) return 0.0;
  const double q = distance / params.horizon;
  return params.p0 * (1.0 - q * q);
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

namespace {
const RoverWorldParams& validated(const RoverWorldParams& p) {
  p.validate();
  return p;
}
}  // namespace

// ---------------------------------------------------------------------------------------------

struct RoverWorld::Impl final : public b2ContactListener {
  WorldLayout layout;
  RoverWorldParams params;
  BoxSpace states, actions, observations;
  RoverObservationLayout obs;
  Eigen::Matrix2Xd ray_units;  // (cos, sin) of each ray offset
  AnalyticRayCaster caster;
  double h;                    // physics step, s

  std::unique_ptr<b2World> world;
  b2Body* rover = nullptr;          // owned by `world`
  b2Fixture* rover_fixture = nullptr;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(RoverStateIndex::size);
  long long steps = 0;              // decisions since reset
  int substep = 0;                  // physics step within the current decision
  double collisions_at_reset = 0.0;
  std::vector<CollisionEvent> events;
  std::size_t events_before_step = 0;
  int rock_site = -1;
  RockState rock = RockState::OnSite;

  Rng ray_rng, detector_rng, odometry_rng;
  Eigen::Vector3d odometry = Eigen::Vector3d::Zero();
  Eigen::Vector2d odometry_velocity = Eigen::Vector2d::Zero();
  double heading_error = 0.0;

  Eigen::Matrix2Xd directions;  // scratch: the fan at the current heading
  Eigen::VectorXd ranges;       // scratch

  Impl(WorldLayout l, const RoverWorldParams& p)
      : layout(std::move(l)), params(validated(p)), caster(layout) {
    layout.validate(params.rover.radius);
    h = params.physics.decision_interval / params.physics.substeps;
    const double lo_v = -2.0 * params.rover.max_speed, hi_v = 2.0 * params.rover.max_speed;
    const double n_sites = static_cast<double>(layout.sites.size());
    Eigen::VectorXd lo(RoverStateIndex::size), hi(RoverStateIndex::size);
    lo << layout.lower.x(), layout.lower.y(), -4 * kPi, lo_v, lo_v, -4 * kPi, 0.0, -1.0, 0.0;
    hi << layout.upper.x(), layout.upper.y(), 4 * kPi, hi_v, hi_v, 4 * kPi, kMaxCollisions,
        n_sites - 1.0, 2.0;
    if (hi(RoverStateIndex::rock_site) < -1.0) hi(RoverStateIndex::rock_site) = -1.0;
    states = BoxSpace(lo, hi, {"x", "y", "heading", "vx", "vy", "omega", "collisions",
                               "rock_site", "rock_state"});
    const RoverParams& r = params.rover;
    if (r.drive == DriveKind::Holonomic) {
      actions = BoxSpace(Eigen::Vector2d::Constant(-r.max_speed),
                         Eigen::Vector2d::Constant(r.max_speed), {"vx_cmd", "vy_cmd"});
    } else {
      actions = BoxSpace(Eigen::Vector2d(-r.max_speed, -r.max_turn_rate),
                         Eigen::Vector2d(r.max_speed, r.max_turn_rate), {"v_cmd", "omega_cmd"});
    }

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

    Rng rng(0);
    Eigen::VectorXd x0 = start_state(0.0, -1);
    reset(x0, rng);
  }

  ~Impl() override = default;

  Eigen::VectorXd start_state(double heading, int site) const {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(RoverStateIndex::size);
    s(RoverStateIndex::x) = layout.start.x();
    s(RoverStateIndex::y) = layout.start.y();
    s(RoverStateIndex::heading) = heading;
    s(RoverStateIndex::rock_site) = site;
    s(RoverStateIndex::rock_state) = static_cast<double>(RockState::OnSite);
    return s;
  }

  void build_world(const Eigen::VectorXd& s) {
    rover = nullptr;
    rover_fixture = nullptr;
    world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
    world->SetContactListener(this);

    // One static body at the origin holds the walls, obstacles and sensor regions, so every
    // shape's world coordinates are its local ones (what the analytic caster assumes).
    b2BodyDef terrain_def;
    b2Body* terrain = world->CreateBody(&terrain_def);
    const float friction = static_cast<float>(params.rover.friction);
    const b2Vec2 corners[4] = {
        b2Vec2(static_cast<float>(layout.lower.x()), static_cast<float>(layout.lower.y())),
        b2Vec2(static_cast<float>(layout.upper.x()), static_cast<float>(layout.lower.y())),
        b2Vec2(static_cast<float>(layout.upper.x()), static_cast<float>(layout.upper.y())),
        b2Vec2(static_cast<float>(layout.lower.x()), static_cast<float>(layout.upper.y()))};
    for (int i = 0; i < 4; ++i) {
      b2EdgeShape edge;
      edge.SetTwoSided(corners[i], corners[(i + 1) % 4]);
      b2FixtureDef def;
      def.shape = &edge;
      def.friction = friction;
      def.restitution = 0.0f;
      def.userData.pointer = make_tag(Tag::Wall, static_cast<std::size_t>(i));
      terrain->CreateFixture(&def);
    }
    for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
      b2CircleShape circle;
      circle.m_p = to_b2(layout.obstacles[i].center);
      circle.m_radius = static_cast<float>(layout.obstacles[i].radius);
      b2FixtureDef def;
      def.shape = &circle;
      def.friction = friction;
      def.restitution = 0.0f;
      def.userData.pointer = make_tag(Tag::Obstacle, i);
      terrain->CreateFixture(&def);
    }
    for (std::size_t k = 0; k < layout.sites.size(); ++k) {
      b2CircleShape circle;
      circle.m_p = to_b2(layout.sites[k].center);
      circle.m_radius = static_cast<float>(layout.sites[k].radius);
      b2FixtureDef def;
      def.shape = &circle;
      def.isSensor = true;
      def.userData.pointer = make_tag(Tag::Site, k);
      terrain->CreateFixture(&def);
    }
    {
      b2CircleShape circle;
      circle.m_p = to_b2(layout.base.center);
      circle.m_radius = static_cast<float>(layout.base.radius);
      b2FixtureDef def;
      def.shape = &circle;
      def.isSensor = true;
      def.userData.pointer = make_tag(Tag::Base);
      terrain->CreateFixture(&def);
    }

    const RoverParams& r = params.rover;
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(static_cast<float>(s(RoverStateIndex::x)),
                     static_cast<float>(s(RoverStateIndex::y)));
    def.angle = static_cast<float>(s(RoverStateIndex::heading));
    def.linearVelocity.Set(static_cast<float>(s(RoverStateIndex::vx)),
                           static_cast<float>(s(RoverStateIndex::vy)));
    const bool holonomic = r.drive == DriveKind::Holonomic;
    def.angularVelocity = holonomic ? 0.0f : static_cast<float>(s(RoverStateIndex::omega));
    def.fixedRotation = holonomic;
    def.allowSleep = false;  // a sleeping rover would ignore a later command's first step
    rover = world->CreateBody(&def);
    b2CircleShape disc;
    disc.m_radius = static_cast<float>(r.radius);
    b2FixtureDef fixture;
    fixture.shape = &disc;
    fixture.density = static_cast<float>(r.mass / (kPi * r.radius * r.radius));
    fixture.friction = friction;
    fixture.restitution = 0.0f;
    fixture.userData.pointer = make_tag(Tag::Rover);
    rover_fixture = rover->CreateFixture(&fixture);
  }

  void reset(const ConstVectorRef& s, Rng& rng) {
    check_vector(s, RoverStateIndex::size, "state");
    const double px = s(RoverStateIndex::x), py = s(RoverStateIndex::y);
    const double rr = params.rover.radius;
    LARA_CHECK(px - rr >= layout.lower.x() && px + rr <= layout.upper.x() &&
                   py - rr >= layout.lower.y() && py + rr <= layout.upper.y(),
               "state position (", px, ", ", py, ") must lie inside the bounds by the rover radius ",
               rr);
    const double c = s(RoverStateIndex::collisions);
    LARA_CHECK(c >= 0 && c <= kMaxCollisions && c == std::floor(c),
               "state[collisions] must be a whole number in [0, 1e6], got ", c);
    const double site = s(RoverStateIndex::rock_site);
    LARA_CHECK(site == std::floor(site) && site >= -1 &&
                   site < static_cast<double>(layout.sites.size()),
               "state[rock_site] must be -1 or a site index below ", layout.sites.size(), ", got ",
               site);
    const double rock_state = s(RoverStateIndex::rock_state);
    LARA_CHECK(rock_state == 0 || rock_state == 1 || rock_state == 2,
               "state[rock_state] must be 0 (on site), 1 (carried) or 2 (delivered), got ",
               rock_state);

    build_world(s);
    steps = 0;
    substep = 0;
    collisions_at_reset = c;
    events.clear();
    events_before_step = 0;
    rock_site = static_cast<int>(site);
    rock = static_cast<RockState>(static_cast<int>(rock_state));
    ray_rng = rng.split("rays");
    detector_rng = rng.split("detector");
    odometry_rng = rng.split("odometry");
    heading_error = 0.0;
    update_state();
    odometry << x(RoverStateIndex::x), x(RoverStateIndex::y), x(RoverStateIndex::heading);
    odometry_velocity = x.segment<2>(RoverStateIndex::vx);
  }

  void update_state() {
    const b2Vec2 p = rover->GetPosition();
    const b2Vec2 v = rover->GetLinearVelocity();
    x(RoverStateIndex::x) = p.x;
    x(RoverStateIndex::y) = p.y;
    x(RoverStateIndex::heading) = rover->GetAngle();
    x(RoverStateIndex::vx) = v.x;
    x(RoverStateIndex::vy) = v.y;
    x(RoverStateIndex::omega) = rover->GetAngularVelocity();
    x(RoverStateIndex::collisions) =
        std::min(kMaxCollisions, collisions_at_reset + static_cast<double>(events.size()));
    x(RoverStateIndex::rock_site) = rock_site;
    x(RoverStateIndex::rock_state) = static_cast<double>(rock);
  }

  // Velocity servo with bounded acceleration, applied before each physics step.
  void drive(const Eigen::Vector2d& u) {
    const RoverParams& r = params.rover;
    const b2Vec2 v = rover->GetLinearVelocity();
    Eigen::Vector2d target;
    if (r.drive == DriveKind::Holonomic) {
      target = u;
      const double speed = target.norm();
      if (speed > r.max_speed) target *= r.max_speed / speed;
    } else {
      const double theta = rover->GetAngle();
      target = u(0) * Eigen::Vector2d(std::cos(theta), std::sin(theta));
      const double alpha = std::clamp((u(1) - rover->GetAngularVelocity()) / h,
                                      -r.max_angular_acceleration, r.max_angular_acceleration);
      rover->ApplyTorque(static_cast<float>(rover->GetInertia() * alpha), true);
    }
    Eigen::Vector2d a = (target - Eigen::Vector2d(v.x, v.y)) / h;
    const double an = a.norm();
    if (an > r.max_acceleration) a *= r.max_acceleration / an;
    const double m = rover->GetMass();
    rover->ApplyForceToCenter(b2Vec2(static_cast<float>(m * a.x()), static_cast<float>(m * a.y())),
                              true);
  }

  // Picks up and unloads the rock through the sensor contacts of the rover.
  void check_sensors() {
    for (b2ContactEdge* edge = rover->GetContactList(); edge; edge = edge->next) {
      b2Contact* contact = edge->contact;
      if (!contact->IsTouching()) continue;
      const b2Fixture* other = contact->GetFixtureA() == rover_fixture ? contact->GetFixtureB()
                                                                       : contact->GetFixtureA();
      const Tag kind = tag_kind(other);
      if (kind == Tag::Site && rock == RockState::OnSite && tag_index(other) == rock_site)
        rock = RockState::Carried;
      else if (kind == Tag::Base && rock == RockState::Carried)
        rock = RockState::Delivered;
    }
  }

  void step(const ConstVectorRef& u_in) {
    actions.validate(u_in, "action");
    const Eigen::Vector2d u = actions.clamped(u_in);
    const double px = x(RoverStateIndex::x), py = x(RoverStateIndex::y);
    events_before_step = events.size();
    for (substep = 0; substep < params.physics.substeps; ++substep) {
      drive(u);
      world->Step(static_cast<float>(h), params.physics.velocity_iterations,
                  params.physics.position_iterations);
      check_sensors();
    }
    substep = 0;
    ++steps;
    update_state();
    update_odometry(x(RoverStateIndex::x) - px, x(RoverStateIndex::y) - py);
  }

  void update_odometry(double dx, double dy) {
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

  void fan_directions(double heading) {
    const double c = std::cos(heading), s = std::sin(heading);
    for (Eigen::Index i = 0; i < directions.cols(); ++i) {
      directions(0, i) = c * ray_units(0, i) - s * ray_units(1, i);
      directions(1, i) = s * ray_units(0, i) + c * ray_units(1, i);
    }
  }

  double box2d_ray(const Eigen::Vector2d& origin, double dx, double dy, double max_range) const {
    const detail::RaySegment2f seg = detail::ray_segment(origin.x(), origin.y(), dx, dy, max_range);
    ClosestHit hit(rover_fixture);
    world->RayCast(&hit, b2Vec2(seg.x1, seg.y1), b2Vec2(seg.x2, seg.y2));
    return static_cast<double>(hit.fraction()) * max_range;
  }

  void true_ranges(const Eigen::Matrix2Xd& dirs, Eigen::Ref<Eigen::VectorXd> out) const {
    const Eigen::Vector2d origin(x(RoverStateIndex::x), x(RoverStateIndex::y));
    const double range = params.rays.max_range;
    if (params.rays.backend == RayBackend::Analytic) {
      caster.cast_fan(origin, dirs, range, out);
    } else {
      for (Eigen::Index i = 0; i < dirs.cols(); ++i)
        out(i) = box2d_ray(origin, dirs(0, i), dirs(1, i), range);
    }
  }

  void observe(VectorRef z) {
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
      double prob = 0.0;
      if (d < params.detector.horizon) {
        prob = rock == RockState::OnSite && k == rock_site
                   ? lara::detection_probability(params.detector, d)
                   : params.detector.false_positive;
      }
      // One draw per site and observation, so the stream never depends on the geometry.
      z(obs.detections + k) = detector_rng.uniform() < prob ? 1.0 : 0.0;
    }
  }

  // b2ContactListener: one collision per begin of a non-sensor contact of the rover.
  void BeginContact(b2Contact* contact) override {
    const b2Fixture* a = contact->GetFixtureA();
    const b2Fixture* b = contact->GetFixtureB();
    if (a->IsSensor() || b->IsSensor()) return;
    const b2Fixture* other = nullptr;
    if (a == rover_fixture)
      other = b;
    else if (b == rover_fixture)
      other = a;
    else
      return;
    b2WorldManifold manifold;
    contact->GetWorldManifold(&manifold);
    const b2Vec2 v = rover->GetLinearVelocity();
    CollisionEvent e;
    e.time = (static_cast<double>(steps) * params.physics.substeps + substep) * h;
    e.point = Eigen::Vector2d(manifold.points[0].x, manifold.points[0].y);
    e.impact_speed = std::abs(static_cast<double>(v.x) * manifold.normal.x +
                              static_cast<double>(v.y) * manifold.normal.y);
    e.obstacle = tag_kind(other) == Tag::Obstacle ? tag_index(other) : -1;
    events.push_back(e);
  }
};

// ---------------------------------------------------------------------------------------------

RoverWorld::RoverWorld(WorldLayout layout, const RoverWorldParams& params)
    : impl_(std::make_unique<Impl>(std::move(layout), params)) {}
RoverWorld::~RoverWorld() = default;
RoverWorld::RoverWorld(RoverWorld&&) noexcept = default;
RoverWorld& RoverWorld::operator=(RoverWorld&&) noexcept = default;

const BoxSpace& RoverWorld::state_space() const { return impl_->states; }
const BoxSpace& RoverWorld::action_space() const { return impl_->actions; }
const BoxSpace& RoverWorld::observation_space() const { return impl_->observations; }
void RoverWorld::reset(const ConstVectorRef& x, Rng& rng) { impl_->reset(x, rng); }
const Eigen::VectorXd& RoverWorld::state() const { return impl_->x; }
void RoverWorld::step(const ConstVectorRef& u) { impl_->step(u); }
void RoverWorld::observe(VectorRef z) { impl_->observe(z); }
double RoverWorld::decision_interval() const { return impl_->params.physics.decision_interval; }

const WorldLayout& RoverWorld::layout() const noexcept { return impl_->layout; }
const RoverWorldParams& RoverWorld::params() const noexcept { return impl_->params; }
const RoverObservationLayout& RoverWorld::observation_layout() const noexcept {
  return impl_->obs;
}
Eigen::VectorXd RoverWorld::start_state(double heading, int rock_site) const {
  LARA_CHECK(std::isfinite(heading), "heading must be finite, got ", heading);
  LARA_CHECK(rock_site >= -1 && rock_site < static_cast<int>(impl_->layout.sites.size()),
             "rock_site must be -1 or a site index below ", impl_->layout.sites.size(), ", got ",
             rock_site);
  return impl_->start_state(heading, rock_site);
}

double RoverWorld::time() const noexcept {
  return static_cast<double>(impl_->steps) * impl_->params.physics.decision_interval;
}
const std::vector<CollisionEvent>& RoverWorld::collisions() const noexcept {
  return impl_->events;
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
