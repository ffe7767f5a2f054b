// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The layout of a rover world (SPEC section 6, "Box2D world"; thesis ch. 5 and 7): a
/// rectangular terrain bounded by walls, static circular obstacles, target sites, a base
/// station, and the start and goal of a navigation trial. A layout is plain data: it comes from
/// the seeded generator (`generate_world`) or from a JSON world file (`read_world_file`), and
/// `RoverWorld` (rover_world.hpp) turns it into a Box2D simulation.
///
/// **World file** (JSON, every key required; lengths in metres):
///
///     {
///       "format": "lara-world", "version": 1,
///       "bounds": {"lower": [0, 0], "upper": [20, 20]},
///       "start": [2, 3], "goal": [17, 16],
///       "base": {"center": [2, 3], "radius": 1},
///       "obstacles": [{"center": [8, 9], "radius": 1.2}, ...],
///       "sites": [{"center": [5, 14], "radius": 0.5, "prior": 0.4}, ...]
///     }
///
/// A malformed file (unreadable, not JSON, a missing key, a value of the wrong type) throws
/// std::runtime_error naming the key path and the value found; a well-formed file whose
/// contents are invalid (see `WorldLayout::validate`) throws std::invalid_argument naming the
/// field and the value.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/params.hpp"

namespace lara {

/// A disc: an obstacle or the base station.
struct Disc {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< metres
  double radius = 1.0;                               ///< metres; > 0
  friend bool operator==(const Disc& a, const Disc& b) {
    return a.center == b.center && a.radius == b.radius;
  }
  friend bool operator!=(const Disc& a, const Disc& b) { return !(a == b); }
};

/// A target site: a place that may hold the rock of the Mars-rover mission (thesis ch. 7),
/// with the prior probability of holding it ("satellite images").
struct TargetSite {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< metres
  double radius = 0.5;                               ///< metres; > 0
  double prior = 1.0;  ///< unnormalised prior weight of holding the rock; >= 0
  friend bool operator==(const TargetSite& a, const TargetSite& b) {
    return a.center == b.center && a.radius == b.radius && a.prior == b.prior;
  }
  friend bool operator!=(const TargetSite& a, const TargetSite& b) { return !(a == b); }
};

/// Everything static about a world. Plain data; check it with `validate`.
struct WorldLayout {
  Eigen::Vector2d lower{0.0, 0.0};    ///< lower-left corner of the walls, metres
  Eigen::Vector2d upper{20.0, 20.0};  ///< upper-right corner, metres; > lower
  std::vector<Disc> obstacles;        ///< static circular obstacles (may overlap in a file)
  std::vector<TargetSite> sites;      ///< target sites (sensor regions, never obstacles)
  Disc base{Eigen::Vector2d(2.0, 2.0), 1.0};  ///< the base station (a sensor region)
  Eigen::Vector2d start{2.0, 2.0};    ///< start of a navigation trial, metres
  Eigen::Vector2d goal{18.0, 18.0};   ///< goal of a navigation trial, metres

  /// Throws std::invalid_argument naming the first bad field and its value unless: the bounds
  /// are finite with lower < upper; every obstacle, site and the base has a finite centre and a
  /// positive finite radius and lies wholly inside the bounds; site priors are finite and >= 0;
  /// start and goal are at least `free_radius` (metres, >= 0; default 0) from every wall and
  /// from the surface of every obstacle ("overlapping start"); and no site centre lies inside an
  /// obstacle.
  void validate(double free_radius = 0.0) const;

  /// Area of the bounds, m^2.
  double area() const { return (upper - lower).prod(); }
  /// Total obstacle area over the bounds' area (overlaps counted twice): the clutter level.
  double obstacle_density() const;

