// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// SINS, the self-improving navigation system (SPEC section 7; thesis ch. 5.3): the motor
/// schemas of motor_schemas.hpp (the control module) driven by parameters that case-based
/// perception (case_perception.hpp) chooses and learns (the adaptation module).
///
/// Every `period` decisions the agent
/// 1. forms its input from the navigation signals (navigation_signals.hpp), by `inputs`:
///    `current` (the signals, window 1), `history` (the signals over a window of `cases.window`
///    periods) or `history-parameters` (the signals and the schema parameters in force, over the
///    window);
/// 2. matches the input history against its case library;
/// 3. picks one of the candidate parameter sets (the product of the level lists below) by the
///    values at the matched case position, with the selection policy (greedy, epsilon-greedy,
///    Boltzmann);
/// 4. lets the library learn (create, extend, adapt), recording the chosen parameters as the
///    case's output, normalised by each level list's largest entry;
/// 5. updates the values model-free with SARSA(lambda) over (case position, candidate):
///    replacing traces, discount `gamma` per period, the reward of the period being the sum of
///    the task's rewards (progress to the goal, time and collision penalties) minus
///    `stall_penalty` when the absolute motion over the period's window is below
///    `stall_threshold` (the "lack of motion" penalty). With `reward = record-progress` the
///    task's reward is replaced by the agent's own from what it senses: the decrease of the
///    estimated goal distance below the smallest distance of the trial so far (retreating costs
///    nothing but time, so escaping a trap is not punished), minus time_penalty per second and
///    collision_penalty per bump, plus goal_reward at the goal.
/// With `learning_trials` >= 0 the agent learns in its first `learning_trials` trials only,
/// then acts greedily on a frozen library (the "after learning" evaluation).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/rng.hpp"
#include "lara/nav/case_perception.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/nav/navigation_signals.hpp"

