// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Tasks posed in the rover world (rover_world.hpp): navigation from start to goal (thesis
/// ch. 5, the SINS problem) and the Mars-rover mission of finding a rock at one of the target
/// sites and bringing it to the base (thesis ch. 7). Both read only the state vector
/// (`RoverStateIndex`), so reward and termination are functions of (x, u, x').
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/task.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"

namespace lara {

/// Navigation task parameters (SPEC section 7). Fields, units and limits: the table below.
struct NavigationTaskParams {
  double goal_radius = 0.5;
  double progress_weight = 1.0;
  double time_penalty = 0.1;
  double collision_penalty = 1.0;
  double goal_reward = 10.0;
  int time_limit = 600;
  double start_heading = 0.0;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<NavigationTaskParams> {
  static constexpr const char* name = "navigation_task";
  static auto fields() {
    using P = NavigationTaskParams;
    return std::make_tuple(
        field("goal_radius", &P::goal_radius).above(0).unit("m").doc("the trial ends when |p - goal| <= goal_radius"),
        field("progress_weight", &P::progress_weight).min(0).unit("1/m").doc("reward per metre of progress towards the goal"),
        field("time_penalty", &P::time_penalty).min(0).unit("1/s").doc("reward -time_penalty per second"),
        field("collision_penalty", &P::collision_penalty).min(0).doc("reward -collision_penalty per collision"),
        field("goal_reward", &P::goal_reward).doc("added on reaching the goal"),
        field("time_limit", &P::time_limit).min(1).max(100000000).doc("decisions per trial (truncation)"),
        field("start_heading", &P::start_heading).unit("rad").doc("heading at the start"));
  }
};

/// From layout().start to layout().goal. Reward of a decision:
/// r = progress_weight * (d(x) - d(x')) - time_penalty * Delta
///     - collision_penalty * (c(x') - c(x)) + [goal reached] goal_reward,
/// with d the true distance to the goal and c the collision count. Terminal when the goal is
/// reached; the time limit truncates.
class NavigationTask final : public Task {
 public:
  /// Copies what it needs from `world` (goal, decision interval, start state); keeps no
  /// reference.
  NavigationTask(const RoverWorld& world, const NavigationTaskParams& params = {});

  /// The world's start state: at rest at layout().start, heading start_heading, no rock.
  void initial_state(Rng& rng, VectorRef x0) const override;
  /// The reward of the class comment (u is not used).
  double reward(const ConstVectorRef& x, const ConstVectorRef& u,
                const ConstVectorRef& x_next) const override;
  /// True within goal_radius of the goal.
  bool is_terminal(const ConstVectorRef& x_next) const override;
  /// Decisions per trial (default 600).
  int time_limit() const override { return params_.time_limit; }

  /// The validated parameters.
  const NavigationTaskParams& params() const noexcept { return params_; }
  /// The goal position, metres.
  const Eigen::Vector2d& goal() const noexcept { return goal_; }
  /// True distance from state x to the goal, metres.
  double distance_to_goal(const ConstVectorRef& x) const;

 private:
  NavigationTaskParams params_;
  Eigen::Vector2d goal_;
  Eigen::VectorXd start_;
  double dt_;
};

/// Mars-rover mission parameters (SPEC section 9). Fields, units and limits: the table below.
struct RoverMissionTaskParams {
  int rock_site = -1;
  double time_penalty = 0.1;
  double energy_weight = 0.1;
  double collision_penalty = 1.0;
  double pickup_reward = 5.0;
  double delivery_reward = 20.0;
  int time_limit = 3000;
  double start_heading = 0.0;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<RoverMissionTaskParams> {
  static constexpr const char* name = "mission_task";
  static auto fields() {
    using P = RoverMissionTaskParams;
    return std::make_tuple(
        field("rock_site", &P::rock_site).min(-1)
            .doc("the site that holds the rock; -1 draws it at each trial start from the sites' priors"),
        field("time_penalty", &P::time_penalty).min(0).unit("1/s").doc("reward -time_penalty per second"),
        field("energy_weight", &P::energy_weight).min(0).unit("1/m").doc("reward -energy_weight per metre driven"),
        field("collision_penalty", &P::collision_penalty).min(0).doc("reward -collision_penalty per collision"),
        field("pickup_reward", &P::pickup_reward).doc("added when the rock is picked up"),
        field("delivery_reward", &P::delivery_reward).doc("added when it is unloaded at the base"),
        field("time_limit", &P::time_limit).min(1).max(100000000).doc("decisions per trial (truncation)"),
        field("start_heading", &P::start_heading).unit("rad").doc("heading at the start"));
  }
};

/// Find the rock at one of the target sites, pick it up (by touching that site) and carry it to
/// the base (by touching the base): the world updates the rock's state, the task rewards it.
/// Reward of a decision: -time_penalty * Delta - energy_weight * |p' - p|
/// - collision_penalty * (c(x') - c(x)) + pickup_reward [picked up in this decision]
/// + delivery_reward [delivered in this decision]. Terminal when the rock is delivered.
class RoverMissionTask final : public Task {
 public:
  /// The world's layout must have at least one site with a positive total prior; a fixed
  /// rock_site must index a site. Copies what it needs; keeps no reference.
  RoverMissionTask(const RoverWorld& world, const RoverMissionTaskParams& params = {});

