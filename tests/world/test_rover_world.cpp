// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Box2D rover world: dynamics, contact counting, sensors against analytic oracles, and the
// golden-hash determinism of a seeded episode.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "lara/core/episode.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/ray_caster.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"

using namespace lara;
using Catch::Matchers::Contains;
using S = RoverStateIndex;

namespace {

constexpr double kPi = 3.14159265358979323846;

// One obstacle of radius 1 at (10, 10) in the default 20 x 20 bounds.
WorldLayout one_obstacle() {
  WorldLayout w;
  w.obstacles.push_back(Disc{Eigen::Vector2d(10.0, 10.0), 1.0});
  w.start = Eigen::Vector2d(5.0, 10.0);
  w.goal = Eigen::Vector2d(18.0, 18.0);
  return w;
}

RoverWorldParams noiseless() {
  RoverWorldParams p;
  p.rays.noise_stddev = 0.0;
  p.odometry.scale_stddev = 0.0;
  p.odometry.heading_drift_stddev = 0.0;
  return p;
}

void run(RoverWorld& env, const Eigen::Vector2d& u, int decisions) {
  for (int t = 0; t < decisions; ++t) env.step(u);
}

// Exact distance from o along unit d to the circle (c, r), or +inf; double precision.
double ray_circle(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& c,
                  double r) {
  const Eigen::Vector2d s = o - c;
  const double b = s.dot(d), q = s.squaredNorm() - r * r;
  const double disc = b * b - q;
  if (q < 0 || disc < 0) return INFINITY;  // inside, or a miss
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : INFINITY;
}

// Exact distance to the walls of [lower, upper] from an inside point.
double ray_walls(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const WorldLayout& w) {
  double t = INFINITY;
  if (d.x() > 0) t = std::min(t, (w.upper.x() - o.x()) / d.x());
  if (d.x() < 0) t = std::min(t, (w.lower.x() - o.x()) / d.x());
  if (d.y() > 0) t = std::min(t, (w.upper.y() - o.y()) / d.y());
  if (d.y() < 0) t = std::min(t, (w.lower.y() - o.y()) / d.y());
  return t;
}

// FNV-1a over the bytes of doubles.
std::uint64_t fnv1a(const double* data, std::size_t n, std::uint64_t h = 0xCBF29CE484222325ULL) {
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &data[i], sizeof(double));
    for (unsigned char b : bytes) {
      h ^= b;
      h *= 0x100000001B3ULL;
    }
  }
  return h;
}

std::uint64_t trajectory_hash(const TrajectoryRecorder& rec) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (int t = 0; t <= rec.steps(); ++t) {
    const auto x = rec.state(t);
    const auto z = rec.observation(t);
    h = fnv1a(x.data(), static_cast<std::size_t>(x.size()), h);
    h = fnv1a(z.data(), static_cast<std::size_t>(z.size()), h);
    if (t < rec.steps()) {
      const auto u = rec.action(t);
      const double r = rec.reward(t);
      h = fnv1a(u.data(), static_cast<std::size_t>(u.size()), h);
      h = fnv1a(&r, 1, h);
    }
  }
  return h;
}

struct EpisodeRun {
  std::uint64_t hash;
  EpisodeResult result;
  int collisions;
};

// The pinned episode: world seed 42 at clutter 0.15, schema agent seed 7, trial seed 2024.
EpisodeRun pinned_episode(RayBackend backend) {
  WorldGeneratorParams g;
  g.clutter = 0.15;
  RoverWorldParams p;
  p.rays.backend = backend;
  RoverWorld env(generate_world(g, 42), p);
  NavigationTask task(env);
  SchemaAgent agent(env, MotorSchemaParams{}, 7);
  Rng rng(2024);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult result = run_episode(env, task, agent, rng, options);
  return {trajectory_hash(rec), result, static_cast<int>(env.collisions().size())};
}

}  // namespace

TEST_CASE("rover world: environment contract, spaces and defaults", "[unit][box2d]") {
  static_assert(is_environment_v<RoverWorld>);
  RoverWorld env(one_obstacle());
  CHECK(env.decision_interval() == 0.1);
  CHECK(env.params().physics.substeps == 4);
  CHECK(env.params().physics.velocity_iterations == 8);
  CHECK(env.params().physics.position_iterations == 3);
  CHECK(env.state_space().dim() == S::size);
  CHECK(env.action_space().dim() == 2);
  CHECK(env.action_space().high()(0) == 1.0);
  const RoverObservationLayout& o = env.observation_layout();
  CHECK(o.ray_count == 16);
  CHECK(o.site_count == 0);
  CHECK(o.size == 9 + 16);
  CHECK(env.observation_space().dim() == o.size);
  CHECK(env.observation_space().name(o.rays) == "range_0");
  CHECK(o.ray_offsets[4] == Approx(kPi / 2));
  const Eigen::VectorXd x0 = env.start_state(0.3, -1);
  CHECK(x0(S::x) == 5.0);
  CHECK(x0(S::heading) == 0.3);
  CHECK(x0(S::rock_site) == -1.0);
}

