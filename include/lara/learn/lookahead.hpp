// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Model-based lookahead with real-time DP backups (SPEC section 3; thesis ch. 6): V over the
/// state is approximated by any Approximator; a model, known or learned from experience,
/// predicts each candidate action's outcome, the agent takes
///   u* = argmax_u  r(s, u) + gamma V(s'(s, u))
/// and backs V(s) up toward that value at every visited state.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/rng.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/one_step_search.hpp"
#include "lara/memory/case_memory.hpp"

namespace lara {

/// What the lookahead agent plans with.
class TransitionModel {
 public:
  virtual ~TransitionModel() = default;
  /// Predicts x' (written into `x_next`), the reward and the terminal flag of (x, u); returns
  /// false when the model cannot predict yet (a learned model with no experience).
  virtual bool predict(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next, ModelOutcome& out) = 0;
  /// Learns from one observed transition; a known model ignores it.
  virtual void observe(const ConstVectorRef& x, const ConstVectorRef& u, double reward, const ConstVectorRef& x_next,
                       bool terminal) {
    static_cast<void>(x), static_cast<void>(u), static_cast<void>(reward), static_cast<void>(x_next),
        static_cast<void>(terminal);
  }
  /// Transitions remembered (0 for a known model).
  virtual std::size_t size() const noexcept { return 0; }
};

/// The exact model of a deterministic simulator and task (see KnownModel: it steps its own
/// scratch simulator, which must not be the environment of the running trial).
class KnownTransitionModel final : public TransitionModel {
 public:
  /// Keeps references to `simulator` and `task`; both must outlive the model, or belong to
  /// `owner`, which the model then keeps alive.
  KnownTransitionModel(Environment& simulator, const Task& task, std::shared_ptr<const void> owner = nullptr)
      : owner_(std::move(owner)), model_(simulator, task) {}
  bool predict(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next, ModelOutcome& out) override {
    out = model_.transition(x, u, x_next);
    return true;
  }

 private:
  std::shared_ptr<const void> owner_;
  KnownModel model_;
};

/// Parameters of the learned model; validated at construction. Fields and limits: the table
/// below. Beyond `reach` predict() returns false and the agent scores the action as unexplored.
struct LearnedModelParams {
  int k = 4;
  double sigma = 0.05;
  double rho = 0.01;
  std::size_t max_cases = 100000;
  double reach = 0.1;
};

template <>
struct ParamTraits<LearnedModelParams> {
  static constexpr const char* name = "learned_model";
  static auto fields() {
    using P = LearnedModelParams;
    return std::make_tuple(
        field("k", &P::k).min(1).max(64).doc("neighbours averaged"),
        field("sigma", &P::sigma).above(0).unit("unit box of (x, u)").doc("kernel width"),
        field("rho", &P::rho).min(0).unit("unit box of (x, u)")
            .doc("a transition this close to a remembered one refines it (running mean) instead of being stored"),
        field("max_cases", &P::max_cases).min(1).max(2147483647.0).doc("remembered transitions at most; further ones only refine"),
        field("reach", &P::reach).above(0).unit("unit box of (x, u)")
            .doc("no prediction when the nearest remembered transition is farther than this"));
  }
};

/// A model learned from experience with the case memory: remembered transitions (x, u) ->
/// (x' - x, r, terminal) indexed by (x, u) scaled into the unit box; a prediction is the
/// kernel-weighted average (w_i = exp(-d_i^2 / sigma^2), normalised) of the k nearest — a local
/// constant fit of the state change, the reward and the terminal probability (terminal when
/// it exceeds 1/2). Beyond `reach` of any experience it declines to predict.
class LearnedTransitionModel final : public TransitionModel {
 public:
  LearnedTransitionModel(BoxSpace states, BoxSpace actions, const LearnedModelParams& params = {});
  bool predict(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next, ModelOutcome& out) override;
  void observe(const ConstVectorRef& x, const ConstVectorRef& u, double reward, const ConstVectorRef& x_next,
               bool terminal) override;
  std::size_t size() const noexcept override { return memory_.size(); }
  const BoxSpace& states() const noexcept { return states_; }
  const BoxSpace& actions() const noexcept { return actions_; }
  const LearnedModelParams& params() const noexcept { return params_; }

