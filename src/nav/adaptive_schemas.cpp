// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/nav/adaptive_schemas.hpp"

#include <algorithm>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

bool HandCase::applies(const NavigationSignals& s, double goal_distance) const {
  const auto in = [](double x, double lo, double hi) { return x >= lo && x < hi; };
  return in(s.obstacle_density, density_low, density_high) && in(s.absolute_motion, motion_low, motion_high) &&
         in(s.relative_motion, relative_low, relative_high) && in(s.goal_motion, goal_low, goal_high) &&
         goal_distance < goal_distance_high;
}

namespace {

HandCase hand_case(std::string name, MotorSchemaParams schemas) {
  HandCase c;
  c.name = std::move(name);
  c.schemas = schemas;
  return c;
}

std::vector<HandCase> build_hand_cases() {
  std::vector<HandCase> cases;
  // Near the goal: head straight in, obstacles barely matter.
  HandCase c = hand_case("goal-near", {1.5, 0.3, 0.5, 0.0, 20});
  c.goal_distance_high = 2.0;
  cases.push_back(c);
  // Stuck among obstacles without progress: a box canyon. Weak goal, wide repulsion, long noise.
  c = hand_case("box-canyon", {0.2, 1.5, 2.0, 0.8, 40});
  c.motion_high = 0.15, c.goal_high = 0.05, c.density_low = 0.4;
  cases.push_back(c);
  // Not moving anywhere: shake loose.
  c = hand_case("no-movement", {0.3, 1.0, 1.0, 1.0, 15});
  c.motion_high = 0.1;
  cases.push_back(c);
  // Going away from the goal fast: turn back to it.
  c = hand_case("retreating", {1.2, 0.5, 0.7, 0.2, 20});
  c.goal_high = -0.3;
  cases.push_back(c);
  // Moving but not straight: oscillating or circling; calm the noise.
  c = hand_case("wandering", {0.8, 0.6, 0.8, 0.1, 20});
  c.relative_high = 0.4;
  cases.push_back(c);
  // Following an obstacle's side without getting closer to the goal.
  c = hand_case("hugging", {0.5, 1.0, 1.5, 0.3, 20});
  c.density_low = 0.25, c.goal_high = 0.1;
  cases.push_back(c);
  // Dense but getting through: small sphere, weak repulsion.
  c = hand_case("squeezing", {1.0, 0.4, 0.5, 0.05, 20});
  c.density_low = 0.4, c.goal_low = 0.1;
  cases.push_back(c);
  // Cluttered and progressing well.
  c = hand_case("cluttered-progress", {1.0, 0.6, 0.8, 0.1, 20});
  c.density_low = 0.2, c.goal_low = 0.3;
  cases.push_back(c);
  // Cluttered and progressing slowly: inflate the repulsion to go round.
  c = hand_case("ballooning", {0.8, 0.9, 1.2, 0.2, 20});
  c.density_low = 0.2;
  cases.push_back(c);
  // Open space with the goal ahead.
  c = hand_case("clear-to-goal", {1.0, 0.2, 0.5, 0.0, 20});
  c.density_high = 0.1, c.goal_low = 0.5;
  cases.push_back(c);
  // Open space.
  c = hand_case("clear-field", {1.0, 0.4, 0.8, 0.1, 20});
  c.density_high = 0.2;
  cases.push_back(c);
  cases.push_back(hand_case("default", MotorSchemaParams{}));
  return cases;
}

}  // namespace

const std::vector<HandCase>& hand_cases() {
  static const std::vector<HandCase> cases = build_hand_cases();
  return cases;
}

void HandCaseParams::validate() const { validate_params(*this); }

HandCaseAgent::HandCaseAgent(const RoverObservationLayout& layout, double decision_interval, const HandCaseParams& params,
                             std::uint64_t seed)
    : params_((params.validate(), params)),
      layout_(layout),
      controller_(layout, MotorSchemaParams{}, Rng(seed, stream_id("noise"))),
      signals_(layout, decision_interval, params.signals) {}

void HandCaseAgent::choose(const ConstVectorRef& z) {
  age_ = 0;
  if (case_ >= 0 && ++held_ < params_.min_hold) return;
  const double goal_distance = Eigen::Vector2d(z(layout_.goal), z(layout_.goal + 1)).norm();
  const std::vector<HandCase>& cases = hand_cases();
  int chosen = static_cast<int>(cases.size()) - 1;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (cases[i].applies(signals_.signals(), goal_distance)) {
      chosen = static_cast<int>(i);
      break;
    }
  }
  if (chosen != case_) {
    case_ = chosen;
    controller_.set_params(cases[static_cast<std::size_t>(chosen)].schemas);
  }
  held_ = 0;
}

