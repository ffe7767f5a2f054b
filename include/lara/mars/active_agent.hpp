// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The active-learning agent of the Mars-rover mission (thesis ch. 7): it learns the value of
/// its internal state, the position estimate and the beliefs over the sites, and chooses each
/// move by looking ahead through the motion and the belief dynamics (mars/lookahead.hpp), so
/// that it goes where what it will sense pays for the detour: past a site to confirm or rule
/// it out before committing to another.
///
/// **Value.** V(p, b) = K(p, b) + A(p, b_0, ..., b_{n-2}), with K the value of complete
/// knowledge, sum_k b_k (energy of the way via site k home), and A an approximator (case-based
/// by default) over the position and all beliefs but the last, which learns the price of not
/// knowing. The ways are straight lines in open terrain and the way map's among obstacles
/// (`ways`; mars/way_map.hpp), so K is a lower bound up to the grid's error. A is 0 where
/// nothing has been learnt, so V is optimistic there and the agent explores.
///
/// **Learning** (real-time dynamic programming over the internal state): at the start of every
/// lookahead move (`HeldMove`) with an uncertain site the lookahead's least Q is the target of
/// V at the current internal state, and A there moves by alpha times the error (a normalised step: the update is
/// alpha * error / |phi|^2 along the active set's weights phi, which for local linear cases
/// grow with the distance to a case; a plain step of that size diverged in the cluttered
/// scenario). A's targets, and its values where V reads them, are clipped to [0, max_price]:
/// K is a lower bound, so the price is never negative (a case's local linear model
/// extrapolated below 0 drew the rover to a wall in early trials). With the rock known (one belief 1,
/// or carried) the agent drives straight to it and then home, with motor schemas avoiding
/// obstacles underneath throughout. `set_learning(false)` freezes A (greedy evaluation).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/mars/automata.hpp"
#include "lara/mars/lookahead.hpp"
#include "lara/mars/site_beliefs.hpp"
#include "lara/mars/way_map.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/mars_rover.hpp"

namespace lara {

/// The active agent's default approximator: case-based with 10000 cases, 8 neighbours and
/// kernel width 0.03 of the (skewed) unit box, 0.6 m across the 20 m terrain (tuned on the
/// triangle and the cluttered scenario at seeds 1-3, docs/results-chapter7.md).
ApproximatorSpec active_rover_approximator_default();

/// Where the active agent's complete-knowledge value takes its ways from.
enum class KnownWays {
  Auto,      ///< straight without obstacles on the map, else the grid
  Straight,  ///< straight lines (complete_knowledge_energy)
  Grid,      ///< the way map (around the known obstacles)
};

template <>
struct EnumNames<KnownWays> {
  static constexpr std::array<std::pair<KnownWays, const char*>, 3> values{
      {{KnownWays::Auto, "auto"}, {KnownWays::Straight, "straight"}, {KnownWays::Grid, "grid"}}};
};

/// Parameters of the active agent. Fields, units and limits: the table below.
struct ActiveRoverParams {
  MarsLookaheadParams lookahead;
  double alpha = 1.0;
  double contact_radius = 0.4;
  ApproximatorSpec approximator = active_rover_approximator_default();
  double belief_skew = 2.0;
  double max_price = 100.0;
  KnownWays ways = KnownWays::Auto;
  double way_cell = 0.25;
  MotorSchemaParams schemas = mars_schema_defaults();
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<ActiveRoverParams> {
  static constexpr const char* name = "active_rover";
  static auto fields() {
    using P = ActiveRoverParams;
    return std::make_tuple(
        field("lookahead", &P::lookahead).doc("the moves looked ahead over"),
        field("alpha", &P::alpha).above(0).max(1).doc("share of the error to the lookahead's target V moves by at the state"),
        field("contact_radius", &P::contact_radius).above(0).unit("m")
            .doc("a site within this of the position estimate, the rock not carried, is empty"),
        field("approximator", &P::approximator).doc("A, the learnt price of not knowing, over (x, y, b_0 .. b_{n-2})"),
        field("belief_skew", &P::belief_skew).min(1).max(100)
            .doc("power skewing of this strength towards 0 on the belief inputs (finer where a site is nearly ruled out), "
                 "unless the approximator has a skewing of its own; 1: uniform"),
        field("max_price", &P::max_price).above(0).unit("energy")
            .doc("A's targets are clipped to [0, max_price], bounds on the price of not knowing"),
        field("ways", &P::ways).doc("the ways of the complete-knowledge value: auto (straight unless the map has obstacles), straight, grid"),
        field("way_cell", &P::way_cell).above(0).unit("m").doc("grid spacing of the way map"),
        field("schemas", &P::schemas).doc("motor schemas towards the move's end and around obstacles"));
  }
};

/// The agent of the file comment.
class ActiveRoverAgent final : public Agent {
 public:
  /// `value` is A, over the box value_box(mission).
  ActiveRoverAgent(const MarsRoverMission& mission, const RoverObservationLayout& layout, const ActiveRoverParams& params,
                   std::unique_ptr<Approximator> value, std::uint64_t seed = 0);

  /// The input box of A: the terrain, then one belief in [0, 1] per site but the last.
  static BoxSpace value_box(const MarsRoverMission& mission);
  /// The approximator as built: `params.approximator`, given the belief skewing of
  /// `params.belief_skew` when it has no skewing of its own.
  static ApproximatorSpec value_spec(const MarsRoverMission& mission, const ActiveRoverParams& params);

  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "active-rover".
  std::string name() const override { return "active-rover"; }
  /// Learning on (default) or off (A frozen).
  bool set_learning(bool on) override;
  /// V at the observation's position estimate and the current beliefs.
  std::optional<double> state_value(const ConstVectorRef& z) const override;
  /// The number of cases or parameters of A.
  std::size_t memory_size() const override;

  /// V(p, b) (energy to go; the Value of MarsLookahead::best).
  double value(const Eigen::Vector2d& p, const Eigen::VectorXd& b) const;
  /// Energy home from p, carrying the rock.
  double home(const Eigen::Vector2d& p) const;
  /// The beliefs after the last observation.
  const SiteBeliefs& beliefs() const noexcept { return beliefs_; }
  /// A.
  const Approximator& approximator() const noexcept { return *value_; }

 private:
  void act(const ConstVectorRef& z, VectorRef u);
  void learn(const Eigen::Vector2d& p, const Eigen::VectorXd& b, double q);
  double known(const Eigen::Vector2d& p, const Eigen::VectorXd& b) const;  // K
  void input(const Eigen::Vector2d& p, const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  MarsRoverMission mission_;
  RoverObservationLayout layout_;
  ActiveRoverParams params_;
  std::unique_ptr<Approximator> value_;
  std::unique_ptr<const MarsWayMap> way_;  // null: straight ways
  SiteBeliefs beliefs_;
  MarsLookahead lookahead_;
  HeldMove held_;
  MotorSchemaController controller_;
  bool learning_ = true;
  ActiveSet active_;
  Eigen::VectorXd sensed_;
  mutable Eigen::VectorXd input_;
};

}  // namespace lara
