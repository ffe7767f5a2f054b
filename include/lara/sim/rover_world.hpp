// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The rover world (SPEC section 6, "Box2D world"; thesis ch. 5 and 7): a circular rover on a
/// flat terrain among static circular obstacles, target sites and a base station, simulated by
/// Box2D 2.4 behind lara's own interface (Box2D is a private dependency: no Box2D type appears
/// here).
///
/// **Physics.** Top-down, no gravity. One decision (default 0.1 s) is `substeps` (default 4)
/// fixed Box2D steps of decision_interval / substeps (default 1/40 s), each with 8 velocity and
/// 3 position iterations. The walls are four two-sided edges on the bounds; obstacles are
/// static circles; sites and the base are sensor circles (no collision response). The rover is
/// a dynamic disc (default radius 0.25 m, mass 20 kg, friction 0.2, restitution 0, never
/// sleeps). Before each physics step a velocity servo applies the force
/// m * clamp((v_cmd - v) / h, max_acceleration), so the rover tracks the commanded velocity
/// with bounded acceleration while the contact solver keeps it out of obstacles.
/// * Holonomic (default): u = (v_x, v_y), the commanded velocity in the world frame, m/s;
///   each entry is clamped to [-max_speed, max_speed] and then the vector's norm to
///   max_speed. The rover does not rotate (its heading stays at the reset value).
/// * Differential drive: u = (v, omega): forward speed in [-max_speed, max_speed] along the
///   heading and turn rate in [-max_turn_rate, max_turn_rate]; the servo drives the velocity
///   to v * (cos theta, sin theta) (no side slip but through contacts) and the angular velocity
///   to omega with bounded angular acceleration.
///
/// **State** x (9 entries, `RoverStateIndex`): pose and velocity (x, y, theta, v_x, v_y,
/// omega) plus the bookkeeping a task needs to stay a function of (x, u, x'): the number of
/// collisions since the trial began, the index of the site that holds the rock (-1: no rock)
/// and the rock's `RockState`. The rock is picked up when the rover touches the sensor of the
/// site that holds it and unloaded when the rover carrying it touches the base's sensor.
///
/// **Observation** z (`RoverObservationLayout`): the odometry estimate of the pose, the
/// odometric velocity, the goal vector from the estimated position, the bump count of the last
/// decision, whether the rover carries the rock, the range rays and one detection flag per
/// site. Sensor models:
/// * Range rays: `count` rays (default 16) over `field_of_view` (default 2 pi: evenly spaced
///   at heading + 2 pi i / n; narrower fields span [-fov/2, fov/2] end to end), measured from
///   the rover centre to the first obstacle surface or wall, capped at `max_range` (default
///   5 m), plus Gaussian noise (default sd 0.02 m), then clipped to [0, max_range].
/// * Target detector: the rock, while on its site, is reported at that site with probability
///   p(d) = p0 * (1 - (d / horizon)^2) for d < horizon and 0 beyond, d being the distance from
///   the rover centre to the site centre (defaults p0 = 0.9, horizon = 3 m); every other site
///   within the horizon gives a false report with probability `false_positive` (default 0).
///   The `rocksample` curve instead reports correctly with RockSample's accuracy
///   a(d) = (1 + 2^(-d / d_half)) / 2 within the horizon: p(d) = a(d) at the rock's site and a
///   false report 1 - a(d) at every other site.
/// * Odometry: the estimate starts at the true pose; each decision the true displacement dp is
///   measured as (1 + e_s) R(e_theta) dp with e_s ~ N(0, scale_stddev^2) (default 0.02) and a
///   heading error e_theta that performs a random walk with steps N(0, heading_drift_stddev^2)
///   (default 0.001 rad per decision); the estimated heading is theta + e_theta. The position
///   error therefore drifts without bound.
///
/// Noise is drawn from the `Rng` passed to `reset` through independent named streams
/// ("rays", "detector", "odometry"), so the same seed gives the same trial bit for bit.
/// Collisions are counted by a Box2D contact listener: one per begin of contact between the
/// rover and an obstacle or wall (however long the contact lasts), with the impact speed (the
/// normal component of the rover's velocity as the contact begins).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/params.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"
#include "lara/sim/world.hpp"

