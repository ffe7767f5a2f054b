// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/lqr.hpp"

#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "agent_io.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/learn/registry.hpp"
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

BinaryWriter LqrAgent::write_state() const {
  const LqrProblem& p = lqr_.problem();
  BinaryWriter out;
  out.u64(static_cast<std::uint64_t>(lqr_.state_dim()));
  out.u64(static_cast<std::uint64_t>(lqr_.action_dim()));
  detail::write_matrix(out, p.A);
  detail::write_matrix(out, p.B);
  detail::write_matrix(out, p.Q);
  detail::write_matrix(out, p.R);
  detail::write_matrix(out, p.Qf);
  out.i64(p.horizon);
  out.i64(t_);
  return out;
}

void LqrAgent::read_state(BinaryReader in) {
  const std::uint64_t n = in.u64("state dimension"), m = in.u64("action dimension");
  in.expect_equal("LQR state dimension", n, static_cast<std::uint64_t>(lqr_.state_dim()), "agent");
  in.expect_equal("LQR action dimension", m, static_cast<std::uint64_t>(lqr_.action_dim()), "agent");
  LqrProblem p;
  p.A = detail::read_matrix(in, "lqr.A");
  p.B = detail::read_matrix(in, "lqr.B");
  p.Q = detail::read_matrix(in, "lqr.Q");
  p.R = detail::read_matrix(in, "lqr.R");
  p.Qf = detail::read_matrix(in, "lqr.Qf");
  const std::int64_t horizon = in.i64("lqr.horizon");
  const std::int64_t t = in.i64("decision counter");
  in.expect_end();
  // The recursion keeps two matrices per step, so the horizon is bounded before it runs: by
  // lqr.horizon's limit in ParamTraits<LqrProblem>, the longest a problem can ask for.
  constexpr std::int64_t kMaxHorizon = 100000000;
  if (horizon < 1 || horizon > kMaxHorizon) {
    in.fail(detail::concat("corrupt: lqr.horizon is ", horizon, ", not in [1, ", kMaxHorizon, "]"));
  }
  if (t < 0 || t > std::numeric_limits<int>::max()) in.fail(detail::concat("corrupt: the decision counter is ", t));
  p.horizon = static_cast<int>(horizon);
  // The constructor checks the dimensions (against n and m, through A and B) and solves.
  if (p.A.rows() != lqr_.state_dim() || p.B.cols() != lqr_.action_dim()) {
    in.fail("corrupt: lqr.A or lqr.B does not match the stored dimensions");
  }
  std::unique_ptr<FiniteHorizonLqr> lqr;
  try {
    lqr = std::make_unique<FiniteHorizonLqr>(std::move(p));
  } catch (const std::invalid_argument& e) {
    in.fail(std::string("corrupt: ") + e.what());
  }
  lqr_ = std::move(*lqr);
  t_ = static_cast<int>(t);
}

std::string LqrAgent::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void LqrAgent::from_bytes(const std::string& bytes) {
  read_state(unpack_binary(bytes, kKind, kFormatVersion, nullptr, "bytes"));
}

void LqrAgent::save(const std::string& path) const { save_binary(path, kKind, kFormatVersion, write_state()); }

void LqrAgent::load(const std::string& path) { read_state(load_binary(path, kKind, kFormatVersion)); }

LqrProblem lqr_problem(const LinearQuadratic& model) {
  LqrProblem p;
  p.A = model.A;
  p.B = model.B;
  p.Q = model.Q;
  p.R = model.R;
  p.horizon = model.horizon;
  return p;
}

}  // namespace lara

namespace {

std::string lqr_requirement(const lara::Scenario& s) {
  if (!s.find<lara::LinearQuadratic>()) return "needs a linear problem (one that offers a LinearQuadratic model)";
  return lara::needs_full_state(s);
}

}  // namespace

LARA_REGISTRATION(agent_lqr) {
  AgentEntry entry = AgentEntry::of<NoParams>(
      "lqr", "the finite-horizon LQR of the problem's linear model and quadratic cost (reactive, optimal there)",
      lqr_requirement, [](const NoParams&, const Scenario& s, std::uint64_t) {
        return std::make_unique<LqrAgent>(FiniteHorizonLqr(lqr_problem(*s.find<LinearQuadratic>())));
      });
  // The Riccati value from the start state: exact, not a simulated trial.
  entry.optimal_cost = [](const std::any&, const Scenario& s) {
    const FiniteHorizonLqr lqr(lqr_problem(*s.find<LinearQuadratic>()));
    Eigen::VectorXd x0(s.environment->state_space().dim());
    Rng rng(0);
    s.task->initial_state(rng, x0);
    return lqr.cost(x0);
  };
  register_agent(std::move(entry));
}
