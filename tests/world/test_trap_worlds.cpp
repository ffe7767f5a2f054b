// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Trap worlds (generate_trap_world: box canyon, narrow gap) and the rover-navigation
// problem's `scenery` and `world_sequence` keys through the experiment runner.
#include <catch2/catch.hpp>

#include <any>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "lara/experiment/runner.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"

using namespace lara;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// True when p lies inside (or on) an obstacle of the layout.
bool blocked(const WorldLayout& w, const Eigen::Vector2d& p) {
  for (const Disc& d : w.obstacles) {
    if ((p - d.center).norm() <= d.radius) return true;
  }
  return false;
}

// The free intervals [lo, hi] of the vertical line x inside the bounds, sampled at the
// midpoints of cells `step` m long (so the points where a disc touches a wall, blocked or not
// by a rounding, are never sampled).
std::vector<std::pair<double, double>> free_intervals(const WorldLayout& w, double x, double step) {
  std::vector<std::pair<double, double>> out;
  bool in_free = false;
  const int n = static_cast<int>(std::round((w.upper.y() - w.lower.y()) / step));
  for (int i = 0; i < n; ++i) {
    const double y = w.lower.y() + (i + 0.5) * step;
    const bool free = !blocked(w, Eigen::Vector2d(x, y));
    if (free && !in_free) out.push_back({y, y});
    if (free) out.back().second = y;
    in_free = free;
  }
  return out;
}

WorldGeneratorParams without_clutter() {
  WorldGeneratorParams g;
  g.clutter = 0.0;
  return g;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("lara-test-trap-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  return dir;
}

// The first state (x, y) of a recorded trajectory file.
Eigen::Vector2d first_position(const fs::path& csv) {
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  REQUIRE(header.rfind("t,", 0) == 0);
  std::istringstream fields(row);
  std::string t, x, y;
  std::getline(fields, t, ',');
  std::getline(fields, x, ',');
  std::getline(fields, y, ',');
  REQUIRE(t == "0");
  return {std::stod(x), std::stod(y)};
}

std::string navigation_experiment(const std::string& problem_keys, const std::string& dir, int trials) {
  return "[experiment]\ntrials = " + std::to_string(trials) + "\nreplications = 2\nseed = 11\n"
         "[problem]\nname = \"rover-navigation\"\ntime_limit = 2\n" + problem_keys +
         "\n[agent]\nname = \"zero\"\n[output]\ndirectory = \"" + dir + "\"\nrecord = [" +
         (trials >= 4 ? "1, 2, 3, 4" : "1") + "]\n";
}

}  // namespace

TEST_CASE("trap worlds: valid, start left and goal right of the middle, deterministic per seed", "[unit]") {
  const WorldGeneratorParams g;  // 20 m x 20 m, clutter 0.1, free_radius 0.75
  for (const TrapKind kind : {TrapKind::BoxCanyon, TrapKind::NarrowGap}) {
    std::vector<WorldLayout> worlds;
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      INFO((kind == TrapKind::BoxCanyon ? "box canyon" : "narrow gap") << ", seed " << seed);
      const WorldLayout w = generate_trap_world(kind, g, seed);
      CHECK_NOTHROW(w.validate(g.free_radius));
      CHECK_NOTHROW(RoverWorld(w));  // room for the rover at start and goal
      CHECK(w.lower == Eigen::Vector2d(0.0, 0.0));
      CHECK(w.upper == g.size);
      CHECK(w.start.x() == 2.0);
      CHECK(std::abs(w.start.y() - 10.0) <= 2.0);
      CHECK(w.goal.x() == 18.0);
      CHECK(std::abs(w.goal.y() - 10.0) <= 2.0);
      CHECK(w.base.center == w.start);
      CHECK(w.sites.size() == 3u);
      CHECK(w.obstacle_density() >= g.clutter);  // trap discs plus the clutter
      // The same seed gives the same layout bit for bit.
      CHECK(generate_trap_world(kind, g, seed) == w);
      for (const WorldLayout& earlier : worlds) CHECK(earlier != w);
      worlds.push_back(w);
    }
  }
  CHECK(generate_trap_world(TrapKind::BoxCanyon, g, 3) != generate_trap_world(TrapKind::NarrowGap, g, 3));
  // Smaller than 12 m x 12 m is refused.
  WorldGeneratorParams small;
  small.size = Eigen::Vector2d(11.0, 20.0);
  CHECK_THROWS_WITH(generate_trap_world(TrapKind::NarrowGap, small, 0), Contains("at least [12, 12]"));
  // The smallest allowed terrain works for both.
  WorldGeneratorParams twelve;
  twelve.size = Eigen::Vector2d(12.0, 12.0);
  twelve.clutter = 0.05;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    CHECK_NOTHROW(generate_trap_world(TrapKind::BoxCanyon, twelve, seed).validate(twelve.free_radius));
    CHECK_NOTHROW(generate_trap_world(TrapKind::NarrowGap, twelve, seed).validate(twelve.free_radius));
  }
}

