// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The world layout: the seeded generator's guarantees and the JSON world file.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include "lara/core/rng.hpp"
#include "lara/sim/world.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string temp_path(const std::string& name) {
  return "/tmp/lara_test_world_" + std::to_string(::getpid()) + "_" + name;
}

// A small valid world as JSON text, to be broken in the validation tests.
std::string sample_json() {
  return R"({
    "format": "lara-world", "version": 1,
    "bounds": {"lower": [0, 0], "upper": [10, 8]},
    "start": [1, 1], "goal": [9, 7],
    "base": {"center": [1, 1], "radius": 0.8},
    "obstacles": [{"center": [5, 4], "radius": 1.0}, {"center": [7, 2], "radius": 0.5}],
    "sites": [{"center": [2, 6], "radius": 0.5, "prior": 0.25},
              {"center": [8, 5], "radius": 0.5, "prior": 0.75}]
  })";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("world generator: the same seed gives the same world, bit for bit", "[unit]") {
  WorldGeneratorParams p;
  p.clutter = 0.2;
  const WorldLayout a = generate_world(p, 17);
  const WorldLayout b = generate_world(p, 17);
  CHECK(a == b);
  CHECK(world_to_json(a) == world_to_json(b));
  const WorldLayout c = generate_world(p, 18);
  CHECK(a != c);
  // Golden values (computed once, pinned): a change of the generator's draws is noticed.
  CHECK(a.obstacles.size() == 27);
  CHECK(a.obstacles[0].center.x() == 1.9413743789568485);
  CHECK(a.obstacles[0].radius == 1.3839942574860489);
  CHECK(stream_id(world_to_json(a)) == 0x30d25c0407ba141fULL);  // FNV-1a of the file text
}

TEST_CASE("world generator: free start and goal, objects inside, no overlaps", "[unit]") {
  for (double clutter : {0.0, 0.05, 0.15, 0.3, 0.45}) {
    WorldGeneratorParams p;
    p.clutter = clutter;
    p.obstacle_gap = clutter <= 0.15 ? 0.3 : 0.0;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      CAPTURE(clutter, seed);
      const WorldLayout w = generate_world(p, seed);
      REQUIRE_NOTHROW(w.validate(p.free_radius));
      CHECK(w.lower == Eigen::Vector2d::Zero());
      CHECK(w.upper == p.size);
      CHECK((w.goal - w.start).norm() >= p.start_goal_separation);
      CHECK(w.base.center == w.start);
      REQUIRE(w.sites.size() == static_cast<std::size_t>(p.sites));
      double prior_sum = 0.0;
      for (const TargetSite& s : w.sites) {
        prior_sum += s.prior;
        CHECK(s.center.x() - s.radius >= 0);
        CHECK(s.center.y() + s.radius <= p.size.y());
      }
      CHECK(prior_sum == Approx(1.0).epsilon(1e-12));
      const double area = p.size.prod();
      const double max_disc = kPi * p.max_obstacle_radius * p.max_obstacle_radius;
      CHECK(w.obstacle_density() >= clutter);
      CHECK(w.obstacle_density() < clutter + max_disc / area);
      for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
        const Disc& o = w.obstacles[i];
        CHECK(o.radius >= p.min_obstacle_radius);
        CHECK(o.radius <= p.max_obstacle_radius);
        CHECK(o.center.x() - o.radius >= w.lower.x());
        CHECK(o.center.x() + o.radius <= w.upper.x());
        CHECK(o.center.y() - o.radius >= w.lower.y());
        CHECK(o.center.y() + o.radius <= w.upper.y());
        // Free start and goal: no obstacle within rover radius + margin of either.
        CHECK((o.center - w.start).norm() - o.radius >= p.free_radius);
        CHECK((o.center - w.goal).norm() - o.radius >= p.free_radius);
        for (const TargetSite& s : w.sites) CHECK((o.center - s.center).norm() - o.radius >= p.free_radius);
        for (std::size_t j = 0; j < i; ++j) {
          const Disc& q = w.obstacles[j];
          CHECK((o.center - q.center).norm() >= o.radius + q.radius + p.obstacle_gap);
        }
      }
      for (const Eigen::Vector2d& pt : {w.start, w.goal}) {
        CHECK(pt.x() - w.lower.x() >= p.free_radius);
        CHECK(w.upper.y() - pt.y() >= p.free_radius);
      }
    }
  }
}

TEST_CASE("world generator: impossible requests and bad parameters are reported", "[unit]") {
  WorldGeneratorParams p;
  p.start_goal_separation = 100.0;  // longer than the diagonal
  CHECK_THROWS_AS(generate_world(p, 0), std::runtime_error);
  CHECK_THROWS_WITH(generate_world(p, 0), Contains("goal"));

  WorldGeneratorParams packed;
  packed.size = Eigen::Vector2d(6.0, 6.0);
  packed.start_goal_separation = 3.0;
  packed.clutter = 0.5;
  packed.obstacle_gap = 0.5;
  packed.max_attempts = 50;
  CHECK_THROWS_WITH(generate_world(packed, 0), Contains("obstacle") && Contains("clutter 0.5"));

  WorldGeneratorParams bad;
  bad.clutter = 0.75;
  CHECK_THROWS_AS(generate_world(bad, 0), std::invalid_argument);
  CHECK_THROWS_WITH(bad.validate(), Contains("clutter") && Contains("0.75"));
  bad = WorldGeneratorParams{};
  bad.max_obstacle_radius = 0.25;
  CHECK_THROWS_WITH(bad.validate(), Contains("max_obstacle_radius") && Contains("0.25"));
  bad = WorldGeneratorParams{};
  bad.sites = -2;
  CHECK_THROWS_WITH(bad.validate(), Contains("sites") && Contains("-2"));
  bad = WorldGeneratorParams{};
  bad.free_radius = std::nan("");
  CHECK_THROWS_WITH(bad.validate(), Contains("free_radius"));
}

