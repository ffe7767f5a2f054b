// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Definitions of lara::CaseMemory. The library instantiates d = 2, 3, 6 and Eigen::Dynamic
/// (src/memory/case_memory.cpp); include this header only to instantiate another fixed
/// dimension, e.g. `template class lara::CaseMemory<4>;` in one of your sources.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
#include "lara/memory/case_memory.hpp"

namespace lara {
namespace detail {

/// Empty when `p` is valid, else a message naming the first bad field and its value.
inline std::string case_memory_params_problem(const CaseMemoryParams& p) {
  try {
    validate_params(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

/// The result order: squared distance, then id.
inline bool neighbor_less(const Neighbor& a, const Neighbor& b) noexcept {
  return a.squared_distance < b.squared_distance ||
         (a.squared_distance == b.squared_distance && a.id < b.id);
}

template <int... I>
inline double squared_distance_unrolled(const double* a, const double* b, std::integer_sequence<int, I...>) noexcept {
  double sum = 0.0;
  const auto add = [&](int i) {
    const double diff = a[i] - b[i];
    sum += diff * diff;
  };
  (add(I), ...);  // left to right: the same sum, in the same order, as the loop below
  return sum;
}

/// sum_i (a_i - b_i)^2 in index order: the one distance formula used by every query.
template <int Dim>
inline double squared_distance(const double* a, const double* b, Eigen::Index dim) noexcept {
  if constexpr (Dim > 0 && Dim <= 8) {
    return squared_distance_unrolled(a, b, std::make_integer_sequence<int, Dim>{});
  } else {
    const Eigen::Index d = Dim > 0 ? Dim : dim;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < d; ++i) {
      const double diff = a[i] - b[i];
      sum += diff * diff;
    }
    return sum;
  }
}

/// Keeps the k smallest (squared distance, id) pairs offered in a sorted array (as nanoflann's
/// KNNResultSet does); for small k.
class KnnCollector {
 public:
  KnnCollector(std::vector<Neighbor>& out, std::size_t k) : out_(out), k_(k) {
    out_.clear();
    out_.reserve(k);
  }
  /// Squared distances above this cannot enter the result.
  double bound() const noexcept { return bound_; }
  /// Takes the pair if it is among the k smallest so far.
  void offer(double squared_distance, CaseId id) {
    const Neighbor item{id, squared_distance};
    std::size_t i = out_.size();
    if (i < k_) {
      out_.push_back(item);
    } else if (neighbor_less(item, out_.back())) {
      i = k_ - 1;
    } else {
      return;
    }
    while (i > 0 && neighbor_less(item, out_[i - 1])) {
      out_[i] = out_[i - 1];
      --i;
    }
    out_[i] = item;
    if (out_.size() == k_) bound_ = out_.back().squared_distance;
  }

 private:
  std::vector<Neighbor>& out_;
  std::size_t k_;
  double bound_ = std::numeric_limits<double>::infinity();
};

/// The same as a max-heap in (squared distance, id) order; for large k.
class KnnHeapCollector {
 public:
  KnnHeapCollector(std::vector<Neighbor>& out, std::size_t k) : out_(out), k_(k) {
    out_.clear();
    out_.reserve(k);
  }
  /// Squared distances above this cannot enter the result.
  double bound() const noexcept { return bound_; }
  /// Takes the pair if it is among the k smallest so far.
  void offer(double squared_distance, CaseId id) {
    const Neighbor item{id, squared_distance};
    if (out_.size() < k_) {
      out_.push_back(item);
      std::push_heap(out_.begin(), out_.end(), neighbor_less);
    } else if (neighbor_less(item, out_.front())) {
      std::pop_heap(out_.begin(), out_.end(), neighbor_less);
      out_.back() = item;
      std::push_heap(out_.begin(), out_.end(), neighbor_less);
    } else {
      return;
    }
    if (out_.size() == k_) bound_ = out_.front().squared_distance;
  }
  /// Sorts the result.
  void finish() { std::sort_heap(out_.begin(), out_.end(), neighbor_less); }

 private:
  std::vector<Neighbor>& out_;
  std::size_t k_;
  double bound_ = std::numeric_limits<double>::infinity();
};

/// Keeps every pair offered within the squared radius.
class RadiusCollector {
 public:
  RadiusCollector(std::vector<Neighbor>& out, double squared_radius)
      : out_(out), bound_(squared_radius) {
    out_.clear();
  }
  /// The squared radius.
  double bound() const noexcept { return bound_; }
  /// Takes every pair offered (the search offers only pairs within the bound).
  void offer(double squared_distance, CaseId id) { out_.push_back({id, squared_distance}); }
  /// Sorts the result.
  void finish() { std::sort(out_.begin(), out_.end(), neighbor_less); }

 private:
  std::vector<Neighbor>& out_;
  double bound_;
};

}  // namespace detail

// --- construction and bookkeeping -------------------------------------------------------------

template <int Dim>
CaseMemory<Dim>::CaseMemory(Eigen::Index dim, const CaseMemoryParams& params)
    : dim_(dim), params_(params) {
  if (Dim > 0) {
    LARA_CHECK(dim == Dim, "CaseMemory<", Dim, ">: dim must be ", Dim, ", got ", dim);
  } else {
    LARA_CHECK(dim >= 1 && dim <= (Eigen::Index{1} << 20), "CaseMemory: dim must lie in [1, 1048576], got ", dim);
  }
  const std::string problem = detail::case_memory_params_problem(params);
  LARA_CHECK(problem.empty(), problem);
  reset_tree();
}

template <int Dim>
void CaseMemory<Dim>::reset_tree() {
  nodes_.clear();
  counts_.clear();
  free_nodes_.clear();
  coords_.clear();
  entry_ids_.clear();
  entry_slots_.clear();
  block_leaf_.clear();
  free_blocks_.clear();
  nodes_.emplace_back();
  counts_.emplace_back();
  nodes_[0].left = new_block(0);
}

template <int Dim>
std::uint32_t CaseMemory<Dim>::new_slot() {
  if (!free_slots_.empty()) {
    const std::uint32_t slot = free_slots_.back();
    free_slots_.pop_back();
    return slot;
  }
  slot_entry_.push_back(kNoEntry);
  return static_cast<std::uint32_t>(slot_entry_.size() - 1);
}

template <int Dim>
std::uint32_t CaseMemory<Dim>::new_node() {
  if (!free_nodes_.empty()) {
    const std::uint32_t node = free_nodes_.back();
    free_nodes_.pop_back();
    nodes_[node] = Node{};
    counts_[node] = Counts{};
    return node;
  }
  nodes_.emplace_back();
  counts_.emplace_back();
  return static_cast<std::uint32_t>(nodes_.size() - 1);
}

template <int Dim>
std::uint32_t CaseMemory<Dim>::new_block(std::uint32_t leaf) {
  std::uint32_t block;
  if (!free_blocks_.empty()) {
    block = free_blocks_.back();
    free_blocks_.pop_back();
  } else {
    block = static_cast<std::uint32_t>(block_leaf_.size());
    const std::size_t cap = block_capacity();
    block_leaf_.push_back(kNone);
    coords_.resize(coords_.size() + cap * static_cast<std::size_t>(dim_));
    entry_ids_.resize(entry_ids_.size() + cap);
    entry_slots_.resize(entry_slots_.size() + cap);
  }
  block_leaf_[block] = leaf;
  return block;
}

template <int Dim>
void CaseMemory<Dim>::write_entry(std::size_t entry, std::uint32_t slot, CaseId id, const double* point) {
  const auto d = static_cast<std::size_t>(dim_);
  std::copy(point, point + d, coords_.data() + entry * d);
  entry_ids_[entry] = id;
  entry_slots_[entry] = slot;
  slot_entry_[slot] = entry;
}

template <int Dim>
void CaseMemory<Dim>::check_point(const ConstRef& point, const char* field) const {
  check_vector(point, dim_, field);
}

template <int Dim>
std::uint32_t CaseMemory<Dim>::slot_or_throw(CaseId id, const char* op) const {
  const auto it = slot_of_.find(id);
  LARA_CHECK(it != slot_of_.end(), "CaseMemory::", op, ": id ", id, " is not stored");
  return it->second;
}

// --- modification -----------------------------------------------------------------------------

template <int Dim>
void CaseMemory<Dim>::insert(CaseId id, const ConstRef& point) {
  check_point(point, "CaseMemory::insert: point");
  LARA_CHECK(slot_of_.count(id) == 0, "CaseMemory::insert: id ", id,
             " is already stored (move changes a stored point)");
  LARA_CHECK(size() < kMaxSize, "CaseMemory::insert: the memory is full (", size(), " points)");
  const std::uint32_t slot = new_slot();
  slot_of_.emplace(id, slot);
  place(slot, id, point.data());
}

template <int Dim>
void CaseMemory<Dim>::remove(CaseId id) {
  const std::uint32_t slot = slot_or_throw(id, "remove");
  unlink(slot);
  free_slots_.push_back(slot);
  slot_of_.erase(id);
  ++changes_since_rebuild_;
  after_change();
}

template <int Dim>
void CaseMemory<Dim>::move(CaseId id, const ConstRef& point) {
  check_point(point, "CaseMemory::move: point");
  const std::uint32_t slot = slot_or_throw(id, "move");
  if (move_in_place(slot, point.data())) return;
  unlink(slot);
  place(slot, id, point.data());
  ++changes_since_rebuild_;
  after_change();
}

// The split bounds above a leaf enclose its points: a new position that satisfies every one of
// them can replace the old in its entry, with no bound widened and no count changed. Such a move
// does not count towards a full rebuild either: it loosens no bound.
template <int Dim>
bool CaseMemory<Dim>::move_in_place(std::uint32_t slot, const double* point) {
  const std::size_t entry = slot_entry_[slot];
  std::uint32_t child = block_leaf_[entry / block_capacity()];
  for (std::uint32_t parent = nodes_[child].parent; parent != kNone; child = parent, parent = nodes_[parent].parent) {
    const Node& up = nodes_[parent];
    const double x = point[up.dim];
    if (up.left == child ? !(x <= up.low_max) : !(x >= up.high_min)) return false;
  }
  const auto d = static_cast<std::size_t>(dim_);
  std::copy(point, point + d, coords_.data() + entry * d);
  return true;
}

template <int Dim>
void CaseMemory<Dim>::clear() {
  slot_of_.clear();
  slot_entry_.clear();
  free_slots_.clear();
  changes_since_rebuild_ = 0;
  size_at_rebuild_ = 0;
  reset_tree();
}

template <int Dim>
void CaseMemory<Dim>::after_change() {
  const double limit = params_.rebuild_fraction * static_cast<double>(std::max(size(), block_capacity()));
  if (static_cast<double>(changes_since_rebuild_) > limit) rebuild();
}

// Descends to the leaf on the point's side of every split (the side a query would search
// first), widening the bound of that side when the point lies beyond it, so that bounds always
// enclose their subtree. The highest node that the insertion leaves out of balance is rebuilt.
template <int Dim>
void CaseMemory<Dim>::place(std::uint32_t slot, CaseId id, const double* point) {
  const double balance = params_.balance;
  const std::size_t min_rebuild = 2 * block_capacity();
  std::uint32_t index = 0;
  std::uint32_t scapegoat = kNone;
  while (nodes_[index].dim >= 0) {
    Node& node = nodes_[index];
    Counts& counts = counts_[index];
    const double v = point[node.dim];
    std::uint32_t next;
    if ((v - node.low_max) + (v - node.high_min) < 0) {
      if (v > node.low_max) node.low_max = v;
      ++counts.low;
      next = node.left;
    } else {
      if (v < node.high_min) node.high_min = v;
      ++counts.high;
      next = node.right;
    }
    if (counts.changes != ~std::uint32_t{0}) ++counts.changes;
    if (scapegoat == kNone) {
      const std::size_t total = std::size_t{counts.low} + counts.high;
      if (total >= min_rebuild && 4 * std::size_t{counts.changes} >= total &&
          std::max(counts.low, counts.high) > balance * static_cast<double>(total)) {
        scapegoat = index;
      }
    }
    index = next;
  }
  Node& leaf = nodes_[index];
  if (leaf.right < block_capacity()) {
    write_entry(leaf.left * block_capacity() + leaf.right, slot, id, point);
    ++leaf.right;
  } else {
    split_leaf(index, slot, id, point);
  }
  if (scapegoat != kNone) rebuild_subtree(scapegoat);
}

// Removes the slot's entry from its leaf (the leaf's last entry fills the hole) and updates the
// counts on the path to the root. The slot itself stays allocated.
template <int Dim>
void CaseMemory<Dim>::unlink(std::uint32_t slot) {
  const std::size_t cap = block_capacity();
  const auto d = static_cast<std::size_t>(dim_);
  const std::size_t entry = slot_entry_[slot];
  const std::uint32_t leaf = block_leaf_[entry / cap];
  Node& node = nodes_[leaf];
  LARA_ASSERT(node.dim < 0 && node.right > 0);
  const std::size_t last = (entry / cap) * cap + node.right - 1;
  if (entry != last) {
    std::copy(coords_.data() + last * d, coords_.data() + (last + 1) * d, coords_.data() + entry * d);
    entry_ids_[entry] = entry_ids_[last];
    entry_slots_[entry] = entry_slots_[last];
    slot_entry_[entry_slots_[entry]] = entry;
  }
  --node.right;
  slot_entry_[slot] = kNoEntry;
  std::uint32_t child = leaf;
  std::uint32_t parent = node.parent;
  while (parent != kNone) {
    const Node& up = nodes_[parent];
    Counts& counts = counts_[parent];
    if (up.left == child) {
      --counts.low;
    } else {
      --counts.high;
    }
    if (counts.changes != ~std::uint32_t{0}) ++counts.changes;
    child = parent;
    parent = up.parent;
  }
}

// A full leaf receiving one more point becomes an inner node over two leaves, split at the
// median of the widest coordinate of its points.
template <int Dim>
void CaseMemory<Dim>::split_leaf(std::uint32_t leaf, std::uint32_t slot, CaseId id, const double* point) {
  const std::size_t cap = block_capacity();
  const auto d = static_cast<std::size_t>(dim_);
  const std::uint32_t block = nodes_[leaf].left;
  const std::size_t n = cap + 1;
  scratch_coords_.assign(coords_.data() + block * cap * d, coords_.data() + (block + 1) * cap * d);
  scratch_coords_.insert(scratch_coords_.end(), point, point + d);
  scratch_ids_.assign(entry_ids_.begin() + static_cast<std::ptrdiff_t>(block * cap),
                      entry_ids_.begin() + static_cast<std::ptrdiff_t>((block + 1) * cap));
  scratch_ids_.push_back(id);
  scratch_slots_.assign(entry_slots_.begin() + static_cast<std::ptrdiff_t>(block * cap),
                        entry_slots_.begin() + static_cast<std::ptrdiff_t>((block + 1) * cap));
  scratch_slots_.push_back(slot);

  std::size_t axis = 0;
  double widest = -1.0;
  for (std::size_t j = 0; j < d; ++j) {
    double lo = scratch_coords_[j], hi = scratch_coords_[j];
    for (std::size_t i = 1; i < n; ++i) {
      lo = std::min(lo, scratch_coords_[i * d + j]);
      hi = std::max(hi, scratch_coords_[i * d + j]);
    }
    if (hi - lo > widest) {
      widest = hi - lo;
      axis = j;
    }
  }
  scratch_order_.resize(n);
  std::iota(scratch_order_.begin(), scratch_order_.end(), 0u);
  const double* c = scratch_coords_.data();
  std::sort(scratch_order_.begin(), scratch_order_.end(), [c, d, axis](std::uint32_t a, std::uint32_t b) {
    return c[a * d + axis] < c[b * d + axis] || (c[a * d + axis] == c[b * d + axis] && a < b);
  });
  const std::size_t m = n / 2;

  const std::uint32_t low = new_node();
  const std::uint32_t high = new_node();
  const std::uint32_t high_block = new_block(high);
  block_leaf_[block] = low;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t src = scratch_order_[i];
    const std::size_t entry = i < m ? block * cap + i : high_block * cap + (i - m);
    write_entry(entry, scratch_slots_[src], scratch_ids_[src], c + src * d);
  }
  Node& a = nodes_[low];
  a.left = block;
  a.right = static_cast<std::uint32_t>(m);
  a.parent = leaf;
  Node& b = nodes_[high];
  b.left = high_block;
  b.right = static_cast<std::uint32_t>(n - m);
  b.parent = leaf;
  Node& node = nodes_[leaf];
  node.dim = static_cast<std::int32_t>(axis);
  node.low_max = c[scratch_order_[m - 1] * d + axis];
  node.high_min = c[scratch_order_[m] * d + axis];
  node.left = low;
  node.right = high;
  counts_[leaf] = Counts{a.right, b.right};
  ++counters_.leaf_splits;
}

// Appends the points of the subtree under `node` to the scratch arrays and frees its blocks and
// every node below it (not `node` itself).
template <int Dim>
void CaseMemory<Dim>::collect(std::uint32_t node) {
  const Node n = nodes_[node];
  if (n.dim < 0) {
    const std::size_t cap = block_capacity();
    const auto d = static_cast<std::size_t>(dim_);
    const std::size_t begin = n.left * cap;
    scratch_coords_.insert(scratch_coords_.end(), coords_.data() + begin * d,
                           coords_.data() + (begin + n.right) * d);
    scratch_ids_.insert(scratch_ids_.end(), entry_ids_.begin() + static_cast<std::ptrdiff_t>(begin),
                        entry_ids_.begin() + static_cast<std::ptrdiff_t>(begin + n.right));
    scratch_slots_.insert(scratch_slots_.end(), entry_slots_.begin() + static_cast<std::ptrdiff_t>(begin),
                          entry_slots_.begin() + static_cast<std::ptrdiff_t>(begin + n.right));
    block_leaf_[n.left] = kNone;
    free_blocks_.push_back(n.left);
    return;
  }
  collect(n.left);
  collect(n.right);
  free_nodes_.push_back(n.left);
  free_nodes_.push_back(n.right);
}

template <int Dim>
void CaseMemory<Dim>::rebuild_subtree(std::uint32_t root) {
  if (root == 0) {
    rebuild();
    --counters_.full_rebuilds;
    ++counters_.partial_rebuilds;
    return;
  }
  scratch_coords_.clear();
  scratch_ids_.clear();
  scratch_slots_.clear();
  collect(root);
  build_scratch(root, nodes_[root].parent);
  ++counters_.partial_rebuilds;
}

template <int Dim>
void CaseMemory<Dim>::rebuild() {
  scratch_coords_.clear();
  scratch_ids_.clear();
  scratch_slots_.clear();
  collect(0);
  reset_tree();
  // reset_tree gave the root a block; the build below allocates its own.
  block_leaf_[nodes_[0].left] = kNone;
  free_blocks_.push_back(nodes_[0].left);
  build_scratch(0, kNone);
  release_scratch();
  changes_since_rebuild_ = 0;
  size_at_rebuild_ = size();
  ++counters_.full_rebuilds;
}

// After a full build the scratch arrays hold a copy of every point; give the memory back.
template <int Dim>
void CaseMemory<Dim>::release_scratch() {
  std::vector<double>().swap(scratch_coords_);
  std::vector<CaseId>().swap(scratch_ids_);
  std::vector<std::uint32_t>().swap(scratch_slots_);
  std::vector<detail::KdBuildNode>().swap(build_nodes_);
  std::vector<std::uint32_t>().swap(build_order_);
}

// Builds the scratch points with nanoflann into the node `root` (keeping its parent link).
template <int Dim>
void CaseMemory<Dim>::build_scratch(std::uint32_t root, std::uint32_t parent) {
  const auto d = static_cast<std::size_t>(dim_);
  const std::size_t build_leaf = std::max<std::size_t>(1, 3 * params_.leaf_size / 4);
  detail::build_kd_tree(scratch_coords_.data(), scratch_ids_.size(), d, build_leaf, build_nodes_, build_order_);
  adopt(0, root, parent);
}

// Copies built node `built` (and its subtree) into node `target`; returns its point count.
template <int Dim>
std::uint32_t CaseMemory<Dim>::adopt(std::uint32_t built, std::uint32_t target, std::uint32_t parent) {
  const detail::KdBuildNode b = build_nodes_[built];
  if (b.dim < 0) {
    const std::size_t cap = block_capacity();
    const auto d = static_cast<std::size_t>(dim_);
    const std::uint32_t block = new_block(target);
    for (std::uint32_t i = b.left; i < b.right; ++i) {
      const std::uint32_t src = build_order_[i];
      write_entry(block * cap + (i - b.left), scratch_slots_[src], scratch_ids_[src],
                  scratch_coords_.data() + static_cast<std::size_t>(src) * d);
    }
    Node& leaf = nodes_[target];
    leaf = Node{};
    leaf.left = block;
    leaf.right = b.right - b.left;
    leaf.parent = parent;
    return leaf.right;
  }
  const std::uint32_t low = new_node();
  const std::uint32_t high = new_node();
  const std::uint32_t low_count = adopt(b.left, low, target);
  const std::uint32_t high_count = adopt(b.right, high, target);
  Node& node = nodes_[target];
  node.dim = b.dim;
  node.low_max = b.low_max;
  node.high_min = b.high_min;
  node.left = low;
  node.right = high;
  node.parent = parent;
  counts_[target] = Counts{low_count, high_count};
  return low_count + high_count;
}

// --- queries ----------------------------------------------------------------------------------

template <int Dim>
typename CaseMemory<Dim>::Point CaseMemory<Dim>::point(CaseId id) const {
  const std::size_t entry = slot_entry_[slot_or_throw(id, "point")];
  return PointView(coords_.data() + entry * static_cast<std::size_t>(dim_), dim_);
}

template <int Dim>
std::vector<CaseId> CaseMemory<Dim>::ids() const {
  std::vector<CaseId> out;
  out.reserve(size());
  for (const auto& item : slot_of_) out.push_back(item.first);
  std::sort(out.begin(), out.end());
  return out;
}

// Branch and bound over the split bounds. gap2[i] is the squared distance from the query to the
// slab that the ancestors' splits along axis i leave for the points below `node`, and
// lower_bound = sum_i gap2[i], updated incrementally as nanoflann does. A subtree is skipped only
// when its lower bound exceeds the collector's bound by the relative margin kPruneSlack: the
// rounding of the incremental sum (a few ulps per level) and of the distances themselves is far
// below it, so no result and no tie with the k-th result is ever pruned.
template <int Dim>
template <class Collector>
void CaseMemory<Dim>::search(std::uint32_t index, const double* query, double* gap2, double lower_bound,
                             Collector& collector) const {
  constexpr double kPruneSlack = 1.0 + 1e-9;
  const Node& node = nodes_[index];
  if (node.dim < 0) {
    const Eigen::Index d = Dim > 0 ? Dim : dim_;
    const std::size_t begin = node.left * block_capacity();
    const double* p = coords_.data() + begin * static_cast<std::size_t>(d);
    const CaseId* ids = entry_ids_.data() + begin;
    for (std::uint32_t e = 0; e < node.right; ++e, p += d) {
      const double dist = detail::squared_distance<Dim>(query, p, d);
      if (dist <= collector.bound()) collector.offer(dist, ids[e]);
    }
    return;
  }
  const int axis = node.dim;
  const double to_low = query[axis] - node.low_max;    // > 0: the query lies above the low side
  const double to_high = query[axis] - node.high_min;  // < 0: the query lies below the high side
  const bool low_first = to_low + to_high < 0;
  const double saved = gap2[axis];
  for (int pass = 0; pass < 2; ++pass) {
    const bool low = (pass == 0) == low_first;
    const double g = low ? (to_low > 0 ? to_low : 0.0) : (to_high < 0 ? -to_high : 0.0);
    const double g2 = g * g;
    double bound = lower_bound;
    if (g2 > saved) {
      bound = lower_bound - saved + g2;
      gap2[axis] = g2;
    }
    if (bound <= collector.bound() * kPruneSlack) {
      search(low ? node.left : node.right, query, gap2, bound, collector);
    }
    gap2[axis] = saved;
  }
}

template <int Dim>
void CaseMemory<Dim>::k_nearest(const ConstRef& query, std::size_t k, std::vector<Neighbor>& out) const {
  check_point(query, "CaseMemory::k_nearest: query");
  out.clear();
  if (k == 0 || empty()) return;
  const double* q = query.data();
  if (k >= size()) {
    out.reserve(size());
    for_each([&](CaseId id, const PointView& p) {
      out.push_back({id, detail::squared_distance<Dim>(q, p.data(), dim_)});
    });
    std::sort(out.begin(), out.end(), detail::neighbor_less);
    return;
  }
  Point gap = Point::Zero(dim_);
  if (k <= 32) {
    detail::KnnCollector collector(out, k);
    search(0, q, gap.data(), 0.0, collector);
  } else {
    detail::KnnHeapCollector collector(out, k);
    search(0, q, gap.data(), 0.0, collector);
    collector.finish();
  }
}

template <int Dim>
std::vector<Neighbor> CaseMemory<Dim>::k_nearest(const ConstRef& query, std::size_t k) const {
  std::vector<Neighbor> out;
  k_nearest(query, k, out);
  return out;
}

template <int Dim>
void CaseMemory<Dim>::radius_search(const ConstRef& query, double radius, std::vector<Neighbor>& out) const {
  check_point(query, "CaseMemory::radius_search: query");
  LARA_CHECK(std::isfinite(radius) && radius >= 0.0,
             "CaseMemory::radius_search: radius must be finite and >= 0, got ", radius);
  Point gap = Point::Zero(dim_);
  detail::RadiusCollector collector(out, radius * radius);
  if (!empty()) search(0, query.data(), gap.data(), 0.0, collector);
  collector.finish();
}

template <int Dim>
std::vector<Neighbor> CaseMemory<Dim>::radius_search(const ConstRef& query, double radius) const {
  std::vector<Neighbor> out;
  radius_search(query, radius, out);
  return out;
}

// --- introspection ----------------------------------------------------------------------------

template <int Dim>
CaseMemoryStats CaseMemory<Dim>::stats() const {
  CaseMemoryStats s = counters_;
  s.size = size();
  s.leaves = 0;
  s.depth = 0;
  std::vector<std::pair<std::uint32_t, std::size_t>> stack{{0u, 1u}};
  while (!stack.empty()) {
    const auto [index, depth] = stack.back();
    stack.pop_back();
    const Node& node = nodes_[index];
    s.depth = std::max(s.depth, depth);
    if (node.dim < 0) {
      ++s.leaves;
    } else {
      stack.emplace_back(node.left, depth + 1);
      stack.emplace_back(node.right, depth + 1);
    }
  }
  return s;
}

template <int Dim>
void CaseMemory<Dim>::verify_structure() const {
  const auto fail = [](const std::string& what) { throw std::logic_error("CaseMemory: " + what); };
  const std::size_t cap = block_capacity();
  const auto d = static_cast<std::size_t>(dim_);
  struct Item {
    std::uint32_t node;
    std::uint32_t parent;
    std::vector<double> lo, hi;  // bounds inherited from the ancestors' splits
  };
  std::vector<Item> stack;
  stack.push_back({0u, kNone, std::vector<double>(d, -std::numeric_limits<double>::infinity()),
                   std::vector<double>(d, std::numeric_limits<double>::infinity())});
  std::size_t points = 0, blocks_in_use = 0;
  std::vector<std::uint32_t> counts(nodes_.size(), 0);
  std::vector<std::uint32_t> order;  // post-order for the counts
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    const Node& node = nodes_[item.node];
    if (node.parent != item.parent) fail(detail::concat("node ", item.node, " has a wrong parent link"));
    order.push_back(item.node);
    if (node.dim < 0) {
      ++blocks_in_use;
      if (node.left >= block_leaf_.size() || block_leaf_[node.left] != item.node) {
        fail(detail::concat("leaf ", item.node, " and its block disagree"));
      }
      if (node.right > cap) fail(detail::concat("leaf ", item.node, " holds ", node.right, " > ", cap, " points"));
      for (std::uint32_t e = 0; e < node.right; ++e) {
        const std::size_t entry = node.left * cap + e;
        const std::uint32_t slot = entry_slots_[entry];
        if (slot >= slot_entry_.size() || slot_entry_[slot] != entry) fail(detail::concat("entry ", entry, " has a stale slot"));
        const auto it = slot_of_.find(entry_ids_[entry]);
        if (it == slot_of_.end() || it->second != slot) fail(detail::concat("id ", entry_ids_[entry], " is not indexed"));
        for (std::size_t j = 0; j < d; ++j) {
          const double x = coords_[entry * d + j];
          if (!(x >= item.lo[j] && x <= item.hi[j])) {
            fail(detail::concat("id ", entry_ids_[entry], " lies outside the split bounds along ", j));
          }
        }
      }
      counts[item.node] = node.right;
      points += node.right;
      continue;
    }
    if (node.dim >= dim_) fail(detail::concat("node ", item.node, " splits dimension ", node.dim));
    Item low{node.left, item.node, item.lo, item.hi};
    low.hi[static_cast<std::size_t>(node.dim)] = std::min(low.hi[static_cast<std::size_t>(node.dim)], node.low_max);
    Item high{node.right, item.node, item.lo, item.hi};
    high.lo[static_cast<std::size_t>(node.dim)] = std::max(high.lo[static_cast<std::size_t>(node.dim)], node.high_min);
    stack.push_back(std::move(low));
    stack.push_back(std::move(high));
  }
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const Node& node = nodes_[*it];
    if (node.dim < 0) continue;
    if (counts[node.left] != counts_[*it].low || counts[node.right] != counts_[*it].high) {
      fail(detail::concat("node ", *it, " has wrong subtree counts"));
    }
    counts[*it] = counts_[*it].low + counts_[*it].high;
  }
  if (points != size()) fail(detail::concat("the tree holds ", points, " points, the index ", size()));
  const auto used = static_cast<std::size_t>(std::count_if(block_leaf_.begin(), block_leaf_.end(),
                                                           [](std::uint32_t leaf) { return leaf != kNone; }));
  if (used != blocks_in_use) fail(detail::concat(used, " blocks are marked used, ", blocks_in_use, " leaves exist"));
  if (free_slots_.size() + size() != slot_entry_.size()) fail("free slots and stored points do not add up");
}

