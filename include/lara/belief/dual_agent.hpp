// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The dual learning agent of the unknown-mass problem (SPEC section 8; thesis ch. 6): it learns
/// V over its internal state (p, v, belief, time) with any approximator (case-based by default)
/// and picks forces by looking ahead through both the physical and the belief dynamics, with an
/// expectation over what it will observe. A push that will teach it the mass moves the belief
/// in the lookahead, and V values the belief, so the agent probes where information pays.
///
/// **Lookahead.** A candidate force u is held for H' = min(horizon, decisions left) decisions.
/// The belief predicts the summed velocity change S over the hold: for two hypotheses a mixture,
/// S ~ N(H' h theta_i, H' sigma^2) with weights b and 1 - b (h = Delta u); for the Gaussian
/// belief S ~ N(H' h mu, (H' h s)^2 + H' sigma^2). S is a sufficient statistic of the hold's
/// observations, so the successor belief is one exact update with the regressor H' h, the
/// observation S and the noise sigma sqrt(H') (belief/belief.hpp). The motion follows the hold's
/// mean path given S (each decision's velocity change S / H'): exact for the velocity and the
/// belief at the end of the hold, an approximation of the position (it ignores the spread of
/// the path within the hold, a second-order effect over a few decisions). Along that path every
/// bound of every decision is linear in S, so the trial stays in the box exactly for S in one
/// interval: leaving has the exact Gaussian probability of S outside it and is worth the exit
/// reward (the running cost of the decisions before the exit is left out), and the staying
/// part is integrated by an n-point Gauss-Legendre rule over the interval (within 6 sd of the
/// component's mean) against the normal density, its weights rescaled to sum to P(stay). (A Gauss-Hermite rule over all of S does not
/// converge here: the exit is a jump in the integrand, and 5, 9, 15 and 31 nodes gave -8.98,
/// -11.19, -4.63 and -7.72 for a score whose rollouts give -6.59 +- 0.11.) The score of u is the
/// expected sum of the rewards along the path plus V at the successor.
///
/// **Learning.** At each decision V(s, t / N) moves toward the best score by alpha (real-time DP
/// backups at the visited internal states); V at the horizon is 0. Time is an input because the
/// task is finite and noisy: without it the running cost of the gusts would drive a stationary
/// V down without bound. Actions are greedy (ties: the first candidate); exploration comes from
/// V's optimistic start (0 where every trial costs more), as in learn/lookahead.hpp.
///
/// **Prior value** (`prior_value = "known-mass"`): V = E_belief[V_m] + the approximator, where
/// V_m is the optimum with the mass m known (in the box, with the gusts; for two hypotheses
/// b V_light + (1 - b) V_heavy; KnownMassValues). That expectation is what the agent could expect
/// if it were about to be told the mass, so it bounds the Bayes-optimal value from above, and the
/// approximator learns the (non-positive) price of not being told: the value of information. The bound is still
/// optimistic, so exploration still comes from it, but only where information is missing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/params.hpp"
#include "lara/belief/belief.hpp"
#include "lara/belief/belief_dp.hpp"

