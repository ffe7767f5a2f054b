// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// One trial driven from outside, one decision per call: run_episode's loop turned inside out,
/// for callers that own the loop (Gymnasium's reset/step, vectorised environments). Each step
/// does what run_episode does for one decision — validate and clamp the action, step the
/// environment, reward the transition from the task, observe — and says whether the trial
/// terminated (the task's terminal set) or was truncated (its time limit).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "lara/core/environment.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/task.hpp"

namespace lara {

/// What one decision gave.
struct StepResult {
  double reward = 0.0;
  bool terminated = false;  ///< the new state is terminal
  bool truncated = false;   ///< the time limit was reached (and the state is not terminal)
};

/// Steps one environment under one task. Keeps references to both, which must outlive it.
/// Not thread-safe (one trial at a time); does not allocate after construction.
class Stepper {
 public:
  Stepper(Environment& env, const Task& task);

  /// Starts a trial at the task's start state drawn from Rng(start_seed), the environment's
  /// noise from Rng(noise_seed); writes the first observation into z.
  void reset(std::uint64_t start_seed, std::uint64_t noise_seed, VectorRef z);
  /// Starts a trial at state x (validated), the noise from Rng(noise_seed).
  void reset_to(const ConstVectorRef& x, std::uint64_t noise_seed, VectorRef z);
  /// One decision under action u (validated: a NaN or a wrong dimension throws naming
  /// "action"; clamped into the action box); writes the new observation into z. Throws
  /// std::logic_error before the first reset.
  StepResult step(const ConstVectorRef& u, VectorRef z);

  /// Truncates after `n` decisions instead of the task's time limit (0: the task's); n >= 0.
  void set_max_steps(int n);
  /// Decisions since the last reset.
  int steps() const noexcept { return steps_; }
  Environment& environment() noexcept { return env_; }
  const Task& task() const noexcept { return task_; }

 private:
  Environment& env_;
  const Task& task_;
  Eigen::VectorXd x_, x_prev_, u_;
  int steps_ = 0;
  int max_steps_ = 0;
  bool started_ = false;
};

}  // namespace lara