TEST_CASE("trap worlds: the box canyon blocks the straight line and is open towards the start", "[unit][box2d]") {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    INFO("seed " << seed);
    for (const WorldGeneratorParams& g : {without_clutter(), WorldGeneratorParams{}}) {
      const WorldLayout w = generate_trap_world(TrapKind::BoxCanyon, g, seed);
      const RoverWorld world(w);
      const double length = (w.goal - w.start).norm();
      const Eigen::Vector2d along = (w.goal - w.start) / length;
      const double hit = world.cast_ray(w.start, along, length);
      CHECK(hit < length - 1.0);  // something stands between start and goal
      if (g.clutter > 0.0) continue;
      // Only the canyon: the ray meets its back wall (45-60 % of the way, discs of 0.35 m).
      CHECK(hit >= 0.45 * length - 0.35 - 1e-9);
      CHECK(hit <= 0.6 * length);
      // Just in front of the back wall: walls to both sides within the half width (1.5-2.5 m),
      // and the way back to the start is free.
      const Eigen::Vector2d across(-along.y(), along.x());
      const Eigen::Vector2d inside = w.start + (hit - 0.5) * along;
      const double left = world.cast_ray(inside, across, 5.0), right = world.cast_ray(inside, -across, 5.0);
      CHECK(left >= 1.5 - 0.35 - 1e-9);
      CHECK(left <= 2.5);
      CHECK(right >= 1.5 - 0.35 - 1e-9);
      CHECK(right <= 2.5);
      CHECK(world.cast_ray(inside, -along, hit - 0.5) == Approx(hit - 0.5));  // nothing hit
      // The corners are closed: diagonal rays towards the back meet a wall within 4 m.
      CHECK(world.cast_ray(inside, (along + across).normalized(), 5.0) < 4.0);
      CHECK(world.cast_ray(inside, (along - across).normalized(), 5.0) < 4.0);
    }
  }
}

TEST_CASE("trap worlds: the narrow gap wall spans the terrain with exactly one gap", "[unit]") {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    for (const WorldGeneratorParams& g : {without_clutter(), WorldGeneratorParams{}}) {
      INFO("seed " << seed << ", clutter " << g.clutter);
      const WorldLayout w = generate_trap_world(TrapKind::NarrowGap, g, seed);
      const double step = 1e-3;
      const auto gaps = free_intervals(w, w.upper.x() / 2, step);
      REQUIRE(gaps.size() == 1u);
      const double width = gaps[0].second - gaps[0].first;
      CHECK(width >= 0.8 - 2 * step);
      CHECK(width <= 1.2 + 2 * step);
      CHECK(width > 2 * RoverWorldParams{}.rover.radius);  // wider than the rover
      const double centre = (gaps[0].first + gaps[0].second) / 2;
      CHECK(centre >= 5.0 - 2 * step);
      CHECK(centre <= w.upper.y() - 5.0 + 2 * step);
      // Beside the wall the line is free nearly everywhere (no clutter): the wall is where it says.
      if (g.clutter == 0.0) CHECK(free_intervals(w, w.upper.x() / 2 + 0.5, step).size() == 1u);
    }
  }
}

TEST_CASE("trap worlds: the scenery key picks the generator", "[unit]") {
  RoverNavigationProblem p;
  CHECK(p.scenery == WorldScenery::Random);
  CHECK(navigation_world(p, 4) == generate_world(p.world, 4));
  p.scenery = WorldScenery::BoxCanyon;
  CHECK(navigation_world(p, 4) == generate_trap_world(TrapKind::BoxCanyon, p.world, 4));
  p.scenery = WorldScenery::NarrowGap;
  CHECK(navigation_world(p, 4) == generate_trap_world(TrapKind::NarrowGap, p.world, 4));
  p.world.clutter = 0.2;
  CHECK(navigation_world(p, 4) == generate_trap_world(TrapKind::NarrowGap, p.world, 4));
  CHECK(navigation_world(p, 4) != generate_trap_world(TrapKind::NarrowGap, WorldGeneratorParams{}, 4));
}

