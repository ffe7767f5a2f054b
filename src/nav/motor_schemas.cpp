// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/nav/motor_schemas.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTurnGain = 2.0;  // differential drive: turn rate per radian of heading error

}  // namespace

void MotorSchemaParams::validate() const { validate_params(*this); }

Eigen::Vector2d move_to_goal(const Eigen::Vector2d& to_goal, double gain) {
  const double d = to_goal.norm();
  if (!(d > 0)) return Eigen::Vector2d::Zero();
  return (gain / d) * to_goal;
}

Eigen::Vector2d avoid_obstacles(const Eigen::Ref<const Eigen::VectorXd>& ranges,
                                const Eigen::Ref<const Eigen::Matrix2Xd>& directions,
                                double rover_radius, double gain, double sphere_of_influence) {
  LARA_CHECK(ranges.size() == directions.cols(), "avoid_obstacles: ", ranges.size(),
             " ranges for ", directions.cols(), " directions");
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < ranges.size(); ++i) {
    const double clearance = ranges(i) - rover_radius;
    if (clearance >= sphere_of_influence) continue;
    // Arkin's linear fall-off, saturated when touching (clearance <= 0).
    const double magnitude = gain * std::min(1.0, (sphere_of_influence - clearance) /
                                                      sphere_of_influence);
    v -= magnitude * directions.col(i);
  }
  return v;
}

NoiseSchema::NoiseSchema(double gain, int persistence, Rng rng)
    : gain_(gain), persistence_(persistence), rng_(rng) {
  LARA_CHECK(std::isfinite(gain) && gain >= 0, "noise gain must be non-negative, got ", gain);
  LARA_CHECK(persistence >= 1, "noise persistence must be at least 1, got ", persistence);
}

void NoiseSchema::set_parameters(double gain, int persistence) {
  LARA_CHECK(std::isfinite(gain) && gain >= 0, "noise gain must be non-negative, got ", gain);
  LARA_CHECK(persistence >= 1, "noise persistence must be at least 1, got ", persistence);
  gain_ = gain;
  persistence_ = persistence;
  age_ = std::min(age_, persistence_ - 1);
}

Eigen::Vector2d NoiseSchema::next() {
  if (age_ == 0) {
    const double angle = rng_.uniform(-kPi, kPi);
    direction_ << std::cos(angle), std::sin(angle);
  }
  age_ = (age_ + 1) % persistence_;
  return gain_ * direction_;
}

MotorSchemaController::MotorSchemaController(const RoverObservationLayout& layout,
                                             const MotorSchemaParams& params, Rng noise_rng)
    : layout_(layout), params_(params),
      noise_((params.validate(), params.noise_gain), params.noise_persistence, noise_rng) {
  LARA_CHECK(layout_.ray_count == static_cast<Eigen::Index>(layout_.ray_offsets.size()),
             "observation layout has ", layout_.ray_offsets.size(), " ray offsets for ",
             layout_.ray_count, " rays");
  directions_.resize(2, layout_.ray_count);
  units_.resize(2, layout_.ray_count);
  for (Eigen::Index i = 0; i < layout_.ray_count; ++i) {
    units_(0, i) = std::cos(layout_.ray_offsets[static_cast<std::size_t>(i)]);
    units_(1, i) = std::sin(layout_.ray_offsets[static_cast<std::size_t>(i)]);
  }
}

void MotorSchemaController::set_params(const MotorSchemaParams& params) {
  params.validate();
  params_ = params;
  noise_.set_parameters(params.noise_gain, params.noise_persistence);
}

Eigen::Vector2d MotorSchemaController::vector(const ConstVectorRef& z) {
  LARA_CHECK(z.size() == layout_.size, "observation must have ", layout_.size, " entries, got ",
             z.size());
  const double c = std::cos(z(layout_.heading)), s = std::sin(z(layout_.heading));
  for (Eigen::Index i = 0; i < layout_.ray_count; ++i) {
    directions_(0, i) = c * units_(0, i) - s * units_(1, i);
    directions_(1, i) = s * units_(0, i) + c * units_(1, i);
  }
  const Eigen::Vector2d to_goal(z(layout_.goal), z(layout_.goal + 1));
  Eigen::Vector2d v = move_to_goal(to_goal, params_.goal_gain);
  v += avoid_obstacles(z.segment(layout_.rays, layout_.ray_count), directions_,
                       layout_.rover_radius, params_.obstacle_gain, params_.sphere_of_influence);
  v += noise_.next();
  return v;
}

void MotorSchemaController::act(const ConstVectorRef& z, VectorRef u) {
  const Eigen::Vector2d v = vector(z);
  if (layout_.drive == DriveKind::Holonomic) {
    u = layout_.max_speed * v;
    return;
  }
  const double magnitude = std::min(1.0, v.norm());
  double error = std::atan2(v.y(), v.x()) - z(layout_.heading);
  error = std::remainder(error, 2.0 * kPi);
  u(0) = layout_.max_speed * magnitude * std::max(0.0, std::cos(error));
  u(1) = std::clamp(kTurnGain * error, -layout_.max_turn_rate, layout_.max_turn_rate);
}

std::string rover_agent_requirement(const Scenario& s) {
  if (!s.find<RoverObservationLayout>()) return "needs a rover world (one that offers its observation layout)";
  if (s.config && !s.config->sensor.keep.empty()) return "needs the rover's whole sensation (no [problem] sensor)";
  return "";
}

SchemaAgent::SchemaAgent(const RoverWorld& world, const MotorSchemaParams& params,
                         std::uint64_t seed)
    : SchemaAgent(world.observation_layout(), params, seed) {}

SchemaAgent::SchemaAgent(const RoverObservationLayout& layout, const MotorSchemaParams& params, std::uint64_t seed)
    : controller_(layout, params, Rng(seed, stream_id("noise"))) {}

void SchemaAgent::start(const ConstVectorRef& z, VectorRef u) {
  controller_.restart();
  controller_.act(z, u);
}

void SchemaAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) {
  controller_.act(z, u);
}

void SchemaAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

}  // namespace lara

LARA_REGISTRATION(agent_motor_schemas) {
  register_agent(AgentEntry::of<MotorSchemaParams>(
      "motor-schemas",
      "the summed move-to-goal, avoid-obstacle and noise schemas with fixed parameters (reactive; the SINS "
      "baseline)",
      rover_agent_requirement,
      [](const MotorSchemaParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<SchemaAgent>(*s.find<RoverObservationLayout>(), p, seed);
      }));
}