TEST_CASE("rover world: parameters and layout are validated naming the field", "[unit][box2d]") {
  RoverWorldParams p;
  p.rover.radius = 0.0;
  CHECK_THROWS_WITH(RoverWorld(one_obstacle(), p), Contains("rover.radius") && Contains("0"));
  p = RoverWorldParams{};
  p.physics.substeps = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("physics.substeps"));
  p = RoverWorldParams{};
  p.rays.count = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("rays.count"));
  p = RoverWorldParams{};
  p.rays.field_of_view = 7.0;
  CHECK_THROWS_WITH(p.validate(), Contains("rays.field_of_view") && Contains("7"));
  p = RoverWorldParams{};
  p.detector.p0 = 1.5;
  CHECK_THROWS_WITH(p.validate(), Contains("detector.p0") && Contains("1.5"));
  p = RoverWorldParams{};
  p.odometry.scale_stddev = -0.1;
  CHECK_THROWS_WITH(p.validate(), Contains("odometry.scale_stddev"));
  p = RoverWorldParams{};
  p.rover.max_speed = 100.0;  // 2.5 m per physics step: beyond Box2D's translation limit
  CHECK_THROWS_WITH(p.validate(), Contains("rover.max_speed"));

  // The start must leave room for the rover (free radius = rover radius).
  WorldLayout w = one_obstacle();
  w.start = Eigen::Vector2d(10.0, 11.1);  // 0.1 m from the obstacle surface
  CHECK_THROWS_AS(RoverWorld(w), std::invalid_argument);
  CHECK_THROWS_WITH(RoverWorld(w), Contains("world.start") && Contains("overlaps"));
  w.start = Eigen::Vector2d(0.2, 5.0);  // 0.2 m from the wall
  CHECK_THROWS_WITH(RoverWorld(w), Contains("world.start"));
}

TEST_CASE("rover world: reset and step reject bad states and actions", "[unit][box2d]") {
  RoverWorld env(one_obstacle());
  Rng rng(0);
  Eigen::VectorXd x = env.start_state();
  CHECK_THROWS_WITH(env.reset(x.head(5), rng), Contains("state"));
  x(S::vy) = std::nan("");
  CHECK_THROWS_WITH(env.reset(x, rng), Contains("state[4]"));
  x = env.start_state();
  x(S::x) = 25.0;
  CHECK_THROWS_WITH(env.reset(x, rng), Contains("state position") && Contains("25"));
  x = env.start_state();
  x(S::rock_site) = 0.0;  // the layout has no sites
  CHECK_THROWS_WITH(env.reset(x, rng), Contains("rock_site"));
  x = env.start_state();
  x(S::rock_state) = 3.0;
  CHECK_THROWS_WITH(env.reset(x, rng), Contains("rock_state") && Contains("3"));
  x = env.start_state();
  x(S::collisions) = 1.5;
  CHECK_THROWS_WITH(env.reset(x, rng), Contains("collisions") && Contains("1.5"));
  env.reset(env.start_state(), rng);
  CHECK_THROWS_WITH(env.step(Eigen::Vector2d(std::nan(""), 0.0)), Contains("action"));
  CHECK_THROWS_WITH(env.step(Eigen::VectorXd::Zero(3)), Contains("action"));
}

