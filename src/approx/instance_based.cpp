// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/instance_based.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <sstream>

#include "lara/approx/registry.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
// The library instantiates CaseMemory<2, 3, 6, Dynamic>; the other fixed dimensions the facade
// serves are instantiated implicitly here.
#include "lara/memory/case_memory-inl.hpp"

namespace lara {
namespace detail {
namespace {

// A memory's content, named: every memory takes a fresh number when it is built and whenever
// it changes, and a copy keeps its original's (the same points), so equal numbers mean equal
// content, across all memories of the process.
std::uint64_t next_content_epoch() noexcept {
  static std::atomic<std::uint64_t> last{0};
  return last.fetch_add(1, std::memory_order_relaxed) + 1;
}

// This thread's last k_nearest_tails: the memory content it ran on, k, its points, its results.
struct RememberedQueries {
  std::uint64_t epoch = 0;  // 0: nothing remembered
  std::size_t k = 0;
  std::size_t count = 0;
  std::vector<double> points;  // count x dim
  std::vector<std::vector<Neighbor>> results;
};

RememberedQueries& remembered_queries() noexcept {
  thread_local RememberedQueries remembered;
  return remembered;
}

template <int Dim>
class FixedUnitCaseMemory final : public UnitCaseMemory {
 public:
  FixedUnitCaseMemory(Eigen::Index dim, const CaseMemoryParams& params) : memory_(dim, params) {}
  std::unique_ptr<UnitCaseMemory> clone() const override { return std::make_unique<FixedUnitCaseMemory>(*this); }
  std::size_t size() const noexcept override { return memory_.size(); }
  void insert(std::uint32_t id, const double* u) override {
    epoch_ = next_content_epoch();
    memory_.insert(id, view(u));
  }
  void move(std::uint32_t id, const double* u) override {
    epoch_ = next_content_epoch();
    memory_.move(id, view(u));
  }
  void k_nearest(const double* u, std::size_t k, std::vector<Neighbor>& out) const override {
    const RememberedQueries& r = remembered_queries();
    if (r.epoch == epoch_ && r.k == k) {
      const auto d = static_cast<std::size_t>(memory_.dim());
      for (std::size_t j = 0; j < r.count; ++j) {
        if (std::equal(u, u + d, r.points.data() + j * d)) {
          out = r.results[j];
          return;
        }
      }
    }
    memory_.k_nearest(view(u), k, out);
  }
  const std::vector<Neighbor>* k_nearest_tails(const double* head, const Eigen::MatrixXd& tails,
                                               std::size_t k) const override {
    RememberedQueries& r = remembered_queries();
    r.epoch = 0;  // until every result is in
    const auto d = static_cast<std::size_t>(memory_.dim());
    const auto nt = static_cast<std::size_t>(tails.rows());
    const auto count = static_cast<std::size_t>(tails.cols());
    r.points.resize(count * d);
    if (r.results.size() < count) r.results.resize(count);
    for (std::size_t j = 0; j < count; ++j) {
      double* point = r.points.data() + j * d;
      std::copy(head, head + (d - nt), point);
      std::copy(tails.col(static_cast<Eigen::Index>(j)).data(), tails.col(static_cast<Eigen::Index>(j)).data() + nt,
                point + (d - nt));
      memory_.k_nearest(view(point), k, r.results[j]);
    }
    r.count = count;
    r.k = k;
    r.epoch = epoch_;
    return r.results.data();
  }

 private:
  Eigen::Map<const Eigen::VectorXd> view(const double* u) const { return {u, memory_.dim()}; }