TEST_CASE("trap worlds: a world sequence makes trial t cross the t-th world of the seed ranges", "[unit][box2d]") {
  const fs::path dir = fresh_dir("sequence");
  const ExperimentSpec spec = load_experiment(Config::parse_string(
      navigation_experiment("scenery = \"box-canyon\"\nworld_sequence = [[5, 2], [9, 1]]", dir.string(), 4),
      "sequence.toml"));
  const auto& p = std::any_cast<const RoverNavigationProblem&>(spec.problem->params);
  REQUIRE(p.world_sequence.rows() == 2);
  REQUIRE(p.scenery == WorldScenery::BoxCanyon);
  const std::uint64_t expected[] = {5, 6, 9, 5};  // cycling after three worlds
  for (int replication = 0; replication < 2; ++replication) {
    const std::vector<TrialRecord> rows = run_replication(spec, replication, nullptr, dir.string());
    REQUIRE(rows.size() == 4u);
    for (int t = 1; t <= 4; ++t) {
      INFO("replication " << replication << ", trial " << t);
      const Eigen::Vector2d start = first_position(trajectory_path(dir.string(), replication, t));
      const WorldLayout world = navigation_world(p, expected[t - 1]);
      // Box2D keeps positions in single precision.
      CHECK(start.x() == Approx(world.start.x()).margin(1e-5));
      CHECK(start.y() == Approx(world.start.y()).margin(1e-5));
      CHECK(world == generate_trap_world(TrapKind::BoxCanyon, p.world, expected[t - 1]));
    }
  }
  // The worlds differ (so the comparison above could tell them apart).
  CHECK(navigation_world(p, 5).start != navigation_world(p, 6).start);
  CHECK(navigation_world(p, 6).start != navigation_world(p, 9).start);
  CHECK(navigation_world(p, 5).start != navigation_world(p, 9).start);

  // The scenario itself: built for trial 1's world, switched by begin_trial.
  Scenario s = make_problem(spec.problem, replication_seed(spec, 0));
  REQUIRE(s.begin_trial);
  const auto* world = dynamic_cast<const RoverWorld*>(s.environment.get());
  REQUIRE(world != nullptr);
  CHECK(world->layout() == navigation_world(p, 5));
  for (int t = 1; t <= 7; ++t) {
    s.begin_trial(t);
    const std::uint64_t seeds[] = {5, 6, 9, 5, 6, 9, 5};
    CHECK(world->layout() == navigation_world(p, seeds[t - 1]));
  }
  fs::remove_all(dir);
}

TEST_CASE("trap worlds: bad world sequences are refused naming world_sequence", "[unit]") {
  const std::string dir = fresh_dir("bad").string();
  const auto load = [&](const std::string& keys) {
    return load_experiment(Config::parse_string(navigation_experiment(keys, dir, 2), "bad.toml"));
  };
  CHECK_NOTHROW(load("world_sequence = [[0, 3]]"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 2, 1]]"), Contains("world_sequence"));
  CHECK_THROWS_WITH(load("world_sequence = [[5.5, 2]]"), Contains("world_sequence") && Contains("first seed"));
  CHECK_THROWS_WITH(load("world_sequence = [[-1, 2]]"), Contains("world_sequence") && Contains("first seed"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 0]]"), Contains("world_sequence") && Contains("count"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 1.5]]"), Contains("world_sequence") && Contains("count"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 2]]\nworld_seed = 3"), Contains("world_sequence") && Contains("world_seed"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 2]]\nworld_file = \"w.json\""),
                    Contains("world_sequence") && Contains("world_file"));
  CHECK_THROWS_WITH(load("world_sequence = [[5, 2], [9]]"), Contains("world_sequence"));
  CHECK_THROWS_WITH(load("scenery = \"maze\""), Contains("scenery"));
  CHECK_THROWS_AS(load("world_sequence = [[5, 0]]"), std::invalid_argument);
}
