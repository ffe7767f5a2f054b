// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The Mars-rover problem (SPEC section 9, thesis ch. 7): in the Box2D rover world a rock lies
/// at one of several target sites, drawn at each trial start from the sites' priors (the
/// "satellite images"); the rover must find it, pick it up by touching its site and bring it
/// to the base, spending little energy and avoiding obstacles. What the rover senses is the
/// rover world's: a drifting odometry estimate of its position, range rays, whether it carries
/// the rock, and one detection flag per site from a detector with a horizon whose reliability
/// falls with distance (`TargetDetectorParams`).
///
/// **Energy** of a decision: energy_weight * (metres driven) + time_penalty * (seconds), the
/// terms of `RoverMissionTask` (driving and a constant power draw). The reward of a decision is
/// minus its energy, minus collision_penalty per collision, plus delivery_reward when the rock
/// reaches the base; the trial ends there (success) or at the time limit.
///
/// **Scenarios** (20 m x 20 m, base and start at (10, 2) unless said, sites of radius 0.5 m;
/// site 0 is the lower-left one):
/// * collinear: sites at (10, 8) and (10, 15), on the line from the base (the trivial case);
/// * triangle: base at (10, 18), sites at (6, 4) and (16, 11): the nearer one (site 1) lies
///   off the way to the farther, and the 90 % prior sits on the farther;
/// * cluttered: sites at (4, 10), (15, 11) and (9, 17) among 14 obstacles.
/// Priors: `equal`, or `lower-left-90` (0.9 on site 0, the rest shared evenly).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/episode.hpp"
#include "lara/core/params.hpp"
#include "lara/core/trajectory.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"

namespace lara {

/// The built-in layouts of the `mars-rover` problem (the file comment).
enum class MarsScenario { Collinear, Triangle, Cluttered };
/// The built-in priors over the sites.
enum class MarsPrior { Equal, LowerLeft90 };

template <>
struct EnumNames<MarsScenario> {
  static constexpr std::array<std::pair<MarsScenario, const char*>, 3> values{
      {{MarsScenario::Collinear, "collinear"}, {MarsScenario::Triangle, "triangle"}, {MarsScenario::Cluttered, "cluttered"}}};
};

template <>
struct EnumNames<MarsPrior> {
  static constexpr std::array<std::pair<MarsPrior, const char*>, 2> values{
      {{MarsPrior::Equal, "equal"}, {MarsPrior::LowerLeft90, "lower-left-90"}}};
};

/// The layout of a built-in scenario with a built-in prior (validated).
WorldLayout mars_rover_world(MarsScenario scenario, MarsPrior prior);

/// The mission's task parameters with the Mars-rover defaults: energy 1 per metre and 0.2 per
/// second, collisions -5, delivery +100, no pick-up bonus, 3000 decisions (300 s).
RoverMissionTaskParams mars_rover_task_defaults();

/// The keys of the `mars-rover` problem's [problem] table.
struct MarsRoverProblem {
  MarsScenario scenario = MarsScenario::Triangle;
  MarsPrior prior = MarsPrior::Equal;
  std::string world_file;
  RoverWorldParams rover_world;
  RoverMissionTaskParams task = mars_rover_task_defaults();
};

template <>
struct ParamTraits<MarsRoverProblem> {
  static constexpr const char* name = "mars_rover";
  static auto fields() {
    using P = MarsRoverProblem;
    return std::make_tuple(
        field("scenario", &P::scenario).doc("collinear, triangle or cluttered (the built-in layouts; see docs/results-chapter7.md)"),
        field("prior", &P::prior).doc("equal, or lower-left-90: 0.9 on site 0"),
        field("world_file", &P::world_file)
            .doc("a JSON world file (relative to the working directory) replacing scenario and prior; its sites' priors are used"),
        field("rover_world", &P::rover_world).flatten(), field("task", &P::task).flatten());
  }
};

/// What agents of the Mars-rover mission know of it (a Scenario fact): the map from the
/// satellite images, the detector's model and the cost of energy.
struct MarsRoverMission {
  std::vector<Eigen::Vector2d> sites;  ///< site centres, metres
  std::vector<double> site_radii;      ///< metres
  std::vector<double> priors;          ///< normalised prior of each site holding the rock
  Eigen::Vector2d base = Eigen::Vector2d::Zero();
  double base_radius = 1.0;
  Eigen::Vector2d lower = Eigen::Vector2d::Zero(), upper = Eigen::Vector2d::Zero();  ///< walls
  std::vector<Disc> obstacles;  ///< the known obstacles of the map
  TargetDetectorParams detector;
  double rover_radius = 0.25;
  double max_speed = 1.0;
  double decision_interval = 0.1;
  double energy_per_metre = 1.0;   ///< the task's energy_weight
  double energy_per_second = 0.2;  ///< the task's time_penalty
  double collision_penalty = 5.0;
  double delivery_reward = 100.0;

  /// The fact of a world and its task.
  static MarsRoverMission of(const RoverWorld& world, const RoverMissionTask& task);
};

/// Per-trial figures of a mission: delivered (1 or 0), energy (the file comment's), collisions,
/// time (seconds), path_length (metres driven) and rock_site (where the rock lay), from the
/// recorded true states.
std::vector<double> mars_rover_metrics(const MarsRoverMission& mission, const TrajectoryRecorder& trajectory,
                                       const EpisodeResult& result);

}  // namespace lara