  CaseMemory<Dim> memory_;
  std::uint64_t epoch_ = next_content_epoch();
};

}  // namespace

std::unique_ptr<UnitCaseMemory> make_unit_case_memory(Eigen::Index dim, const CaseMemoryParams& params) {
  switch (dim) {
    case 1: return std::make_unique<FixedUnitCaseMemory<1>>(dim, params);
    case 2: return std::make_unique<FixedUnitCaseMemory<2>>(dim, params);
    case 3: return std::make_unique<FixedUnitCaseMemory<3>>(dim, params);
    case 4: return std::make_unique<FixedUnitCaseMemory<4>>(dim, params);
    case 5: return std::make_unique<FixedUnitCaseMemory<5>>(dim, params);
    case 6: return std::make_unique<FixedUnitCaseMemory<6>>(dim, params);
    case 7: return std::make_unique<FixedUnitCaseMemory<7>>(dim, params);
    case 8: return std::make_unique<FixedUnitCaseMemory<8>>(dim, params);
    default: return std::make_unique<FixedUnitCaseMemory<Eigen::Dynamic>>(dim, params);
  }
}

void normalised_kernel_weights(const Neighbor* neighbors, std::size_t n, double inv_sigma2, double* w) noexcept {
  const double nearest = neighbors[0].squared_distance;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = std::exp(-(neighbors[i].squared_distance - nearest) * inv_sigma2);
    sum += w[i];
  }
  const double inv = 1.0 / sum;  // sum >= 1: the nearest has weight 1
  for (std::size_t i = 0; i < n; ++i) w[i] *= inv;
}

std::vector<Neighbor>& thread_neighbor_scratch() noexcept {
  // Reserved to kMaxKernelNeighbors at first use, so k-nearest queries never reallocate it.
  thread_local std::vector<Neighbor> scratch = [] {
    std::vector<Neighbor> v;
    v.reserve(kMaxKernelNeighbors);
    return v;
  }();
  return scratch;
}

}  // namespace detail

InstanceBased::InstanceBased(BoxSpace bounds, InstanceBasedParams params, const Skewing& skewing)
    : Approximator(std::move(bounds), skewing), params_(params) {
  validate_params(params_);
  inv_sigma2_ = 1.0 / (params_.sigma * params_.sigma);
  rho2_ = params_.rho * params_.rho;
  memory_ = detail::UnitCaseMemoryHandle(detail::make_unit_case_memory(input_dim()));
  scratch_.reserve(params_.k);
}

double InstanceBased::kernel(const double* u, ActiveSet* out) const {
  if (values_.empty()) return params_.initial_value;
  std::vector<Neighbor>& nb = detail::thread_neighbor_scratch();
  memory_->k_nearest(u, params_.k, nb);
  return kernel_of(nb.data(), nb.size(), out);
}

double InstanceBased::kernel_of(const Neighbor* nb, std::size_t n, ActiveSet* out) const {
  double w[detail::kMaxKernelNeighbors];
  detail::normalised_kernel_weights(nb, n, inv_sigma2_, w);
  double f = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto slot = static_cast<std::uint32_t>(nb[i].id);
    f += w[i] * values_[slot];
    if (out) out->push_back(slot, w[i]);
  }
  return f;
}

double InstanceBased::do_predict(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  return kernel(u.data(), nullptr);
}

void InstanceBased::do_predict_prepared(UnitPoint& u, const PreparedTails& tails, double* out) const {
  const Eigen::MatrixXd& mapped = static_cast<const DefaultTails&>(tails).unit;
  if (values_.empty() || mapped.rows() == input_dim()) return Approximator::do_predict_prepared(u, tails, out);
  const std::vector<Neighbor>* nb = memory_->k_nearest_tails(u.data(), mapped, params_.k);
  for (Eigen::Index j = 0; j < mapped.cols(); ++j) out[j] = kernel_of(nb[j].data(), nb[j].size(), nullptr);
}

void InstanceBased::do_active_set(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  kernel(u.data(), &out);
}

double InstanceBased::do_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) const {
  return kernel(u.data(), &out);
}