TEST_CASE("rover world: holonomic drive tracks the command with bounded acceleration",
          "[unit][box2d]") {
  RoverWorld env(one_obstacle(), noiseless());
  Rng rng(0);
  Eigen::VectorXd x = env.start_state(0.4);
  x(S::y) = 4.0;  // clear of the obstacle
  env.reset(x, rng);
  env.step(Eigen::Vector2d(1.0, 0.0));
  // 2 m/s^2 for 0.1 s.
  CHECK(env.state()(S::vx) == Approx(0.2).epsilon(1e-5));
  CHECK(env.state()(S::vy) == Approx(0.0).margin(1e-6));
  run(env, Eigen::Vector2d(1.0, 0.0), 5);
  CHECK(env.state()(S::vx) == Approx(1.0).epsilon(1e-5));
  // The norm of the command is clamped to max_speed.
  run(env, Eigen::Vector2d(1.0, 1.0), 10);
  const Eigen::Vector2d v(env.state()(S::vx), env.state()(S::vy));
  CHECK(v.norm() == Approx(1.0).epsilon(1e-5));
  CHECK(v.x() == Approx(v.y()).epsilon(1e-5));
  // Holonomic: the rover never turns.
  CHECK(env.state()(S::heading) == Approx(0.4).margin(1e-6));
  CHECK(env.state()(S::omega) == 0.0);
  CHECK(env.time() == Approx(1.6));
}

TEST_CASE("rover world: differential drive moves along the heading and turns", "[unit][box2d]") {
  RoverWorldParams p = noiseless();
  p.rover.drive = DriveKind::DifferentialDrive;
  RoverWorld env(one_obstacle(), p);
  CHECK(env.action_space().name(1) == "omega_cmd");
  CHECK(env.action_space().high()(1) == 2.0);
  Rng rng(0);
  Eigen::VectorXd x = env.start_state(kPi / 2);
  x(S::y) = 3.0;
  env.reset(x, rng);
  run(env, Eigen::Vector2d(1.0, 0.0), 10);
  CHECK(env.state()(S::vy) == Approx(1.0).epsilon(1e-4));
  CHECK(env.state()(S::vx) == Approx(0.0).margin(1e-4));
  CHECK(env.state()(S::y) > 3.5);
  // Angular acceleration 8 rad/s^2: full turn rate 2 rad/s after 0.25 s.
  run(env, Eigen::Vector2d(0.0, 2.0), 1);
  CHECK(env.state()(S::omega) == Approx(0.8).epsilon(1e-4));
  run(env, Eigen::Vector2d(0.0, 2.0), 9);
  CHECK(env.state()(S::omega) == Approx(2.0).epsilon(1e-4));
  // Heading after 1 s (40 physics steps of h = 1/40 s, semi-implicit Euler): the turn rate
  // ramps 0.2, 0.4, ..., 2.0 rad/s over 10 steps, then holds 2 rad/s for 30.
  CHECK(env.state()(S::heading) == Approx(kPi / 2 + 0.025 * (0.2 * 55 + 2.0 * 30)).epsilon(1e-4));
}

TEST_CASE("rover world: a collision is counted once per contact", "[unit][box2d]") {
  RoverWorld env(one_obstacle(), noiseless());
  Rng rng(0);
  Eigen::VectorXd z(env.observation_layout().size);
  const Eigen::Index bump = env.observation_layout().bump;
  env.reset(env.start_state(), rng);  // (5, 10), heading 0; the obstacle surface is at x = 9
  int first_bump = -1;
  for (int t = 0; t < 100; ++t) {
    env.step(Eigen::Vector2d(1.0, 0.0));  // into the obstacle, and keep pushing
    env.observe(z);
    if (z(bump) > 0 && first_bump < 0) first_bump = t;
    if (t > first_bump && first_bump >= 0) CHECK(z(bump) == 0.0);
  }
  REQUIRE(env.collisions().size() == 1);
  CHECK(env.state()(S::collisions) == 1.0);
  CHECK(first_bump >= 0);
  const CollisionEvent& e = env.collisions()[0];
  CHECK(e.obstacle == 0);
  CHECK(e.impact_speed == Approx(1.0).epsilon(0.02));
  CHECK(e.point.x() == Approx(9.0).margin(0.02));
  CHECK(e.point.y() == Approx(10.0).margin(1e-4));
  // The rover rests against the obstacle, not in it.
  CHECK(env.state()(S::x) == Approx(10.0 - 1.25).margin(0.01));

  // Sliding along it keeps the same contact.
  run(env, Eigen::Vector2d(0.3, 1.0), 3);
  CHECK(env.collisions().size() == 1);
  // Backing off and hitting again is a second collision.
  run(env, Eigen::Vector2d(-1.0, 0.0), 15);
  run(env, Eigen::Vector2d(1.0, 0.0), 40);
  CHECK(env.collisions().size() == 2);
  CHECK(env.state()(S::collisions) == 2.0);

  // Pressing along a wall for 10 s: one contact however long it lasts; the wall is -1.
  Eigen::VectorXd x = env.start_state();
  x(S::x) = 3.0;
  x(S::y) = 2.0;
  x(S::collisions) = 5.0;  // the count continues from the state's
  env.reset(x, rng);
  CHECK(env.collisions().empty());
  run(env, Eigen::Vector2d(0.6, -0.8), 100);
  REQUIRE(env.collisions().size() == 1);
  CHECK(env.collisions()[0].obstacle == -1);
  CHECK(env.collisions()[0].impact_speed == Approx(0.8).epsilon(0.03));
  CHECK(env.state()(S::collisions) == 6.0);
  // Edges carry Box2D's 0.01 m skin; the rover rests 0.25 + 0.01 - slop above the wall and
  // slides along it (slowed by friction 0.2 against the servo's push).
  CHECK(env.state()(S::y) == Approx(0.26).margin(0.006));
  CHECK(env.state()(S::x) > 6.5);
}

