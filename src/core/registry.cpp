// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/registry.hpp"

#include <atomic>
#include <thread>

namespace lara::detail {

void ensure_builtins() {
  // 0: not started, 1: running (in `owner`), 2: done. A registration that reaches an accessor
  // (its own thread) returns at once; other threads wait until the registrations are done.
  static std::atomic<int> state{0};
  static std::atomic<std::thread::id> owner{};
  static std::mutex mutex;
  if (state.load(std::memory_order_acquire) == 2) return;
  if (state.load(std::memory_order_acquire) == 1 && owner.load() == std::this_thread::get_id()) return;
  std::lock_guard<std::mutex> lock(mutex);
  if (state.load() == 2) return;
  owner.store(std::this_thread::get_id());
  state.store(1, std::memory_order_release);
  register_builtins();
  state.store(2, std::memory_order_release);
}

}  // namespace lara::detail