namespace lara {

/// What V starts from before it learns.
enum class DualPriorValue {
  None,       ///< V is the approximator alone (0 where it has not learnt: optimistic)
  KnownMass,  ///< V = the belief's expectation of the known-mass optima + the approximator
};

template <>
struct EnumNames<DualPriorValue> {
  static constexpr std::array<std::pair<DualPriorValue, const char*>, 2> values{
      {{DualPriorValue::None, "none"}, {DualPriorValue::KnownMass, "known-mass"}}};
};

/// Lookahead and learning parameters. Fields and limits: the table below.
struct DualParams {
  double alpha = 0.5;
  int horizon = 5;
  int forces = 9;
  int quadrature = 12;
  DualPriorValue prior_value = DualPriorValue::None;
  int prior_nodes = 41;
  int prior_masses = 10;
  /// Two hypotheses: the P(light) the agent's belief starts from, 0 for the problem's prior. Set
  /// above the prior it weighs the light car more than the prior does: cheaper light trials,
  /// dearer heavy ones (the trade-off of docs/results-chapter6.md). The environment still draws
  /// the mass from the problem's prior.
  double prior_light = 0.0;
  /// false: no backups from the first trial on (V stays at its start: the prior value and an
  /// untrained approximator), the frozen ablation; set_learning can still turn them on.
  bool learn = true;
};

template <>
struct ParamTraits<DualParams> {
  static constexpr const char* name = "dual";
  static auto fields() {
    using P = DualParams;
    return std::make_tuple(
        field("alpha", &P::alpha).above(0).max(1).doc("step of the backup V(s) += alpha * (best score - V(s))"),
        field("horizon", &P::horizon).min(1).max(1000).doc("decisions each candidate force is held for in the lookahead"),
        field("forces", &P::forces).min(2).max(1001).doc("candidate forces, evenly spaced over the force box"),
        field("quadrature", &P::quadrature).min(1).max(64).doc("Gauss-Legendre nodes per component of the predicted observation, over its staying range"),
        field("prior_value", &P::prior_value)
            .doc("none, or known-mass: V starts from the belief's expectation of the known-mass optima and learns the difference"),
        field("prior_nodes", &P::prior_nodes).min(2).max(1001).doc("known-mass: grid nodes along p and along v of the known-mass programs"),
        field("prior_masses", &P::prior_masses).min(2).max(64)
            .doc("known-mass, Gaussian prior: values of 1/m solved over the prior's range (even)"),
        field("prior_light", &P::prior_light).min(0).below(1)
            .doc("two hypotheses: the P(light) the belief starts from (0: the problem's prior); "
                 "above the prior it trades heavy-trial cost for light-trial cost"),
        field("learn", &P::learn).doc("false: V never learns (stays at its start; the frozen ablation)"));
  }
};

/// The keys of a `dual` [agent] table.
struct DualAgentParams {
  DualParams planning;
  /// A case-based memory with its defaults (lara show case-based).
  ApproximatorSpec approximator{"case-based", {}, {}, std::nullopt};
};

template <>
struct ParamTraits<DualAgentParams> {
  static constexpr const char* name = "dual";
  static auto fields() {
    using P = DualAgentParams;
    return std::make_tuple(field("planning", &P::planning).flatten(),
                           field("approximator", &P::approximator)
                               .doc("V over (p, v, belief, time): kind, its keys (lara show <kind>) and a [skewing] table"));
  }
};

/// The known-mass optima V_m(p, v, t) of the masses a problem's prior allows, and their
/// expectation under a belief: the prior value of the dual agent. Each optimum is a slice of the
/// belief program on a belief axis of two nodes, 0 and 1, where a certain belief stays certain,
/// so each slice is the noisy known-mass program in the box (belief/belief_dp.hpp); the
/// programs are cached like solve_hypotheses.
///
/// * Two hypotheses: one program; the expectation is b V_light + (1 - b) V_heavy.
/// * Gaussian over theta = 1/m: `masses` values of theta evenly over the prior's range (mean +-
///   4 std), solved two at a time; the expectation is a 7-node Gauss-Hermite rule over N(mean,
///   std^2), each node clamped into the range and V linear in theta between the solved values.
class KnownMassValues {
 public:
  /// `nodes` grid nodes along p and along v; `masses` (even, >= 2) is read for a Gaussian prior.
  KnownMassValues(const UnknownMassProblem& problem, int nodes, int masses);
  /// The belief's expectation of V_m at the internal state s = (p, v, belief...) and decision t.
  double expected(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const;
  /// V_m(p, v, t) for theta = 1/m (linear between the solved values for a Gaussian prior).
  double at_theta(double theta, double p, double v, int t) const;
  /// N, the problem's time limit.
  int horizon() const noexcept { return horizon_; }
  /// The solved values of theta, descending (light first).
  const std::vector<double>& thetas() const noexcept { return thetas_; }

 private:
  struct Slice {
    std::shared_ptr<const HypothesesValueIteration> program;
    double belief;  // 1: the program's light mass, 0: its heavy mass
  };
  double slice_value(const Slice& slice, double p, double v, int t) const;
  bool hypotheses_ = true;  // the prior's kind: two masses, or a Gaussian over theta
  std::vector<double> thetas_;
  std::vector<Slice> slices_;  // one per theta
  QuadratureRule rule_;
  int horizon_ = 0;
};

/// The dual learning agent (see the file comment).
class DualAgent final : public Agent {
 public:
  /// `v` must be built over value_box(problem). With prior_value = known-mass, `known` holds the
  /// problem's known-mass optima; otherwise it is ignored.
  DualAgent(const UnknownMassProblem& problem, std::unique_ptr<Approximator> v, const DualParams& params,
            std::shared_ptr<const KnownMassValues> known = nullptr);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  std::string name() const override { return "dual"; }
  std::size_t memory_size() const override { return v_->size(); }
  /// V at (z, the current belief, the current decision).
  std::optional<double> state_value(const ConstVectorRef& z) const override;

