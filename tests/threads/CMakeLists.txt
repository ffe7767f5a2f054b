# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Threads sharing one case memory or approximator under its AccessLock (docs/concurrency.md).
# Small and quick, so that the ThreadSanitizer build (./setup.sh tsan) runs them alone.
find_package(Threads REQUIRED)
lara_add_test_area(threads test_case_memory_threads.cpp test_approximator_threads.cpp)
target_link_libraries(lara_test_threads PRIVATE Threads::Threads)
