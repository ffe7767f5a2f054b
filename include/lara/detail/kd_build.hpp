// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The bulk k-d tree build behind `lara::CaseMemory` (SPEC section 4, case memory). It runs
/// nanoflann's `KDTreeSingleIndexAdaptor` build over a point set and hands back the tree as
/// plain data, so that nanoflann is included from `src/memory/kd_build.cpp` only and no public
/// header (nor a consumer of `lara::lara`) depends on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lara {
namespace detail {

/// One node of a built k-d tree, in the order nanoflann's build creates them (pre-order; the
/// root is node 0).
struct KdBuildNode {
  /// Split dimension of an inner node; -1 marks a leaf.
  std::int32_t dim = -1;
  /// Inner node: the largest coordinate along `dim` in the `left` subtree (nanoflann's divlow).
  double low_max = 0.0;
  /// Inner node: the smallest coordinate along `dim` in the `right` subtree (nanoflann's divhigh).
  double high_min = 0.0;
  /// Inner node: child indices into the node array. Leaf: the range [left, right) of `order`.
  std::uint32_t left = 0, right = 0;
};

/// Builds a k-d tree over `n` points stored row by row in `coords` (`dim` doubles each) with
/// nanoflann (leaf_max_size = `leaf_size`), and writes its nodes and the point order: leaf
/// ranges index `order`, whose entries are point indices in [0, n). With n = 0, `nodes` holds
/// one empty leaf. Deterministic: the same input gives the same tree.
void build_kd_tree(const double* coords, std::size_t n, std::size_t dim, std::size_t leaf_size,
                   std::vector<KdBuildNode>& nodes, std::vector<std::uint32_t>& order);

}  // namespace detail
}  // namespace lara
