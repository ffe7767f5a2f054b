// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// A process-wide cache of immutable solutions (dynamic programs, value iterations) by key, so
/// that agents of one configuration share one solve.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace lara {

/// Solutions of type T by key. One solve at a time: a caller whose key is missing builds it
/// under the lock, so concurrent callers of the same key wait for it instead of repeating it.
/// Entries live until the process ends.
template <class T>
class SolutionCache {
 public:
  /// The solution of `key`, built by `build()` (returning std::shared_ptr<const T>) if missing.
  /// An exception from `build` leaves the cache as it was.
  template <class Build>
  std::shared_ptr<const T> get(const std::string& key, Build&& build) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    std::shared_ptr<const T> solution = build();
    cache_.emplace(key, solution);
    return solution;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const T>> cache_;
};

}  // namespace lara