TEST_CASE("rover world: a moved world keeps its contact listener", "[unit][box2d]") {
  RoverWorld a(one_obstacle(), noiseless());
  RoverWorld b(std::move(a));
  Rng rng(0);
  b.reset(b.start_state(), rng);
  run(b, Eigen::Vector2d(1.0, 0.0), 60);
  CHECK(b.collisions().size() == 1);
}

TEST_CASE("rover world: Box2D rays agree with analytic ray-circle and ray-wall distances",
          "[unit][box2d]") {
  WorldGeneratorParams g;
  g.clutter = 0.25;
  const WorldLayout w = generate_world(g, 5);
  RoverWorld env(w, noiseless());
  Rng rng(11);
  int hits = 0, walls = 0, misses = 0, grazing = 0;
  const int rays = 3000;
  for (int k = 0; k < rays; ++k) {
    const Eigen::Vector2d o(rng.uniform(0.3, 19.7), rng.uniform(0.3, 19.7));
    const double a = rng.uniform(-kPi, kPi);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const double range = 8.0;
    double exact = ray_walls(o, d, w);
    bool wall = true, tangent = false;
    for (const Disc& c : w.obstacles) {
      const Eigen::Vector2d s = c.center - o;
      const double miss_distance = std::abs(s.x() * d.y() - s.y() * d.x());
      // Within 1 mm of tangency Box2D's single-precision quadratic is ill-conditioned (it may
      // even turn a graze into a miss); such rays are counted, not compared.
      tangent = tangent || std::abs(miss_distance - c.radius) < 1e-3;
      const double t = ray_circle(o, d, c.center, c.radius);
      if (t < exact) {
        exact = t;
        wall = false;
      }
    }
    if (tangent) {
      ++grazing;
      continue;
    }
    const double measured = env.cast_ray(o, d, range);
    CAPTURE(k, o.transpose(), a, exact, measured);
    if (exact >= range) {
      CHECK(measured == range);
      ++misses;
    } else {
      // Single precision: rounding of coordinates up to 20 m and of the quadratic's terms.
      CHECK(measured == Approx(exact).margin(2e-4));
      ++(wall ? walls : hits);
    }
  }
  // The sample exercised every case, and few rays were grazing.
  CHECK(hits > 500);
  CHECK(walls > 200);
  CHECK(misses > 200);
  CHECK(grazing < rays / 50);

  // A ray from inside an obstacle does not see it; one pointing away from everything within
  // range sees nothing.
  RoverWorld single(one_obstacle(), noiseless());
  CHECK(single.cast_ray(Eigen::Vector2d(10.0, 10.0), Eigen::Vector2d(1.0, 0.0), 3.0) == 3.0);
  CHECK(single.cast_ray(Eigen::Vector2d(5.0, 10.0), Eigen::Vector2d(1.0, 0.0), 6.0) ==
        Approx(4.0).margin(1e-6));
  CHECK(single.cast_ray(Eigen::Vector2d(5.0, 10.0), Eigen::Vector2d(-1.0, 0.0), 3.0) == 3.0);
  CHECK(single.cast_ray(Eigen::Vector2d(5.0, 10.0), Eigen::Vector2d(-1.0, 0.0), 6.0) ==
        Approx(5.0).margin(1e-6));
  CHECK_THROWS_WITH(single.cast_ray(Eigen::Vector2d(5.0, 10.0), Eigen::Vector2d(2.0, 0.0)),
                    Contains("unit vector"));
}

