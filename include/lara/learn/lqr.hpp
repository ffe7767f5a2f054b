// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The finite-horizon discrete linear-quadratic regulator: the exact optimal controller of a
/// linear system with quadratic cost, by the backward Riccati recursion (SPEC section 2, the
/// reference solution of the double integrator).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/core/scenario.hpp"

namespace lara {

class BinaryWriter;
class BinaryReader;

/// System x_{t+1} = A x_t + B u_t, cost sum_{t<N} (x_t' Q x_t + u_t' R u_t) + x_N' Qf x_N.
struct LqrProblem {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
  Eigen::MatrixXd Q;
  Eigen::MatrixXd R;
  Eigen::MatrixXd Qf;
  int horizon = 1;
};

/// The shapes and definiteness are checked by FiniteHorizonLqr.
template <>
struct ParamTraits<LqrProblem> {
  static constexpr const char* name = "lqr";
  static auto fields() {
    using P = LqrProblem;
    return std::make_tuple(field("A", &P::A).doc("n x n state transition"), field("B", &P::B).doc("n x m input"),
                           field("Q", &P::Q).doc("n x n state cost, symmetric positive semi-definite"),
                           field("R", &P::R).doc("m x m action cost, symmetric positive definite"),
                           field("Qf", &P::Qf).doc("n x n terminal weight; empty means zero"),
                           field("horizon", &P::horizon).min(1).max(100000000).doc("N, decisions"));
  }
};

/// The LQR problem of a linear-quadratic view of a problem (Qf = 0).
LqrProblem lqr_problem(const LinearQuadratic& model);

/// The solved regulator: time-varying gains K_t with u_t = -K_t x_t, and cost-to-go matrices
/// P_t with optimal cost x' P_t x from time t.
class FiniteHorizonLqr {
 public:
  /// Validates the dimensions and finiteness of the problem and runs the recursion
  /// P_N = Qf, K_t = (R + B' P_{t+1} B)^{-1} B' P_{t+1} A, P_t = Q + A' P_{t+1} (A - B K_t).
  explicit FiniteHorizonLqr(LqrProblem problem);

  int horizon() const noexcept { return problem_.horizon; }
  Eigen::Index state_dim() const noexcept { return problem_.A.rows(); }
  Eigen::Index action_dim() const noexcept { return problem_.B.cols(); }
  /// K_t, t in [0, N).
  const Eigen::MatrixXd& gain(int t) const;
  /// P_t, t in [0, N].
  const Eigen::MatrixXd& cost_to_go(int t) const;
  /// The optimal cost x' P_t x from state x at time t (default t = 0).
  double cost(const Eigen::Ref<const Eigen::VectorXd>& x, int t = 0) const;
  /// The optimal action -K_t x; past the horizon the last gain is used.
  Eigen::VectorXd action(const Eigen::Ref<const Eigen::VectorXd>& x, int t) const;
  const LqrProblem& problem() const noexcept { return problem_; }

 private:
  LqrProblem problem_;
  std::vector<Eigen::MatrixXd> gains_, cost_to_go_;
};

/// A reactive agent (fixed policy, s = z) applying the time-varying LQR gains; it counts its
/// decisions from `start`. It assumes perfect perception (z = x).
class LqrAgent final : public Agent {
 public:
  explicit LqrAgent(FiniteHorizonLqr lqr) : lqr_(std::move(lqr)) {}
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double, const ConstVectorRef&, Outcome) override {}
  std::string name() const override { return "lqr"; }
  /// Minus the optimal cost from z over the whole horizon (V_0 of the quadratic task, ignoring
  /// any box).
  std::optional<double> state_value(const ConstVectorRef& z) const override { return -lqr_.cost(z); }
  const FiniteHorizonLqr& lqr() const noexcept { return lqr_; }
  /// Decisions taken since the last start() (the gain used next is K_decisions()).
  int decisions() const noexcept { return t_; }

  /// The kind of the agent's save files and byte strings.
  static constexpr std::string_view kKind = "lqr-agent";
  /// The format version written (and the newest read).
  static constexpr std::uint32_t kFormatVersion = 1;
  /// The agent as a lara binary container of kind kKind: the problem (A, B, Q, R, Qf, the
  /// horizon) and the decision counter, which is the whole state, so it may be saved at any
  /// time, during a trial too.
  std::string to_bytes() const;
  /// Replaces the problem (the gains are recomputed from it, bit for bit as at construction)
  /// and the decision counter by those of to_bytes() of an LqrAgent with the same state and
  /// action dimensions. Truncated, corrupted, foreign, newer or other-dimension bytes, or a
  /// problem the recursion rejects, raise std::runtime_error naming the field, the agent
  /// unchanged.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 private:
  BinaryWriter write_state() const;
  void read_state(BinaryReader in);
  void act(const ConstVectorRef& z, VectorRef u);
  FiniteHorizonLqr lqr_;
  int t_ = 0;
};

}  // namespace lara
