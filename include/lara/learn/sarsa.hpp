// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Gradient-descent SARSA(lambda) over the joint state-action space with one-step search
/// (SPEC sections 3 and 5; thesis ch. 4): Q(s, u) is any Approximator over q = [z; u], actions
/// come from OneStepSearch, and the TD error
///   delta = r + gamma Q(s', u') - Q(s, u)   (terminal s': delta = r - Q(s, u))
/// is applied along eligibility traces of the active sets. Q(s, u) is the value of the pair when
/// it began (with its visit and active set, one query for the memory-based approximators): only
/// the agent changes Q during a trial (run_episode holds it), and between the pair's start and
/// the TD error that uses it the agent only reads Q.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"
#include "lara/learn/one_step_search.hpp"
#include "lara/learn/traces.hpp"

namespace lara {

/// Learning parameters; validated by SarsaAgent's constructor. Fields and limits: the table
/// below. The update adds alpha * step_size_scale() * delta * e_i, so alpha is the fraction of
/// the error corrected at a visited input (for a CMAC, alpha / T per tiling).
struct SarsaParams {
  double alpha = 0.5;
  double gamma = 1.0;
  double lambda = 0.9;
  TraceKind traces = TraceKind::Replacing;
  double trace_cutoff = 1e-3;
  /// Trials over which the step size falls to half: alpha_t = alpha * tau / (tau + t) after t
  /// learning trials (a schedule whose sum diverges and whose squares' sum converges, so the
  /// estimate can settle); 0 keeps alpha constant (the thesis's algorithm).
  double alpha_decay = 0.0;
  /// Learning trials after which epsilon (epsilon-greedy) and the temperature (Boltzmann) are
  /// halved: exploration fades geometrically, so early trials explore and late ones act
  /// nearly greedily; 0 keeps them constant.
  double exploration_half_life = 0.0;
  ActionSearchParams search;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<SarsaParams> {
  static constexpr const char* name = "sarsa";
  static auto fields() {
    using P = SarsaParams;
    return std::make_tuple(
        field("alpha", &P::alpha).above(0).max(1).doc("step size: the fraction of the TD error corrected at a visited input"),
        field("gamma", &P::gamma).min(0).max(1).doc("discount; 1 for the finite-horizon trials of the thesis"),
        field("lambda", &P::lambda).min(0).max(1).doc("trace decay"),
        field("traces", &P::traces).doc("eligibility traces"),
        field("trace_cutoff", &P::trace_cutoff).min(0).below(1).doc("traces below this are dropped"),
        field("alpha_decay", &P::alpha_decay).min(0).max(1e9).unit("trials")
            .doc("alpha * tau / (tau + t) after t learning trials; 0 = constant alpha"),
        field("exploration_half_life", &P::exploration_half_life).min(0).max(1e9).unit("trials")
            .doc("epsilon and the Boltzmann temperature halve every this many learning trials; 0 = constant"),
        field("search", &P::search).doc("candidate actions and exploration"));
  }
};

/// The keys of a sarsa [agent] table: the learning parameters and Q's approximator.
struct SarsaAgentParams {
  SarsaParams learning;
  ApproximatorSpec approximator;
};

template <>
struct ParamTraits<SarsaAgentParams> {
  static constexpr const char* name = "sarsa";
  static auto fields() {
    using P = SarsaAgentParams;
    return std::make_tuple(
        field("learning", &P::learning).flatten(),
        field("approximator", &P::approximator)
            .doc("Q over the joint (z, u) box: kind, its keys (lara show <kind>) and a [skewing] table"));
  }
};

/// A learning-adaptive agent in the sense of thesis table 2 when learning (its policy changes
/// with experience); with `set_learning(false)` it acts greedily on a frozen Q (reactive).
/// Perception is perfect (s = z). Per-decision work does not allocate.
class SarsaAgent final : public Agent {
 public:
  /// `q` must be built over product(observations, actions) (its input dimension is checked).
  /// With `loop = Compiled` the agent runs the compiled decision loop for Q's concrete type
  /// when there is one (a dense CMAC over a grid of candidates without refinement), and the
  /// loop over the virtual Approximator interface otherwise; `Generic` always runs the latter.
  /// Both give the same actions and updates bit for bit.
  enum class Loop { Compiled, Generic };
  SarsaAgent(std::unique_ptr<Approximator> q, BoxSpace observations, BoxSpace actions,
             const SarsaParams& params, std::uint64_t seed, Loop loop = Loop::Compiled);
  ~SarsaAgent() override;
  SarsaAgent(SarsaAgent&&);
  SarsaAgent& operator=(SarsaAgent&&);

  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  std::string name() const override { return "sarsa"; }
  std::size_t memory_size() const override { return q_->size(); }
  /// max_u Q(z, u) over 21 actions per action dimension spaced evenly across the action box,
  /// ends included (read-only: the agent's state and random streams are untouched).
  std::optional<double> state_value(const ConstVectorRef& z) const override;

