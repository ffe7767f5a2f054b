// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The finite-state agents of the Mars-rover mission (thesis ch. 7): a fixed plan over the
/// target sites, driven by motor schemas (move-to-goal towards the current target, obstacle
/// avoidance, a little noise; nav/motor_schemas.hpp).
///
/// **The plan** (`plan`): from the start, the next site is the nearest of those not yet in the
/// plan, measured from the previous one (`nearest`, the default: the thesis's fixed agent), or
/// the one of largest prior / distance (`likely-nearest`: it weighs the satellite prior too).
/// The agent seeks the first site of the plan that its beliefs (mars/site_beliefs.hpp) have
/// not ruled out; once it carries the rock it returns to the base.
///
/// * `automaton` (non-learning): its beliefs change only by contact: a site is ruled out when
///   the rover has reached it without picking up the rock.
/// * `passive-automaton` (passive learning): the same plan, but its beliefs also follow every
///   detection and non-detection on the way. It skips a site whose belief has fallen below
///   `skip_below` and heads straight for a site whose belief exceeds `confirm_above`; it never
///   changes its route to learn more.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/mars/site_beliefs.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/mars_rover.hpp"

namespace lara {

struct Scenario;

/// Why a Mars-rover agent cannot act in `s` ("" when it can): it needs the mission fact and
/// the rover's observation layout (the `mars-rover` problem).
std::string mars_agent_requirement(const Scenario& s);

/// The schema gains the Mars-rover agents drive with (noise 0.1, the rest MotorSchemaParams').
MotorSchemaParams mars_schema_defaults();

/// How the automata order the sites (the file comment).
enum class SitePlan { Nearest, LikelyNearest };

template <>
struct EnumNames<SitePlan> {
  static constexpr std::array<std::pair<SitePlan, const char*>, 2> values{
      {{SitePlan::Nearest, "nearest"}, {SitePlan::LikelyNearest, "likely-nearest"}}};
};

/// Parameters of the non-learning automaton. Fields, units and limits: the table below.
struct AutomatonParams {
  SitePlan plan = SitePlan::Nearest;
  double speed = 1.0;
  double contact_radius = 0.4;
  MotorSchemaParams schemas = mars_schema_defaults();
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<AutomatonParams> {
  static constexpr const char* name = "automaton";
  static auto fields() {
    using P = AutomatonParams;
    return std::make_tuple(
        field("plan", &P::plan).doc("the visiting order: nearest (next = the nearest site) or likely-nearest "
                                    "(next = the largest prior / distance)"),
        field("speed", &P::speed).above(0).unit("m/s").doc("driving speed (the rover's max_speed bounds it)"),
        field("contact_radius", &P::contact_radius).above(0).unit("m")
            .doc("a site within this of the position estimate, the rock not carried, is empty"),
        field("schemas", &P::schemas).doc("motor schemas towards the target and around obstacles"));
  }
};

/// Parameters of the passive-learning automaton.
struct PassiveAutomatonParams {
  AutomatonParams automaton;
  double skip_below = 0.02;
  double confirm_above = 0.95;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<PassiveAutomatonParams> {
  static constexpr const char* name = "passive_automaton";
  static auto fields() {
    using P = PassiveAutomatonParams;
    return std::make_tuple(field("automaton", &P::automaton).flatten(),
                           field("skip_below", &P::skip_below).min(0).below(1)
                               .doc("a site whose belief falls below this is skipped"),
                           field("confirm_above", &P::confirm_above).above(0).max(1)
                               .doc("a site whose belief exceeds this is sought at once"));
  }
  /// skip_below < confirm_above.
  static void check(const PassiveAutomatonParams& p);
};

/// Steers by the motor schemas towards `target` (the goal vector of z replaced by target minus
/// the position estimate, in the scratch `sensed`) and caps the speed at `speed`: the holonomic
/// command's norm, the differential drive's forward speed. Every Mars-rover agent drives so.
void drive_to(MotorSchemaController& controller, const RoverObservationLayout& layout, const ConstVectorRef& z,
              const Eigen::Vector2d& target, double speed, Eigen::VectorXd& sensed, VectorRef u);

/// The visiting order of the file comment from `from`: site indices.
std::vector<int> site_plan(const MarsRoverMission& mission, const Eigen::Vector2d& from, SitePlan rule);

/// Both automata (the file comment); `passive` chooses the passive-learning one.
class SiteAutomatonAgent final : public Agent {
 public:
  /// Plans from the mission's base; the noise schema draws from stream "noise" of `seed`.
  SiteAutomatonAgent(const MarsRoverMission& mission, const RoverObservationLayout& layout,
                     const PassiveAutomatonParams& params, bool passive, std::uint64_t seed = 0);

  /// Restarts the beliefs and the plan, then acts on z.
  void start(const ConstVectorRef& z, VectorRef u) override;
  /// Updates the beliefs from z, picks the target and drives towards it.
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  /// Nothing to learn across trials.
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "automaton" or "passive-automaton".
  std::string name() const override { return passive_ ? "passive-automaton" : "automaton"; }

  /// The beliefs after the last observation.
  const SiteBeliefs& beliefs() const noexcept { return beliefs_; }
  /// The plan (site indices in visiting order).
  const std::vector<int>& plan() const noexcept { return plan_; }
  /// The site sought after the last observation, or -1 while returning to the base.
  int target() const noexcept { return target_; }

 private:
  void act(const ConstVectorRef& z, VectorRef u);
  int choose_target() const;

  MarsRoverMission mission_;
  RoverObservationLayout layout_;
  PassiveAutomatonParams params_;
  bool passive_;
  SiteBeliefs beliefs_;
  MotorSchemaController controller_;
  std::vector<int> plan_;
  int target_ = -1;
  Eigen::VectorXd sensed_;  // z with the goal vector pointing at the target
};

}  // namespace lara
