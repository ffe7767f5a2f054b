// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The binary save-file readers under fuzz, one entry per loader: each builds a fresh object of
/// a fixed shape, loads bytes into it and uses what it loaded. The fuzz harness
/// (fuzz_binary.cpp) picks an entry by the first input byte; the seed writer
/// (make_seeds.cpp) writes each entry's seeds from objects of the same shape, so the seeds get
/// past the shape checks.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace lara::fuzz {

struct BinaryTarget {
  const char* name;  ///< file-name stem of its seeds, e.g. "cmac-hashed"
  /// Loads `bytes` (a whole container, as to_bytes() writes it) into a fresh object and, when
  /// the load succeeds, uses the object and checks that its own to_bytes() loads again.
  /// Throws std::exception when the reader rejects the bytes; aborts on an inconsistency.
  std::function<void(const std::string& bytes)> load;
  /// to_bytes() of objects of the loader's shape after some use: the seed inputs.
  std::function<std::vector<std::string>()> seeds;
};

/// Every loader, in the order of the selector byte.
const std::vector<BinaryTarget>& binary_targets();

/// Prints `what` and aborts: a loader accepted a state that is not consistent.
[[noreturn]] void inconsistent(const std::string& what);

}  // namespace lara::fuzz
