// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Motor schemas (SPEC section 7) and the fixed schema agent, the reactive baseline of SINS.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "lara/core/episode.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/world.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rate {
  int solved = 0;
  int worlds = 0;
  double collisions = 0.0;
  double fraction() const { return static_cast<double>(solved) / worlds; }
};

// The fixed schema agent over `worlds` generated worlds at a clutter level. Seeds 1000 + i:
// the defaults were chosen on seeds 0..99, so these worlds are fresh.
Rate goal_rate(double clutter, int worlds) {
  Rate rate;
  for (int i = 0; i < worlds; ++i) {
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(i);
    WorldGeneratorParams g;
    g.clutter = clutter;
    RoverWorld env(generate_world(g, seed));
    NavigationTask task(env);
    SchemaAgent agent(env, MotorSchemaParams{}, seed);
    Rng rng(seed);
    const EpisodeResult r = run_episode(env, task, agent, rng);
    rate.solved += r.outcome == Outcome::Terminated;
    rate.collisions += static_cast<double>(env.collisions().size());
    ++rate.worlds;
  }
  rate.collisions /= worlds;
  return rate;
}

}  // namespace

TEST_CASE("motor schemas: move-to-goal and avoid-static-obstacle vectors", "[unit]") {
  const Eigen::Vector2d g = move_to_goal(Eigen::Vector2d(3.0, 4.0), 2.0);
  CHECK(g.x() == Approx(1.2));
  CHECK(g.y() == Approx(1.6));
  CHECK(move_to_goal(Eigen::Vector2d::Zero(), 1.0) == Eigen::Vector2d::Zero());

  Eigen::Matrix2Xd dirs(2, 3);
  dirs << 1, 0, -1,
          0, 1, 0;
  Eigen::Vector3d ranges(0.25 + 0.4, 5.0, 0.25 + 0.9);  // clearances 0.4, 4.75, 0.9
  const double gain = 0.5, sphere = 1.0, radius = 0.25;
  const Eigen::Vector2d v = avoid_obstacles(ranges, dirs, radius, gain, sphere);
  // Ray 0 pushes -x by 0.5 * 0.6, ray 2 pushes +x by 0.5 * 0.1; ray 1 is beyond the sphere.
  CHECK(v.x() == Approx(-0.3 + 0.05));
  CHECK(v.y() == Approx(0.0).margin(1e-15));
  // Touching (or a reading below the radius) saturates at the gain.
  ranges << 0.1, 5.0, 5.0;
  CHECK(avoid_obstacles(ranges, dirs, radius, gain, sphere).x() == Approx(-0.5));
  ranges << 5.0, 1.25, 5.0;  // clearance exactly the sphere: no effect
  CHECK(avoid_obstacles(ranges, dirs, radius, gain, sphere) == Eigen::Vector2d::Zero());
  CHECK_THROWS_WITH(avoid_obstacles(Eigen::Vector2d(1, 1), dirs, radius, gain, sphere),
                    Contains("2 ranges for 3 directions"));
}

TEST_CASE("motor schemas: noise holds its direction for the persistence", "[unit]") {
  NoiseSchema noise(0.4, 3, Rng(5));
  std::vector<Eigen::Vector2d> v;
  for (int k = 0; k < 9; ++k) v.push_back(noise.next());
  for (const Eigen::Vector2d& n : v) CHECK(n.norm() == Approx(0.4));
  CHECK(v[0] == v[1]);
  CHECK(v[1] == v[2]);
  CHECK(v[2] != v[3]);
  CHECK(v[3] == v[5]);
  CHECK(v[5] != v[6]);
  // Seeded: the same stream gives the same directions.
  NoiseSchema again(0.4, 3, Rng(5));
  CHECK(again.next() == v[0]);
  // Directions cover the circle (mean of many unit draws near zero).
  NoiseSchema many(1.0, 1, Rng(6));
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int k = 0; k < 4000; ++k) sum += many.next();
  CHECK(sum.norm() / 4000 < 0.05);
  CHECK_THROWS_WITH(NoiseSchema(1.0, 0, Rng(0)), Contains("persistence"));
}

