// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/traces.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "lara/core/check.hpp"

namespace lara {

const char* to_string(TraceKind kind) noexcept { return enum_name(kind); }

TraceKind parse_trace_kind(const std::string& name, const char* field) { return parse_enum<TraceKind>(name, field); }

void EligibilityTraces::reserve(std::size_t parameter_count) {
  if (slot_.size() < parameter_count) slot_.resize(parameter_count, -1);
  // Live traces have distinct indices, so there are never more than parameter_count of them.
  const std::size_t room = std::min<std::size_t>(parameter_count, 1 << 16);
  if (index_.size() < room) {
    index_.resize(room);
    trace_.resize(room);
  }
}

void EligibilityTraces::grow(std::size_t more) {
  const std::size_t n = std::max(size_ + more, 2 * index_.size());
  index_.resize(n);
  trace_.resize(n);
}

void EligibilityTraces::mark(const ActiveSet& active, TraceKind kind) {
  make_room(active.size());
  // Pass 1: give every index of the set a slot; replacing traces restart from 0.
  for (std::uint32_t i : active.index) {
    if (i >= slot_.size()) slot_.resize(static_cast<std::size_t>(i) + 1 + slot_.size() / 2, -1);
    if (slot_[i] < 0) {
      slot_[i] = static_cast<std::int32_t>(size_);
      index_[size_] = i;
      trace_[size_] = 0.0;
      ++size_;
    } else if (kind == TraceKind::Replacing) {
      trace_[static_cast<std::size_t>(slot_[i])] = 0.0;
    }
  }
  // Pass 2: replacing keeps the largest weight of an index in the set, accumulating adds.
  for (std::size_t k = 0; k < active.size(); ++k) {
    double& e = trace_[static_cast<std::size_t>(slot_[active.index[k]])];
    e = kind == TraceKind::Replacing ? std::max(e, active.weight[k]) : e + active.weight[k];
  }
}

void EligibilityTraces::decay(double factor, double cutoff) {
  Eigen::Map<Eigen::ArrayXd>(trace_.data(), static_cast<Eigen::Index>(size_)) *= factor;
  drop_below(cutoff);
}

void EligibilityTraces::drop_below(double cutoff) {
  // A vectorised look for the smallest trace first; the scan only when it is below the cutoff.
  // A dropped trace is replaced by the last one (examined next), so live traces never shift and
  // only a moved trace's slot is rewritten. The order of the traces is not observable in the
  // update: indices are distinct, so each parameter receives one independent addition.
  std::size_t n = size_;
  if (n == 0) return;
  double* trace = trace_.data();
  if (!(Eigen::Map<const Eigen::ArrayXd>(trace, static_cast<Eigen::Index>(n)).abs().minCoeff() < cutoff)) return;
  std::size_t k = 0;
  while (k < n) {
    if (!(std::abs(trace[k]) < cutoff)) {
      ++k;
      continue;
    }
    slot_[index_[k]] = -1;
    if (k < --n) {
      index_[k] = index_[n];
      trace[k] = trace[n];
      slot_[index_[k]] = static_cast<std::int32_t>(k);
    }
  }
  size_ = n;
}

void EligibilityTraces::apply_and_decay(double* theta, double alpha_delta, double factor, double cutoff) noexcept {
  // As update, decay and drop_below in turn, in one pass: a dropped trace's place is taken by
  // the last one, which is then applied and decayed at that place (each exactly once).
  // Raw pointers and a trace read before the store to theta: theta may alias the traces as far
  // as the compiler knows, so reading after the store would reload.
  std::uint32_t* index = index_.data();
  double* trace = trace_.data();
  std::int32_t* slot = slot_.data();
  std::size_t n = size_, k = 0;
  while (k < n) {
    const std::uint32_t i = index[k];
    const double e0 = trace[k];
    theta[i] += alpha_delta * e0;
    const double e = e0 * factor;
    if (!(std::abs(e) < cutoff)) {
      trace[k++] = e;
      continue;
    }
    slot[i] = -1;
    if (k < --n) {
      index[k] = index[n];
      trace[k] = trace[n];
      slot[index[k]] = static_cast<std::int32_t>(k);
    }
  }
  size_ = n;
}

void EligibilityTraces::clear() noexcept {
  for (std::size_t k = 0; k < size_; ++k) slot_[index_[k]] = -1;
  size_ = 0;
}

double EligibilityTraces::trace(std::uint32_t i) const noexcept {
  if (i >= slot_.size() || slot_[i] < 0) return 0.0;
  return trace_[static_cast<std::size_t>(slot_[i])];
}

}  // namespace lara