  /// Turns learning and exploration on (default) or off.
  bool set_learning(bool on) noexcept override {
    learning_ = on;
    return true;
  }
  bool learning() const noexcept { return learning_; }
  const Approximator& q() const noexcept { return *q_; }
  Approximator& q() noexcept { return *q_; }
  const SarsaParams& params() const noexcept { return params_; }
  /// Q(z, u) of the current estimate.
  double value(const ConstVectorRef& z, const ConstVectorRef& u) const;
  /// The greedy action at z (no exploration), written into u; returns its value.
  double greedy_action(const ConstVectorRef& z, VectorRef u);
  /// The loop the agent runs: Compiled only when Q has a compiled path.
  Loop loop() const noexcept { return cmac_ ? Loop::Compiled : Loop::Generic; }
  /// Live traces (for tests and diagnostics).
  const EligibilityTraces& traces() const noexcept { return traces_; }
  /// True between start() and end(): a trial is in progress.
  bool in_trial() const noexcept { return in_trial_; }
  /// Learning trials ended so far (the t of the alpha and exploration schedules).
  std::int64_t learning_trials() const noexcept { return learning_trials_; }
  /// The step size of the next trial, or of the current one during a trial (alpha under its
  /// schedule).
  double current_alpha() const noexcept;
  /// The factor on epsilon and the temperature set at the start of the last trial
  /// (2^(-t / exploration_half_life), 1 without a half-life).
  double exploration_scale() const noexcept { return search_.exploration_scale(); }

  // ---- persistence ------------------------------------------------------------------------------

  /// The kind of the agent's save files and byte strings.
  static constexpr std::string_view kKind = "sarsa-agent";
  /// The format version written (and the newest read). Version 2 adds the schedule
  /// parameters and the count of learning trials; version 1 files load with a count of 0.
  static constexpr std::uint32_t kFormatVersion = 2;

  /// The agent between trials as a lara binary container (binary_io.hpp) of kind kKind: the
  /// observation and action boxes and every parameter (for checking), the learning flag, the
  /// exploration generator's exact state, the count of learning trials and Q's own
  /// to_bytes(). Nothing of a trial is stored: between trials the eligibility traces are
  /// empty and the current pair is dead, so a loaded agent's next start() continues exactly as
  /// the saved one's would (same actions, same updates, bit for bit). Throws std::invalid_argument during a trial (between start() and
  /// end()), when the traces and the current pair would be lost.
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() into this agent, which must have the same shape:
  /// the same observation and action boxes, the same parameters (SarsaParams, compared bit for
  /// bit) and a Q of the same kind and shape. Truncated, corrupted, foreign, newer or other-
  /// shape bytes raise std::runtime_error naming the field, and leave the agent unchanged.
  /// Ends any trial in progress (the traces are cleared; call start() next).
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 private:
  // The decision loop is written once, over a "path" type: how Q scores the candidates, forms
  // the active set of the current pair and values it (sarsa.cpp). GenericPath uses the virtual
  // Approximator interface (any approximator, any candidates); DenseCmacPath is the compiled
  // composition for a dense CMAC over a fixed grid of candidates, which reuses the chosen
  // candidate's tiles from the scoring. Both give the same numbers bit for bit.
  struct GenericPath;
  struct DenseCmacPath;
  template <class Path>
  double choose_on(Path& path, const ConstVectorRef& z, VectorRef u, bool explore);
  template <class Path>
  void start_on(Path& path, const ConstVectorRef& z, VectorRef u);
  template <class Path>
  void step_on(Path& path, double reward, const ConstVectorRef& z, VectorRef u);
  template <class Path>
  void end_on(Path& path, double reward, const ConstVectorRef& z, Outcome outcome);
  template <class F>
  decltype(auto) on_path(F&& f);

  BinaryWriter write_state() const;
  void read_state(BinaryReader in, std::uint32_t version);
  double scheduled_alpha() const noexcept;  // alpha after learning_trials_ trials
  void begin_trial();                       // the schedules of the trial starting

  std::unique_ptr<Approximator> q_;
  BoxSpace observations_, actions_;
  SarsaParams params_;
  OneStepSearch search_;
  Rng rng_;
  EligibilityTraces traces_;
  std::unique_ptr<GenericPath> generic_;  // exactly one of the two paths is set
  std::unique_ptr<DenseCmacPath> cmac_;
  Eigen::VectorXd u_next_;
  bool learning_ = true;
  bool in_trial_ = false;
  std::int64_t learning_trials_ = 0;
  double alpha_ = 0.0;  // params_.alpha under its schedule, fixed for the trial
};

}  // namespace lara
