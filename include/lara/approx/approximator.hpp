// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The function-approximator interface shared by the lookup table, the CMAC and the instance-
/// and case-based approximators (SPEC section 4; thesis ch. 4.2-4.3).
///
/// An approximator represents f(q) over an input vector q (for Q(s, u): the state and the
/// action concatenated). Inputs are first mapped into the unit box by the bounds, clamped, and
/// then skewed (InputMap); all approximator-specific work happens in that skewed unit box.
///
/// ## The learner's protocol
///
/// At each visited input q a learner (SARSA(lambda), real-time DP) calls, in order,
///
/// 1. `visit(q)`: lets a memory-based approximator allocate or move cases at q (a no-op for the
///    lookup table and the dense CMAC; the hashed CMAC records which slots its tiles claim);
/// 2. `active_set(q, set)`: the parameters that produce f(q) and their weights (or
///    `evaluate(q, set)`, which also returns f(q));
/// 3. `update(set_or_traces, alpha * step_size_scale() * delta)`: adds
///    alpha_delta * weight_i to each parameter i of the set. The set may be an active set or a
///    traced set whose weights are eligibility traces.
///
/// For approximators that are linear in their parameters, f(q) = sum_i w_i theta_i over the
/// active set, so the update is gradient descent on (target - f(q))^2 / 2. Indices stay valid
/// across visits for the lookup table and the CMAC, so traces may outlive many steps; a
/// memory-based approximator that reuses a slot when visit() evicts a case must document what
/// happens to traces on that slot.
///
/// ## Errors
///
/// q with the wrong number of entries or a NaN/inf entry raises std::invalid_argument naming
/// the approximator, the operation and the entry; inputs outside the bounds are *clamped*
/// (each coordinate to the nearest bound), never rejected. A save file or byte string that is
/// truncated, corrupted, of another kind, of a newer format version, or holds an approximator
/// of another shape (dimension, bounds, skewing, resolution, tilings, ...) raises
/// std::runtime_error and leaves the object unchanged.
///
/// ## Threads and allocation
///
/// const methods are thread-safe (they use stack scratch only): any number of threads may
/// predict from one approximator at once. A modification (visit, update,
/// writes through linear_parameters(), from_bytes, load) needs exclusive access: no other thread
/// may use the approximator meanwhile. The approximator takes no lock itself — a learner calls
/// it several times per decision — but carries an `access_lock()` that threads sharing it take,
/// shared around queries and exclusive around modifications (the Python binding does, around
/// every call; docs/concurrency.md). predict, active_set and evaluate (into a reused ActiveSet:
/// they reserve max_active_size() entries on first use) and update never allocate; visit() may,
/// while a memory-based approximator grows.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/approx/input_map.hpp"
#include "lara/approx/skewing.hpp"
#include "lara/core/access_lock.hpp"
#include "lara/core/space.hpp"

namespace lara {

class BinaryWriter;
class BinaryReader;

/// The parameters behind one value f(q), or a traced set: parallel arrays of parameter
/// indices and weights (thesis ch. 4.2). Reuse one ActiveSet across calls: clear() keeps the
/// capacity, so filling it never allocates in steady state.
struct ActiveSet {
  /// Parameter indices, each below the approximator's parameter_count().
  std::vector<std::uint32_t> index;
  /// The weight of each index (for a linear approximator, df/dtheta_i; for a traced set, the
  /// eligibility trace). Same length as `index`.
  std::vector<double> weight;