// --- persistence ------------------------------------------------------------------------------

template <int Dim>
void CaseMemory<Dim>::write_payload(BinaryWriter& out) const {
  out.u64(static_cast<std::uint64_t>(dim_));
  out.u64(params_.leaf_size);
  out.f64(params_.balance);
  out.f64(params_.rebuild_fraction);
  const std::vector<CaseId> sorted = ids();
  out.u64(sorted.size());
  const auto d = static_cast<std::size_t>(dim_);
  for (const CaseId id : sorted) {
    out.u64(id);
    const double* p = coords_.data() + slot_entry_[slot_of_.at(id)] * d;
    for (std::size_t j = 0; j < d; ++j) out.f64(p[j]);
  }
}

template <int Dim>
CaseMemory<Dim> CaseMemory<Dim>::parse(BinaryReader& in, Eigen::Index expected_dim) {
  const std::uint64_t dim = in.u64("dimension");
  if (dim < 1 || dim > (std::uint64_t{1} << 20)) in.fail(detail::concat("corrupt: dimension ", dim));
  if (expected_dim > 0) in.expect_equal("dimension", dim, static_cast<std::uint64_t>(expected_dim), "case memory");
  CaseMemoryParams params;
  params.leaf_size = static_cast<std::size_t>(in.u64("leaf_size"));
  params.balance = in.f64("balance");
  params.rebuild_fraction = in.f64("rebuild_fraction");
  const std::string problem = detail::case_memory_params_problem(params);
  if (!problem.empty()) in.fail("corrupt: " + problem);
  const std::uint64_t count = in.u64("point count");
  if (count > kMaxSize) in.fail(detail::concat("corrupt: ", count, " points exceed the limit of ", kMaxSize));
  const std::uint64_t record = 8 * (dim + 1);
  if (count > in.remaining() / record || count * record != in.remaining()) {
    in.fail(detail::concat("truncated or corrupt: ", count, " points need ", count, " x ", record, " bytes, ",
                   in.remaining(), " left"));
  }
  CaseMemory memory(static_cast<Eigen::Index>(dim), params);
  const auto n = static_cast<std::size_t>(count);
  const auto d = static_cast<std::size_t>(dim);
  memory.scratch_ids_.resize(n);
  memory.scratch_coords_.resize(n * d);
  memory.scratch_slots_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const CaseId id = in.u64("id");
    if (i > 0 && id <= memory.scratch_ids_[i - 1]) {
      in.fail(detail::concat("corrupt: ids are not strictly increasing at point ", i, " (id ", id, ")"));
    }
    memory.scratch_ids_[i] = id;
    for (std::size_t j = 0; j < d; ++j) {
      const double x = in.f64("coordinate");
      if (!std::isfinite(x)) in.fail(detail::concat("corrupt: point ", i, " (id ", id, ") has coordinate ", x));
      memory.scratch_coords_[i * d + j] = x;
    }
  }
  in.expect_end();
  memory.slot_entry_.assign(n, kNoEntry);
  memory.slot_of_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    memory.scratch_slots_[i] = static_cast<std::uint32_t>(i);
    memory.slot_of_.emplace(memory.scratch_ids_[i], static_cast<std::uint32_t>(i));
  }
  memory.reset_tree();
  memory.block_leaf_[memory.nodes_[0].left] = kNone;
  memory.free_blocks_.push_back(memory.nodes_[0].left);
  memory.build_scratch(0, kNone);
  memory.release_scratch();
  memory.size_at_rebuild_ = n;
  ++memory.counters_.full_rebuilds;
  return memory;
}

template <int Dim>
void CaseMemory<Dim>::save(const std::string& path) const {
  BinaryWriter out;
  write_payload(out);
  save_binary(path, kKind, kFormatVersion, out);
}

template <int Dim>
std::string CaseMemory<Dim>::to_bytes() const {
  BinaryWriter out;
  write_payload(out);
  return pack_binary(kKind, kFormatVersion, out);
}

template <int Dim>
void CaseMemory<Dim>::load(const std::string& path) {
  BinaryReader in = load_binary(path, kKind, kFormatVersion);
  CaseMemory loaded = parse(in, dim_);
  *this = std::move(loaded);
}

template <int Dim>
CaseMemory<Dim> CaseMemory<Dim>::from_bytes(const std::string& bytes) {
  BinaryReader in = unpack_binary(bytes, kKind, kFormatVersion);
  return parse(in, Dim > 0 ? Eigen::Index{Dim} : Eigen::Index{-1});
}

}  // namespace lara