namespace lara {

/// How the rover is driven.
enum class DriveKind {
  Holonomic,          ///< u = commanded velocity (v_x, v_y), world frame (default)
  DifferentialDrive,  ///< u = (forward speed, turn rate)
};

/// Which implementation computes the range rays; both give the same readings bit for bit.
enum class RayBackend {
  Box2D,     ///< b2World::RayCast through the broad phase (default)
  Analytic,  ///< AnalyticRayCaster (ray_caster.hpp): circles and walls only, faster
};

/// Where the rock of the mission is (state entry `RoverStateIndex::rock_state`).
enum class RockState {
  OnSite = 0,     ///< lying at site x[rock_site] (or no rock when rock_site = -1)
  Carried = 1,    ///< on board the rover
  Delivered = 2,  ///< unloaded at the base station
};

template <>
struct EnumNames<DriveKind> {
  static constexpr std::array<std::pair<DriveKind, const char*>, 2> values{
      {{DriveKind::Holonomic, "holonomic"}, {DriveKind::DifferentialDrive, "differential-drive"}}};
};
template <>
struct EnumNames<RayBackend> {
  static constexpr std::array<std::pair<RayBackend, const char*>, 2> values{
      {{RayBackend::Box2D, "box2d"}, {RayBackend::Analytic, "analytic"}}};
};

/// The rover's body and drive. Fields, units and limits: the tables below (one per struct).
struct RoverParams {
  double radius = 0.25;
  double mass = 20.0;
  double max_speed = 1.0;
  double max_acceleration = 2.0;
  double max_turn_rate = 2.0;
  double max_angular_acceleration = 8.0;
  double friction = 0.2;
  DriveKind drive = DriveKind::Holonomic;
};

/// The fixed physics step.
struct PhysicsParams {
  double decision_interval = 0.1;
  int substeps = 4;
  int velocity_iterations = 8;
  int position_iterations = 3;
};

/// The range sensor.
struct RaySensorParams {
  int count = 16;
  double field_of_view = 6.283185307179586;
  double max_range = 5.0;
  double noise_stddev = 0.02;
  RayBackend backend = RayBackend::Box2D;
};

/// The shape of the detector's reliability over distance (the class comment of RoverWorld).
enum class DetectionCurve {
  Quadratic,   ///< p(d) = p0 (1 - (d / horizon)^2), false reports at rate false_positive (default)
  RockSample,  ///< correct with accuracy (1 + 2^(-d / d_half)) / 2, as RockSample's check action
};

template <>
struct EnumNames<DetectionCurve> {
  static constexpr std::array<std::pair<DetectionCurve, const char*>, 2> values{
      {{DetectionCurve::Quadratic, "quadratic"}, {DetectionCurve::RockSample, "rocksample"}}};
};

/// The target (rock) detector.
struct TargetDetectorParams {
  double horizon = 3.0;
  double p0 = 0.9;
  double false_positive = 0.0;
  DetectionCurve curve = DetectionCurve::Quadratic;
  double d_half = 1.0;
};

/// The odometry.
struct OdometryParams {
  double scale_stddev = 0.02;
  double heading_drift_stddev = 0.001;
};

/// Everything about the rover world except the layout; validated at construction.
struct RoverWorldParams {
  RoverParams rover;
  PhysicsParams physics;
  RaySensorParams rays;
  TargetDetectorParams detector;
  OdometryParams odometry;
  /// Throws std::invalid_argument naming the first bad field ("rover.radius", ...) and value.
  void validate() const;
};

template <>
struct ParamTraits<RoverParams> {
  static constexpr const char* name = "rover";
  static auto fields() {
    using P = RoverParams;
    return std::make_tuple(
        field("radius", &P::radius).above(0).unit("m").doc("the rover is a disc of this radius"),
        field("mass", &P::mass).above(0).unit("kg").doc("mass"),
        field("max_speed", &P::max_speed).above(0).unit("m/s").doc("bound on |v|"),
        field("max_acceleration", &P::max_acceleration).above(0).unit("m/s^2").doc("bound on |dv/dt| from the drive"),
        field("max_turn_rate", &P::max_turn_rate).above(0).unit("rad/s").doc("differential drive: bound on |omega|"),
        field("max_angular_acceleration", &P::max_angular_acceleration).above(0).unit("rad/s^2").doc("differential drive"),
        field("friction", &P::friction).min(0).doc("Coulomb friction against obstacles and walls"),
        field("drive", &P::drive).doc("holonomic: u = (v_x, v_y); differential-drive: u = (forward speed, turn rate)"));
  }
};

template <>
struct ParamTraits<PhysicsParams> {
  static constexpr const char* name = "physics";
  static auto fields() {
    using P = PhysicsParams;
    return std::make_tuple(
        field("decision_interval", &P::decision_interval).above(0).max(3600).unit("s").doc("time per decision"),
        field("substeps", &P::substeps).min(1).max(1000).doc("Box2D steps per decision"),
        field("velocity_iterations", &P::velocity_iterations).min(1).max(1000).doc("Box2D velocity-constraint iterations per step"),
        field("position_iterations", &P::position_iterations).min(1).max(1000).doc("Box2D position-constraint iterations per step"));
  }
};

template <>
struct ParamTraits<RaySensorParams> {
  static constexpr const char* name = "rays";
  static auto fields() {
    using P = RaySensorParams;
    return std::make_tuple(
        field("count", &P::count).min(1).max(4096).doc("number of range rays"),
        field("field_of_view", &P::field_of_view).above(0).max(6.283185307179586).unit("rad").doc("spanned by the rays (2 pi: evenly around)"),
        field("max_range", &P::max_range).above(0).unit("m").doc("readings are capped here"),
        field("noise_stddev", &P::noise_stddev).min(0).unit("m").doc("Gaussian noise on each reading"),
        field("backend", &P::backend).doc("who casts the rays (the same readings either way)"));
  }
};

template <>
struct ParamTraits<TargetDetectorParams> {
  static constexpr const char* name = "detector";
  static auto fields() {
    using P = TargetDetectorParams;
    return std::make_tuple(
        field("horizon", &P::horizon).above(0).unit("m").doc("perception horizon: nothing is detected beyond it"),
        field("p0", &P::p0).min(0).max(1).doc("detection probability at distance 0 (p(d) = p0 (1 - (d / horizon)^2))"),
        field("false_positive", &P::false_positive).min(0).max(1).doc("quadratic: false report per site within the horizon and decision"),
        field("curve", &P::curve).doc("quadratic: p0 (1 - (d / horizon)^2); rocksample: correct with (1 + 2^(-d / d_half)) / 2"),
        field("d_half", &P::d_half).above(0).unit("m").doc("rocksample: distance at which the accuracy's excess over 1/2 halves"));
  }
};

template <>
struct ParamTraits<OdometryParams> {
  static constexpr const char* name = "odometry";
  static auto fields() {
    using P = OdometryParams;
    return std::make_tuple(
        field("scale_stddev", &P::scale_stddev).min(0).doc("relative error of each measured displacement"),
        field("heading_drift_stddev", &P::heading_drift_stddev).min(0).unit("rad per decision").doc("heading random-walk step"));
  }
};

template <>
struct ParamTraits<RoverWorldParams> {
  static constexpr const char* name = "rover_world";
  static auto fields() {
    using P = RoverWorldParams;
    return std::make_tuple(field("rover", &P::rover).doc("body and drive"),
                           field("physics", &P::physics).doc("fixed step and sub-steps"),
                           field("rays", &P::rays).doc("range sensor"), field("detector", &P::detector).doc("rock detector"),
                           field("odometry", &P::odometry).doc("position estimate"));
  }
  /// Box2D moves a body at most 2 m per step.
  static void check(const RoverWorldParams& p);
};

/// Indices into the state vector.
struct RoverStateIndex {
  static constexpr Eigen::Index x = 0;           ///< position, metres
  static constexpr Eigen::Index y = 1;
  static constexpr Eigen::Index heading = 2;     ///< theta, radians (not wrapped)
  static constexpr Eigen::Index vx = 3;          ///< velocity, m/s
  static constexpr Eigen::Index vy = 4;
  static constexpr Eigen::Index omega = 5;       ///< angular velocity, rad/s
  static constexpr Eigen::Index collisions = 6;  ///< collisions since the trial began
  static constexpr Eigen::Index rock_site = 7;   ///< site holding the rock, -1 for none
  static constexpr Eigen::Index rock_state = 8;  ///< a RockState as a number
  static constexpr Eigen::Index size = 9;
};

/// Where each sensor lives in the observation, and what an agent may know of its own body and
/// sensors (ray directions, range, speed limits). Obtained from `RoverWorld`.
struct RoverObservationLayout {
  Eigen::Index position = 0;    ///< z[0..1]: odometry estimate of (x, y), metres
  Eigen::Index heading = 2;     ///< z[2]: estimated heading, radians
  Eigen::Index velocity = 3;    ///< z[3..4]: odometric velocity (world frame), m/s
  Eigen::Index goal = 5;        ///< z[5..6]: goal minus estimated position, metres
  Eigen::Index bump = 7;        ///< z[7]: collisions begun during the last decision
  Eigen::Index carrying = 8;    ///< z[8]: 1 while the rover carries the rock, else 0
  Eigen::Index rays = 9;        ///< z[rays .. rays + ray_count): ranges, metres
  Eigen::Index ray_count = 0;   ///< number of range rays
  Eigen::Index detections = 9;  ///< z[detections .. + site_count): 1 when the rock is seen there
  Eigen::Index site_count = 0;  ///< number of target sites
  Eigen::Index size = 9;        ///< observation dimension
  /// Ray i points at heading + ray_offsets[i], radians.
  std::vector<double> ray_offsets;
  double max_range = 5.0;       ///< metres
  double rover_radius = 0.25;   ///< metres
  double max_speed = 1.0;       ///< m/s
  double max_turn_rate = 2.0;   ///< rad/s
  DriveKind drive = DriveKind::Holonomic;  ///< how actions are read
};

/// A collision between the rover and an obstacle or a wall, counted once per contact.
struct CollisionEvent {
  double time = 0.0;              ///< seconds since reset (at the physics step it began)
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< contact point, metres
  double impact_speed = 0.0;      ///< normal approach speed, m/s
  int obstacle = -1;              ///< index into layout().obstacles, or -1 for a wall
};

/// A ray of the range sensor as drawn: from the rover centre to its noise-free end point.
struct RaySegment {
  Eigen::Vector2d from = Eigen::Vector2d::Zero();  ///< the rover centre, metres
  Eigen::Vector2d to = Eigen::Vector2d::Zero();    ///< the hit point or the end of the range
  bool hit = false;  ///< true when the ray ended on an obstacle or wall within max_range
};

/// The Box2D rover world as a lara::Environment. Move-only; not thread-safe for mutation,
/// const queries are safe to share.
class RoverWorld final : public Environment {
 public:
  /// Builds the world. The layout is validated with free_radius = rover radius (start and goal
  /// must leave room for the rover) and copied; `params` is validated. The rover starts at
  /// `layout.start` at rest with heading 0 and no rock until the first `reset`.
  explicit RoverWorld(WorldLayout layout, const RoverWorldParams& params = {});
  ~RoverWorld() override;
  /// Moves keep the Box2D world (and its contact listener) where it is: the moved-from world
  /// may only be destroyed or assigned to.
  RoverWorld(RoverWorld&&) noexcept;
  /// See the move constructor.
  RoverWorld& operator=(RoverWorld&&) noexcept;
  RoverWorld(const RoverWorld&) = delete;
  RoverWorld& operator=(const RoverWorld&) = delete;

