// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// A regular grid of nodes over a box, with multilinear interpolation of values stored at the
/// nodes (SPEC section 2; thesis ch. 3.1: the state grid of the dynamic-programming reference
/// solver, and the grid of candidate actions).
///
/// Nodes are evenly spaced in each dimension and include both bounds; the flat index of a node
/// runs fastest along dimension 0 (flat = sum_i k_i * stride_i, stride_0 = 1). Interpolating at
/// a point touches the 2^d corners of the cell that holds it; the weights are the products of
/// the per-dimension fractions, so they are non-negative, sum to 1, reproduce node values
/// exactly and reproduce every multilinear function (a + b x_0 + c x_1 + d x_0 x_1 + ...)
/// exactly. Cost: O(2^d) per point, no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "lara/core/space.hpp"

namespace lara {

/// The largest dimension a RegularGrid supports (an interpolation then touches 64 corners).
inline constexpr int grid_max_dim = 6;
/// The most corners one interpolation touches: 2^grid_max_dim.
inline constexpr int grid_max_corners = 1 << grid_max_dim;

/// The corners of the cell that holds a point, and their multilinear weights. Fixed capacity,
/// so that filling it allocates nothing; only the first `count` (= 2^dim) entries are used.
struct GridCorners {
  // Left uninitialised on purpose: zeroing 1 KiB per query would dominate a 2-D lookup.
  std::array<Eigen::Index, grid_max_corners> index;  ///< flat node indices
  std::array<double, grid_max_corners> weight;       ///< weights in [0, 1], summing to 1
  int count = 0;                                     ///< 2^dim of the grid that filled it
};

/// The cell that holds a point: the flat index of its lowest corner and how far across the cell
/// the point lies along each dimension. Corner c of the cell (bit i of c set: the upper node
/// along dimension i) is node `base + grid.corner_offset(c)`, with the weight
/// prod_i (bit i of c ? f_i : 1 - f_i). Fixed capacity; only the first dim() fractions are used.
struct GridCell {
  Eigen::Index base = 0;                        ///< flat index of the cell's lowest corner
  std::array<double, grid_max_dim> fraction;    ///< f_i in [0, 1], one per dimension
};

namespace detail {
/// The 2^d multilinear weights of a cell from its d fractions, in corner order, written into
/// `weight` (2^d entries). Built dimension by dimension, so every weight is the product
/// ((1 * g_0) * g_1) * ... with g_i = f_i or 1 - f_i: the same numbers wherever they are formed.
inline void multilinear_weights(const double* fraction, Eigen::Index d, double* weight) noexcept {
  weight[0] = 1.0;
  int filled = 1;
  for (Eigen::Index i = 0; i < d; ++i) {
    const double f = fraction[i];
    for (int c = 0; c < filled; ++c) {
      weight[c + filled] = weight[c] * f;
      weight[c] = weight[c] * (1.0 - f);
    }
    filled *= 2;
  }
}
}  // namespace detail

/// A regular grid over a box: `nodes(i)` evenly spaced nodes along dimension i, from low(i) to
/// high(i) inclusive. Immutable after construction; all queries are const and thread-safe.
class RegularGrid {
 public:
  /// A grid over `box` with `nodes[i]` nodes along dimension i. Throws std::invalid_argument
  /// naming the field unless 1 <= box.dim() <= grid_max_dim, nodes has box.dim() entries, each
  /// >= 2 ("grid.nodes[i]"), every dimension of the box has positive width ("grid.box"), and
  /// the node count fits in 32-bit indices ("grid.nodes", at most 2^31 - 1 nodes).
  RegularGrid(BoxSpace box, std::vector<int> nodes);
  /// The same node count along every dimension.
  RegularGrid(BoxSpace box, int nodes_per_dim);

