// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// SVG rendering of a world, a trajectory, rays and targets.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "lara/core/episode.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/world_svg.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The text of the <g class="..."> group.
std::string group(const std::string& svg, const std::string& name) {
  const auto begin = svg.find("<g class=\"" + name + "\">");
  if (begin == std::string::npos) return {};
  return svg.substr(begin, svg.find("</g>", begin) - begin);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("svg: the layout, a recorded trajectory, rays and targets are drawn", "[unit][box2d]") {
  WorldGeneratorParams g;
  g.clutter = 0.1;
  const WorldLayout w = generate_world(g, 4);
  RoverWorld env(w);
  NavigationTask task(env);
  SchemaAgent agent(env, MotorSchemaParams{}, 1);
  Rng rng(3);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  options.max_steps = 50;
  run_episode(env, task, agent, rng, options);

  WorldScene scene = current_scene(env);
  scene.trajectory = trajectory_points(rec);
  REQUIRE(scene.trajectory.size() == 51);
  CHECK((scene.trajectory.front() - w.start).norm() < 1e-5);  // Box2D stores floats
  REQUIRE(scene.rays.size() == 16);
  scene.rock_site = 1;
  SvgOptions opt;
  opt.title = "clutter <0.1> & seed 4";
  const std::string svg = world_svg(w, scene, opt);

  CHECK(svg.rfind("<?xml", 0) == 0);
  CHECK(svg.find("</svg>") != std::string::npos);
  CHECK_THAT(svg, Contains("<title>clutter &lt;0.1&gt; &amp; seed 4</title>"));
  CHECK(count(group(svg, "obstacles"), "<circle") == static_cast<int>(w.obstacles.size()));
  CHECK(count(group(svg, "sites"), "<circle") == 3);
  CHECK(count(group(svg, "sites"), "fill=\"#f2c14e\"") == 1);  // the rock's site
  CHECK(count(group(svg, "rays"), "<line") == 16);
  CHECK(count(group(svg, "trajectory"), "<polyline") == 1);
  CHECK(count(group(svg, "trajectory"), ",") == 51);  // one x,y pair per state
  CHECK(count(group(svg, "rover"), "<circle") == 1);
  // 20 m at 30 px/m plus 10 px margins.
  CHECK_THAT(svg, Contains("width=\"620.00\" height=\"620.00\""));

  // y is flipped: a point at world y = 0 is drawn at the bottom (610 px).
  WorldLayout simple;
  WorldScene one;
  one.trajectory = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(20.0, 20.0)};
  CHECK_THAT(world_svg(simple, one), Contains("points=\"10.00,610.00 610.00,10.00\""));

  opt.pixels_per_metre = 0.0;
  CHECK_THROWS_WITH(world_svg(w, scene, opt), Contains("pixels_per_metre"));
}

TEST_CASE("svg: the file is written atomically", "[unit]") {
  const std::string path = "/tmp/lara_test_svg_" + std::to_string(::getpid()) + ".svg";
  WorldLayout w;
  w.obstacles.push_back(Disc{Eigen::Vector2d(10.0, 10.0), 2.0});
  write_world_svg(path, w);
  const std::string text = slurp(path);
  CHECK(text == world_svg(w));
  CHECK(count(group(text, "obstacles"), "<circle") == 1);
  CHECK_FALSE(std::ifstream(path + ".tmp." + std::to_string(::getpid())).good());
  std::remove(path.c_str());
  // A directory that does not exist: std::runtime_error, nothing written.
  CHECK_THROWS_AS(write_world_svg("/nonexistent-dir/x.svg", w), std::runtime_error);
}