TEST_CASE("rover world: the analytic caster gives Box2D's readings bit for bit",
          "[unit][box2d]") {
  int compared = 0, mismatched = 0;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    WorldGeneratorParams g;
    g.clutter = 0.05 + 0.08 * static_cast<double>(seed);
    const WorldLayout w = generate_world(g, seed);
    RoverWorld env(w, noiseless());
    const AnalyticRayCaster caster(w);
    REQUIRE(caster.obstacle_count() == static_cast<int>(w.obstacles.size()));
    Rng rng(seed + 100);
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d o(rng.uniform(0.1, 19.9), rng.uniform(0.1, 19.9));
      const double a = rng.uniform(-kPi, kPi);
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      const double range = k % 2 ? 5.0 : 30.0;
      const double box2d = env.cast_ray(o, d, range);
      const double analytic = caster.cast(o, d, range);
      ++compared;
      if (box2d != analytic) {
        ++mismatched;
        UNSCOPED_INFO("seed " << seed << " ray " << k << ": box2d " << box2d << " analytic "
                              << analytic);
      }
    }
  }
  CHECK(compared == 10000);
  CHECK(mismatched == 0);

  // The fan form and the sensor's two backends agree as well.
  WorldGeneratorParams g;
  g.clutter = 0.2;
  const WorldLayout w = generate_world(g, 3);
  RoverWorldParams box = noiseless(), fast = noiseless();
  fast.rays.backend = RayBackend::Analytic;
  RoverWorld a(w, box), b(w, fast);
  Rng rng(1);
  a.reset(a.start_state(0.7), rng);
  b.reset(b.start_state(0.7), rng);
  Eigen::VectorXd ra(16), rb(16), rc(16);
  a.true_ranges(ra);
  b.true_ranges(rb);
  AnalyticRayCaster(w).cast_fan(a.state().head<2>(), a.ray_directions(), 5.0, rc);
  CHECK(ra == rb);
  CHECK(ra == rc);
}

TEST_CASE("rover world: range readings are the true ranges plus the stated noise",
          "[unit][box2d]") {
  RoverWorldParams p;
  p.rays.noise_stddev = 0.05;
  RoverWorld env(one_obstacle(), p);
  Rng rng(3);
  env.reset(env.start_state(), rng);
  const RoverObservationLayout& o = env.observation_layout();
  Eigen::VectorXd truth(o.ray_count), z(o.size);
  env.true_ranges(truth);
  CHECK(truth(0) == Approx(4.0).margin(1e-5));  // ray 0 points at the obstacle, 4 m away
  CHECK(truth(8) == Approx(5.0).margin(1e-5));  // ray 8 (pi): the wall at 5 m = max range
  double sum = 0.0, sum_sq = 0.0;
  int n = 0;
  for (int k = 0; k < 3000; ++k) {
    env.observe(z);
    for (Eigen::Index i = 0; i < o.ray_count; ++i) {
      const double r = z(o.rays + i);
      CHECK(r >= 0.0);
      CHECK(r <= 5.0);
      if (truth(i) < 4.5) {  // away from the clip at max range
        sum += r - truth(i);
        sum_sq += (r - truth(i)) * (r - truth(i));
        ++n;
      }
    }
  }
  REQUIRE(n >= 3000);
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  CHECK(std::abs(mean) < 4 * 0.05 / std::sqrt(n));
  CHECK(sd == Approx(0.05).epsilon(0.05));

  // A narrower field of view spans [-fov/2, fov/2] end to end.
  RaySensorParams narrow;
  narrow.count = 5;
  narrow.field_of_view = kPi / 2;
  const std::vector<double> off = ray_offsets(narrow);
  CHECK(off.front() == Approx(-kPi / 4));
  CHECK(off[2] == Approx(0.0).margin(1e-15));
  CHECK(off.back() == Approx(kPi / 4));
}