  /// The box V lives on: (p, v) of the problem, the belief's statistics, and time in [0, 1].
  static BoxSpace value_box(const UnknownMassProblem& problem);
  /// The internal state (p, v, belief...).
  const Eigen::VectorXd& internal_state() const noexcept { return s_; }
  /// The scores of the candidate forces at the last decision (candidate order) and the forces.
  const Eigen::VectorXd& scores() const noexcept { return scores_; }
  const Eigen::VectorXd& forces() const noexcept { return forces_; }
  const Approximator& value_function() const noexcept { return *v_; }

  /// Turns learning on (default) or off. Off, the agent acts as it would on the same V but
  /// backs nothing up: V and its approximator's state stay as they are, bit for bit (for
  /// evaluation episodes and frozen ablations).
  bool set_learning(bool on) noexcept override {
    learning_ = on;
    return true;
  }
  bool learning() const noexcept { return learning_; }
  /// True between start() and end().
  bool in_trial() const noexcept { return in_trial_; }

  // ---- persistence ------------------------------------------------------------------------------

  /// The kind of the agent's save files and byte strings.
  static constexpr std::string_view kKind = "dual-agent";
  /// The save format version this build writes (and the newest it reads).
  static constexpr std::uint32_t kFormatVersion = 1;
  /// The agent between trials as a lara binary container (binary_io.hpp) of kind kKind: every
  /// problem field the agent plans with and every DualParams field (for checking), the
  /// learning flag and V's own to_bytes(). The belief and the decision count start afresh with
  /// each trial and the known-mass optima follow from the problem, so a loaded agent's next
  /// trials equal the saved one's bit for bit. The problem's true_mass is not checked: it is
  /// the environment's, not the agent's knowledge (an agent trained on drawn masses may be
  /// evaluated on a fixed one), nor is `learn` (the flag itself is saved). Throws
  /// std::invalid_argument during a trial.
  std::string to_bytes() const;
  /// Restores a to_bytes() state into this agent, which must plan with the same problem and
  /// parameters and hold a V of the same kind and shape. Bad bytes raise std::runtime_error
  /// naming the field and leave the agent unchanged; std::invalid_argument during a trial.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 private:
  void act(VectorRef u);
  double score(double u);
  double value_at(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const;
  // The prior part of V at (s, t): 0, or the belief's mix of the known-mass optima.
  double prior_at(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const;
  BinaryWriter write_state() const;
  void read_state(BinaryReader in);

  UnknownMassProblem problem_;
  std::unique_ptr<Approximator> v_;
  DualParams params_;
  std::shared_ptr<const KnownMassValues> known_;
  std::unique_ptr<Perception> belief_;
  QuadratureRule rule_;
  Eigen::VectorXd forces_, scores_, s_, s_next_, input_;
  mutable Eigen::VectorXd scratch_;  // value_at's input
  Eigen::VectorXd node_weight_;      // score's unnormalised rule weights
  ActiveSet active_;
  double u_prev_ = 0.0;
  int t_ = 0;
  bool learning_ = true;
  bool in_trial_ = false;
};

}  // namespace lara