  /// The number of dimensions d.
  Eigen::Index dim() const noexcept { return box_.dim(); }
  /// The number of nodes, prod_i nodes(i).
  Eigen::Index size() const noexcept { return size_; }
  /// The node count along dimension i.
  int nodes(Eigen::Index i) const { return nodes_[static_cast<std::size_t>(i)]; }
  /// All node counts, one per dimension.
  const std::vector<int>& node_counts() const noexcept { return nodes_; }
  /// The distance between neighbouring nodes along dimension i, in the units of the box:
  /// width(i) / (nodes(i) - 1).
  double spacing(Eigen::Index i) const { return spacing_(i); }
  /// The box the grid spans.
  const BoxSpace& box() const noexcept { return box_; }
  /// The flat-index step of dimension i (1 for dimension 0).
  Eigen::Index stride(Eigen::Index i) const { return strides_[static_cast<std::size_t>(i)]; }
  /// The number of corners an interpolation touches, 2^dim().
  int corner_count() const noexcept { return 1 << dim(); }
  /// The flat-index offset of corner c (0 <= c < corner_count()) from a cell's lowest corner:
  /// the sum of stride(i) over the bits i set in c.
  Eigen::Index corner_offset(int c) const { return corner_offsets_[static_cast<std::size_t>(c)]; }

  /// The multi-index (k_0, ..., k_{d-1}) of node `flat`, written into `multi` (d entries).
  /// Throws std::invalid_argument naming "grid node index" unless 0 <= flat < size().
  void multi_index(Eigen::Index flat, Eigen::Ref<Eigen::VectorXi> multi) const;
  /// The same, returned.
  Eigen::VectorXi multi_index(Eigen::Index flat) const;
  /// The flat index of a multi-index; throws std::invalid_argument naming "grid multi-index"
  /// unless it has d entries with 0 <= k_i < nodes(i).
  Eigen::Index flat_index(const Eigen::Ref<const Eigen::VectorXi>& multi) const;

  /// The coordinates of node `flat`, written into `x` (d entries). Nodes on the upper bound are
  /// exactly high(i), so every node lies inside the box.
  void node(Eigen::Index flat, Eigen::Ref<Eigen::VectorXd> x) const;
  /// The same, returned.
  Eigen::VectorXd node(Eigen::Index flat) const;

  /// The cell that holds `x`, written into `out`. `x` is clamped into the box first (a point
  /// outside takes the value of the nearest point of the box); the upper bound belongs to the
  /// last cell (fraction 1). A point within 1e-9 cell widths of a node plane is snapped onto
  /// it, so that node coordinates computed in floating point interpolate exactly to the node.
  /// Throws std::invalid_argument naming "grid point" unless x has d finite entries. O(d).
  void locate(const Eigen::Ref<const Eigen::VectorXd>& x, GridCell& out) const;
  /// The corners and weights that interpolate at `x`, written into `out`: locate() and the
  /// weights of that cell; same clamping, snapping and errors. O(2^d), no allocation.
  void corners(const Eigen::Ref<const Eigen::VectorXd>& x, GridCorners& out) const;

  /// The multilinear interpolation at `x` (clamped into the box) of `values`, one per node in
  /// flat order. Throws std::invalid_argument naming "grid values" unless values has size()
  /// entries, or "grid point" as corners() does. No allocation.
  double interpolate(const Eigen::Ref<const Eigen::VectorXd>& values,
                     const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The interpolation with corners already computed by this grid (unchecked: `values` must
  /// have size() entries).
  static double interpolate(const Eigen::Ref<const Eigen::VectorXd>& values,
                            const GridCorners& corners) noexcept {
    double v = 0.0;
    for (int c = 0; c < corners.count; ++c) {
      v += corners.weight[static_cast<std::size_t>(c)] *
           values(corners.index[static_cast<std::size_t>(c)]);
    }
    return v;
  }

 private:
  BoxSpace box_;
  std::vector<int> nodes_;
  std::vector<Eigen::Index> strides_, corner_offsets_;
  Eigen::VectorXd spacing_, inv_spacing_;
  Eigen::Index size_ = 0;
};

}  // namespace lara