  /// Starts at layout().start at rest with the rock on its site (drawn from the priors unless
  /// fixed).
  void initial_state(Rng& rng, VectorRef x0) const override;
  /// The reward of the class comment (u is not used).
  double reward(const ConstVectorRef& x, const ConstVectorRef& u,
                const ConstVectorRef& x_next) const override;
  /// True once the rock is delivered (RockState::Delivered).
  bool is_terminal(const ConstVectorRef& x_next) const override;
  /// Decisions per trial (default 3000).
  int time_limit() const override { return params_.time_limit; }

  /// The validated parameters.
  const RoverMissionTaskParams& params() const noexcept { return params_; }
  /// The normalised prior over sites.
  const std::vector<double>& site_priors() const noexcept { return priors_; }

 private:
  RoverMissionTaskParams params_;
  std::vector<double> priors_;
  Eigen::VectorXd start_;
  double dt_;
};

/// What kind of world the `rover-navigation` problem generates.
enum class WorldScenery {
  Random,     ///< generate_world: obstacles scattered at the clutter level
  BoxCanyon,  ///< generate_trap_world(TrapKind::BoxCanyon), clutter added around the canyon
  NarrowGap,  ///< generate_trap_world(TrapKind::NarrowGap)
};

template <>
struct EnumNames<WorldScenery> {
  static constexpr std::array<std::pair<WorldScenery, const char*>, 3> values{
      {{WorldScenery::Random, "random"}, {WorldScenery::BoxCanyon, "box-canyon"}, {WorldScenery::NarrowGap, "narrow-gap"}}};
};

/// The keys of the `rover-navigation` problem's [problem] table: the world (generated, or
/// read from a world file), the rover world's parameters (sub-tables rover, physics, rays,
/// detector, odometry) and the navigation task.
///
/// **World sequences.** `world_sequence = [[first, count], ...]` makes trial t cross the t-th
/// world of the concatenated seed ranges first, first + 1, ..., first + count - 1 (cycling
/// when there are more trials): e.g. [[0, 100], [1000, 100]] is 100 training worlds, then 100
/// held-out test worlds, the same for every replication.
struct RoverNavigationProblem {
  std::string world_file;
  std::int64_t world_seed = -1;
  WorldScenery scenery = WorldScenery::Random;
  Eigen::MatrixXd world_sequence = Eigen::MatrixXd(0, 2);
  WorldGeneratorParams world;
  RoverWorldParams rover_world;
  NavigationTaskParams task;
};

template <>
struct ParamTraits<RoverNavigationProblem> {
  static constexpr const char* name = "rover_navigation";
  static auto fields() {
    using P = RoverNavigationProblem;
    return std::make_tuple(
        field("world_file", &P::world_file).doc("a JSON world file (relative to the working directory); empty: generate one"),
        field("world_seed", &P::world_seed).min(-1)
            .doc("seed of the generated world; -1: drawn from the problem's seed (each replication its own world)"),
        field("scenery", &P::scenery).doc("random: scattered obstacles; box-canyon, narrow-gap: a trap between start and goal"),
        field("world_sequence", &P::world_sequence)
            .doc("[[first seed, count], ...]: trial t crosses the t-th world of these seed ranges (empty: one world)"),
        field("world", &P::world).flatten(), field("rover_world", &P::rover_world).flatten(),
        field("task", &P::task).flatten());
  }
  /// World sequences are whole, non-negative seed ranges of generated worlds.
  static void check(const RoverNavigationProblem& p);
};

struct Scenario;

/// Sets the observation bounds of a rover world's scenario: the world's observation space,
/// except that the odometry estimate of the pose and the goal vector drift without bound.
void set_rover_observation_bounds(const RoverWorld& world, Scenario& s);

/// The layout of world seed `seed` of the problem's generator and scenery.
WorldLayout navigation_world(const RoverNavigationProblem& p, std::uint64_t seed);

}  // namespace lara
