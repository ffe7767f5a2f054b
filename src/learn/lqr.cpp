// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/lqr.hpp"

#include <Eigen/Cholesky>

#include "lara/core/check.hpp"

namespace lara {
namespace {

void check_matrix(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols, const char* field) {
  LARA_CHECK(M.rows() == rows && M.cols() == cols, field, " must be ", rows, " x ", cols, ", got ",
             M.rows(), " x ", M.cols());
  LARA_CHECK(M.allFinite(), field, " must be finite");
}

}  // namespace

FiniteHorizonLqr::FiniteHorizonLqr(LqrProblem problem) : problem_(std::move(problem)) {
  const Eigen::Index n = problem_.A.rows(), m = problem_.B.cols();
  LARA_CHECK(n > 0 && m > 0, "lqr: A and B must be non-empty");
  check_matrix(problem_.A, n, n, "lqr.A");
  check_matrix(problem_.B, n, m, "lqr.B");
  check_matrix(problem_.Q, n, n, "lqr.Q");
  check_matrix(problem_.R, m, m, "lqr.R");
  if (problem_.Qf.size() == 0) problem_.Qf = Eigen::MatrixXd::Zero(n, n);
  check_matrix(problem_.Qf, n, n, "lqr.Qf");
  LARA_CHECK(problem_.horizon >= 1, "lqr.horizon must be at least 1, got ", problem_.horizon);

  const auto N = static_cast<std::size_t>(problem_.horizon);
  gains_.resize(N);
  cost_to_go_.resize(N + 1);
  cost_to_go_[N] = problem_.Qf;
  const Eigen::MatrixXd& A = problem_.A;
  const Eigen::MatrixXd& B = problem_.B;
  for (std::size_t t = N; t-- > 0;) {
    const Eigen::MatrixXd& P = cost_to_go_[t + 1];
    const Eigen::MatrixXd S = problem_.R + B.transpose() * P * B;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    LARA_CHECK(ldlt.info() == Eigen::Success && ldlt.isPositive(),
               "lqr: R + B' P B is not positive definite at t = ", t, " (check lqr.R)");
    gains_[t] = ldlt.solve(B.transpose() * P * A);
    Eigen::MatrixXd next = problem_.Q + A.transpose() * P * (A - B * gains_[t]);
    cost_to_go_[t] = 0.5 * (next + next.transpose());  // keep it symmetric against round-off
  }
}

const Eigen::MatrixXd& FiniteHorizonLqr::gain(int t) const {
  LARA_CHECK(t >= 0 && t < horizon(), "lqr gain time ", t, " is outside [0, ", horizon(), ")");
  return gains_[static_cast<std::size_t>(t)];
}

const Eigen::MatrixXd& FiniteHorizonLqr::cost_to_go(int t) const {
  LARA_CHECK(t >= 0 && t <= horizon(), "lqr cost-to-go time ", t, " is outside [0, ", horizon(), "]");
  return cost_to_go_[static_cast<std::size_t>(t)];
}

double FiniteHorizonLqr::cost(const Eigen::Ref<const Eigen::VectorXd>& x, int t) const {
  check_vector(x, state_dim(), "lqr state");
  return x.dot(cost_to_go(t) * x);
}

Eigen::VectorXd FiniteHorizonLqr::action(const Eigen::Ref<const Eigen::VectorXd>& x, int t) const {
  check_vector(x, state_dim(), "lqr state");
  LARA_CHECK(t >= 0, "lqr action time must be non-negative, got ", t);
  const int k = t < horizon() ? t : horizon() - 1;
  return -(gains_[static_cast<std::size_t>(k)] * x);
}

void LqrAgent::act(const ConstVectorRef& z, VectorRef u) {
  u = lqr_.action(z, t_);
  ++t_;
}

void LqrAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  act(z, u);
}

void LqrAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) { act(z, u); }

}  // namespace lara
