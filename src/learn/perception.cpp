// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/perception.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "lara/core/check.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

LinearObserver::LinearObserver(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd L,
                               BoxSpace states)
    : A_(std::move(A)), B_(std::move(B)), C_(std::move(C)), L_(std::move(L)), states_(std::move(states)) {
  const Eigen::Index n = A_.rows();
  LARA_CHECK(n >= 1 && A_.cols() == n, "observer.A must be square, got ", A_.rows(), "x", A_.cols());
  LARA_CHECK(B_.rows() == n && B_.cols() >= 1, "observer.B must be ", n, "xm, got ", B_.rows(), "x", B_.cols());
  LARA_CHECK(C_.cols() == n && C_.rows() >= 1, "observer.C must be px", n, ", got ", C_.rows(), "x", C_.cols());
  LARA_CHECK(L_.rows() == n && L_.cols() == C_.rows(), "observer.L must be ", n, "x", C_.rows(), ", got ",
             L_.rows(), "x", L_.cols());
  LARA_CHECK(A_.allFinite() && B_.allFinite() && C_.allFinite() && L_.allFinite(),
             "observer matrices must be finite");
  LARA_CHECK(states_.dim() == n, "observer.states must have ", n, " dimensions, got ", states_.dim());
  const Eigen::MatrixXd error = (Eigen::MatrixXd::Identity(n, n) - L_ * C_) * A_;
  error_decay_ = error.eigenvalues().cwiseAbs().maxCoeff();
  LARA_CHECK(error_decay_ < 1.0, "observer.L does not make the estimation error decay: the spectral radius of "
             "(I - L C) A is ", error_decay_);
  C_pinv_ = C_.completeOrthogonalDecomposition().pseudoInverse();
  predicted_.resize(n);
}

void LinearObserver::start(const ConstVectorRef& z, VectorRef s) {
  check_vector(z, C_.rows(), "observer sensation");
  s = C_pinv_ * z;
  states_.clamp(s);
}

void LinearObserver::update(const ConstVectorRef& u, const ConstVectorRef& z, VectorRef s) {
  check_vector(u, B_.cols(), "observer action");
  check_vector(z, C_.rows(), "observer sensation");
  predicted_.noalias() = A_ * s;
  predicted_.noalias() += B_ * u;
  s = predicted_;
  s.noalias() += L_ * (z - C_ * predicted_);
  states_.clamp(s);
}

PerceivingAgent::PerceivingAgent(std::unique_ptr<Perception> perception, std::unique_ptr<Agent> inner)
    : perception_(std::move(perception)), inner_(std::move(inner)) {
  LARA_CHECK(perception_ != nullptr && inner_ != nullptr, "perceiving agent: the perception and the agent are required");
  s_.resize(perception_->state_space().dim());
}

void PerceivingAgent::start(const ConstVectorRef& z, VectorRef u) {
  perception_->start(z, s_);
  inner_->start(s_, u);
  u_prev_ = u;
}

void PerceivingAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  perception_->update(u_prev_, z, s_);
  inner_->step(reward, s_, u);
  u_prev_ = u;
}

void PerceivingAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  perception_->update(u_prev_, z, s_);
  inner_->end(reward, s_, outcome);
}

}  // namespace lara

namespace lara {
namespace {

/// The keys of an observer `perception` table.
struct ObserverParams {
  std::vector<double> gain;
};

}  // namespace

template <>
struct ParamTraits<ObserverParams> {
  static constexpr const char* name = "observer";
  static auto fields() {
    return std::make_tuple(field("gain", &ObserverParams::gain)
                               .size(1, 10000)
                               .doc("required: the observer gain L, row by row (states x sensed entries); (I - L C) A must be stable"));
  }
};

}  // namespace lara

LARA_REGISTRATION(perception_observer) {
  register_perception(PerceptionEntry::of<ObserverParams>(
      "observer", "a linear state observer (predict with the linear model, correct with the innovation)",
      [](const Scenario& sensed) -> std::string {
        if (!sensed.find<LinearQuadratic>()) return "needs a linear problem (one that offers a LinearQuadratic model)";
        return "";
      },
      [](const ObserverParams& p, const Scenario& sensed, const Scenario& plant) -> std::unique_ptr<Perception> {
        const LinearQuadratic& m = *plant.find<LinearQuadratic>();
        const Eigen::Index n = m.A.rows();
        // The sensor keeps some state entries (all of them without a sensor): C selects them.
        std::vector<int> keep = sensed.config->sensor.keep;
        if (keep.empty()) {
          for (Eigen::Index i = 0; i < n; ++i) keep.push_back(static_cast<int>(i));
        }
        const auto rows = static_cast<Eigen::Index>(keep.size());
        Eigen::MatrixXd C = Eigen::MatrixXd::Zero(rows, n);
        for (Eigen::Index r = 0; r < rows; ++r) C(r, keep[static_cast<std::size_t>(r)]) = 1.0;
        LARA_CHECK(static_cast<Eigen::Index>(p.gain.size()) == n * rows, "observer.gain must have ", n * rows,
                   " entries (", n, " states x ", rows, " sensed), row by row; got ", p.gain.size());
        Eigen::MatrixXd L(n, rows);
        for (Eigen::Index i = 0; i < n; ++i) {
          for (Eigen::Index j = 0; j < rows; ++j) L(i, j) = p.gain[static_cast<std::size_t>(i * rows + j)];
        }
        return std::make_unique<LinearObserver>(m.A, m.B, C, L, plant.environment->state_space());
      }));
}
