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
  index_.reserve(std::min<std::size_t>(parameter_count, 1 << 16));
  trace_.reserve(index_.capacity());
}

void EligibilityTraces::mark(const ActiveSet& active, TraceKind kind) {
  // Pass 1: give every index of the set a slot; replacing traces restart from 0.
  for (std::uint32_t i : active.index) {
    if (i >= slot_.size()) slot_.resize(static_cast<std::size_t>(i) + 1 + slot_.size() / 2, -1);
    if (slot_[i] < 0) {
      slot_[i] = static_cast<std::int32_t>(index_.size());
      index_.push_back(i);
      trace_.push_back(0.0);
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

void EligibilityTraces::mark_ones(const std::uint32_t* index, std::size_t n, TraceKind kind) {
  // mark()'s two passes in one: with distinct indices and weights of 1, a replacing trace
  // becomes max(0, 1) = 1 and an accumulating one e + 1 (0 + 1 when new).
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = index[k];
    if (i >= slot_.size()) slot_.resize(static_cast<std::size_t>(i) + 1 + slot_.size() / 2, -1);
    if (slot_[i] < 0) {
      slot_[i] = static_cast<std::int32_t>(index_.size());
      index_.push_back(i);
      trace_.push_back(1.0);
    } else {
      double& e = trace_[static_cast<std::size_t>(slot_[i])];
      e = kind == TraceKind::Replacing ? 1.0 : e + 1.0;
    }
  }
}

void EligibilityTraces::decay(double factor, double cutoff) {
  Eigen::Map<Eigen::ArrayXd>(trace_.data(), static_cast<Eigen::Index>(trace_.size())) *= factor;
  drop_below(cutoff);
}

void EligibilityTraces::drop_below(double cutoff) {
  // A vectorised look for the smallest trace first; the scan only when it is below the cutoff.
  // A dropped trace is replaced by the last one (examined next), so live traces never shift and
  // only a moved trace's slot is rewritten. The order of the traces is not observable in the
  // update: indices are distinct, so each parameter receives one independent addition.
  std::size_t n = index_.size();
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
  index_.resize(n);
  trace_.resize(n);
}

void EligibilityTraces::apply_and_decay(double* theta, double alpha_delta, double factor, double cutoff) noexcept {
  // As update, decay and drop_below in turn, in one pass: a dropped trace's place is taken by
  // the last one, which is then applied and decayed at that place (each exactly once).
  // Raw pointers and a trace read before the store to theta: theta may alias the traces as far
  // as the compiler knows, so reading after the store would reload.
  std::uint32_t* index = index_.data();
  double* trace = trace_.data();
  std::int32_t* slot = slot_.data();
  std::size_t n = index_.size(), k = 0;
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
  index_.resize(n);
  trace_.resize(n);
}

void EligibilityTraces::clear() noexcept {
  for (std::uint32_t i : index_) slot_[i] = -1;
  index_.clear();
  trace_.clear();
}

double EligibilityTraces::trace(std::uint32_t i) const noexcept {
  if (i >= slot_.size() || slot_[i] < 0) return 0.0;
  return trace_[static_cast<std::size_t>(slot_[i])];
}

}  // namespace lara
