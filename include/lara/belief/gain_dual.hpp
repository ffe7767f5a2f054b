// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Dual control of the integrator with an unknown gain (sim/unknown_gain.hpp; Astrom and
/// Helmersson 1986): the exact belief, the optimal dual law by dynamic programming, and the
/// certainty-equivalence and cautious laws it is compared with.
///
/// **Belief.** The gain b is N(bhat, P) before a decision; y' - y = b u + sigma e is a linear
/// observation of it, so the Kalman step is the exact posterior (posterior_gain):
///
///     K = u P / (u^2 P + sigma^2),   bhat' = bhat + K (y' - y - bhat u),   P' = P sigma^2 / (u^2 P + sigma^2).
///
/// **Normalised problem.** In eta = y / sigma, beta = bhat / sqrt(P) and the normalised control
/// mu = u sqrt(P) / sigma, the belief MDP has two state variables and one standard normal
/// innovation xi (the predicted output's error over its deviation):
///
///     eta' = eta + beta mu + sqrt(1 + mu^2) xi,     beta' = sqrt(1 + mu^2) beta + mu xi,
///
/// and the expected cost of a decision is sigma^2 ((eta + beta mu)^2 + 1 + mu^2). So one
/// solve serves every noise level and prior: with k decisions to go,
///
///     V_k(eta, beta) = min_mu  (eta + beta mu)^2 + 1 + mu^2 + E_xi V_{k-1}(eta', beta'),   V_0 = 0,
///
/// and the expected cost of a trial is sigma^2 V_N(y0 / sigma, bhat0 / sqrt(P0)). V is even in
/// eta and in beta (flip the sign of mu), so the grid covers eta, beta >= 0. The expectation
/// is a Gauss-Hermite rule; V between nodes is bilinear; beyond eta_max it grows along the
/// last cell's slope in eta^2 (V is quadratic in eta for large eta), beyond beta_max it is
/// held (a gain known that well is as good as known).
///
/// **The three laws**, all as normalised controls:
///
/// * certainty equivalence: u = -y / bhat (mu = -eta / beta), clipped to |mu| <= control_max;
///   when bhat is near 0 it pushes very hard, and learns the gain at a high price;
/// * cautious: the minimiser of the next cost alone, u = -bhat y / (bhat^2 + P)
///   (mu = -beta eta / (1 + beta^2)): the less it knows, the less it pushes, so with beta near 0
///   it stops exciting the system, the belief stops improving and y drifts (the turn-off);
/// * dual: the minimiser of the k-step cost above, which probes when the information pays.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/agent.hpp"
#include "lara/core/params.hpp"
#include "lara/sim/unknown_gain.hpp"

namespace lara {

/// A Gaussian belief over the gain.
struct GainBelief {
  double mean = 0.0;
  double std = 1.0;
};

/// The Kalman step of the belief after control u moved the output by dy with noise sigma (the
/// file comment). u = 0 leaves the belief unchanged.
GainBelief posterior_gain(const GainBelief& prior, double u, double dy, double noise);

/// The grid of the normalised dynamic program. Fields and limits: the table below.
struct GainDualParams {
  int output_nodes = 121;
  double output_max = 12.0;
  int belief_nodes = 81;
  double belief_max = 8.0;
  int controls = 161;
  double control_max = 8.0;
  int quadrature = 9;
};

template <>
struct ParamTraits<GainDualParams> {
  static constexpr const char* name = "gain_dual";
  static auto fields() {
    using P = GainDualParams;
    return std::make_tuple(
        field("output_nodes", &P::output_nodes).min(2).max(4001).doc("grid nodes along eta = y / sigma in [0, output_max]"),
        field("output_max", &P::output_max).above(0).max(1e3).doc("the grid's largest |eta|"),
        field("belief_nodes", &P::belief_nodes).min(2).max(4001).doc("grid nodes along beta = bhat / sqrt(P) in [0, belief_max]"),
        field("belief_max", &P::belief_max).above(0).max(1e3).doc("the grid's largest |beta|"),
        field("controls", &P::controls).min(3).max(10001).doc("candidate normalised controls, evenly spaced over [-control_max, control_max]"),
        field("control_max", &P::control_max).above(0).max(1e3)
            .doc("the largest |mu| = |u| sqrt(P) / sigma of every law (certainty equivalence is clipped to it)"),
        field("quadrature", &P::quadrature).min(1).max(64).doc("Gauss-Hermite nodes of the expectation over the innovation"));
  }
};

/// The solved normalised program V_0 ... V_N (the file comment). Immutable; const queries are
/// thread-safe.
class GainDualSolution {
 public:
  /// Solves N = `horizon` stages. Throws std::invalid_argument naming the grid when the values
  /// would need more than 8 GB.
  GainDualSolution(int horizon, const GainDualParams& params);

