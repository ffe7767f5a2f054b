// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Motor schemas (after Arkin 1989; the control module of SINS, SPEC section 7, thesis ch. 5):
/// each schema maps the sensation to a 2-D vector in the world frame, in units of the rover's
/// maximum speed, and their sum is the velocity command.
/// * move-to-goal: goal_gain times the unit vector towards the (estimated) goal;
/// * avoid-static-obstacle: for each range ray whose clearance c = range - rover radius is
///   below the sphere of influence S, obstacle_gain * (S - c) / S (at most obstacle_gain)
///   pointing away from the ray's direction;
/// * noise: noise_gain times a random unit vector, redrawn every noise_persistence decisions.
/// `SchemaAgent` applies the sum with fixed parameters: the reactive baseline of SINS.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/rng.hpp"
#include "lara/sim/rover_world.hpp"

namespace lara {

struct Scenario;

/// Why an agent that drives the rover by its observation layout cannot act in `s` ("" when it
/// can): it needs a rover world and the rover's whole sensation. The requirement of every
/// navigation agent's registry entry.
std::string rover_agent_requirement(const Scenario& s);

/// The schema parameters (the "output" vector that SINS adapts). Defaults are those of the
/// fixed baseline, chosen on low-clutter worlds (docs/world.md). Fields, units and limits: the
/// table below.
struct MotorSchemaParams {
  double goal_gain = 1.0;
  double obstacle_gain = 0.5;
  double sphere_of_influence = 1.0;
  double noise_gain = 0.3;
  int noise_persistence = 20;
  /// Throws std::invalid_argument naming the first bad field and value.
  void validate() const;
};

template <>
struct ParamTraits<MotorSchemaParams> {
  static constexpr const char* name = "motor_schemas";
  static auto fields() {
    using P = MotorSchemaParams;
    return std::make_tuple(
        field("goal_gain", &P::goal_gain).min(0).unit("max speed").doc("move-to-goal magnitude"),
        field("obstacle_gain", &P::obstacle_gain).min(0).unit("max speed").doc("avoid-static-obstacle magnitude per ray"),
        field("sphere_of_influence", &P::sphere_of_influence).above(0).unit("m").doc("clearance within which obstacles repel"),
        field("noise_gain", &P::noise_gain).min(0).unit("max speed").doc("noise magnitude"),
        field("noise_persistence", &P::noise_persistence).min(1).max(1000000).doc("decisions a noise direction is held"));
  }
};

/// Move-to-goal: gain * to_goal / |to_goal| (zero when to_goal is zero).
Eigen::Vector2d move_to_goal(const Eigen::Vector2d& to_goal, double gain);

/// Avoid-static-obstacle from a ray fan: ranges[i] (metres, from the rover centre) along the
/// unit directions.col(i); see the file comment for the magnitude.
Eigen::Vector2d avoid_obstacles(const Eigen::Ref<const Eigen::VectorXd>& ranges,
                                const Eigen::Ref<const Eigen::Matrix2Xd>& directions,
                                double rover_radius, double gain, double sphere_of_influence);

/// The noise schema: a random direction held for `persistence` calls.
class NoiseSchema {
 public:
  /// Draws from `rng` (copied; the schema owns its stream).
  NoiseSchema(double gain, int persistence, Rng rng);
  /// The next noise vector (a new direction every `persistence` calls).
  Eigen::Vector2d next();
  /// Restarts the persistence count (the next call draws a new direction).
  void restart() noexcept { age_ = 0; }
  /// Changes gain and persistence (validated), keeping the random stream and current direction.
  void set_parameters(double gain, int persistence);
  /// The random stream's state (for saving an agent between trials).
  Rng::State stream_state() const noexcept { return rng_.state(); }
  /// Continues the stream of a state taken with stream_state().
  void set_stream_state(const Rng::State& state) { rng_.set_state(state); }

 private:
  double gain_;
  int persistence_;
  int age_ = 0;
  Eigen::Vector2d direction_ = Eigen::Vector2d::Zero();
  Rng rng_;
};

/// The summed schemas over a rover observation: the vector command in the world frame, in
/// units of max speed, and its translation into the rover's action.
class MotorSchemaController {
 public:
  /// Copies the observation layout (ray offsets, range, drive) of the world it will drive.
  MotorSchemaController(const RoverObservationLayout& layout, const MotorSchemaParams& params,
                        Rng noise_rng);
  /// The summed schema vector for sensation z (draws noise).
  Eigen::Vector2d vector(const ConstVectorRef& z);
  /// Writes the action for sensation z: holonomic u = max_speed * v (the world clamps its
  /// norm); differential drive u = (max_speed * min(1, |v|) * max(0, cos e),
  /// clamp(turn_gain * e, +-max_turn_rate)),
  /// e the angle from the estimated heading to v, turn_gain = 2 per second.
  void act(const ConstVectorRef& z, VectorRef u);
  /// Starts a trial (restarts the noise persistence).
  void restart() noexcept { noise_.restart(); }
  /// The current schema parameters.
  const MotorSchemaParams& params() const noexcept { return params_; }
  /// Changes the schema parameters (validated); SINS adapts them every decision.
  void set_params(const MotorSchemaParams& params);
  /// The noise schema's random stream (for saving an agent between trials).
  Rng::State noise_state() const noexcept { return noise_.stream_state(); }
  /// Continues the noise schema's stream from a state taken with noise_state().
  void set_noise_state(const Rng::State& state) { noise_.set_stream_state(state); }

 private:
  RoverObservationLayout layout_;
  MotorSchemaParams params_;
  NoiseSchema noise_;
  Eigen::Matrix2Xd units_;       // (cos, sin) of the ray offsets
  Eigen::Matrix2Xd directions_;  // scratch: the fan at the estimated heading
};

/// The reactive motor-schema agent: fixed parameters, s = z (thesis table 2, "reactive").
class SchemaAgent final : public Agent {
 public:
  /// Reads the observation layout from `world` (no reference kept); the noise schema draws
  /// from stream "noise" of `seed`.
  SchemaAgent(const RoverWorld& world, const MotorSchemaParams& params = {},
              std::uint64_t seed = 0);
  /// The same from the observation layout of the world it will drive.
  SchemaAgent(const RoverObservationLayout& layout, const MotorSchemaParams& params = {}, std::uint64_t seed = 0);
  /// Restarts the noise persistence and acts on z.
  void start(const ConstVectorRef& z, VectorRef u) override;
  /// Acts on z (the reward is ignored: the parameters are fixed).
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  /// Nothing to learn.
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "motor-schemas".
  std::string name() const override { return "motor-schemas"; }
  /// The controller (parameters, layout).
  const MotorSchemaController& controller() const noexcept { return controller_; }

 private:
  MotorSchemaController controller_;
};

}  // namespace lara