  /// The kind of the model's save files and byte strings.
  static constexpr std::string_view kKind = "learned-transition-model";
  /// The format version written (and the newest read).
  static constexpr std::uint32_t kFormatVersion = 1;
  /// The remembered transitions as a lara binary container of kind kKind: the state and action
  /// boxes and the parameters (for checking), each case's mean state change, reward, terminal
  /// frequency and count, and the case memory's own to_bytes(). Predictions of a loaded model
  /// equal the saved one's bit for bit (case memory queries do not depend on its tree).
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() into this model, which must have the same boxes
  /// and parameters; otherwise, and for truncated, corrupted, foreign or newer bytes,
  /// std::runtime_error naming the field, the model unchanged.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 private:
  BinaryWriter write_state() const;
  void read_state(BinaryReader in);
  void key(const ConstVectorRef& x, const ConstVectorRef& u);
  BoxSpace states_, actions_, joint_;
  LearnedModelParams params_;
  CaseMemory<Eigen::Dynamic> memory_;
  std::vector<Eigen::VectorXd> delta_;  // per case id: mean state change
  std::vector<double> reward_, terminal_, count_;
  Eigen::VectorXd q_, unit_;
  std::vector<Neighbor> neighbors_;
};

/// Parameters of the lookahead agent; validated at construction. Fields and limits: the table
/// below. The score of a candidate u is sum_{h<H} gamma^h r_h + gamma^H V(s_H) along the model's
/// prediction of holding u for H = horizon decisions (truncated at a predicted terminal state,
/// and bootstrapped from V where a learned model stops predicting). H = 1 is the one-step
/// lookahead; a larger H lets V's differences show when one decision moves the state less than
/// V's resolution (the double integrator moves 0.05 s per decision).
struct LookaheadParams {
  double alpha = 0.5;
  double gamma = 1.0;
  int horizon = 1;
  /// Greedy by default: V's optimism usually explores enough.
  ActionSearchParams search{CandidateKind::Grid, 9, 0, ExplorationKind::Greedy};
};

template <>
struct ParamTraits<LookaheadParams> {
  static constexpr const char* name = "lookahead";
  static auto fields() {
    using P = LookaheadParams;
    return std::make_tuple(
        field("alpha", &P::alpha).above(0).max(1).doc("step of the backup V(s) += alpha * step_size_scale * (target - V(s))"),
        field("gamma", &P::gamma).min(0).max(1).doc("discount"),
        field("horizon", &P::horizon).min(1).max(1000).doc("decisions each candidate is held for in the lookahead"),
        field("search", &P::search).doc("candidate actions (exploration applies too)"));
  }
};

/// Where the lookahead agent's model comes from.
enum class ModelKind {
  Known,    ///< a scratch copy of the problem's own simulator and task
  Learned,  ///< a LearnedTransitionModel of the agent's experience
};
template <>
struct EnumNames<ModelKind> {
  static constexpr std::array<std::pair<ModelKind, const char*>, 2> values{
      {{ModelKind::Known, "known"}, {ModelKind::Learned, "learned"}}};
};

/// The model of a lookahead [agent.model] table.
struct ModelSpec {
  ModelKind kind = ModelKind::Known;
  LearnedModelParams learned;
};

template <>
struct ParamTraits<ModelSpec> {
  static constexpr const char* name = "model";
  static auto fields() {
    using P = ModelSpec;
    return std::make_tuple(field("kind", &P::kind).doc("the simulator itself, or a model learned from experience"),
                           field("learned", &P::learned).flatten());
  }
};

/// The keys of a lookahead [agent] table.
struct LookaheadAgentParams {
  LookaheadParams planning;
  ModelSpec model;
  ApproximatorSpec approximator;
};

template <>
struct ParamTraits<LookaheadAgentParams> {
  static constexpr const char* name = "lookahead";
  static auto fields() {
    using P = LookaheadAgentParams;
    return std::make_tuple(field("planning", &P::planning).flatten(),
                           field("model", &P::model).doc("the transition model it looks ahead through"),
                           field("approximator", &P::approximator)
                               .doc("V over the observation box: kind, its keys (lara show <kind>) and a [skewing] table"));
  }
};

/// A learning agent in the sense of thesis table 2: its knowledge (V and, with a learned
/// model, the model) changes with experience, and its policy is the fixed rule "look one step
/// ahead through the model". Perception is perfect (s = z).
class LookaheadAgent final : public Agent {
 public:
  /// `v` must be built over `observations`.
  LookaheadAgent(std::unique_ptr<Approximator> v, std::unique_ptr<TransitionModel> model, BoxSpace observations,
                 BoxSpace actions, const LookaheadParams& params, std::uint64_t seed);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  std::string name() const override { return "lookahead"; }
  std::size_t memory_size() const override { return v_->size() + model_->size(); }
  /// V(z).
  std::optional<double> state_value(const ConstVectorRef& z) const override { return v_->predict(z); }
  /// Turns learning (V's backups and a learned model's new transitions) and the search's
  /// exploration on (default) or off: off, the agent acts greedily on what it knows, which
  /// stays unchanged bit for bit. Not part of the saved state: loading keeps this agent's own.
  bool set_learning(bool on) noexcept override {
    learning_ = on;
    return true;
  }
  bool learning() const noexcept { return learning_; }
  const Approximator& value_function() const noexcept { return *v_; }
  const TransitionModel& model() const noexcept { return *model_; }
  const LookaheadParams& params() const noexcept { return params_; }
  /// True between start() and end(): a trial is in progress.
  bool in_trial() const noexcept { return in_trial_; }