  /// An empty set.
  ActiveSet() = default;
  /// An empty set with room for `n` entries.
  explicit ActiveSet(std::size_t n) { reserve(n); }
  /// Number of entries.
  std::size_t size() const noexcept { return index.size(); }
  /// True when the set has no entries.
  bool empty() const noexcept { return index.empty(); }
  /// Removes every entry; keeps the capacity.
  void clear() noexcept {
    index.clear();
    weight.clear();
  }
  /// Reserves room for `n` entries in both arrays.
  void reserve(std::size_t n) {
    index.reserve(n);
    weight.reserve(n);
  }
  /// Appends one entry.
  void push_back(std::uint32_t i, double w) {
    index.push_back(i);
    weight.push_back(w);
  }
  /// The sum of the weights.
  double weight_sum() const noexcept {
    double s = 0.0;
    for (double w : weight) s += w;
    return s;
  }
};

class Approximator;

/// The tails of predict_tails() prepared once for many calls (for Q(s, u): a fixed grid of
/// candidate actions): validated, mapped, and whatever else the approximator can precompute
/// (the CMAC: each candidate's share of every tile key). Made by Approximator::prepare_tails;
/// valid for the approximator that made it.
class PreparedTails {
 public:
  virtual ~PreparedTails() = default;
  /// Number of tails (candidates).
  Eigen::Index count() const noexcept { return count_; }
  /// Entries per tail.
  Eigen::Index tail_dim() const noexcept { return tail_dim_; }

 protected:
  PreparedTails(const Approximator* owner, Eigen::Index tail_dim, Eigen::Index count)
      : owner_(owner), tail_dim_(tail_dim), count_(count) {}

 private:
  friend class Approximator;
  const Approximator* owner_;
  Eigen::Index tail_dim_, count_;
};

/// The abstract function approximator f: R^n -> R (thesis ch. 4.2-4.3). See the file comment
/// for the learner's protocol, the error policy and the threading and allocation guarantees.
///
/// Public methods are non-virtual: they validate and map the input once (InputMap) and then
/// call the protected do_* virtuals with the point u of the skewed unit box. A new
/// approximator implements those and the serialisation hooks, and is run through the
/// conformance suite in tests/approx/conformance.hpp.
class Approximator {
 public:
  /// Approximators are used through owning pointers to the base (std::unique_ptr<Approximator>).
  virtual ~Approximator() = default;

  // ---- the input ------------------------------------------------------------------------------

  /// Number of inputs n (for Q(s, u): state dimension + action dimension).
  Eigen::Index input_dim() const noexcept { return map_.dim(); }
  /// The input box; inputs outside it are clamped.
  const BoxSpace& bounds() const noexcept { return map_.bounds(); }
  /// The skewing of each input dimension (identity by default).
  const Skewing& skewing() const noexcept { return map_.skewing(); }
  /// The map of inputs into the skewed unit box.
  const InputMap& input_map() const noexcept { return map_; }
  /// The lock that threads sharing this approximator take (shared to query, exclusive to
  /// modify); the approximator's own functions never take it. A clone or copy has its own.
  AccessLock& access_lock() const noexcept { return access_lock_; }

  // ---- prediction and learning ----------------------------------------------------------------

