// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The instance-based approximator: a growing memory of instances (q_i, v_i) in a k-d tree case
/// memory, predicting a normalised-kernel average of the k nearest (SPEC section 4,
/// "Instance-based"; thesis ch. 4.3). Also declares the small case-memory facade shared with
/// the case-based approximator (case_based.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lara/approx/approximator.hpp"
#include "lara/memory/case_memory.hpp"

namespace lara {
namespace detail {

/// A case memory over the skewed unit box with the dimension chosen at run time. Dimensions 1
/// to 8 are served by a fixed-dimension CaseMemory<D> (whose queries keep their scratch on the
/// stack), others by CaseMemory<Eigen::Dynamic>. Internal to the instance- and case-based
/// approximators; ids are their case slots.
class UnitCaseMemory {
 public:
  virtual ~UnitCaseMemory() = default;
  /// An independent copy.
  virtual std::unique_ptr<UnitCaseMemory> clone() const = 0;
  /// Points stored.
  virtual std::size_t size() const noexcept = 0;
  /// Stores `u` (dim() doubles) under the new id `id`.
  virtual void insert(std::uint32_t id, const double* u) = 0;
  /// Moves the point stored under `id` to `u`.
  virtual void move(std::uint32_t id, const double* u) = 0;
  /// The min(k, size()) nearest points, sorted by (squared distance, id), into `out`. When `u`
  /// is bit for bit one of the points of this thread's last k_nearest_tails on this memory,
  /// with the same k and the memory unchanged since, its remembered result is copied instead.
  virtual void k_nearest(const double* u, std::size_t k, std::vector<Neighbor>& out) const = 0;
  /// k_nearest of the points [head; tails.col(j)] (head: dim() - tails.rows() doubles), one per
  /// column; returns tails.cols() results, valid until this thread's next k_nearest_tails on
  /// any memory. The points and results are remembered for k_nearest (above): the search's
  /// query of the chosen pair serves the visit of that pair.
  virtual const std::vector<Neighbor>* k_nearest_tails(const double* head, const Eigen::MatrixXd& tails,
                                                       std::size_t k) const = 0;
};

/// A memory of dimension `dim` (>= 1).
std::unique_ptr<UnitCaseMemory> make_unit_case_memory(Eigen::Index dim, const CaseMemoryParams& params = {});

/// An owning pointer to a UnitCaseMemory that deep-copies, so that the approximators holding
/// one keep their default copy semantics (clone()).
class UnitCaseMemoryHandle {
 public:
  /// An empty handle.
  UnitCaseMemoryHandle() = default;
  /// Takes ownership of `memory`.
  explicit UnitCaseMemoryHandle(std::unique_ptr<UnitCaseMemory> memory) : memory_(std::move(memory)) {}
  /// A deep copy.
  UnitCaseMemoryHandle(const UnitCaseMemoryHandle& other)
      : memory_(other.memory_ ? other.memory_->clone() : nullptr) {}
  /// Deep-copy assignment.
  UnitCaseMemoryHandle& operator=(const UnitCaseMemoryHandle& other) {
    if (this != &other) memory_ = other.memory_ ? other.memory_->clone() : nullptr;
    return *this;
  }
  UnitCaseMemoryHandle(UnitCaseMemoryHandle&&) noexcept = default;
  UnitCaseMemoryHandle& operator=(UnitCaseMemoryHandle&&) noexcept = default;
  /// Exchanges the memories (never throws).
  void swap(UnitCaseMemoryHandle& other) noexcept { memory_.swap(other.memory_); }
  /// The memory.
  UnitCaseMemory* operator->() const noexcept { return memory_.get(); }

