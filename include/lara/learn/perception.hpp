// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Perception functions and the agent kinds of thesis table 2 (SPEC section 1) as
/// compositions. An agent's internal state follows s_t = Psi(s_{t-1}, u_{t-1}, z_t) and its
/// policy acts on s:
///
/// | kind              | internal state           | policy        | in lara                                  |
/// |-------------------|--------------------------|---------------|------------------------------------------|
/// | reactive          | s = z                    | fixed         | `ReactiveAgent`, `LqrAgent`              |
/// | adaptive          | s = z                    | learns        | `SarsaAgent`                             |
/// | learning          | knowledge through Psi    | fixed         | `PerceivingAgent(Psi, fixed-policy agent)`, `LookaheadAgent` (its knowledge is V and the model) |
/// | learning-adaptive | knowledge through Psi    | learns        | `PerceivingAgent(Psi, SarsaAgent)`       |
///
/// `PerceivingAgent` runs a Perception in front of any agent, which then sees s instead of z.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/space.hpp"

namespace lara {

/// A perception function Psi: the internal state s from the previous one, the previous action
/// and the new sensation.
class Perception {
 public:
  virtual ~Perception() = default;
  /// The range of s: what the agent behind the perception observes.
  virtual const BoxSpace& state_space() const = 0;
  /// s_0 from the first sensation of a trial, written into s (state_space().dim() entries).
  virtual void start(const ConstVectorRef& z, VectorRef s) = 0;
  /// s <- Psi(s, u, z) in place: u is the previous decision's action, z the new sensation.
  virtual void update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) = 0;
  /// A short name for reports ("observer", ...).
  virtual std::string name() const = 0;
};

/// A linear state observer for x' = A x + B u, z = C x (+ noise): predicts s- = A s + B u
/// and corrects with the innovation, s = s- + L (z - C s-). The estimation error then evolves
/// as e' = (I - L C) A e, so L must make that matrix stable (checked: spectral radius < 1).
/// The first estimate is the least-squares state of z, s_0 = pinv(C) z.
class LinearObserver final : public Perception {
 public:
  /// A: n x n, B: n x m, C: p x n, L: n x p, all finite; `states` (n dimensions) bounds the
  /// estimate and is the state_space(). Throws std::invalid_argument naming the matrix.
  LinearObserver(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd L, BoxSpace states);
  const BoxSpace& state_space() const override { return states_; }
  void start(const ConstVectorRef& z, VectorRef s) override;
  void update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) override;
  std::string name() const override { return "observer"; }
  /// The spectral radius of (I - L C) A: the error's decay per decision.
  double error_decay() const noexcept { return error_decay_; }

 private:
  Eigen::MatrixXd A_, B_, C_, L_, C_pinv_;
  BoxSpace states_;
  Eigen::VectorXd predicted_;
  double error_decay_ = 0.0;
};

/// An agent whose inner agent acts on the internal state of a Perception instead of on the
/// sensation: thesis table 2's learning agent (fixed inner policy) or learning-adaptive agent
/// (learning inner agent). The inner agent must be built over perception->state_space().
/// The action handed to Psi is the one the inner agent chose (the episode loop clamps it into
/// the action box before applying it; for actions inside the box they agree).
class PerceivingAgent final : public Agent {
 public:
  PerceivingAgent(std::unique_ptr<Perception> perception, std::unique_ptr<Agent> inner);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "<inner>+<perception>", e.g. "lqr+observer".
  std::string name() const override { return inner_->name() + "+" + perception_->name(); }
  std::size_t memory_size() const override { return inner_->memory_size(); }
  bool set_learning(bool on) override { return inner_->set_learning(on); }
  /// The current internal state s.
  const Eigen::VectorXd& internal_state() const noexcept { return s_; }
  const Agent& inner() const noexcept { return *inner_; }
  Agent& inner() noexcept { return *inner_; }

 private:
  std::unique_ptr<Perception> perception_;
  std::unique_ptr<Agent> inner_;
  Eigen::VectorXd s_, u_prev_;
};

}  // namespace lara