TEST_CASE("motor schemas: the controller turns the summed vector into the rover's action",
          "[unit][box2d]") {
  WorldLayout w;  // empty; start (2, 2), goal (18, 18)
  RoverWorldParams wp;
  wp.rays.noise_stddev = 0.0;
  RoverWorld env(w, wp);
  MotorSchemaParams p;
  p.noise_gain = 0.0;
  MotorSchemaController c(env.observation_layout(), p, Rng(0));
  const RoverObservationLayout& o = env.observation_layout();
  Eigen::VectorXd z = Eigen::VectorXd::Zero(o.size);
  z.segment(o.rays, o.ray_count).setConstant(5.0);
  z(o.goal) = 3.0;
  z(o.goal + 1) = 4.0;
  Eigen::VectorXd u(2);
  c.act(z, u);
  CHECK(u(0) == Approx(0.6));
  CHECK(u(1) == Approx(0.8));
  // An obstacle straight ahead along +x at clearance 0.5 pushes back by 0.5 * 0.5.
  z(o.goal) = 1.0;
  z(o.goal + 1) = 0.0;
  z(o.rays + 0) = 0.75;
  c.act(z, u);
  CHECK(u(0) == Approx(1.0 - 0.25));
  CHECK(u(1) == Approx(0.0).margin(1e-12));

  RoverWorldParams dp = wp;
  dp.rover.drive = DriveKind::DifferentialDrive;
  RoverWorld diff(w, dp);
  MotorSchemaController cd(diff.observation_layout(), p, Rng(0));
  Eigen::VectorXd zd = Eigen::VectorXd::Zero(diff.observation_layout().size);
  zd.segment(o.rays, o.ray_count).setConstant(5.0);
  zd(o.goal + 1) = 1.0;  // goal straight "up", heading 0: turn left, drive slowly
  cd.act(zd, u);
  CHECK(u(0) == Approx(0.0).margin(1e-12));  // cos(pi/2) = 0
  CHECK(u(1) == Approx(2.0));                // clamped at max_turn_rate
  zd(o.heading) = kPi / 2 - 0.1;
  cd.act(zd, u);
  CHECK(u(0) == Approx(std::cos(0.1)));
  CHECK(u(1) == Approx(0.2));

  MotorSchemaParams bad;
  bad.sphere_of_influence = 0.0;
  CHECK_THROWS_WITH(bad.validate(), Contains("motor_schemas.sphere_of_influence"));
  bad = MotorSchemaParams{};
  bad.noise_persistence = 0;
  CHECK_THROWS_WITH(SchemaAgent(env, bad), Contains("motor_schemas.noise_persistence"));
  CHECK_THROWS_WITH(c.set_params(bad), Contains("noise_persistence"));
}

TEST_CASE("schema agent: reaches the goal in most low-clutter worlds, less as clutter grows",
          "[box2d]") {
  static_assert(is_agent_v<SchemaAgent>);
  // Measured with the defaults over seeds 1000..1099 (docs/world.md): the bounds sit a few
  // points below the measured rates, and each level must be clearly below the previous one.
  const Rate low = goal_rate(0.05, 100);
  const Rate mid = goal_rate(0.15, 100);
  const Rate high = goal_rate(0.25, 100);
  std::printf("schema agent goal rate: clutter 0.05 %d/100 (%.2f collisions), 0.15 %d/100 "
              "(%.2f), 0.25 %d/100 (%.2f)\n",
              low.solved, low.collisions, mid.solved, mid.collisions, high.solved,
              high.collisions);
  CHECK(low.fraction() >= 0.95);
  CHECK(mid.fraction() >= 0.75);
  CHECK(mid.fraction() < low.fraction() - 0.03);
  CHECK(high.fraction() < mid.fraction() - 0.1);
  CHECK(high.collisions > low.collisions);
}
