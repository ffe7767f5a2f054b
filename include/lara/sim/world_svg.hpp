// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// SVG rendering of a rover world (SPEC section 6): walls, obstacles, target sites, the base,
/// start and goal, with an optional trajectory, odometry estimate, sensor rays, collision marks
/// and the rover itself. World y points up; the SVG is flipped accordingly.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/trajectory.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"

namespace lara {

/// What is drawn over the layout. All positions in metres, world frame.
struct WorldScene {
  std::vector<Eigen::Vector2d> trajectory;  ///< true path, drawn as a polyline
  std::vector<Eigen::Vector2d> estimate;    ///< e.g. the odometry estimate, dashed polyline
  std::vector<RaySegment> rays;             ///< sensor rays (hits end in a dot)
  std::vector<Eigen::Vector2d> collisions;  ///< collision points, drawn as crosses
  std::optional<Eigen::Vector2d> rover;     ///< the rover's position, if drawn
  double rover_radius = 0.25;               ///< metres
  int rock_site = -1;                       ///< site drawn as holding the rock, -1 for none
};

/// Drawing options. Fields, units and limits: the table below.
struct SvgOptions {
  double pixels_per_metre = 30.0;
  double margin = 10.0;
  std::string title;
};

template <>
struct ParamTraits<SvgOptions> {
  static constexpr const char* name = "svg";
  static auto fields() {
    using P = SvgOptions;
    return std::make_tuple(field("pixels_per_metre", &P::pixels_per_metre).above(0).max(1e6).doc("scale"),
                           field("margin", &P::margin).min(0).max(1e6).unit("px").doc("space around the bounds"),
                           field("title", &P::title).doc("optional <title> (escaped)"));
  }
};

/// The layout and scene as a standalone SVG document. Options are validated.
std::string world_svg(const WorldLayout& layout, const WorldScene& scene = {},
                      const SvgOptions& options = {});
/// Writes world_svg(...) to `path` atomically (complete or absent).
void write_world_svg(const std::string& path, const WorldLayout& layout,
                     const WorldScene& scene = {}, const SvgOptions& options = {});

/// The (x, y) positions of a recorded trial, taking columns `x_index` and `y_index` of the
/// states (defaults: the rover state's x and y).
std::vector<Eigen::Vector2d> trajectory_points(const TrajectoryRecorder& recorder,
                                               Eigen::Index x_index = RoverStateIndex::x,
                                               Eigen::Index y_index = RoverStateIndex::y);

/// The world's current rover, rays, collisions and rock as a scene (no trajectory).
WorldScene current_scene(const RoverWorld& world);

}  // namespace lara
