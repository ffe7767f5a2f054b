// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The case-based approximator: a fixed budget of self-organising cases, each a local linear
/// model, in a k-d tree case memory (SPEC section 4, "Case-based"; thesis ch. 4.3).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lara/approx/approximator.hpp"
#include "lara/approx/instance_based.hpp"

namespace lara {

/// How the cases are first placed in the skewed unit box (thesis ch. 4.3: uniform in the
/// skewed space, so a skewing concentrates them near its centre in the input space).
enum class CasePlacement : std::uint8_t {
  random = 0,  ///< independent uniform positions drawn with CaseBasedParams.seed
  grid = 1,    ///< the centres of a regular m^n grid (cases must equal m^n)
};

template <>
struct EnumNames<CasePlacement> {
  static constexpr std::array<std::pair<CasePlacement, const char*>, 2> values{
      {{CasePlacement::random, "random"}, {CasePlacement::grid, "grid"}}};
};

/// Configuration of a CaseBased approximator; validated by its constructor. Distances are in
/// the skewed unit box (each input mapped onto [0, 1] by its bounds, then skewed). Fields and
/// limits: ParamTraits<CaseBasedParams> below CaseBased.
struct CaseBasedParams {
  std::size_t cases = 1000;
  std::size_t k = 8;
  double sigma = 0.1;
  double eta = 0.05;
  bool learn_gradient = true;
  CasePlacement placement = CasePlacement::random;
  /// 0: the owner's seed (an agent derives one from its own, so every replication places its
  /// own cases; a CaseBased built alone uses 0 itself).
  std::uint64_t seed = 0;
  double initial_value = 0.0;
};

/// A fixed, preallocated budget of N cases (thesis ch. 4.3), case i with a position c_i in the
/// skewed unit box, a value v_i and a local gradient g_i, kept in a k-d tree case memory.
///
/// **Prediction.** With u the input mapped into the skewed unit box and w_i the normalised
/// kernel weights exp(-d_i^2 / sigma^2) / sum of the k nearest cases (computed relative to the
/// nearest, detail::normalised_kernel_weights),
///
///     f(u) = sum_i w_i (v_i + g_i^T (u - c_i)).
///
/// **Parameters and active set.** Case i owns the parameter slots [i s, (i + 1) s) with
/// s = 1 + n when gradients are learnt (n = input_dim()), else s = 1: slot i s is v_i with
/// weight w_i; slot i s + 1 + j is h_ij = sigma * g_ij (the gradient in value per kernel width)
/// with weight w_i (u - c_i)_j / sigma. So f is linear in the parameters given the weights,
/// and update() is gradient descent on the squared TD error; scaling the gradient by sigma
/// gives its weights the size of the value weights, so one step size suits both.
/// step_size_scale() is 1. size() == capacity() == N; parameter_count() == N s.
///
/// **Self-organisation (visit).** visit(u) moves each of the k nearest cases toward u,
/// c_i += eta w_i (u - c_i) (a convex step: cases stay in the unit box), through
/// CaseMemory::move. When gradients are learnt, v_i += g_i^T (delta c_i) as well, which leaves
/// each case's local linear model unchanged as a function of u; only the weights change. So
/// cases gather where inputs are dense and resolution follows the agent. With eta = 0 visit()
/// does nothing.
///
/// **Cost.** predict/active_set/evaluate: one k-nearest query and k exps; update: O(set size),
/// never allocating; visit (eta > 0): a query plus k moves in the case memory, which may
/// allocate when a move splits a leaf or triggers the memory's rebuild (every
/// rebuild_fraction * N moves, CaseMemoryParams).
class CaseBased final : public Approximator {
 public:
  /// Largest number of cases.
  static constexpr std::size_t kMaxCases = std::size_t{1} << 26;

  /// N cases over `bounds` (1 to kMaxInputDim inputs) skewed by `skewing` (identity by
  /// default), placed as `params.placement` says, every value initial_value and every gradient
  /// 0. Throws std::invalid_argument naming the field of `params` that is out of range.
  explicit CaseBased(BoxSpace bounds, CaseBasedParams params = {}, const Skewing& skewing = {});