 private:
  std::unique_ptr<UnitCaseMemory> memory_;
};

/// The most neighbours a kernel average uses (the k of both memory-based approximators).
inline constexpr std::size_t kMaxKernelNeighbors = 64;

/// Normalised Gaussian kernel weights w_i = exp(-d_i^2 / sigma^2) / sum_j exp(-d_j^2 / sigma^2)
/// of `n` >= 1 neighbours sorted by distance, into `w`. Computed as exp(-(d_i^2 - d_0^2) /
/// sigma^2) / sum, equal in exact arithmetic and free of underflow: however far the query is
/// from every case, the nearest gets the largest weight and the weights sum to 1.
void normalised_kernel_weights(const Neighbor* neighbors, std::size_t n, double inv_sigma2, double* w) noexcept;

/// A per-thread neighbour buffer for const queries (reserved once per thread, so steady-state
/// queries never allocate and const methods stay thread-safe).
std::vector<Neighbor>& thread_neighbor_scratch() noexcept;

}  // namespace detail

/// Configuration of an InstanceBased approximator; validated by its constructor. Distances
/// are measured in the skewed unit box (each input dimension mapped onto [0, 1] by its bounds,
/// then skewed), so rho and sigma are fractions of the box's width.
/// Fields and limits: ParamTraits<InstanceBasedParams> below InstanceBased.
struct InstanceBasedParams {
  std::size_t k = 8;
  double sigma = 0.1;
  double rho = 0.05;
  std::size_t max_cases = 100000;
  double initial_value = 0.0;
};

/// A growing memory of instances (q_i, v_i) stored in a k-d tree case memory over the skewed
/// unit box (thesis ch. 4.3), so density radii are uniform in the skewed space.
///
/// **Prediction.** f(q) = sum_i w_i v_i over the k nearest instances (fewer while the memory
/// holds fewer), w_i = exp(-d_i^2 / sigma^2) normalised to sum 1 (computed relative to the
/// nearest, detail::normalised_kernel_weights, so there is no "all-far" case: far from every
/// instance f tends to the nearest ones' values). An empty memory predicts initial_value with
/// an empty active set.
///
/// **Active set.** The neighbours' slots with their normalised weights; f is linear in the
/// values given the weights, so update() spreads the TD error over the neighbours in proportion
/// to their weights. step_size_scale() is 1. parameter_count() is max_cases; parameter(i) of
/// a slot that holds no instance yet reads initial_value, and updates to it are ignored (no
/// active set contains it).
///
/// **visit(q).** The k nearest instances are marked as used (most recent first, in the order
/// of the LRU list below). When the memory is empty or the nearest instance is farther than rho
/// (squared distance > rho^2), a new instance is stored at q with v = f(q) computed before it
/// is stored. So no two instances are ever within rho of each other. Storing it changes f(q)
/// only through the neighbour it pushes out of the k nearest (and the instance it evicts).
///
/// **Eviction (bounded memory).** When max_cases instances are stored, a new instance takes
/// the slot of the *least recently used* one — the instance that has gone longest without
/// being among the k nearest of a visited input (or being created). The visit marks its own k
/// nearest as used before it evicts, so a new instance never displaces one of its neighbours
/// (unless max_cases <= k, when it displaces the farthest). Other slots never change,
/// so indices held by a learner stay valid; but a reused slot now holds another instance, and
/// eligibility traces still held on it are stale (they credit the new instance). Learners
/// that keep traces across many steps should size max_cases so that eviction is rare.
///
/// **Cost.** predict/active_set/evaluate: one k-nearest query (about O(k log n)) and k exps;
/// update: O(set size); visit: a query plus, when an instance is stored, an insertion (or a
/// move, when evicting); visit_evaluate_mapped: the visit's query serves the evaluation too (a
/// second query only when max_cases <= k and the visit evicted). visit() allocates while the
/// memory grows; predict, active_set, evaluate and update never allocate in steady state.
class InstanceBased final : public Approximator {
 public:
  /// Largest max_cases.
  static constexpr std::size_t kMaxCases = (std::size_t{1} << 31) - 1;

  /// An empty memory over `bounds` (1 to kMaxInputDim inputs) skewed by `skewing` (identity by
  /// default). Throws std::invalid_argument naming the field of `params` that is out of range.
  explicit InstanceBased(BoxSpace bounds, InstanceBasedParams params = {}, const Skewing& skewing = {});