void HandCaseAgent::start(const ConstVectorRef& z, VectorRef u) {
  controller_.restart();
  signals_.begin();
  signals_.update(z);
  case_ = -1;
  held_ = 0;
  choose(z);
  controller_.act(z, u);
}

void HandCaseAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) {
  signals_.update(z);
  if (++age_ >= params_.period) choose(z);
  controller_.act(z, u);
}

void HandCaseAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

void LearningMomentumParams::validate() const { validate_params(*this); }

void ParamTraits<LearningMomentumParams>::check(const LearningMomentumParams& p) {
  for (int i = 0; i < 4; ++i) {
    LARA_CHECK(p.upper(i) > p.lower(i), "learning_momentum.upper[", i, "] must be above lower[", i, "] (", p.lower(i),
               "), got ", p.upper(i));
  }
  LARA_CHECK(p.lower(2) > 0, "learning_momentum.lower[2] (the sphere of influence) must be positive, got ", p.lower(2));
}

Eigen::Vector4d momentum_step(MomentumSituation situation) {
  switch (situation) {
    case MomentumSituation::NoMovement: return {-0.1, 0.05, 0.1, 0.1};
    case MomentumSituation::Progress: return {0.05, -0.05, -0.05, -0.05};
    case MomentumSituation::BlockedByObstacles: return {-0.05, 0.1, 0.1, 0.05};
    case MomentumSituation::NoProgress: return {0.1, -0.05, 0.0, -0.05};
  }
  return Eigen::Vector4d::Zero();
}

LearningMomentumAgent::LearningMomentumAgent(const RoverObservationLayout& layout, double decision_interval,
                                             const LearningMomentumParams& params, std::uint64_t seed)
    : params_((params.validate(), params)),
      controller_(layout, MotorSchemaParams{}, Rng(seed, stream_id("noise"))),
      signals_(layout, decision_interval, params.signals) {}

void LearningMomentumAgent::adjust() {
  age_ = 0;
  const NavigationSignals& s = signals_.signals();
  if (s.absolute_motion < params_.motion_threshold) {
    situation_ = MomentumSituation::NoMovement;
  } else if (s.goal_motion > params_.progress_threshold) {
    situation_ = MomentumSituation::Progress;
  } else if (s.obstacle_density >= params_.density_threshold) {
    situation_ = MomentumSituation::BlockedByObstacles;
  } else {
    situation_ = MomentumSituation::NoProgress;
  }
  MotorSchemaParams m = controller_.params();
  Eigen::Vector4d x(m.goal_gain, m.obstacle_gain, m.sphere_of_influence, m.noise_gain);
  x = (x + params_.momentum * momentum_step(situation_)).cwiseMax(params_.lower).cwiseMin(params_.upper);
  m.goal_gain = x(0);
  m.obstacle_gain = x(1);
  m.sphere_of_influence = x(2);
  m.noise_gain = x(3);
  controller_.set_params(m);
}

void LearningMomentumAgent::start(const ConstVectorRef& z, VectorRef u) {
  controller_.restart();
  MotorSchemaParams m;
  Eigen::Vector4d x(m.goal_gain, m.obstacle_gain, m.sphere_of_influence, m.noise_gain);
  x = x.cwiseMax(params_.lower).cwiseMin(params_.upper);
  controller_.set_params(MotorSchemaParams{x(0), x(1), x(2), x(3), m.noise_persistence});
  signals_.begin();
  signals_.update(z);
  age_ = 0;
  situation_ = MomentumSituation::Progress;
  controller_.act(z, u);
}

void LearningMomentumAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) {
  signals_.update(z);
  if (++age_ >= params_.period) adjust();
  controller_.act(z, u);
}

void LearningMomentumAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

}  // namespace lara

LARA_REGISTRATION(agent_adaptive_schemas) {
  register_agent(AgentEntry::of<HandCaseParams>(
      "hand-cases",
      "motor schemas whose parameters a dozen hand-written cases choose from the navigation signals (ACBARR style)",
      rover_agent_requirement, [](const HandCaseParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<HandCaseAgent>(*s.find<RoverObservationLayout>(), s.environment->decision_interval(), p,
                                               seed);
      }));
  register_agent(AgentEntry::of<LearningMomentumParams>(
      "learning-momentum",
      "motor schemas whose parameters are nudged on line by the situation (Clark, Arkin and Ram 1992)", rover_agent_requirement,
      [](const LearningMomentumParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<LearningMomentumAgent>(*s.find<RoverObservationLayout>(),
                                                       s.environment->decision_interval(), p, seed);
      }));
}
