// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Access to a shared lara object for the length of one binding call (docs/concurrency.md):
// queries share the object's AccessLock, modifications hold it alone, and a call that finds it
// taken waits for it with the GIL released.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include <pybind11/pybind11.h>

#include "lara/core/access_lock.hpp"

namespace lara::python {

namespace py = pybind11;

/// Whether a call only queries the object or modifies it.
enum class AccessMode { read, write };

/// Holds `lock` (shared for AccessMode::read, exclusive for write) from construction to
/// destruction. Constructed with the GIL held. When the lock is taken by another thread it
/// waits with the GIL released and takes the GIL back before returning: no thread ever blocks
/// on an object's lock while holding the GIL, so a call that holds the lock and needs the GIL
/// (a Python callback inside run_episode) cannot deadlock with one that waits. A thread that
/// already holds the lock — a Python callback running inside a call on the same object, e.g.
/// a Python task's reward that queries the agent running it — gets RuntimeError instead of
/// waiting for itself forever. Accesses are scoped, so each thread's are nested.
class Access {
 public:
  Access(AccessLock& lock, AccessMode mode, const char* what) : lock_(&lock), mode_(mode) {
    Held& held = held_by_this_thread();
    if (held.count == Held::kDepth) {
      throw std::runtime_error(std::string(what) + ": more than " + std::to_string(Held::kDepth) +
                               " calls on lara objects nested in callbacks on one thread");
    }
    if (!(mode_ == AccessMode::read ? lock_->try_lock_shared() : lock_->try_lock())) {
      // Only a lock that cannot be had at once may be this thread's own (a query inside a query
      // shares it), so the check costs nothing on the common path.
      for (std::size_t i = 0; i < held.count; ++i) {
        if (held.locks[i] == lock_) {
          throw std::runtime_error(std::string(what) +
                                   " is in use by a call on this thread (a callback cannot use the object whose "
                                   "call is running it)");
        }
      }
      py::gil_scoped_release release;
      if (mode_ == AccessMode::read) {
        lock_->lock_shared();
      } else {
        lock_->lock();
      }
    }
    held.locks[held.count++] = lock_;
  }
  ~Access() {
    --held_by_this_thread().count;  // nested: this access is the innermost
    if (mode_ == AccessMode::read) {
      lock_->unlock_shared();
    } else {
      lock_->unlock();
    }
  }
  Access(const Access&) = delete;
  Access& operator=(const Access&) = delete;

 private:
  // The locks this thread holds, innermost last. Plain data (no constructor or destructor),
  // so a thread_local of it costs a plain TLS access: a std::vector here cost ~70 ns per call.
  struct Held {
    static constexpr std::size_t kDepth = 16;
    const AccessLock* locks[kDepth];
    std::size_t count;
  };
  static Held& held_by_this_thread() {
    static thread_local Held held;
    return held;
  }

  AccessLock* lock_;
  AccessMode mode_;
};

/// Shared access for a query.
struct ReadAccess : Access {
  ReadAccess(AccessLock& lock, const char* what) : Access(lock, AccessMode::read, what) {}
};
/// Exclusive access for a modification.
struct WriteAccess : Access {
  WriteAccess(AccessLock& lock, const char* what) : Access(lock, AccessMode::write, what) {}
};

}  // namespace lara::python
