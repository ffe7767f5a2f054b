// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The episode ("trial") loop: environment, task and agent in synchronous discrete time
/// (SPEC section 1). A trial ends at a terminal state of the task (termination) or at its time
/// limit or a state where the task truncates it (truncation); the agent is told which.
#pragma once

#include "lara/core/agent.hpp"
#include "lara/core/check.hpp"
#include "lara/core/criterion.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/task.hpp"
#include "lara/core/trajectory.hpp"

namespace lara {

/// The summary of one trial.
struct EpisodeResult {
  int steps = 0;               ///< decisions taken
  double total_reward = 0.0;   ///< sum of rewards (finite-horizon criterion)
  double criterion_value = 0.0;///< the task's criterion applied to the rewards
  Outcome outcome = Outcome::Truncated;
  /// The cost the thesis reports: minus the summed reward.
  double cost() const noexcept { return -total_reward; }
};

/// Options of one trial.
struct EpisodeOptions {
  /// Decisions before truncation; 0 (default) uses the task's time_limit().
  int max_steps = 0;
  /// When not null, receives the trial's trajectory.
  TrajectoryRecorder* recorder = nullptr;
};

/// Runs one trial. `rng` is the trial's generator: the start state and the environment's noise
/// draw from independent sub-streams of it ("initial-state", "environment"), so an agent that
/// draws from its own generator never shifts them. Actions are validated (a NaN or a wrong
/// dimension throws std::invalid_argument naming "action") and clamped into the action box
/// before they are applied, recorded and rewarded.
template <class Env, class Tsk, class Agt>
EpisodeResult run_episode(Env& env, const Tsk& task, Agt& agent, Rng& rng,
                          const EpisodeOptions& options = {}) {
  static_assert(is_environment_v<Env>, "Env does not meet the environment requirements");
  static_assert(is_task_v<Tsk>, "Tsk does not meet the task requirements");
  static_assert(is_agent_v<Agt>, "Agt does not meet the agent requirements");
  const BoxSpace& actions = env.action_space();
  const int limit = options.max_steps > 0 ? options.max_steps : task.time_limit();
  LARA_CHECK(limit > 0, "episode time limit must be positive, got ", limit);

  Eigen::VectorXd x(env.state_space().dim()), x_prev(x.size());
  Eigen::VectorXd z(env.observation_space().dim()), u(actions.dim());
  Rng start_rng = rng.split("initial-state");
  Rng env_rng = rng.split("environment");
  task.initial_state(start_rng, x);
  env.reset(x, env_rng);
  env.observe(z);
  if (options.recorder) {
    options.recorder->begin(env.state_space(), env.observation_space(), actions);
    options.recorder->record_start(env.state(), z);
  }

  CriterionAccumulator criterion(task.criterion());
  EpisodeResult result;
  u.setZero();
  agent.start(z, u);
  for (int t = 0;; ++t) {
    actions.validate(u, "action");
    actions.clamp(u);
    x_prev = env.state();
    env.step(u);
    const double r = task.reward(x_prev, u, env.state());
    criterion.add(r);
    result.total_reward += r;
    env.observe(z);
    if (options.recorder) options.recorder->record_step(u, r, env.state(), z);
    result.steps = t + 1;
    if (task.is_terminal(env.state())) {
      result.outcome = Outcome::Terminated;
      agent.end(r, z, Outcome::Terminated);
      break;
    }
    if (result.steps >= limit || task_truncates(task, env.state())) {
      result.outcome = Outcome::Truncated;
      agent.end(r, z, Outcome::Truncated);
      break;
    }
    agent.step(r, z, u);
  }
  result.criterion_value = criterion.value();
  return result;
}

extern template EpisodeResult run_episode<Environment, Task, Agent>(Environment&, const Task&,
                                                                    Agent&, Rng&,
                                                                    const EpisodeOptions&);

}  // namespace lara
