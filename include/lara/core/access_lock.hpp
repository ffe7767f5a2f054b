// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The reader/writer lock that a shareable object carries for the callers that share it
/// among threads (docs/concurrency.md).
///
/// lara's objects follow the standard library's rule: any number of threads may call const
/// member functions of one object at the same time, and a modification needs exclusive
/// access. The library never takes a lock itself — the single-threaded learning step calls
/// the approximator several times per decision and must not pay for locking — but a
/// `CaseMemory` and an `Approximator` each carry an `AccessLock`, so that all the code sharing
/// one object agrees on which lock guards it. Take it shared around queries and exclusive
/// around modifications, once per batch rather than once per query:
///
/// ```cpp
/// { std::shared_lock read(memory.access_lock()); memory.k_nearest(q, k, out); }
/// { std::unique_lock write(memory.access_lock()); memory.insert(id, p); }
/// ```
///
/// The Python bindings take it around every call (readers share it, writers wait).
#pragma once

#include <shared_mutex>

namespace lara {

/// A `std::shared_mutex` that belongs to one object and stays with it: copying or moving the
/// object gives the copy a new, unlocked lock, and assigning to the object keeps its own lock
/// (whoever holds it keeps holding it). Meets the standard SharedMutex requirements, so
/// `std::shared_lock` and `std::unique_lock` take it. Not recursive.
class AccessLock {
 public:
  AccessLock() = default;
  /// A new, unlocked lock: a copy of an object is another object.
  AccessLock(const AccessLock&) noexcept {}
  /// Keeps this lock: the object assigned to is still the same object.
  AccessLock& operator=(const AccessLock&) noexcept { return *this; }
  ~AccessLock() = default;

  /// Exclusive access (a modification); blocks while any other access is held.
  void lock() { mutex_.lock(); }
  /// Exclusive access if no other access is held; false otherwise.
  bool try_lock() { return mutex_.try_lock(); }
  /// Ends exclusive access.
  void unlock() { mutex_.unlock(); }
  /// Shared access (queries); blocks while exclusive access is held.
  void lock_shared() { mutex_.lock_shared(); }
  /// Shared access if no exclusive access is held; false otherwise.
  bool try_lock_shared() { return mutex_.try_lock_shared(); }
  /// Ends shared access.
  void unlock_shared() { mutex_.unlock_shared(); }

 private:
  std::shared_mutex mutex_;
};

}  // namespace lara