  /// The configuration.
  const CaseBasedParams& params() const noexcept { return params_; }
  /// The position c_i of case `i` (< size()) in the skewed unit box.
  Eigen::VectorXd unit_position(std::uint32_t i) const;
  /// The position of case `i` in the input space (input_map().unmap).
  Eigen::VectorXd position(std::uint32_t i) const;
  /// The value v_i of case `i`.
  double value(std::uint32_t i) const;
  /// The local gradient g_i of case `i`, per unit of the skewed unit box (zero when gradients
  /// are not learnt).
  Eigen::VectorXd gradient(std::uint32_t i) const;
  /// Parameter slots per case: 1 + input_dim() when gradients are learnt, else 1.
  std::size_t stride() const noexcept { return stride_; }

  /// N.
  std::size_t size() const noexcept override { return params_.cases; }
  /// N.
  std::size_t capacity() const noexcept override { return params_.cases; }
  /// N * stride().
  std::size_t parameter_count() const noexcept override { return theta_.size(); }
  /// The case values and scaled gradients (see the layout above).
  double* linear_parameters() noexcept override { return theta_.data(); }
  /// k * stride().
  std::size_t max_active_size() const noexcept override { return params_.k * stride_; }
  /// "case-based(1000 cases, k=8, sigma=0.1, eta=0.05, gradients)".
  std::string name() const override;
  /// "case-based".
  std::string_view kind() const noexcept override { return "case-based"; }
  /// A deep copy.
  std::unique_ptr<Approximator> clone() const override { return std::make_unique<CaseBased>(*this); }

 protected:
  double do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  // The candidates' queries through k_nearest_tails, so that the visit of the chosen pair
  // finds its neighbours remembered.
  void do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const override;
  void do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  double do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  void do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) override;
  // The visit moves its k nearest cases towards u, so they stay the k nearest: the evaluation
  // takes them without a second query when the memory's arithmetic agrees (checked).
  double do_visit_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) override;
  void do_update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta) override;
  double do_parameter(std::uint32_t index) const override { return theta_[index]; }
  std::uint32_t format_version() const noexcept override { return 1; }
  void write_payload(BinaryWriter& out) const override;
  std::function<void()> read_payload(BinaryReader& in, std::uint32_t version) override;

 private:
  // f(u) and, when `out` is given, the active set; the one code path of predict and evaluate.
  double kernel(const double* u, ActiveSet* out) const;
  // The kernel average at u over its `n` >= 1 neighbours sorted by distance (kernel's second half).
  double kernel_of(const double* u, const Neighbor* neighbors, std::size_t n, ActiveSet* out) const;

  CaseBasedParams params_;
  std::size_t stride_ = 1;
  double inv_sigma_ = 0.0;
  double inv_sigma2_ = 0.0;
  detail::UnitCaseMemoryHandle memory_;
  std::vector<double> positions_;  // per case, input_dim() coordinates in the skewed unit box
  std::vector<double> theta_;      // per case, stride_ parameters: v, then sigma * g
  std::vector<Neighbor> scratch_;  // visit()'s neighbours
  std::vector<Neighbor> revisited_;  // the same cases after the visit moved them
};

template <>
struct ParamTraits<CaseBasedParams> {
  static constexpr const char* name = "case_based";
  static auto fields() {
    using P = CaseBasedParams;
    return std::make_tuple(
        field("cases", &P::cases).min(1).max(static_cast<double>(CaseBased::kMaxCases)).doc("the budget N of cases, all preallocated"),
        field("k", &P::k).min(1).max(detail::kMaxKernelNeighbors).doc("neighbours in the kernel average; <= cases"),
        field("sigma", &P::sigma).above(0).unit("skewed unit box").doc("kernel width: w = exp(-d^2 / sigma^2)"),
        field("eta", &P::eta).min(0).max(1)
            .doc("self-organisation rate: a visit moves each of the k nearest cases by eta w_i (q - c_i)"),
        field("learn_gradient", &P::learn_gradient).doc("learn the local gradients (else each case is a constant)"),
        field("placement", &P::placement).doc("initial positions: random, or the centres of a regular m^n grid (cases = m^n)"),
        field("seed", &P::seed).max(9223372036854775807.0)
            .doc("seed of the random placement; 0 = derived from the agent's seed (each replication its own)"),
        field("initial_value", &P::initial_value).doc("every case's value before learning"));
  }
  /// k <= cases.
  static void check(const CaseBasedParams& p);
};

}  // namespace lara