  /// f(q). Throws std::invalid_argument for a q of the wrong size or with a non-finite entry.
  double predict(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// f([head; tails.col(j)]) into out[j] for every column j: many inputs that share their first
  /// entries (for Q(s, u): one state and K candidate actions), with the shared part validated
  /// and mapped once. head.size() + tails.rows() must equal input_dim(); every out[j] equals
  /// predict() of that input bit for bit. Throws std::invalid_argument like predict, naming the
  /// entry of the assembled input. Never allocates.
  void predict_tails(const Eigen::Ref<const Eigen::VectorXd>& head, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                     double* out) const;
  /// Validates q (as predict does) and writes its point of the skewed unit box into `u`, for
  /// the *_mapped calls below: a learner that visits, takes the active set of and later
  /// re-predicts the same input maps it once. The map is fixed for the approximator's life.
  void map_input(const Eigen::Ref<const Eigen::VectorXd>& q, UnitPoint& u) const {
    map_.map_checked(q, u, kind(), "map_input");
  }
  /// predict(q) for u = map_input(q).
  double predict_mapped(const UnitPoint& u) const;
  /// visit(q) for u = map_input(q).
  void visit_mapped(const UnitPoint& u);
  /// active_set(q, out) for u = map_input(q).
  void active_set_mapped(const UnitPoint& u, ActiveSet& out) const;
  /// visit_mapped(u), then evaluate at u into `out`, returning f(u) after the visit: steps 1
  /// and 2 of the learner's protocol in one call, equal to the two calls bit for bit. A memory
  /// whose visit leaves its cases where they were answers both from the visit's one query.
  double visit_evaluate_mapped(const UnitPoint& u, ActiveSet& out);
  /// Validates and prepares `tails` (1 <= tails.rows() <= input_dim(), finite) for
  /// predict_prepared(); allocates.
  std::unique_ptr<PreparedTails> prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const;
  /// predict_tails(head, tails, out) for tails prepared by this approximator's prepare_tails():
  /// bit for bit the same values, with the tails' share of the work done once. Throws
  /// std::invalid_argument for a head of the wrong size or not finite, or tails prepared by
  /// another approximator. Never allocates.
  void predict_prepared(const Eigen::Ref<const Eigen::VectorXd>& head, const PreparedTails& tails, double* out) const;
  /// Fills `out` (cleared first, capacity kept) with the indices and weights of the parameters
  /// that produce f(q); reserves max_active_size() entries when `out` has less capacity.
  void active_set(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const;
  /// active_set(q, out) and f(q) together, mapping q only once: what a learner needs at each
  /// step. Returns exactly predict(q).
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const;
  /// Tells a memory-based approximator that q is being visited, before its active set is
  /// taken, so it can allocate or move cases there; no-op by default. Validates q likewise.
  void visit(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// theta_i += alpha_delta * weight_i for each entry of `set` (an active set or a traced set;
  /// a repeated index receives each of its entries). `alpha_delta` is the step size times the
  /// TD error, already multiplied by step_size_scale(). Throws std::invalid_argument, leaving
  /// the parameters unchanged, when alpha_delta is not finite, the arrays differ in length or
  /// an index is not below parameter_count(), and std::domain_error when an entry would make
  /// its parameter overflow to inf.
  void update(const ActiveSet& set, double alpha_delta);
  /// The same over raw parallel arrays of `n` entries (for a learner's own trace storage).
  void update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta);

  /// The parameter array itself, when update() is exactly theta_i += alpha_delta * weight_i on
  /// an array of parameter_count() entries whose size never changes (the lookup table, the
  /// CMAC, the case-based memory); nullptr otherwise (the instance-based memory). A learner may
  /// then apply its traced updates itself, fused with its own bookkeeping; it must keep to
  /// indices of active sets and finite increments, as update() would check.
  virtual double* linear_parameters() noexcept { return nullptr; }

  /// The factor the learner multiplies its step size alpha by before update(), so that alpha
  /// means the same fraction of the error for every approximator: 1/T for a CMAC with T
  /// tilings (its active weights are 1 and there are T of them), 1 for the lookup table.
  virtual double step_size_scale() const noexcept { return 1.0; }

  // ---- size ------------------------------------------------------------------------------------

  /// Parameters (dense tables) or cases (memory-based) in use.
  virtual std::size_t size() const noexcept = 0;
  /// The most that size() can reach.
  virtual std::size_t capacity() const noexcept = 0;
  /// Number of parameter slots: every index of an active set is below it.
  virtual std::size_t parameter_count() const noexcept = 0;
  /// The most entries an active set can have (a learner may reserve its sets with it).
  virtual std::size_t max_active_size() const noexcept = 0;
  /// The value of parameter `index`; throws std::invalid_argument unless index <
  /// parameter_count().
  double parameter(std::uint32_t index) const;

  // ---- identity, copies, persistence ---------------------------------------------------------

  /// A human-readable description, e.g. "cmac(8 tilings, asymmetric, dense, 10x10x10)".
  virtual std::string name() const = 0;
  /// The kind stored in save files, e.g. "tile-coder".
  virtual std::string_view kind() const noexcept = 0;
  /// An independent copy.
  virtual std::unique_ptr<Approximator> clone() const = 0;

  /// The state as a lara binary container (binary_io.hpp) of kind(): the InputMap header,
  /// then the approximator's own payload. Throws std::domain_error when a parameter is not
  /// finite (a diverged learner): the loaders refuse such files, so they are never written.
  std::string to_bytes() const;
  /// Restores a state written by to_bytes() of an approximator of the same kind and shape;
  /// throws std::runtime_error (object unchanged) otherwise.
  void from_bytes(const std::string& bytes);
  /// to_bytes(), written atomically to `path`.
  void save(const std::string& path) const;
  /// from_bytes() of the file at `path`; errors name the path.
  void load(const std::string& path);

 protected:
  /// Validates nothing beyond what InputMap checks: 1 <= bounds.dim() <= kMaxInputDim and a
  /// skewing of dimension 0 (identity) or bounds.dim().
  Approximator(BoxSpace bounds, const Skewing& skewing) : map_(std::move(bounds), skewing) {}
  Approximator(const Approximator&) = default;
  Approximator(Approximator&&) = default;
  Approximator& operator=(const Approximator&) = default;
  Approximator& operator=(Approximator&&) = default;

  /// f at the point u of the skewed unit box (input_dim() entries in [0, 1]).
  virtual double do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const = 0;
  /// predict_tails() with the head already validated and mapped into the first entries of `u`
  /// (which has input_dim() entries; the rest are scratch) and `tails` validated but not mapped.
  /// By default maps each tail into `u` and calls do_predict; an approximator that can reuse
  /// work on the head (the CMAC's partial tile keys) overrides it. Must equal do_predict exactly.
  virtual void do_predict_tails(UnitPoint& u, Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                                double* out) const;
  /// prepare_tails() of validated tails; by default keeps their mapped values (DefaultTails).
  virtual std::unique_ptr<PreparedTails> do_prepare_tails(const Eigen::Ref<const Eigen::MatrixXd>& tails) const;
  /// predict_prepared() with the head validated and mapped into the first entries of `u`; by
  /// default assembles each point from DefaultTails and calls do_predict. An approximator that
  /// overrides do_prepare_tails overrides this too.
  virtual void do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const;
  /// The default prepared tails: their mapped values, tail_dim() x count(), column per tail.
  struct DefaultTails : PreparedTails {
    DefaultTails(const Approximator* owner, Eigen::MatrixXd mapped)
        : PreparedTails(owner, mapped.rows(), mapped.cols()), unit(std::move(mapped)) {}
    Eigen::MatrixXd unit;
  };
  /// Appends the active set at u to `out` (already cleared, with max_active_size() capacity).
  virtual void do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const = 0;
  /// evaluate() at u, `out` prepared as for do_active_set; by default do_active_set then
  /// do_predict. Must return exactly do_predict(u).
  virtual double do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
    do_active_set(u, out);
    return do_predict(u);
  }
  /// visit() at u; no-op by default.
  virtual void do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) { static_cast<void>(u); }
  /// visit_evaluate_mapped() at u, `out` prepared as for do_active_set; by default do_visit then
  /// do_evaluate. Must equal them exactly.
  virtual double do_visit_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) {
    do_visit(u);
    return do_evaluate(u, out);
  }
  /// update() with validated arguments: every index < parameter_count(), alpha_delta finite.
  virtual void do_update(const std::uint32_t* index, const double* weight, std::size_t n,
                         double alpha_delta) = 0;
  /// Parameter `index` < parameter_count().
  virtual double do_parameter(std::uint32_t index) const = 0;

  /// The version of this kind's payload format (>= 1); files of a newer version are refused.
  virtual std::uint32_t format_version() const noexcept = 0;
  /// Appends everything but the InputMap header to `out`.
  virtual void write_payload(BinaryWriter& out) const = 0;
  /// Parses a payload of format `version` without yet modifying *this: checks the shape against
  /// this approximator's (through in.fail, naming the field, on a mismatch) and reads the state
  /// into temporaries. Returns the commit: a callable that installs the parsed state and must
  /// not throw. The caller checks in.expect_end() before committing.
  virtual std::function<void()> read_payload(BinaryReader& in, std::uint32_t version) = 0;

 private:
  void check_update(const std::uint32_t* index, std::size_t n, double alpha_delta, const char* op) const;
  // std::domain_error, before anything changes, when an entry would make its parameter non-finite.
  void check_increments(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta,
                        const char* op) const;
  void load_from(BinaryReader in, std::uint32_t version);

  InputMap map_;
  mutable AccessLock access_lock_;
};

}  // namespace lara