  /// Position within the bounds, heading in [-4 pi, 4 pi], velocity within +-2 max_speed,
  /// collisions in [0, 1e6], rock_site in [-1, sites - 1], rock_state in [0, 2].
  const BoxSpace& state_space() const override;
  /// Holonomic: [-max_speed, max_speed]^2; differential drive: forward speed and turn rate.
  const BoxSpace& action_space() const override;
  /// The ranges of the observation entries (RoverObservationLayout), named for CSV headers.
  const BoxSpace& observation_space() const override;
  /// Rebuilds the Box2D world from the layout (so a trial never depends on the previous one)
  /// and puts the rover at x. Throws std::invalid_argument naming "state" unless x has 9
  /// finite entries with the position inside the bounds by at least the rover radius, a
  /// whole non-negative collision count, a rock_site in [-1, sites) and a rock_state in
  /// {0, 1, 2}. Sensor noise streams are split from `rng`; the odometry estimate starts at x.
  void reset(const ConstVectorRef& x, Rng& rng) override;
  /// The current state (RoverStateIndex), positions and velocities as Box2D holds them (float).
  const Eigen::VectorXd& state() const override;
  /// One decision: `substeps` Box2D steps under the servo towards u (validated, clamped),
  /// then the odometry update.
  void step(const ConstVectorRef& u) override;
  /// Writes the observation (draws ray noise and detections).
  void observe(VectorRef z) override;
  /// physics.decision_interval, seconds (default 0.1).
  double decision_interval() const override;

