// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Counts calls of the global operator new in this test executable, so that tests can check that
// a steady-state loop allocates nothing. alloc_counter.cpp replaces the global allocation
// functions; link it into the executable exactly once. (Eigen's own heap allocations go through
// std::malloc and are not counted; lara's approximators keep Eigen temporaries on the stack.)
#pragma once

#include <cstddef>

namespace lara::test {

/// Calls of any global operator new / new[] so far, in all threads.
std::size_t allocation_count() noexcept;

}  // namespace lara::test