  friend bool operator==(const WorldLayout& a, const WorldLayout& b);
  friend bool operator!=(const WorldLayout& a, const WorldLayout& b) { return !(a == b); }
};

/// Parameters of the seeded world generator. Defaults: a 20 m x 20 m terrain at clutter 0.1
/// (about 12 obstacles), three target sites. Fields, units and limits: the table below.
/// Obstacles are added until their area reaches clutter * terrain area, so the achieved density
/// exceeds it by at most one obstacle; exceeding max_attempts for one object throws
/// std::runtime_error (the clutter is too high for the terrain).
struct WorldGeneratorParams {
  Eigen::Vector2d size{20.0, 20.0};
  double clutter = 0.1;
  double min_obstacle_radius = 0.5;
  double max_obstacle_radius = 1.5;
  double obstacle_gap = 0.0;
  int sites = 3;
  double site_radius = 0.5;
  double base_radius = 1.0;
  double start_goal_separation = 14.0;
  double free_radius = 0.75;
  int max_attempts = 2000;
  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;
};

template <>
struct ParamTraits<WorldGeneratorParams> {
  static constexpr const char* name = "world_generator";
  static auto fields() {
    using P = WorldGeneratorParams;
    return std::make_tuple(
        field("size", &P::size).above(0).unit("m").doc("terrain size (lower corner at the origin)"),
        field("clutter", &P::clutter).min(0).max(0.5).doc("obstacle area density to reach (total obstacle area / terrain area)"),
        field("min_obstacle_radius", &P::min_obstacle_radius).above(0).unit("m").doc("obstacle radii are uniform in [min, max]"),
        field("max_obstacle_radius", &P::max_obstacle_radius).above(0).unit("m").doc(">= min_obstacle_radius"),
        field("obstacle_gap", &P::obstacle_gap).min(0).unit("m").doc("smallest gap between two obstacles (0: they may touch)"),
        field("sites", &P::sites).min(0).max(1000).doc("number of target sites"),
        field("site_radius", &P::site_radius).above(0).unit("m").doc("radius of a target site"),
        field("base_radius", &P::base_radius).above(0).unit("m").doc("radius of the base station, centred on the start"),
        field("start_goal_separation", &P::start_goal_separation).min(0).unit("m").doc("smallest distance between start and goal"),
        field("free_radius", &P::free_radius).above(0).unit("m")
            .doc("no obstacle and no wall within this of start, goal and every site centre (rover radius + margin)"),
        field("max_attempts", &P::max_attempts).min(1).max(100000000).doc("rejection-sampling budget per placed object"));
  }
  /// The radii and free space must fit the terrain.
  static void check(const WorldGeneratorParams& p);
};

/// Generates a world from `seed`: the same parameters and seed give the same layout, bit for
/// bit, on every platform (lara::Rng). Placement order: start and goal as a pair (each uniform
/// at free_radius from the walls, redrawn together until they are start_goal_separation
/// apart), the base (centred on the start), the sites (uniform, free_radius from the walls and at least 2 * free_radius
/// from start, goal and each other), then obstacles: radii are drawn uniform in the range until
/// their area reaches the clutter target, and placed largest first (the obstacle list is in
/// that order), each centre uniform wholly inside the bounds and rejected when closer than
/// r + free_radius to start, goal or a site centre, or closer than r_i + r_j + obstacle_gap to
/// another obstacle. Site priors
/// are uniform in [0.2, 1] normalised to sum 1. The result satisfies
/// `WorldLayout::validate(free_radius)`.
WorldLayout generate_world(const WorldGeneratorParams& params, std::uint64_t seed);

/// Worlds built around a trap for a reactive navigator (thesis ch. 5: where fixed motor
/// schemas fail). Both put the start near the middle of the left wall and the goal near the
/// middle of the right wall (each offset by up to 2 m vertically), so the straight line between
/// them meets the trap.
enum class TrapKind {
  BoxCanyon,  ///< a U of touching discs between start and goal, open towards the start
  NarrowGap,  ///< a wall of touching discs across the terrain with one gap 0.8-1.2 m wide
};

template <>
struct EnumNames<TrapKind> {
  static constexpr std::array<std::pair<TrapKind, const char*>, 2> values{
      {{TrapKind::BoxCanyon, "box-canyon"}, {TrapKind::NarrowGap, "narrow-gap"}}};
};

/// A trap world from `seed` (the same seed gives the same layout bit for bit). The trap is made
/// of overlapping discs of radius 0.35 m, centres 0.6 m apart (no gap between them). Box canyon: back wall across the start-goal line at 45-60 % of the way, 3-5 m
/// wide, side walls 2-3.5 m long towards the start. Narrow gap: a wall across the whole height at
/// the middle of the terrain, the gap's centre uniform in [5 m, height - 5 m]. The generator's
/// `clutter` then adds obstacles as `generate_world` does (radii, largest first), kept
/// `free_radius` from start, goal, sites and the trap's discs and out of the canyon's inside;
/// the sites are placed as `generate_world` places them, also clear of the trap. `size` must be
/// at least 12 m x 12 m. Satisfies `WorldLayout::validate(free_radius)`.
WorldLayout generate_trap_world(TrapKind kind, const WorldGeneratorParams& params, std::uint64_t seed);

/// True when a disc of radius `clearance` can move from the layout's start to its goal without
/// touching an obstacle or a wall: a flood fill over a grid of `cell`-metre cells (> 0), a cell
/// free when its centre is more than `clearance` from every wall and obstacle surface. The grid
/// errs towards "unreachable" only in passages narrower than 2 * clearance + cell. The oracle
/// for "could any navigator solve this world".
bool goal_reachable(const WorldLayout& layout, double clearance, double cell = 0.05);

/// The layout as a JSON world file (see the file comment); doubles are written so that they
/// read back bit for bit.
std::string world_to_json(const WorldLayout& layout);
/// Parses and validates a JSON world (validate with free_radius 0): std::runtime_error for a
/// malformed document, std::invalid_argument for invalid contents, each naming the key.
WorldLayout world_from_json(const std::string& text);
/// Writes `world_to_json(layout)` to `path` atomically (complete or absent).
void write_world_file(const std::string& path, const WorldLayout& layout);
/// Reads a world file; errors as world_from_json, plus std::runtime_error naming the path
/// when it cannot be read.
WorldLayout read_world_file(const std::string& path);

}  // namespace lara
