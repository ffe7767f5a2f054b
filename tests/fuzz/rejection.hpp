// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// What a harness does with a rejected input: nothing, unless the environment variable
/// LARA_FUZZ_VERBOSE is set (to triage a corpus: which inputs are rejected, and why).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace lara::fuzz {

inline void show_rejection(const std::exception& e) {
  static const bool verbose = std::getenv("LARA_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
}

}  // namespace lara::fuzz