namespace lara {

/// What a SINS case sees (Study 1's input-representation factor).
enum class SinsInputs { Current, History, HistoryParameters };
/// How SINS picks a candidate from the values (Study 1's parameter-selection factor).
enum class SinsSelection { Greedy, EpsilonGreedy, Boltzmann };
/// The reward SINS learns from.
enum class SinsReward {
  Task,            ///< the task's reward (progress, time and collision penalties, goal bonus)
  RecordProgress,  ///< progress counted only past the closest the rover has been to the goal
};

template <>
struct EnumNames<SinsInputs> {
  static constexpr std::array<std::pair<SinsInputs, const char*>, 3> values{
      {{SinsInputs::Current, "current"}, {SinsInputs::History, "history"},
       {SinsInputs::HistoryParameters, "history-parameters"}}};
};
template <>
struct EnumNames<SinsReward> {
  static constexpr std::array<std::pair<SinsReward, const char*>, 2> values{
      {{SinsReward::Task, "task"}, {SinsReward::RecordProgress, "record-progress"}}};
};
template <>
struct EnumNames<SinsSelection> {
  static constexpr std::array<std::pair<SinsSelection, const char*>, 3> values{
      {{SinsSelection::Greedy, "greedy"}, {SinsSelection::EpsilonGreedy, "epsilon-greedy"},
       {SinsSelection::Boltzmann, "boltzmann"}}};
};

/// SINS parameters. Fields, units and limits: the table below; `cases` and `signals` are
/// sub-tables.
struct SinsParams {
  SinsInputs inputs = SinsInputs::History;
  SinsSelection selection = SinsSelection::EpsilonGreedy;
  SinsReward reward = SinsReward::Task;
  int period = 5;
  std::vector<double> goal_levels{0.5, 1.0};
  std::vector<double> obstacle_levels{0.3, 0.6};
  std::vector<double> sphere_levels{1.0, 1.5};
  std::vector<double> noise_levels{0.3, 0.8};
  int noise_persistence = 40;
  double alpha = 0.2;
  double alpha_half_life = 50.0;
  double gamma = 0.9;
  double lambda = 0.7;
  double epsilon = 0.1;
  double temperature = 0.1;
  double stall_penalty = 0.5;
  double time_penalty = 0.1;
  double collision_penalty = 1.0;
  double goal_reward = 10.0;
  double stall_threshold = 0.1;
  std::int64_t learning_trials = -1;
  CasePerceptionParams cases = default_cases();
  NavigationSignalParams signals;
  /// The case-perception settings SINS starts from: 20 cases of up to 5 positions, thresholds
  /// 0.5, one value vector per case (docs/results-chapter5.md, "Tuning").
  static CasePerceptionParams default_cases() {
    CasePerceptionParams c;
    c.max_cases = 20;
    c.max_case_length = 5;
    c.match_threshold = 0.5;
    c.keep_threshold = 0.5;
    c.shared_values = true;
    return c;
  }
  /// Throws std::invalid_argument naming the first bad field and value.
  void validate() const;
};

template <>
struct ParamTraits<SinsParams> {
  static constexpr const char* name = "sins";
  static auto fields() {
    using P = SinsParams;
    return std::make_tuple(
        field("inputs", &P::inputs).doc("current: the signals now; history: over the case window; history-parameters: "
                                        "with the schema parameters in force"),
        field("selection", &P::selection).doc("greedy, epsilon-greedy or boltzmann over the matched position's values"),
        field("reward", &P::reward).doc("task: the task's reward; record-progress: progress past the closest approach so far"),
        field("period", &P::period).min(1).max(100000).doc("decisions between parameter choices"),
        field("goal_levels", &P::goal_levels).min(0).max(100).doc("candidate move-to-goal gains"),
        field("obstacle_levels", &P::obstacle_levels).min(0).max(100).doc("candidate avoid-obstacle gains"),
        field("sphere_levels", &P::sphere_levels).above(0).max(100).unit("m").doc("candidate spheres of influence"),
        field("noise_levels", &P::noise_levels).min(0).max(100).doc("candidate noise gains"),
        field("noise_persistence", &P::noise_persistence).min(1).max(1000000).doc("decisions a noise direction is held"),
        field("alpha", &P::alpha).min(0).max(1).doc("value step size"),
        field("alpha_half_life", &P::alpha_half_life).min(0).unit("trials")
            .doc("step size alpha * h / (h + trials before this one); 0: constant"),
        field("gamma", &P::gamma).min(0).max(1).doc("discount per period"),
        field("lambda", &P::lambda).min(0).max(1).doc("trace decay"),
        field("epsilon", &P::epsilon).min(0).max(1).doc("epsilon-greedy: chance of a uniform candidate"),
        field("temperature", &P::temperature).above(0).doc("boltzmann: temperature of exp(Q / T)"),
        field("stall_penalty", &P::stall_penalty).min(0).doc("subtracted from a period's reward when the rover barely moved"),
        field("time_penalty", &P::time_penalty).min(0).unit("1/s").doc("record-progress: reward -time_penalty per second"),
        field("collision_penalty", &P::collision_penalty).min(0).doc("record-progress: reward -collision_penalty per bump"),
        field("goal_reward", &P::goal_reward).doc("record-progress: added when the trial ends at the goal"),
        field("stall_threshold", &P::stall_threshold).min(0).max(1).doc("absolute motion below which a period is a stall"),
        field("learning_trials", &P::learning_trials).min(-1)
            .doc("trials with learning (-1: every trial); later trials are greedy on the frozen library"),
        field("cases", &P::cases).doc("case-based perception"), field("signals", &P::signals).doc("input signals"));
  }
  /// Each level list holds 1 to 16 entries.
  static void check(const SinsParams& p);
};

/// The candidate parameter sets of SINS: the product of the level lists (goal varying slowest),
/// each with the given noise persistence.
std::vector<MotorSchemaParams> sins_candidates(const SinsParams& params);

/// The SINS agent. Not thread-safe (one per replication).
class SinsAgent final : public Agent {
 public:
  /// `layout` is the rover's observation layout, `decision_interval` the world's (seconds);
  /// `seed` seeds the noise schema (stream "noise") and the selection policy ("selection").
  SinsAgent(const RoverObservationLayout& layout, double decision_interval, const SinsParams& params = {},
            std::uint64_t seed = 0);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "sins".
  std::string name() const override { return "sins"; }
  /// Positions stored over all cases.
  std::size_t memory_size() const override { return perception_.positions(); }