  /// The configuration.
  const InstanceBasedParams& params() const noexcept { return params_; }
  /// The position of the instance in `slot` (< size()) in the skewed unit box.
  Eigen::VectorXd unit_position(std::uint32_t slot) const;
  /// The position of the instance in `slot` (< size()) in the input space (input_map().unmap).
  Eigen::VectorXd position(std::uint32_t slot) const;
  /// The value v of the instance in `slot` (< size()).
  double value(std::uint32_t slot) const;
  /// The slots from the most to the least recently used (the next to be evicted is last).
  std::vector<std::uint32_t> usage_order() const;

  /// Instances stored.
  std::size_t size() const noexcept override { return values_.size(); }
  /// max_cases.
  std::size_t capacity() const noexcept override { return params_.max_cases; }
  /// max_cases: every slot an instance can occupy.
  std::size_t parameter_count() const noexcept override { return params_.max_cases; }
  /// k.
  std::size_t max_active_size() const noexcept override { return params_.k; }
  /// "instance-based(k=8, sigma=0.1, rho=0.05, max 100000)".
  std::string name() const override;
  /// "instance-based".
  std::string_view kind() const noexcept override { return "instance-based"; }
  /// A deep copy.
  std::unique_ptr<Approximator> clone() const override { return std::make_unique<InstanceBased>(*this); }

 protected:
  double do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  // The candidates' queries through k_nearest_tails, so that the visit of the chosen pair
  // finds its neighbours remembered.
  void do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const override;
  void do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  double do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const override;
  void do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) override;
  // The visit's one query serves the evaluation (visit_knowing_neighbours).
  double do_visit_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) override;
  void do_update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta) override;
  double do_parameter(std::uint32_t index) const override;
  std::uint32_t format_version() const noexcept override { return 1; }
  void write_payload(BinaryWriter& out) const override;
  std::function<void()> read_payload(BinaryReader& in, std::uint32_t version) override;

 private:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  // f(u) and, when `out` is given, the active set; the one code path of predict and evaluate.
  double kernel(const double* u, ActiveSet* out) const;
  // The kernel average over `n` >= 1 neighbours sorted by distance (kernel's second half).
  double kernel_of(const Neighbor* neighbors, std::size_t n, ActiveSet* out) const;
  // The visit. Leaves in scratch_ the neighbours of u after it, sorted, when it can tell them
  // without another query (returns true): when it only marked them, and when it stored an
  // instance at u next to them (the new instance first, at distance 0); false otherwise.
  bool visit_knowing_neighbours(const double* u);
  void touch(std::uint32_t slot) noexcept;  // moves `slot` to the front of the LRU list
  std::uint32_t store(const double* u, double value);  // returns the slot

  InstanceBasedParams params_;
  double inv_sigma2_ = 0.0;
  double rho2_ = 0.0;
  detail::UnitCaseMemoryHandle memory_;
  std::vector<double> positions_;  // per slot, input_dim() coordinates in the skewed unit box
  std::vector<double> values_;     // per slot
  // The LRU list, doubly linked through the slots: head_ most, tail_ least recently used.
  std::vector<std::uint32_t> prev_, next_;
  std::uint32_t head_ = kNone, tail_ = kNone;
  std::vector<Neighbor> scratch_;  // visit()'s neighbours
};

template <>
struct ParamTraits<InstanceBasedParams> {
  static constexpr const char* name = "instance_based";
  static auto fields() {
    using P = InstanceBasedParams;
    return std::make_tuple(
        field("k", &P::k).min(1).max(detail::kMaxKernelNeighbors).doc("neighbours in the kernel average"),
        field("sigma", &P::sigma).above(0).unit("skewed unit box").doc("kernel width: w = exp(-d^2 / sigma^2)"),
        field("rho", &P::rho).min(0).unit("skewed unit box")
            .doc("density radius: a visit stores a new instance when the nearest is farther than rho"),
        field("max_cases", &P::max_cases).min(1).max(static_cast<double>(InstanceBased::kMaxCases))
            .doc("most instances kept; beyond it the least recently used one is evicted"),
        field("initial_value", &P::initial_value).doc("the prediction of an empty memory"));
  }
};

}  // namespace lara
