// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/automata.hpp"

#include <algorithm>
#include <memory>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

std::string mars_agent_requirement(const Scenario& s) {
  if (!s.find<MarsRoverMission>()) return "needs the Mars-rover mission (problem mars-rover)";
  return rover_agent_requirement(s);
}

MotorSchemaParams mars_schema_defaults() {
  MotorSchemaParams p;
  p.noise_gain = 0.1;
  return p;
}

void AutomatonParams::validate() const { validate_params(*this); }
void PassiveAutomatonParams::validate() const { validate_params(*this); }

void ParamTraits<PassiveAutomatonParams>::check(const PassiveAutomatonParams& p) {
  LARA_CHECK(p.skip_below < p.confirm_above, "passive_automaton.skip_below (", detail::format_number(p.skip_below),
             ") must be below confirm_above (", detail::format_number(p.confirm_above), ")");
}

void drive_to(MotorSchemaController& controller, const RoverObservationLayout& layout, const ConstVectorRef& z,
              const Eigen::Vector2d& target, double speed, Eigen::VectorXd& sensed, VectorRef u) {
  sensed = z;
  sensed.segment<2>(layout.goal) = target - Eigen::Vector2d(z(layout.position), z(layout.position + 1));
  controller.act(sensed, u);
  if (layout.drive == DriveKind::Holonomic) {
    const double norm = u.norm();
    if (norm > speed) u *= speed / norm;
  } else {
    u(0) = std::min(u(0), speed);
  }
}

std::vector<int> site_plan(const MarsRoverMission& mission, const Eigen::Vector2d& from, SitePlan rule) {
  std::vector<int> plan;
  std::vector<bool> taken(mission.sites.size(), false);
  Eigen::Vector2d here = from;
  for (std::size_t step = 0; step < mission.sites.size(); ++step) {
    int best = -1;
    double best_score = -1.0;
    for (std::size_t k = 0; k < mission.sites.size(); ++k) {
      if (taken[k]) continue;
      // A site at the current point has an unbounded score; 1e-9 m keeps the ratio finite.
      const double weight = rule == SitePlan::LikelyNearest ? mission.priors[k] : 1.0;
      const double score = weight / std::max((mission.sites[k] - here).norm(), 1e-9);
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(k);
      }
    }
    taken[static_cast<std::size_t>(best)] = true;
    plan.push_back(best);
    here = mission.sites[static_cast<std::size_t>(best)];
  }
  return plan;
}

namespace {

SiteBeliefParams belief_params(const AutomatonParams& p, bool passive) {
  SiteBeliefParams b;
  b.contact_radius = p.contact_radius;
  b.detections = passive;
  return b;
}

}  // namespace

SiteAutomatonAgent::SiteAutomatonAgent(const MarsRoverMission& mission, const RoverObservationLayout& layout,
                                       const PassiveAutomatonParams& params, bool passive, std::uint64_t seed)
    : mission_(mission), layout_(layout), params_(params), passive_(passive),
      beliefs_(mission, layout, belief_params(params.automaton, passive)),
      controller_(layout, params.automaton.schemas, Rng(seed, stream_id("noise"))),
      sensed_(layout.size) {
  params_.validate();
}

int SiteAutomatonAgent::choose_target() const {
  if (beliefs_.carrying()) return -1;
  const Eigen::VectorXd& b = beliefs_.beliefs();
  if (passive_) {
    Eigen::Index best = 0;
    if (b.maxCoeff(&best) > params_.confirm_above) return static_cast<int>(best);
  }
  const double floor = passive_ ? params_.skip_below : 0.0;
  for (int k : plan_)
    if (b(k) > floor) return k;
  // Every site has fallen below the floor (only the passive agent's can all be small):
  // the most likely one.
  Eigen::Index best = 0;
  b.maxCoeff(&best);
  return static_cast<int>(best);
}

void SiteAutomatonAgent::act(const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(z.size() == layout_.size, "automaton: the observation has ", z.size(), " entries, expected ",
             layout_.size);
  beliefs_.update(z);
  target_ = choose_target();
  const Eigen::Vector2d goal = target_ < 0 ? mission_.base : mission_.sites[static_cast<std::size_t>(target_)];
  drive_to(controller_, layout_, z, goal, std::min(params_.automaton.speed, mission_.max_speed), sensed_, u);
}

void SiteAutomatonAgent::start(const ConstVectorRef& z, VectorRef u) {
  beliefs_.reset();
  controller_.restart();
  plan_ = site_plan(mission_, Eigen::Vector2d(z(layout_.position), z(layout_.position + 1)), params_.automaton.plan);
  act(z, u);
}

void SiteAutomatonAgent::step(double /*reward: the plan is fixed*/, const ConstVectorRef& z, VectorRef u) { act(z, u); }

void SiteAutomatonAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

}  // namespace lara

LARA_REGISTRATION(agents_mars_automata) {
  register_agent(AgentEntry::of<AutomatonParams>(
      "automaton",
      "Mars rover: visits the sites nearest first (or weighed by the prior), learning only by reaching them (non-learning finite-state "
      "agent)",
      mars_agent_requirement,
      [](const AutomatonParams& p, const Scenario& s, std::uint64_t seed) {
        PassiveAutomatonParams passive;
        passive.automaton = p;
        return std::make_unique<SiteAutomatonAgent>(*s.find<MarsRoverMission>(), *s.find<RoverObservationLayout>(),
                                                    passive, false, seed);
      }));
  register_agent(AgentEntry::of<PassiveAutomatonParams>(
      "passive-automaton",
      "Mars rover: the automaton's plan with beliefs updated from every detection on the way (passive learning)",
      mars_agent_requirement,
      [](const PassiveAutomatonParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<SiteAutomatonAgent>(*s.find<MarsRoverMission>(), *s.find<RoverObservationLayout>(), p,
                                                    true, seed);
      }));
}
