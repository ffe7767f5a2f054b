// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The task contract (SPEC section 1; thesis ch. 2): where trials start, the reward
/// r' = R(x, u, x'), which states end a trial, the time limit, and the performance criterion.
///
/// **Task requirements** (for templates). A type `T` is a task when, for `const T& t`,
/// `Rng& rng`, vectors `x`, `u`, `x_next` and a writable `x0`:
///
/// | expression | meaning |
/// |---|---|
/// | `t.initial_state(rng, x0)` | writes the start state of a trial |
/// | `t.reward(x, u, x_next)` | `double`: the reward of the transition (includes any terminal reward) |
/// | `t.is_terminal(x_next)` | `bool`: the trial ends in x_next (termination: bootstraps 0) |
/// | `t.time_limit()` | `int`: decisions per trial; reaching it truncates (bootstraps) |
/// | `t.criterion()` | `PerformanceCriterion` used to score a trial |
///
/// Optionally, `t.is_truncated(x_next)` (`bool`): the trial stops in x_next before the time
/// limit without x_next being terminal (it bootstraps, like the time limit). Tasks whose trials
/// end only at the time limit leave it out; `task_truncates(t, x_next)` asks a task that has it.
///
/// `is_task_v<T>` checks these; `Task` is the type-erased form.
#pragma once

#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "lara/core/criterion.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/rng.hpp"

namespace lara {

/// Abstract task. Implementations are immutable after construction (const member functions).
class Task {
 public:
  virtual ~Task() = default;
  virtual void initial_state(Rng& rng, VectorRef x0) const = 0;
  virtual double reward(const ConstVectorRef& x, const ConstVectorRef& u,
                        const ConstVectorRef& x_next) const = 0;
  virtual bool is_terminal(const ConstVectorRef& x_next) const = 0;
  virtual int time_limit() const = 0;
  virtual PerformanceCriterion criterion() const { return {}; }
  /// True when the trial stops in x_next before the time limit, x_next not being terminal (an
  /// outside limit, such as a wrapped Gymnasium environment's); false by default.
  virtual bool is_truncated(const ConstVectorRef& /*x_next*/) const { return false; }
};

namespace detail {
template <class T, class = void>
struct is_task : std::false_type {};
template <class T>
struct is_task<
    T, std::void_t<decltype(std::declval<const T&>().initial_state(
                       std::declval<Rng&>(), std::declval<Eigen::VectorXd&>())),
                   decltype(double(std::declval<const T&>().reward(
                       std::declval<const Eigen::VectorXd&>(), std::declval<const Eigen::VectorXd&>(),
                       std::declval<const Eigen::VectorXd&>()))),
                   decltype(bool(std::declval<const T&>().is_terminal(
                       std::declval<const Eigen::VectorXd&>()))),
                   decltype(int(std::declval<const T&>().time_limit())),
                   decltype(PerformanceCriterion(std::declval<const T&>().criterion()))>>
    : std::true_type {};
}  // namespace detail

/// True when T meets the task requirements above.
template <class T>
inline constexpr bool is_task_v = detail::is_task<T>::value;

namespace detail {
template <class T, class = void>
struct has_truncation : std::false_type {};
template <class T>
struct has_truncation<T, std::void_t<decltype(bool(std::declval<const T&>().is_truncated(
                             std::declval<const Eigen::VectorXd&>())))>> : std::true_type {};
}  // namespace detail

/// t.is_truncated(x_next) for a task that has it; false (at no cost) for one that does not.
template <class T, class X>
bool task_truncates(const T& t, const X& x_next) {
  if constexpr (detail::has_truncation<T>::value) {
    return t.is_truncated(x_next);
  } else {
    return false;
  }
}

}  // namespace lara
