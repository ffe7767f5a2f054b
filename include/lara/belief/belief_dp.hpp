// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The Bayes-optimal reference of the two-hypothesis unknown-mass problem (SPEC section 8;
/// thesis ch. 6): finite-horizon value iteration over the belief state (p, v, P(light)), with
/// the expectation over the next observation, and the agent that acts greedily on it.
///
/// **The backup.** From node (p, v, b) under the candidate force u, the next velocity change is
/// dv = Delta theta u + w: with probability b under theta_L, 1 - b under theta_H, and w by an
/// n-point Gauss-Hermite rule for N(0, sigma^2). Each (hypothesis, node of the rule) gives the
/// successor (p', v') of the exact motion and the successor belief b' = posterior_light(b,
/// Delta u, dv) (belief/belief.hpp); the value there is the trilinear interpolation of V_{t+1}.
/// Leaving the box pays the exit reward and ends the trial:
///
///     V_t(p, v, b) = max_u  sum_h P(h) sum_j omega_j [ exit ? exit_reward : r(p, u) + V_{t+1}(p', v', b') ].
///
/// So the agent values what a push will teach it: b' moves towards 0 or 1 the harder it pushes.
/// **Structure used.** (p', v') depends on (p, v, u, h, j) and not on b; b' depends on
/// (b, u, h, j) and not on (p, v). The solver tabulates both parts once (interpolation cells and
/// fractions, a few MB) and a backup is then 8 multiply-adds per successor: a 41 x 41 x 41 grid
/// with 21 forces and 7 quadrature nodes takes about 20 M successors per stage.
///
/// **Errors.** Interpolation in b of a value that is convex in b biases V upwards (optimistic)
/// by O(h_b^2); in (p, v), of a concave value, downwards, O(h^2) as in
/// learn/dynamic_programming.hpp. At the defaults the second wins: the grid's cost falls as the
/// grid refines (docs/results-chapter6.md). The rule is exact for polynomial integrands of
/// degree < 2n; it is not for the exit, a jump, which it resolves to the nodes' weights.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/perception.hpp"
#include "lara/sim/unknown_mass.hpp"

namespace lara {

/// The nodes and weights of a quadrature rule.
struct QuadratureRule {
  Eigen::VectorXd nodes, weights;
};

/// Nodes and weights (summing to 1) of the n-point Gauss-Hermite rule for the standard normal:
/// E[f(X)] ~ sum_j weight_j f(node_j), exact for polynomials of degree < 2n. From the
/// eigen-decomposition of the Jacobi matrix of the probabilists' Hermite polynomials.
/// The rule with n points, 1 <= n <= 64 (std::invalid_argument otherwise).
QuadratureRule gauss_hermite(int n);

/// Nodes in [-1, 1] and weights (summing to 2) of the n-point Gauss-Legendre rule: the integral
/// of f over [-1, 1] ~ sum_j weight_j f(node_j), exact for polynomials of degree < 2n. From the
/// Jacobi matrix of the Legendre polynomials (off-diagonal k / sqrt(4 k^2 - 1)); 1 <= n <= 64.
QuadratureRule gauss_legendre(int n);

/// Grid and rule of the belief value iteration. Fields and limits: the table below.
struct BeliefDpParams {
  int position_nodes = 41;
  int velocity_nodes = 41;
  int belief_nodes = 41;
  int actions = 21;
  int quadrature = 7;
};

template <>
struct ParamTraits<BeliefDpParams> {
  static constexpr const char* name = "belief_dp";
  static auto fields() {
    using P = BeliefDpParams;
    return std::make_tuple(
        field("position_nodes", &P::position_nodes).min(2).max(1001).doc("grid nodes along p"),
        field("velocity_nodes", &P::velocity_nodes).min(2).max(1001).doc("grid nodes along v"),
        field("belief_nodes", &P::belief_nodes).min(2).max(1001).doc("grid nodes along P(light) in [0, 1]"),
        field("actions", &P::actions).min(2).max(1001).doc("candidate forces, evenly spaced over the force box"),
        field("quadrature", &P::quadrature).min(1).max(64).doc("Gauss-Hermite nodes of the expectation over the noise"));
  }
  static void check(const BeliefDpParams& p);
};

/// The solved problem: V_0 ... V_N on the grid. Immutable; queries are const and thread-safe.
class HypothesesValueIteration {
 public:
  /// Solves the problem's two-hypothesis belief MDP over its time limit. Throws
  /// std::invalid_argument when the problem's prior is not "hypotheses", or when the values and
  /// tables would need more than 8 GB (naming the grid, actions, quadrature and time_limit).
  HypothesesValueIteration(const UnknownMassProblem& problem, const BeliefDpParams& params);