  /// V_k(eta, beta), k in [0, N] decisions to go; any sign of eta and beta.
  double value(double eta, double beta, int to_go) const;
  /// The expected cost of mu now and the optimal law after it, k in [1, N].
  double action_cost(double eta, double beta, double mu, int to_go) const;
  /// The optimal mu at (eta, beta) with k in [1, N] decisions to go: the best candidate, refined
  /// on a grid 20 times finer around it.
  double control(double eta, double beta, int to_go) const;

  int horizon() const noexcept { return static_cast<int>(values_.size()) - 1; }
  const GainDualParams& params() const noexcept { return params_; }

 private:
  // V_k at eta, beta >= 0 (bilinear; the extrapolation of the file comment).
  double lookup(const Eigen::VectorXd& v, double eta, double beta) const;
  // The expected cost of mu at (eta, beta) with the next stage's values `next`.
  double backup(const Eigen::VectorXd& next, double eta, double beta, double mu) const;
  GainDualParams params_;
  double h_eta_ = 0.0, h_beta_ = 0.0;
  Eigen::VectorXd nodes_, weights_, controls_;
  std::vector<Eigen::VectorXd> values_;  // V_0 ... V_N, eta-major
};

/// The solution for a horizon and grid, cached per process (agents of one configuration share it).
std::shared_ptr<const GainDualSolution> solve_gain_dual(int horizon, const GainDualParams& params);

/// Which law an `unknown-gain` agent follows.
enum class GainLaw {
  CertaintyEquivalence,
  Cautious,
  Dual,
};

template <>
struct EnumNames<GainLaw> {
  static constexpr std::array<std::pair<GainLaw, const char*>, 3> values{
      {{GainLaw::CertaintyEquivalence, "certainty-equivalence"}, {GainLaw::Cautious, "cautious"},
       {GainLaw::Dual, "dual"}}};
};

/// The keys of an `unknown-gain` [agent] table.
struct GainAgentParams {
  GainLaw law = GainLaw::Dual;
  GainDualParams grid;
};

template <>
struct ParamTraits<GainAgentParams> {
  static constexpr const char* name = "unknown_gain_agent";
  static auto fields() {
    using P = GainAgentParams;
    return std::make_tuple(field("law", &P::law).doc("certainty-equivalence, cautious, or the optimal dual law"),
                           field("grid", &P::grid).flatten());
  }
};

/// The normalised control of `law` at (eta, beta) with k decisions to go (the dual law needs
/// `solution`; the others ignore it).
double gain_law_control(GainLaw law, const GainDualParams& grid, const GainDualSolution* solution, double eta,
                        double beta, int to_go);

/// Keeps the exact belief over the gain (reset to the prior each trial) and acts by its law.
class GainAgent final : public Agent {
 public:
  /// `solution` is required for the dual law (its horizon at least the problem's time limit).
  GainAgent(const UnknownGainProblem& problem, const GainAgentParams& params,
            std::shared_ptr<const GainDualSolution> solution);
  void start(const ConstVectorRef& z, VectorRef u) override;
  void step(double reward, const ConstVectorRef& z, VectorRef u) override;
  void end(double reward, const ConstVectorRef& z, Outcome outcome) override;
  /// "unknown-gain".
  std::string name() const override { return "unknown-gain"; }
  /// For the dual law, minus the expected cost to go, sigma^2 V_k (the others have none).
  std::optional<double> state_value(const ConstVectorRef& z) const override;

  const GainBelief& belief() const noexcept { return belief_; }

 private:
  void act(VectorRef u);
  UnknownGainProblem problem_;
  GainAgentParams params_;
  std::shared_ptr<const GainDualSolution> solution_;
  GainBelief belief_;
  double y_ = 0.0, u_prev_ = 0.0;
  int t_ = 0;
};

}  // namespace lara
