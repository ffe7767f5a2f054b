// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// RoverWorld's private state, shared by the files that implement it (private to src/, so Box2D
// stays out of include/):
//   rover_world.cpp    construction, reset and step orchestration, the state vector;
//   rover_physics.cpp  the Box2D world, the velocity servo, stepping, collision counting;
//   rover_sensors.cpp  range rays, target detector, odometry, the observation layout and space;
//   rover_mission.cpp  rock pickup and delivery.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <box2d/box2d.h>

#include "lara/sim/ray_caster.hpp"
#include "lara/sim/rover_world.hpp"

namespace lara::detail {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

// Fixture tags (b2FixtureUserData::pointer): kind in the high bits, index in the low ones.
enum class Tag : std::uintptr_t { Rover = 1, Wall = 2, Obstacle = 3, Site = 4, Base = 5 };
inline constexpr std::uintptr_t kIndexBits = 24;

inline std::uintptr_t make_tag(Tag kind, std::size_t index = 0) {
  return (static_cast<std::uintptr_t>(kind) << kIndexBits) | static_cast<std::uintptr_t>(index);
}
inline Tag tag_kind(const b2Fixture* f) {
  return static_cast<Tag>(const_cast<b2Fixture*>(f)->GetUserData().pointer >> kIndexBits);
}
inline int tag_index(const b2Fixture* f) {
  return static_cast<int>(const_cast<b2Fixture*>(f)->GetUserData().pointer &
                          ((std::uintptr_t{1} << kIndexBits) - 1));
}

}  // namespace lara::detail

namespace lara {

struct RoverWorld::Impl final : public b2ContactListener {
  WorldLayout layout;
  RoverWorldParams params;
  BoxSpace states, actions, observations;
  RoverObservationLayout obs;
  Eigen::Matrix2Xd ray_units;  // (cos, sin) of each ray offset
  AnalyticRayCaster caster;
  double h;                    // physics step, s

  std::unique_ptr<b2World> world;
  b2Body* rover = nullptr;          // owned by `world`
  b2Fixture* rover_fixture = nullptr;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(RoverStateIndex::size);
  long long steps = 0;              // decisions since reset
  int substep = 0;                  // physics step within the current decision
  double collisions_at_reset = 0.0;
  std::vector<CollisionEvent> events;
  std::size_t events_before_step = 0;
  int rock_site = -1;
  RockState rock = RockState::OnSite;

  Rng ray_rng, detector_rng, odometry_rng;
  Eigen::Vector3d odometry = Eigen::Vector3d::Zero();
  Eigen::Vector2d odometry_velocity = Eigen::Vector2d::Zero();
  double heading_error = 0.0;

  Eigen::Matrix2Xd directions;  // scratch: the fan at the current heading
  Eigen::VectorXd ranges;       // scratch

  // rover_world.cpp
  Impl(WorldLayout l, const RoverWorldParams& p);
  ~Impl() override = default;
  Eigen::VectorXd start_state(double heading, int site) const;
  void reset(const ConstVectorRef& s, Rng& rng);
  void update_state();
  void step(const ConstVectorRef& u_in);

  // rover_physics.cpp
  void build_world(const Eigen::VectorXd& s);
  // Velocity servo with bounded acceleration, applied before each physics step.
  void drive(const Eigen::Vector2d& u);
  // The physics steps of one decision under the servo towards u.
  void run_substeps(const Eigen::Vector2d& u);
  // b2ContactListener: one collision per begin of a non-sensor contact of the rover.
  void BeginContact(b2Contact* contact) override;

  // rover_sensors.cpp
  // The observation layout, the ray fan and the observation space.
  void init_sensors();
  void update_odometry(double dx, double dy);
  void fan_directions(double heading);
  double box2d_ray(const Eigen::Vector2d& origin, double dx, double dy, double max_range) const;
  void true_ranges(const Eigen::Matrix2Xd& dirs, Eigen::Ref<Eigen::VectorXd> out) const;
  void observe(VectorRef z);

  // rover_mission.cpp
  // Picks up and unloads the rock through the sensor contacts of the rover.
  void check_sensors();
};

}  // namespace lara