TEST_CASE("world file: write then read gives the same layout, bit for bit", "[unit]") {
  WorldGeneratorParams p;
  p.clutter = 0.15;
  const WorldLayout w = generate_world(p, 99);
  const std::string path = temp_path("roundtrip.json");
  write_world_file(path, w);
  const WorldLayout back = read_world_file(path);
  CHECK(back == w);
  CHECK(world_to_json(back) == world_to_json(w));
  std::remove(path.c_str());
  // No temporary file is left behind by the atomic write.
  CHECK_FALSE(std::ifstream(path + ".tmp." + std::to_string(::getpid())).good());

  const WorldLayout sample = world_from_json(sample_json());
  CHECK(sample.obstacles.size() == 2);
  CHECK(sample.sites[1].prior == 0.75);
  CHECK(sample.upper == Eigen::Vector2d(10, 8));
  CHECK(world_from_json(world_to_json(sample)) == sample);
}

TEST_CASE("world file: malformed documents name the key", "[unit]") {
  const std::string ok = sample_json();
  REQUIRE_NOTHROW(world_from_json(ok));

  CHECK_THROWS_AS(world_from_json("{ not json"), std::runtime_error);
  CHECK_THROWS_WITH(world_from_json("{ not json"), Contains("not valid JSON"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("goal": [9, 7],)", "")),
                    Contains("'goal'") && Contains("missing"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("radius": 0.5, "prior": 0.25)",
                                             R"("r": 0.5, "prior": 0.25)")),
                    Contains("sites[0].radius") && Contains("missing"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("radius": 1.0})", R"("radius": "big"})")),
                    Contains("obstacles[0].radius") && Contains("number") && Contains("\"big\""));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("start": [1, 1])", R"("start": [1])")),
                    Contains("'start'") && Contains("[1]"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("version": 1)", R"("version": 2)")),
                    Contains("version") && Contains("2"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("format": "lara-world")", R"("format": "x")")),
                    Contains("format") && Contains("\"x\""));
  CHECK_THROWS_AS(world_from_json(replaced(ok, R"("radius": 1.0})", R"("radius": null})")),
                  std::runtime_error);
  // A deeply nested value is shown elided, not dumped whole (that recursed into a stack
  // overflow; found by tests/fuzz/fuzz_world.cpp).
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  CHECK_THROWS_WITH(world_from_json(deep), Contains("'<document>' must be an object, got [[[") && Contains("..."));
  CHECK_THROWS_WITH(world_from_json(R"({"format": )" + deep + "}"), Contains("'format'") && Contains("[[[..."));

  CHECK_THROWS_AS(read_world_file(temp_path("does-not-exist.json")), std::runtime_error);
  CHECK_THROWS_WITH(read_world_file(temp_path("does-not-exist.json")),
                    Contains("does-not-exist.json"));
}

TEST_CASE("world file: invalid contents are std::invalid_argument naming field and value",
          "[unit]") {
  const std::string ok = sample_json();
  // Out-of-bounds obstacle.
  const std::string out = replaced(ok, R"({"center": [7, 2], "radius": 0.5})",
                                   R"({"center": [9.8, 2], "radius": 0.5})");
  CHECK_THROWS_AS(world_from_json(out), std::invalid_argument);
  CHECK_THROWS_WITH(world_from_json(out), Contains("obstacles[1]") && Contains("9.8") &&
                                              Contains("outside the bounds"));
  // Start inside an obstacle.
  const std::string overlap = replaced(ok, R"("start": [1, 1])", R"("start": [5.5, 4])");
  CHECK_THROWS_WITH(world_from_json(overlap), Contains("world.start") && Contains("5.5") &&
                                                  Contains("overlaps world.obstacles[0]"));
  // Bad numbers.
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("radius": 1.0})", R"("radius": -1.0})")),
                    Contains("obstacles[0].radius") && Contains("-1"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("prior": 0.25)", R"("prior": -0.25)")),
                    Contains("sites[0].prior") && Contains("-0.25"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("upper": [10, 8])", R"("upper": [-10, 8])")),
                    Contains("bounds") && Contains("-10"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("goal": [9, 7])", R"("goal": [11, 7])")),
                    Contains("world.goal") && Contains("11"));
  CHECK_THROWS_WITH(world_from_json(replaced(ok, R"("center": [2, 6])", R"("center": [5, 4])")),
                    Contains("sites[0].center") && Contains("inside world.obstacles[0]"));

  // The free radius of a rover: start 0.5 m from the obstacle surface is too close for 0.6.
  WorldLayout w = world_from_json(ok);
  w.start = Eigen::Vector2d(5.0, 5.5);
  CHECK_NOTHROW(w.validate(0.375));
  CHECK_THROWS_WITH(w.validate(0.625), Contains("world.start") && Contains("free radius 0.625"));
  // Writing an invalid layout fails before touching the file system.
  w.obstacles[0].radius = std::nan("");
  CHECK_THROWS_AS(write_world_file(temp_path("never.json"), w), std::invalid_argument);
  CHECK_FALSE(std::ifstream(temp_path("never.json")).good());
}