void InstanceBased::touch(std::uint32_t slot) noexcept {
  if (head_ == slot) return;
  // Unlink (the slot is linked unless it is new: then prev_ and next_ are kNone and it is not
  // the tail, except in a list of one, handled by head_ == slot above).
  const std::uint32_t p = prev_[slot], n = next_[slot];
  if (p != kNone) next_[p] = n;
  if (n != kNone) prev_[n] = p;
  if (tail_ == slot) tail_ = p;
  prev_[slot] = kNone;
  next_[slot] = head_;
  if (head_ != kNone) prev_[head_] = slot;
  head_ = slot;
  if (tail_ == kNone) tail_ = slot;
}

std::uint32_t InstanceBased::store(const double* u, double value) {
  const auto d = static_cast<std::size_t>(input_dim());
  if (values_.size() < params_.max_cases) {
    const auto slot = static_cast<std::uint32_t>(values_.size());
    memory_->insert(slot, u);  // first: if it throws, nothing else has changed
    positions_.insert(positions_.end(), u, u + d);
    values_.push_back(value);
    prev_.push_back(kNone);
    next_.push_back(kNone);
    touch(slot);
    return slot;
  }
  // Evict the least recently used instance and reuse its slot; move() keeps the id, so the
  // memory's id index is not touched.
  const std::uint32_t slot = tail_;
  memory_->move(slot, u);
  std::copy(u, u + d, positions_.begin() + static_cast<std::ptrdiff_t>(slot * d));
  values_[slot] = value;
  touch(slot);
  return slot;
}

bool InstanceBased::visit_knowing_neighbours(const double* u) {
  if (values_.empty()) {
    store(u, params_.initial_value);
    return false;
  }
  memory_->k_nearest(u, params_.k, scratch_);
  // Mark the neighbours as used, the farthest first, so the nearest ends up most recent.
  for (std::size_t i = scratch_.size(); i-- > 0;) touch(static_cast<std::uint32_t>(scratch_[i].id));
  if (scratch_.front().squared_distance <= rho2_) return true;
  const std::uint32_t slot = store(u, kernel_of(scratch_.data(), scratch_.size(), nullptr));
  // The new instance is at distance 0 and every other farther than rho; the instance it
  // evicted is none of the marked neighbours unless max_cases <= k.
  if (params_.max_cases <= params_.k) return false;
  if (scratch_.size() == params_.k) scratch_.pop_back();
  scratch_.insert(scratch_.begin(), Neighbor{slot, 0.0});
  return true;
}

void InstanceBased::do_visit(const Eigen::Ref<const Eigen::VectorXd>& u) { visit_knowing_neighbours(u.data()); }

double InstanceBased::do_visit_evaluate(const Eigen::Ref<const Eigen::VectorXd>& u, ActiveSet& out) {
  if (visit_knowing_neighbours(u.data())) return kernel_of(scratch_.data(), scratch_.size(), &out);
  return kernel(u.data(), &out);
}

void InstanceBased::do_update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta) {
  double* v = values_.data();
  const std::size_t used = values_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (index[i] < used) v[index[i]] += alpha_delta * weight[i];
  }
}

double InstanceBased::do_parameter(std::uint32_t index) const {
  return index < values_.size() ? values_[index] : params_.initial_value;
}

Eigen::VectorXd InstanceBased::unit_position(std::uint32_t slot) const {
  LARA_CHECK(slot < size(), "InstanceBased::unit_position: slot ", slot, " is not below size() = ", size());
  const auto d = static_cast<std::size_t>(input_dim());
  return Eigen::Map<const Eigen::VectorXd>(positions_.data() + slot * d, input_dim());
}

Eigen::VectorXd InstanceBased::position(std::uint32_t slot) const {
  LARA_CHECK(slot < size(), "InstanceBased::position: slot ", slot, " is not below size() = ", size());
  return input_map().unmap(unit_position(slot));
}

double InstanceBased::value(std::uint32_t slot) const {
  LARA_CHECK(slot < size(), "InstanceBased::value: slot ", slot, " is not below size() = ", size());
  return values_[slot];
}

std::vector<std::uint32_t> InstanceBased::usage_order() const {
  std::vector<std::uint32_t> order;
  order.reserve(size());
  for (std::uint32_t s = head_; s != kNone; s = next_[s]) order.push_back(s);
  return order;
}

