// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The environment contract (SPEC section 1; thesis ch. 2): a state x in R^n, actions u in a box
/// U, dynamics x' = F(x, u) and a sensor z = H(x).
///
/// **Environment requirements** (for templates such as `run_episode`). A type `E` is an
/// environment when, for `E& e`, `const E& ce`, `Rng& rng`, vectors `x`, `u` and a writable
/// `z`:
///
/// | expression | meaning |
/// |---|---|
/// | `ce.state_space()` | `const BoxSpace&`: the nominal region of x (scaling, plotting) |
/// | `ce.action_space()` | `const BoxSpace&`: U; `step` clamps u into it |
/// | `ce.observation_space()` | `const BoxSpace&`: the range of z |
/// | `e.reset(x, rng)` | sets the state to x; `rng` seeds process and sensor noise for the trial |
/// | `ce.state()` | `const Eigen::VectorXd&`: the current x |
/// | `e.step(u)` | advances one decision interval: x <- F(x, clamp(u)) |
/// | `e.observe(z)` | writes z = H(x) (may draw sensor noise) |
/// | `ce.decision_interval()` | seconds per decision |
///
/// `is_environment_v<E>` checks these at compile time. `Environment` below is the type-erased
/// form for runtime composition; it satisfies the requirements itself.
#pragma once

#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"

namespace lara {

using VectorRef = Eigen::Ref<Eigen::VectorXd>;
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// Abstract environment: dynamics and sensing, no reward (that is the Task's).
class Environment {
 public:
  virtual ~Environment() = default;

  virtual const BoxSpace& state_space() const = 0;
  virtual const BoxSpace& action_space() const = 0;
  virtual const BoxSpace& observation_space() const = 0;
  /// Starts a trial at state x (validated: dimension and finiteness). `rng` is the trial's
  /// stream for process and sensor noise; deterministic environments ignore it.
  virtual void reset(const ConstVectorRef& x, Rng& rng) = 0;
  virtual const Eigen::VectorXd& state() const = 0;
  /// One decision interval under action u, clamped into action_space() (u is validated: a NaN
  /// or a wrong dimension throws std::invalid_argument naming "action").
  virtual void step(const ConstVectorRef& u) = 0;
  /// The sensation z = H(x), written into z (observation_space().dim() entries). The default is
  /// perfect perception, z = x.
  virtual void observe(VectorRef z) { z = state(); }
  /// Seconds per decision.
  virtual double decision_interval() const = 0;
};

namespace detail {
template <class E, class = void>
struct is_environment : std::false_type {};
template <class E>
struct is_environment<
    E, std::void_t<decltype(std::declval<const E&>().state_space()),
                   decltype(std::declval<const E&>().action_space()),
                   decltype(std::declval<const E&>().observation_space()),
                   decltype(std::declval<E&>().reset(std::declval<const Eigen::VectorXd&>(),
                                                     std::declval<Rng&>())),
                   decltype(std::declval<const E&>().state()),
                   decltype(std::declval<E&>().step(std::declval<const Eigen::VectorXd&>())),
                   decltype(std::declval<E&>().observe(std::declval<Eigen::VectorXd&>())),
                   decltype(std::declval<const E&>().decision_interval())>>
    : std::true_type {};
}  // namespace detail

/// True when E meets the environment requirements above.
template <class E>
inline constexpr bool is_environment_v = detail::is_environment<E>::value;

}  // namespace lara
