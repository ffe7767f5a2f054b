// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The binding's view of lara's contracts: the box that owns a C++ agent (with the spaces its
// start/step calls are validated against), and the adapters that let objects written in
// Python act as an Environment, a Task or an Agent inside C++ loops.
#pragma once

#include <memory>
#include <string>

#include <pybind11/pybind11.h>

#include "lara/core/access_lock.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/space.hpp"
#include "lara/core/task.hpp"

namespace lara::python {

namespace py = pybind11;

/// What a Python `lara.Agent` object holds: the C++ agent and its observation and action
/// boxes (the C++ Agent interface does not expose them; start/step from Python need them to
/// validate z and size u). Concrete agent classes derive from it so that Python sees the
/// hierarchy Agent -> SarsaAgent, LookaheadAgent, LqrAgent, ValueGreedyAgent.
///
/// Every call on the agent holds its lock (access.hpp): start/step/end, run_episode and
/// from_bytes alone, the queries shared.
struct AgentBox {
  std::unique_ptr<Agent> agent;
  BoxSpace observations;
  BoxSpace actions;
  virtual ~AgentBox() = default;
  /// The lock that guards the agent. An agent whose approximator Python can reach (agent.q,
  /// agent.value_function) uses that approximator's lock, so that one lock guards both: a
  /// learning step changes the approximator, and the approximator's own calls take its lock.
  virtual AccessLock& access_lock() const { return lock_; }

 private:
  mutable AccessLock lock_;
};

/// The typed box of a concrete agent A.
template <class A>
struct TypedAgentBox : AgentBox {
  A& get() { return static_cast<A&>(*agent); }
  const A& get() const { return static_cast<const A&>(*agent); }
};

/// The Python object of a C++ agent: a SarsaAgent, LookaheadAgent or LqrAgent when it is one
/// (with their methods), else a plain lara.Agent; `observations` and `actions` are its boxes.
/// Defined in bind_learn.cpp.
py::object wrap_agent(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions);
/// wrap_agent for a SinsAgent: a lara.SinsAgent. Defined in bind_nav.cpp.
py::object wrap_sins(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions);
/// wrap_agent for a DualAgent: a lara.DualAgent. Defined in bind_belief.cpp.
py::object wrap_dual(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions);

/// The GIL for a callback into Python. A thread Python did not start (a runner's worker) has
/// no Python thread state, and pybind11's gil_scoped_acquire would create and destroy one at
/// every callback, most of what a callback costs; such a thread keeps the state its first
/// callback made until the thread exits.
class CallbackGil {
 public:
  CallbackGil();
  CallbackGil(const CallbackGil&) = delete;
  CallbackGil& operator=(const CallbackGil&) = delete;

 private:
  pybind11::gil_scoped_acquire gil_;
};

/// `space` as a BoxSpace: a lara.BoxSpace, or any object with `low` and `high` arrays (such
/// as a gymnasium.spaces.Box). TypeError naming `what` otherwise.
BoxSpace box_from(py::handle space, const std::string& what);

/// An Environment implemented by a Python object (see lara.PythonEnvironment's docstring for
/// the protocol). Keeps a reference to the object. Every call acquires the GIL.
class PythonEnvironment final : public Environment {
 public:
  explicit PythonEnvironment(py::object env);
  ~PythonEnvironment() override;
  const BoxSpace& state_space() const override { return states_; }
  const BoxSpace& action_space() const override { return actions_; }
  const BoxSpace& observation_space() const override { return observations_; }
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return x_; }
  void step(const ConstVectorRef& u) override;
  void observe(VectorRef z) override;
  double decision_interval() const override { return dt_; }
  /// The wrapped Python object.
  const py::object& object() const { return env_; }

 private:
  py::object env_;
  BoxSpace states_, actions_, observations_;
  double dt_ = 1.0;
  bool has_observe_ = false;
  Eigen::VectorXd x_;
};

/// A Task implemented by a Python object (see lara.PythonTask's docstring for the protocol).
class PythonTask final : public Task {
 public:
  explicit PythonTask(py::object task);
  ~PythonTask() override;
  void initial_state(Rng& rng, VectorRef x0) const override;
  double reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& x_next) const override;
  bool is_terminal(const ConstVectorRef& x_next) const override;
  int time_limit() const override { return time_limit_; }
  bool is_truncated(const ConstVectorRef& x_next) const override;
  const py::object& object() const { return task_; }

 private:
  py::object task_;
  int time_limit_ = 0;
  bool has_truncation_ = false;
};

/// An Agent implemented by a Python object with start(z) -> u, step(reward, z) -> u and
/// end(reward, z, outcome); `actions` sizes and checks the actions it returns.
class PythonAgent final : public Agent {
 public:
  PythonAgent(py::object agent, Eigen::Index action_dim);
  ~PythonAgent() override;
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  std::string name() const override;

 private:
  py::object agent_;
  Eigen::Index action_dim_;
};

}  // namespace lara::python