  /// True while the current trial learns.
  bool learning() const noexcept { return learning_; }
  /// The case library.
  const CasePerception& perception() const noexcept { return perception_; }
  /// The case library, writable: seed it with hand-made cases (add_case) or retune it
  /// (set_params) between trials.
  CasePerception& perception() noexcept { return perception_; }
  /// The candidate parameter sets.
  const std::vector<MotorSchemaParams>& candidates() const noexcept { return candidates_; }
  /// The schema parameters in force.
  const MotorSchemaParams& schema_params() const noexcept { return controller_.params(); }
  /// The candidate in force (-1 before the first choice).
  int candidate() const noexcept { return action_; }
  /// The signal tracker (last signals).
  const NavigationSignalTracker& signals() const noexcept { return signals_; }
  /// Trials started.
  std::int64_t trials() const noexcept { return trials_; }
  /// The kind of the agent's save files and byte strings.
  static constexpr std::string_view kKind = "sins-agent";
  /// The save format version this build writes (and the newest it reads).
  /// Version 2 holds a version-2 library (case_perception.hpp); version 1 files still load.
  static constexpr std::uint32_t kFormatVersion = 2;
  /// What the agent has learnt and where its random streams are: the case library with its
  /// values (case_perception.hpp), the trials started, the event counters and the states of
  /// the selection and noise streams. Saved between trials, a loaded agent continues exactly as
  /// the saved one would (same choices, same updates, bit for bit). Throws std::invalid_argument
  /// during a trial (between start() and end()).
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() into this agent, whose parameters must give the
  /// same candidates and input size (the library's own parameters come from the bytes).
  /// Damaged, foreign, newer or other-shape bytes throw std::runtime_error naming the problem
  /// and leave the agent as it was.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

  /// Cases created, extended and adapted since construction.
  std::int64_t created() const noexcept { return created_; }
  std::int64_t extended() const noexcept { return extended_; }
  std::int64_t adapted() const noexcept { return adapted_; }

 private:
  void choose(const ConstVectorRef& z);
  void update(double target_value);
  int select(const Eigen::Ref<const Eigen::VectorXd>& q);
  Eigen::VectorXd input_of(const NavigationSignals& s) const;
  Eigen::VectorXd normalised(int candidate) const;
  double period_reward() const;

  struct Trace {
    int c, j, a;
    double e;
  };
  SinsParams params_;
  std::vector<MotorSchemaParams> candidates_;
  Eigen::Vector4d scale_;  // largest level of each parameter list
  MotorSchemaController controller_;
  NavigationSignalTracker signals_;
  CasePerception perception_;
  Rng rng_;
  std::vector<Trace> traces_;
  bool learning_ = true;
  std::int64_t trials_ = 0;
  int age_ = 0;        // decisions since the last choice
  int action_ = -1;
  int c_ = -1, j_ = -1;  // the position the choice was made at (after learning)
  double reward_ = 0.0;  // the reward over the current period
  double closest_ = 0.0;  // record-progress: the smallest estimated goal distance of the trial
  double dt_;
  RoverObservationLayout layout_;
  void add_reward(double task_reward, const ConstVectorRef& z);
  BinaryWriter write_state() const;
  void read_state(BinaryReader in, std::uint32_t version);
  bool in_trial_ = false;
  std::int64_t created_ = 0, extended_ = 0, adapted_ = 0;
};

}  // namespace lara