  // ---- persistence ------------------------------------------------------------------------------

  /// The kind of the agent's save files and byte strings.
  static constexpr std::string_view kKind = "lookahead-agent";
  /// The format version written (and the newest read).
  static constexpr std::uint32_t kFormatVersion = 1;

  /// The agent between trials as a lara binary container of kind kKind: the boxes and every
  /// parameter (for checking), the generator's exact state, V's own to_bytes() and the model:
  /// a LearnedTransitionModel's to_bytes(), or for a KnownTransitionModel only a marker (it
  /// refers to a simulator and a task, which are not data). The previous decision (the only
  /// state of a trial) is not stored, so a loaded agent's next start() continues exactly as
  /// the saved one's would. Throws std::invalid_argument during a trial, or for a model of
  /// another class.
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() into this agent, which must have the same shape:
  /// the same boxes, parameters (bit for bit), a V of the same kind and shape, and a model of
  /// the same class (a known model marker needs this agent to have a KnownTransitionModel,
  /// which is kept; a learned one needs a LearnedTransitionModel of the same boxes and
  /// parameters). Otherwise, and for truncated, corrupted, foreign or newer bytes,
  /// std::runtime_error naming the problem, the agent unchanged. Ends any trial in progress.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 private:
  BinaryWriter write_state() const;
  void read_state(BinaryReader in);
  void act(const ConstVectorRef& z, VectorRef u);
  double score(const ConstVectorRef& z, const ConstVectorRef& u, double here);
  // An action the model cannot predict scores V(z): with optimistic initial values that makes
  // unexplored actions attractive, so exploration comes from V, not from random moves.
  std::unique_ptr<Approximator> v_;
  std::unique_ptr<TransitionModel> model_;
  BoxSpace observations_, actions_;
  LookaheadParams params_;
  OneStepSearch search_;
  Rng rng_;
  ActiveSet active_;
  Eigen::VectorXd z_prev_, u_prev_, x_next_, x_ahead_;
  bool in_trial_ = false;
  bool learning_ = true;
};

}  // namespace lara
