// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// nanoflann's static k-d tree build, flattened into lara::detail::KdBuildNode. nanoflann keeps
// the tree in its own pool; its nodes are read through the public members of
// KDTreeBaseClass, which nanoflann 1.5 renamed (root_node -> root_node_, vAcc -> vAcc_), so both
// spellings are accepted.
#include "lara/detail/kd_build.hpp"

#include <nanoflann.hpp>

#include "lara/core/check.hpp"

namespace lara {
namespace detail {
namespace {

// The point set as nanoflann's dataset adaptor sees it (row-major, borrowed).
struct PointRows {
  const double* coords;
  std::size_t n;
  std::size_t dim;
  std::size_t kdtree_get_point_count() const { return n; }
  double kdtree_get_pt(std::size_t i, std::size_t j) const { return coords[i * dim + j]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, PointRows, double, std::uint32_t>;
using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, PointRows, -1, std::uint32_t>;

template <class T>
auto root_of(const T& tree, int) -> decltype(tree.root_node_) {
  return tree.root_node_;
}
template <class T>
auto root_of(const T& tree, long) -> decltype(tree.root_node) {
  return tree.root_node;
}
template <class T>
auto order_of(const T& tree, int) -> const decltype(tree.vAcc_)& {
  return tree.vAcc_;
}
template <class T>
auto order_of(const T& tree, long) -> const decltype(tree.vAcc)& {
  return tree.vAcc;
}

template <class NodePtr>
std::uint32_t flatten(NodePtr node, std::vector<KdBuildNode>& out) {
  const auto index = static_cast<std::uint32_t>(out.size());
  out.emplace_back();
  if (node->child1 == nullptr && node->child2 == nullptr) {
    out[index].left = static_cast<std::uint32_t>(node->node_type.lr.left);
    out[index].right = static_cast<std::uint32_t>(node->node_type.lr.right);
    return index;
  }
  out[index].dim = node->node_type.sub.divfeat;
  out[index].low_max = node->node_type.sub.divlow;
  out[index].high_min = node->node_type.sub.divhigh;
  const std::uint32_t left = flatten(node->child1, out);
  const std::uint32_t right = flatten(node->child2, out);
  out[index].left = left;
  out[index].right = right;
  return index;
}

}  // namespace

void build_kd_tree(const double* coords, std::size_t n, std::size_t dim, std::size_t leaf_size,
                   std::vector<KdBuildNode>& nodes, std::vector<std::uint32_t>& order) {
  LARA_ASSERT(dim >= 1 && leaf_size >= 1);
  nodes.clear();
  order.clear();
  if (n == 0) {
    nodes.emplace_back();  // one empty leaf
    return;
  }
  const PointRows rows{coords, n, dim};
  const Tree tree(static_cast<int>(dim), rows, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
  const auto& vacc = order_of(tree, 0);
  order.assign(vacc.begin(), vacc.end());
  nodes.reserve(2 * (n / leaf_size + 1));
  flatten(root_of(tree, 0), nodes);
}

}  // namespace detail
}  // namespace lara
