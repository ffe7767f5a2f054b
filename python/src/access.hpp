// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Access to a shared lara object for the length of one binding call (docs/concurrency.md):
// queries share the object's AccessLock, modifications hold it alone, and a call that finds it
// taken waits for it with the GIL released.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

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
/// a Python environment's step that queries the agent running it — gets RuntimeError instead
/// of waiting for itself forever.
class Access {
 public:
  Access(AccessLock& lock, AccessMode mode, const char* what) : lock_(&lock), mode_(mode) {
    std::vector<const AccessLock*>& held = held_by_this_thread();
    if (std::find(held.begin(), held.end(), lock_) != held.end()) {
      throw std::runtime_error(std::string(what) +
                               " is in use by a call on this thread (a callback cannot use the object whose call "
                               "is running it)");
    }
    held.reserve(held.size() + 1);  // so that recording the lock below cannot fail once it is held
    if (!(mode_ == AccessMode::read ? lock_->try_lock_shared() : lock_->try_lock())) {
      py::gil_scoped_release release;
      if (mode_ == AccessMode::read) {
        lock_->lock_shared();
      } else {
        lock_->lock();
      }
    }
    held.push_back(lock_);
  }
  ~Access() {
    std::vector<const AccessLock*>& held = held_by_this_thread();
    held.erase(std::find(held.begin(), held.end(), lock_));
    if (mode_ == AccessMode::read) {
      lock_->unlock_shared();
    } else {
      lock_->unlock();
    }
  }
  Access(const Access&) = delete;
  Access& operator=(const Access&) = delete;

 private:
  static std::vector<const AccessLock*>& held_by_this_thread() {
    thread_local std::vector<const AccessLock*> held;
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
