// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The exact reference of the Mars-rover mission with two sites (the triangle scenarios): the
/// least expected energy by dynamic programming over a discretised internal state, the
/// position on a grid and the belief b = P(rock at site 0) on a grid of belief points.
///
/// **Model.** The grid and the known ways of `MarsWayMap` (mars/way_map.hpp) at `cell`; each of
/// its moves at each of `speed_levels` speeds (max speed times 1/n, 2/n, ..., 1). A move of
/// length L at speed v costs energy_per_metre L + energy_per_second L / v and looks at the
/// sites once per decision interval along it (at distances v dt, 2 v dt, ... up to L), as the
/// rover world's detector does. The detector must make no false reports (the quadratic curve
/// with false_positive 0): then a detection is certain, and without one the belief follows
/// Bayes' rule,
///     b' = b qA / (b qA + (1 - b) qB),
/// qA and qB the probabilities that sites 0 and 1 stay silent through the move if the rock is
/// there. A move ending on a node that touches a site settles it: with probability b' (or
/// 1 - b') the rock is there and the rover carries it home, else the other site holds it. Once
/// the site is known the rest is the way map's known way. Value iteration (Gauss-Seidel,
/// alternating directions, b linear between belief points) runs to `tolerance`.
///
/// The reference is the value at the start node with the prior belief. It is exact for this
/// discretised problem, not for the continuous one: grid paths are at most 2.7 % longer than
/// straight ones in 16 directions, and a detection within a move is acted on at the move's end.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/mars/automata.hpp"
#include "lara/mars/lookahead.hpp"
#include "lara/mars/site_beliefs.hpp"
#include "lara/mars/way_map.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/sim/mars_rover.hpp"

namespace lara {

/// Discretisation of the exact reference. Fields, units and limits: the table below.
struct MarsReferenceParams {
  double cell = 0.5;
  int belief_points = 101;
  int speed_levels = 2;
  double tolerance = 1e-9;
  int max_sweeps = 100000;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<MarsReferenceParams> {
  static constexpr const char* name = "reference";
  static auto fields() {
    using P = MarsReferenceParams;
    return std::make_tuple(
        field("cell", &P::cell).above(0).unit("m").doc("grid spacing of the positions"),
        field("belief_points", &P::belief_points).min(3).max(100001).doc("grid points of b = P(rock at site 0) over [0, 1]"),
        field("speed_levels", &P::speed_levels).min(1).max(16).doc("moves go at max speed times 1/n, 2/n, ..., 1"),
        field("tolerance", &P::tolerance).above(0).doc("value iteration stops when no value changes by more"),
        field("max_sweeps", &P::max_sweeps).min(1).max(100000000).doc("bound on value-iteration sweeps"));
  }
};

/// Why the exact reference cannot solve `mission` ("" when it can): two sites, no false reports.
std::string mars_reference_requirement(const MarsRoverMission& mission);

/// The solved reference (the file comment).
class MarsExactReference {
 public:
  /// Solves the mission from `start`; throws std::invalid_argument with the requirement's
  /// reason when the mission is not one it solves, std::runtime_error when value iteration does
  /// not converge within max_sweeps.
  MarsExactReference(const MarsRoverMission& mission, const Eigen::Vector2d& start, const MarsReferenceParams& params = {});

  /// The least expected energy from the start with the prior belief.
  double expected_energy() const;
  /// The least expected energy from the node nearest `position` with belief b in site 0.
  double expected_energy(const Eigen::Vector2d& position, double b) const;
  /// Energy from the node nearest `position` when the rock is known to be at `site`.
  double known_energy(int site, const Eigen::Vector2d& position) const;

  /// The value at any position (bilinear between the free nodes around it, else the nearest
  /// node's) and beliefs b over the two sites: the Value of MarsLookahead::best.
  double value(const Eigen::Vector2d& position, const Eigen::VectorXd& b) const;
  /// The energy home from any position (interpolated as value()).
  double home(const Eigen::Vector2d& position) const;

  /// Value-iteration sweeps taken.
  int sweeps() const noexcept { return sweeps_; }
  /// Free grid nodes.
  int nodes() const noexcept { return way_.nodes(); }

 private:
  struct Transition {
    int to;
    double cost, speed, silent0, silent1;  // silent_k: P(no report at site k | rock at k)
  };
  double continuation(int node, double b) const;  // after a move's observations, at `node`
  double interpolate(int node, double b) const;
  double q_value(const Transition& t, double b) const;
  void solve();

  MarsRoverMission mission_;
  MarsReferenceParams params_;
  MarsWayMap way_;
  std::vector<std::vector<Transition>> moves_;  // per node
  std::vector<double> value_;  // node * belief_points + i
  int start_ = 0;
  double prior_ = 0.5;
  int sweeps_ = 0;
};

struct Scenario;

/// The reference of a `mars-rover` scenario from its start, solved once per problem
/// configuration and discretisation and shared (SolutionCache).
std::shared_ptr<const MarsExactReference> shared_mars_reference(const Scenario& s, const MarsReferenceParams& p = {});

/// Parameters of the agent that follows the exact reference's policy.
struct MarsDpAgentParams {
  MarsReferenceParams reference;
  MarsLookaheadParams lookahead;
  double contact_radius = 0.4;
  MotorSchemaParams schemas = mars_schema_defaults();
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<MarsDpAgentParams> {
  static constexpr const char* name = "mars_dp";
  static auto fields() {
    using P = MarsDpAgentParams;
    return std::make_tuple(field("reference", &P::reference).flatten(),
                           field("lookahead", &P::lookahead).doc("the moves the policy looks ahead over"),
                           field("contact_radius", &P::contact_radius).above(0).unit("m")
                               .doc("a site within this of the position estimate, the rock not carried, is empty"),
                           field("schemas", &P::schemas).doc("motor schemas towards the move's end and around obstacles"));
  }
};

/// Drives the reference's optimal policy in the rover world: from its beliefs (detections and
/// contact) and its position estimate, the lookahead (mars/lookahead.hpp) over the reference's
/// value picks the move, whose end point the motor schemas steer to at its speed; once the site
/// is known (belief 1, or carrying) the rover drives straight there, then home.
class MarsDpAgent final : public Agent {
 public:
  MarsDpAgent(std::shared_ptr<const MarsExactReference> reference, const MarsRoverMission& mission,
              const RoverObservationLayout& layout, const MarsDpAgentParams& params, std::uint64_t seed = 0);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "mars-dp".
  std::string name() const override { return "mars-dp"; }
  /// The beliefs after the last observation.
  const SiteBeliefs& beliefs() const noexcept { return beliefs_; }
  /// The solved reference.
  const MarsExactReference& reference() const noexcept { return *reference_; }

 private:
  void act(const ConstVectorRef& z, VectorRef u);

  std::shared_ptr<const MarsExactReference> reference_;
  MarsRoverMission mission_;
  RoverObservationLayout layout_;
  MarsDpAgentParams params_;
  SiteBeliefs beliefs_;
  MarsLookahead lookahead_;
  HeldMove held_;
  MotorSchemaController controller_;
  Eigen::VectorXd sensed_;
};

}  // namespace lara