TEST_CASE("rover world: detection probability follows p(d) = p0 (1 - (d/h)^2)",
          "[unit][box2d]") {
  TargetDetectorParams d;
  CHECK(detection_probability(d, 0.0) == 0.9);
  CHECK(detection_probability(d, 1.5) == Approx(0.9 * 0.75));
  CHECK(detection_probability(d, 3.0) == 0.0);
  CHECK(detection_probability(d, 10.0) == 0.0);

  WorldLayout w = one_obstacle();
  w.sites.push_back(TargetSite{Eigen::Vector2d(5.0, 14.0), 0.5, 0.5});  // 4 m above the start
  w.sites.push_back(TargetSite{Eigen::Vector2d(6.5, 10.0), 0.5, 0.5});  // 1.5 m to the right
  RoverWorldParams p;
  p.detector.false_positive = 0.2;
  RoverWorld env(w, p);
  const RoverObservationLayout& o = env.observation_layout();
  REQUIRE(o.site_count == 2);
  Eigen::VectorXd z(o.size);
  Rng rng(9);
  const int n = 4000;
  auto frequency = [&](int rock_site, int site) {
    env.reset(env.start_state(0.0, rock_site), rng);
    int seen = 0;
    for (int k = 0; k < n; ++k) {
      env.observe(z);
      seen += z(o.detections + site) > 0.5;
    }
    return static_cast<double>(seen) / n;
  };
  const double p_near = 0.9 * (1.0 - 0.25);
  CHECK(std::abs(frequency(1, 1) - p_near) < 4 * std::sqrt(p_near * (1 - p_near) / n));
  CHECK(frequency(0, 0) == 0.0);  // the rock is 4 m away, beyond the 3 m horizon
  // A site within the horizon without the rock gives false reports at the stated rate.
  CHECK(std::abs(frequency(0, 1) - 0.2) < 4 * std::sqrt(0.2 * 0.8 / n));
  CHECK(frequency(-1, 0) == 0.0);  // out of the horizon: not even false reports
}

TEST_CASE("rover world: odometry is exact without noise and drifts with it", "[unit][box2d]") {
  WorldLayout w;  // empty 20 x 20
  w.start = Eigen::Vector2d(2.0, 2.0);
  RoverWorld exact(w, noiseless());
  Rng rng(1);
  exact.reset(exact.start_state(), rng);
  Eigen::VectorXd z(exact.observation_layout().size);
  for (int t = 0; t < 150; ++t) exact.step(Eigen::Vector2d(0.8, 0.6));
  exact.observe(z);
  CHECK((exact.odometry().head<2>() - exact.state().head<2>()).norm() < 1e-9);
  CHECK(z(0) == Approx(exact.state()(S::x)).margin(1e-9));
  CHECK(z(3) == Approx(0.8).epsilon(1e-4));  // odometric velocity
  CHECK(z(5) == Approx(w.goal.x() - exact.state()(S::x)).margin(1e-9));

  // With noise, the mean position error over seeds grows with the distance driven.
  RoverWorldParams noisy;
  noisy.odometry.heading_drift_stddev = 0.002;
  RoverWorld env(w, noisy);
  double early = 0.0, late = 0.0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    Rng r(seed);
    env.reset(env.start_state(), r);
    for (int t = 0; t < 200; ++t) {
      env.step(Eigen::Vector2d(0.6, 0.6));
      if (t == 19) early += (env.odometry().head<2>() - env.state().head<2>()).norm();
    }
    late += (env.odometry().head<2>() - env.state().head<2>()).norm();
  }
  CHECK(early > 0.0);
  CHECK(late > 3 * early);
}

TEST_CASE("rover world: a seeded episode is bit-identical and matches its golden hash",
          "[box2d]") {
  const EpisodeRun a = pinned_episode(RayBackend::Box2D);
  const EpisodeRun b = pinned_episode(RayBackend::Box2D);
  CHECK(a.hash == b.hash);
  CHECK(a.result.steps == b.result.steps);
  // The analytic backend reproduces the whole trial, bit for bit.
  const EpisodeRun c = pinned_episode(RayBackend::Analytic);
  CHECK(c.hash == a.hash);
  // Golden values, computed once (Debian 12, GCC 12, libbox2d 2.4.1, x86-64) and pinned; a
  // change means the simulation or its noise streams changed.
  CHECK(a.result.steps == 210);
  CHECK(a.hash == 0xf09cdd1086e3f8abULL);
  INFO("hash " << std::hex << a.hash << std::dec << " steps " << a.result.steps);
  CHECK(a.result.outcome == Outcome::Terminated);

  // Reusing one world object for a second trial gives the same trial (reset rebuilds Box2D).
  WorldGeneratorParams g;
  g.clutter = 0.15;
  RoverWorld env(generate_world(g, 42));
  NavigationTask task(env);
  std::uint64_t hashes[2];
  for (std::uint64_t& h : hashes) {
    SchemaAgent agent(env, MotorSchemaParams{}, 7);
    Rng rng(2024);
    TrajectoryRecorder rec;
    EpisodeOptions options;
    options.recorder = &rec;
    run_episode(env, task, agent, rng, options);
    h = trajectory_hash(rec);
  }
  CHECK(hashes[0] == a.hash);
  CHECK(hashes[1] == a.hash);
}
