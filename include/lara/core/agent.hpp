// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The agent contract (SPEC section 1; thesis ch. 2, table 2): an internal state
/// s_t = Psi(s_{t-1}, u_{t-1}, z_t) kept by the agent and a policy u_t = pi(s_t).
///
/// The episode loop talks to an agent through three calls, so that an on-policy learner sees
/// (s, u, r, s', u') in one place:
///
/// | expression | meaning |
/// |---|---|
/// | `a.start(z, u)` | a trial begins with sensation z; write the first action into u |
/// | `a.step(r, z, u)` | reward r arrived with sensation z; write the next action into u |
/// | `a.end(r, z, outcome)` | the trial ended with reward r in sensation z, terminated or truncated |
///
/// A truncated trial's last state is not terminal: a learner bootstraps from it
/// (SPEC section 5). `is_agent_v<A>` checks these; `Agent` is the type-erased form. The four
/// agent kinds of the thesis differ in what `step` changes: a reactive agent keeps s = z and a
/// fixed pi; an adaptive one changes pi; a learning one keeps knowledge in s; a learning
/// adaptive one does both.
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "lara/core/environment.hpp"

namespace lara {

/// How a trial ended.
enum class Outcome {
  Terminated,  ///< a terminal state of the task was reached (value 0 beyond it)
  Truncated,   ///< the time limit was reached (the state still has a value)
};

/// "terminated" or "truncated".
const char* to_string(Outcome outcome) noexcept;

/// Abstract agent.
///
/// **Threads** (docs/concurrency.md): start, step, end and loading change the agent; only
/// const member functions (name, memory_size, state_value) may run while another thread uses
/// it, and only with each other. Agents take no lock (the learning step must not pay for one):
/// threads sharing an agent synchronise themselves — the Python binding holds the lock of the
/// agent's approximator (or of the agent) around every call and a whole run_episode.
class Agent {
 public:
  virtual ~Agent() = default;
  virtual void start(const ConstVectorRef& z, VectorRef u) = 0;
  virtual void step(double reward, const ConstVectorRef& z, VectorRef u) = 0;
  virtual void end(double reward, const ConstVectorRef& z, Outcome outcome) = 0;
  /// A short name for reports ("lqr", "sarsa-cmac", ...).
  virtual std::string name() const = 0;
  /// Memory in use by what the agent learned: parameters or cases (0 for fixed policies).
  virtual std::size_t memory_size() const { return 0; }
  /// The value the agent holds for sensation z (value-function pictures): e.g. max_u Q(z, u) of
  /// a learner, V(z) of a planner; none for agents without one. Read-only.
  virtual std::optional<double> state_value(const ConstVectorRef& z) const {
    static_cast<void>(z);
    return std::nullopt;
  }
  /// Switches learning and exploration off (greedy evaluation episodes that leave what was
  /// learned alone) or back on. Returns false, changing nothing, for an agent that cannot.
  virtual bool set_learning(bool on) {
    static_cast<void>(on);
    return false;
  }
};

namespace detail {
template <class A, class = void>
struct is_agent : std::false_type {};
template <class A>
struct is_agent<A, std::void_t<decltype(std::declval<A&>().start(
                                   std::declval<const Eigen::VectorXd&>(),
                                   std::declval<Eigen::VectorXd&>())),
                               decltype(std::declval<A&>().step(
                                   0.0, std::declval<const Eigen::VectorXd&>(),
                                   std::declval<Eigen::VectorXd&>())),
                               decltype(std::declval<A&>().end(
                                   0.0, std::declval<const Eigen::VectorXd&>(), Outcome{}))>>
    : std::true_type {};
}  // namespace detail

/// True when A meets the agent requirements above.
template <class A>
inline constexpr bool is_agent_v = detail::is_agent<A>::value;

}  // namespace lara