  /// The (validated) layout the world was built from.
  const WorldLayout& layout() const noexcept;
  /// The (validated) parameters.
  const RoverWorldParams& params() const noexcept;
  /// Indices of the observation entries and what an agent may know of its sensors.
  const RoverObservationLayout& observation_layout() const noexcept;
  /// The state a trial starts from at the layout's start: at rest, given heading, no
  /// collisions, rock at `rock_site` (-1: none) on its site.
  Eigen::VectorXd start_state(double heading = 0.0, int rock_site = -1) const;

  /// Seconds since the last reset.
  double time() const noexcept;
  /// Collisions since the last reset, in order.
  const std::vector<CollisionEvent>& collisions() const noexcept;
  /// The odometry estimate (x, y, theta).
  Eigen::Vector3d odometry() const noexcept;
  /// The detection probability p(d) of the rock at distance d (metres) from its site centre.
  double detection_probability(double distance) const noexcept;

  /// Noise-free ranges of the ray fan from the current pose (ray_count entries), through the
  /// configured backend.
  void true_ranges(Eigen::Ref<Eigen::VectorXd> ranges) const;
  /// Distance along the unit vector `direction` from `origin` to the first obstacle or wall
  /// through Box2D's b2World::RayCast (the rover and the sensor regions are ignored), capped at
  /// max_range (the sensor's, unless given: > 0).
  double cast_ray(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                  double max_range = 0.0) const;
  /// The rays of the current pose, for rendering.
  std::vector<RaySegment> ray_segments() const;
  /// The 2 x ray_count unit direction vectors of the fan at the current true heading.
  Eigen::Matrix2Xd ray_directions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The probability that the rock, lying on a site at `distance` metres from the rover centre, is
/// reported there: p0 * (1 - (d / horizon)^2) (quadratic) or (1 + 2^(-d / d_half)) / 2
/// (rocksample) for 0 <= d < horizon, else 0.
double detection_probability(const TargetDetectorParams& params, double distance) noexcept;
/// The probability that a site without the rock at `distance` metres is reported:
/// false_positive (quadratic) or 1 - (1 + 2^(-d / d_half)) / 2 (rocksample) within the horizon,
/// else 0.
double false_report_probability(const TargetDetectorParams& params, double distance) noexcept;

/// The angular offsets, radians, of a ray fan: ray i at angle offsets[i] relative to the heading, as
/// documented for RaySensorParams (full circle: 2 pi i / n; else -fov/2 + fov i / (n - 1)).
std::vector<double> ray_offsets(const RaySensorParams& params);

}  // namespace lara