std::string InstanceBased::name() const {
  std::ostringstream s;
  s << "instance-based(k=" << params_.k << ", sigma=" << params_.sigma << ", rho=" << params_.rho << ", max "
    << params_.max_cases << (skewing().is_identity() ? ")" : ", skewed)");
  return s.str();
}

void InstanceBased::write_payload(BinaryWriter& out) const {
  out.u64(params_.k);
  out.f64(params_.sigma);
  out.f64(params_.rho);
  out.u64(params_.max_cases);
  out.f64(params_.initial_value);
  out.f64s(positions_);
  out.f64s(values_);
  for (std::uint32_t s = head_; s != kNone; s = next_[s]) out.u32(s);
}

std::function<void()> InstanceBased::read_payload(BinaryReader& in, std::uint32_t /*version*/) {
  in.expect_equal("k", in.u64("k"), std::uint64_t{params_.k}, "approximator");
  in.expect_equal("sigma", in.f64("sigma"), params_.sigma, "approximator");
  in.expect_equal("rho", in.f64("rho"), params_.rho, "approximator");
  in.expect_equal("max_cases", in.u64("max_cases"), std::uint64_t{params_.max_cases}, "approximator");
  in.expect_equal("initial_value", in.f64("initial_value"), params_.initial_value, "approximator");
  const auto d = static_cast<std::size_t>(input_dim());

  struct State {
    std::vector<double> positions, values;
    std::vector<std::uint32_t> prev, next;
    std::uint32_t head = kNone, tail = kNone;
    detail::UnitCaseMemoryHandle memory;
  };
  auto s = std::make_shared<State>();
  s->positions = in.f64s("positions");
  s->values = in.f64s("values");
  const std::size_t n = s->values.size();
  if (n > params_.max_cases) in.fail(detail::concat("corrupt: ", n, " instances exceed max_cases ", params_.max_cases));
  if (s->positions.size() != n * d) {
    in.fail(detail::concat("corrupt: ", s->positions.size(), " coordinates for ", n, " instances of dimension ", d));
  }
  for (double x : s->positions) {
    if (!(x >= 0.0 && x <= 1.0)) in.fail("corrupt: an instance lies outside the unit box");
  }
  for (double v : s->values) {
    if (!std::isfinite(v)) in.fail("corrupt: an instance value is not finite");
  }
  if (in.remaining() != 4 * n) in.fail(detail::concat("corrupt: the usage order must hold ", n, " slots"));
  s->prev.assign(n, kNone);
  s->next.assign(n, kNone);
  std::vector<char> seen(n, 0);
  std::uint32_t last = kNone;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t slot = in.u32("usage order");
    if (slot >= n || seen[slot]) in.fail("corrupt: the usage order is not a permutation of the slots");
    seen[slot] = 1;
    if (last == kNone) {
      s->head = slot;
    } else {
      s->next[last] = slot;
      s->prev[slot] = last;
    }
    last = slot;
  }
  s->tail = last;
  s->memory = detail::UnitCaseMemoryHandle(detail::make_unit_case_memory(input_dim()));
  for (std::size_t i = 0; i < n; ++i) s->memory->insert(static_cast<std::uint32_t>(i), s->positions.data() + i * d);
  return [this, s]() noexcept {
    positions_.swap(s->positions);
    values_.swap(s->values);
    prev_.swap(s->prev);
    next_.swap(s->next);
    head_ = s->head;
    tail_ = s->tail;
    memory_.swap(s->memory);
  };
}

}  // namespace lara

LARA_REGISTRATION(approximator_instance_based) {
  register_approximator(ApproximatorEntry::of<InstanceBasedParams>(
      "instance-based", "a growing memory of instances in the k-d tree case memory, kernel-weighted k-nearest average",
      [](const InstanceBasedParams& p, const BoxSpace& bounds, const Skewing& skewing) {
        return std::make_unique<InstanceBased>(bounds, p, skewing);
      }));
}
