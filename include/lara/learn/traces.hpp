// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Eligibility traces over approximator parameters (SPEC section 5; thesis ch. 4.1): a sparse
/// set of (parameter index, trace) pairs with O(1) lookup, so that decaying and applying the
/// traces costs time proportional to the number of live traces, not to the parameter count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lara/approx/approximator.hpp"

#include "lara/core/params.hpp"

namespace lara {

/// Replacing traces set e_i = w_i for the active parameters; accumulating traces add w_i.
enum class TraceKind { Replacing, Accumulating };
template <>
struct EnumNames<TraceKind> {
  static constexpr std::array<std::pair<TraceKind, const char*>, 2> values{
      {{TraceKind::Replacing, "replacing"}, {TraceKind::Accumulating, "accumulating"}}};
};
const char* to_string(TraceKind kind) noexcept;
TraceKind parse_trace_kind(const std::string& name, const char* field = "sarsa.traces");

/// The live traces. Steady-state operations do not allocate once `reserve` has sized the
/// storage for the approximator's parameter count.
class EligibilityTraces {
 public:
  /// Sizes the index map for parameters [0, parameter_count) (grows later if needed).
  void reserve(std::size_t parameter_count);
  /// Marks the parameters of an active set: replacing sets e_i to the largest weight of i in
  /// the set (a set may repeat an index), accumulating adds every weight of i to e_i.
  void mark(const ActiveSet& active, TraceKind kind);
  /// mark() of the set of `n` distinct indices, each with weight 1 (a dense CMAC's tiles, one
  /// per tiling): the same traces, without the set's weight array.
  void mark_ones(const std::uint32_t* index, std::size_t n, TraceKind kind) { mark_ones_n<0>(index, n, kind); }
  /// mark_ones() with the count fixed at compile time (N > 0; N = 0 reads n), so that the loop
  /// unrolls: a dense CMAC's T tiles for the common T.
  template <std::size_t N>
  void mark_ones_n(const std::uint32_t* index, std::size_t n, TraceKind kind);
  /// e_i *= factor for every trace, and drops the traces that fall below `cutoff`.
  void decay(double factor, double cutoff);
  /// Drops the traces whose magnitude is below `cutoff` (decay() without the scaling).
  void drop_below(double cutoff);
  /// In one pass: theta[i] += alpha_delta * e_i for every trace, then decay(factor, cutoff) —
  /// for an approximator's linear_parameters(). Every index must be below the array's size.
  void apply_and_decay(double* theta, double alpha_delta, double factor, double cutoff) noexcept;
  void clear() noexcept;
  std::size_t size() const noexcept { return size_; }
  const std::uint32_t* indices() const noexcept { return index_.data(); }
  const double* values() const noexcept { return trace_.data(); }
  /// The trace of parameter i (0 when not live).
  double trace(std::uint32_t i) const noexcept;

 private:
  // Room for `more` traces beyond size_ (grows the arrays geometrically when needed).
  void make_room(std::size_t more) {
    if (size_ + more > index_.size()) grow(more);
  }
  void grow(std::size_t more);
  // The live traces are the first size_ entries of index_ and trace_: the arrays are sized
  // ahead, so marking writes into them without a capacity check per entry.
  std::vector<std::uint32_t> index_;
  std::vector<double> trace_;
  std::size_t size_ = 0;
  std::vector<std::int32_t> slot_;  // slot_[parameter] = position in index_/trace_, or -1
};

template <std::size_t N>
inline void EligibilityTraces::mark_ones_n(const std::uint32_t* index, std::size_t n, TraceKind kind) {
  // mark()'s two passes in one: with distinct indices and weights of 1, a replacing trace
  // becomes max(0, 1) = 1 and an accumulating one e + 1 (0 + 1 when new).
  const std::size_t count = N > 0 ? N : n;
  make_room(count);
  std::uint32_t* live_index = index_.data();
  double* live_trace = trace_.data();
  const bool replacing = kind == TraceKind::Replacing;
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = index[k];
    if (i >= slot_.size()) slot_.resize(static_cast<std::size_t>(i) + 1 + slot_.size() / 2, -1);
    std::int32_t& slot = slot_[i];
    if (slot < 0) {
      slot = static_cast<std::int32_t>(size_);
      live_index[size_] = i;
      live_trace[size_] = 1.0;
      ++size_;
    } else {
      double& e = live_trace[static_cast<std::size_t>(slot)];
      e = replacing ? 1.0 : e + 1.0;
    }
  }
}

}  // namespace lara