  /// V_t(p, v, b) by trilinear interpolation (the point clamped into the grid); t in [0, N].
  double value(const Eigen::Vector3d& s, int t = 0) const;
  /// The backed-up value of every candidate force at s and decision t (successors from V_{t+1}),
  /// written into q (candidate order); t in [0, N).
  void action_values(const Eigen::Vector3d& s, int t, Eigen::VectorXd& q) const;
  /// The candidate forces.
  const Eigen::VectorXd& forces() const noexcept { return forces_; }
  /// N, the problem's time limit.
  int horizon() const noexcept { return static_cast<int>(values_.size()) - 1; }
  const RegularGrid& grid() const noexcept { return grid_; }
  const UnknownMassProblem& problem() const noexcept { return problem_; }
  /// Bytes of the value arrays V_0 ... V_N (the tables of the solve are freed when it ends).
  std::size_t memory_bytes() const noexcept;

 private:
  UnknownMassProblem problem_;
  BeliefDpParams params_;
  RegularGrid grid_;
  QuadratureRule rule_;
  DoubleIntegratorTask task_;  // the rewards and the box, built once
  Eigen::VectorXd forces_;
  std::vector<Eigen::VectorXd> values_;  // V_0 ... V_N
};

/// What the greedy agent takes its belief to be when it scores the forces. The known-mass
/// policies are the optimal ones of the noisy problem in the box (the LQR is not: it ignores the
/// box, and its trials with the heavy car leave it often).
enum class BeliefAssumption {
  Belief,      ///< the exact belief: Bayes-optimal
  MostLikely,  ///< certainty in the more likely hypothesis (certainty equivalence, box-aware)
  Light,       ///< the light mass known (optimal-light)
  Heavy,       ///< the heavy mass known (optimal-heavy)
};

template <>
struct EnumNames<BeliefAssumption> {
  static constexpr std::array<std::pair<BeliefAssumption, const char*>, 4> values{
      {{BeliefAssumption::Belief, "belief"},
       {BeliefAssumption::MostLikely, "most-likely"},
       {BeliefAssumption::Light, "light"},
       {BeliefAssumption::Heavy, "heavy"}}};
};

/// The keys of a `belief-value-iteration` [agent] table.
struct BeliefDpAgentParams {
  BeliefDpParams grid;
  BeliefAssumption assume = BeliefAssumption::Belief;
};

template <>
struct ParamTraits<BeliefDpAgentParams> {
  static constexpr const char* name = "belief_value_iteration";
  static auto fields() {
    using P = BeliefDpAgentParams;
    return std::make_tuple(field("grid", &P::grid).flatten(),
                           field("assume", &P::assume)
                               .doc("the belief it acts on: the exact one, certainty in the likelier mass, or a known mass"));
  }
};

/// The solution of a problem (cached per problem and grid: agents of the same configuration
/// share one solve; the prior P(light), the start and the true mass do not change it).
std::shared_ptr<const HypothesesValueIteration> solve_hypotheses(const UnknownMassProblem& problem,
                                                                 const BeliefDpParams& params);

/// Acts greedily on the solution: keeps the exact belief (MassHypothesesPerception) and takes
/// the candidate of the highest backed-up value at its decision count (the first of ties), with
/// P(light) replaced as `assume` says (1 or 0 stays put in the backup, so a certain belief
/// scores with the known-mass optimum).
class BeliefGreedyAgent final : public Agent {
 public:
  /// `problem` is the scenario's own (its prior and start), which may differ from the one the
  /// shared solution was solved for in what the solution does not depend on.
  BeliefGreedyAgent(std::shared_ptr<const HypothesesValueIteration> solution, const UnknownMassProblem& problem,
                    BeliefAssumption assume = BeliefAssumption::Belief);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  std::string name() const override { return "belief-value-iteration"; }
  /// V_t at (z, current belief).
  std::optional<double> state_value(const ConstVectorRef& z) const override;
  /// (p, v, P(light)).
  const Eigen::VectorXd& internal_state() const noexcept { return s_; }

 private:
  void act(VectorRef u);
  // P(light) as the agent scores with it.
  double assumed_light() const;
  std::shared_ptr<const HypothesesValueIteration> solution_;
  BeliefAssumption assume_;
  std::unique_ptr<Perception> belief_;
  Eigen::VectorXd s_, q_;
  double u_prev_ = 0.0;
  int t_ = 0;
};

}  // namespace lara
