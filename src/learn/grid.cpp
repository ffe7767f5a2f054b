// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/grid.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "lara/core/check.hpp"

namespace lara {
namespace {

// Points this close to a node plane (in cell widths) count as on it: node coordinates computed
// in floating point then interpolate to exactly the node's value.
constexpr double snap_tolerance = 1e-9;

}  // namespace

RegularGrid::RegularGrid(BoxSpace box, std::vector<int> nodes)
    : box_(std::move(box)), nodes_(std::move(nodes)) {
  const Eigen::Index d = box_.dim();
  LARA_CHECK(d >= 1 && d <= grid_max_dim, "grid.box must have 1 to ", grid_max_dim,
             " dimensions, got ", d);
  LARA_CHECK(nodes_.size() == static_cast<std::size_t>(d), "grid.nodes must have ", d,
             " entries (one per dimension of grid.box), got ", nodes_.size());
  spacing_.resize(d);
  inv_spacing_.resize(d);
  strides_.resize(static_cast<std::size_t>(d));
  Eigen::Index size = 1;
  for (Eigen::Index i = 0; i < d; ++i) {
    const int n = nodes_[static_cast<std::size_t>(i)];
    LARA_CHECK(n >= 2, "grid.nodes[", i, "] (", box_.name(i), ") must be at least 2, got ", n);
    LARA_CHECK(box_.width()(i) > 0.0, "grid.box must have positive width in every dimension; ",
               box_.name(i), " spans [", box_.low()(i), ", ", box_.high()(i), "]");
    LARA_CHECK(size <= std::numeric_limits<std::int32_t>::max() / n,
               "grid.nodes: more than 2^31 - 1 nodes in total");
    strides_[static_cast<std::size_t>(i)] = size;
    size *= n;
    spacing_(i) = box_.width()(i) / (n - 1);
    inv_spacing_(i) = (n - 1) / box_.width()(i);
  }
  size_ = size;
  corner_offsets_.resize(static_cast<std::size_t>(corner_count()));
  for (int c = 0; c < corner_count(); ++c) {
    Eigen::Index offset = 0;
    for (Eigen::Index i = 0; i < d; ++i) {
      if ((c >> i) & 1) offset += strides_[static_cast<std::size_t>(i)];
    }
    corner_offsets_[static_cast<std::size_t>(c)] = offset;
  }
}

RegularGrid::RegularGrid(BoxSpace box, int nodes_per_dim)
    : RegularGrid(box, std::vector<int>(static_cast<std::size_t>(box.dim()), nodes_per_dim)) {}

void RegularGrid::multi_index(Eigen::Index flat, Eigen::Ref<Eigen::VectorXi> multi) const {
  LARA_CHECK(flat >= 0 && flat < size_, "grid node index ", flat, " is outside [0, ", size_, ")");
  LARA_CHECK(multi.size() == dim(), "grid multi-index must have ", dim(), " entries, got ",
             multi.size());
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const int n = nodes_[static_cast<std::size_t>(i)];
    multi(i) = static_cast<int>(flat % n);
    flat /= n;
  }
}

Eigen::VectorXi RegularGrid::multi_index(Eigen::Index flat) const {
  Eigen::VectorXi multi(dim());
  multi_index(flat, multi);
  return multi;
}

Eigen::Index RegularGrid::flat_index(const Eigen::Ref<const Eigen::VectorXi>& multi) const {
  LARA_CHECK(multi.size() == dim(), "grid multi-index must have ", dim(), " entries, got ",
             multi.size());
  Eigen::Index flat = 0;
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const int n = nodes_[static_cast<std::size_t>(i)];
    LARA_CHECK(multi(i) >= 0 && multi(i) < n, "grid multi-index[", i, "] = ", multi(i),
               " is outside [0, ", n, ")");
    flat += multi(i) * strides_[static_cast<std::size_t>(i)];
  }
  return flat;
}

void RegularGrid::node(Eigen::Index flat, Eigen::Ref<Eigen::VectorXd> x) const {
  LARA_CHECK(flat >= 0 && flat < size_, "grid node index ", flat, " is outside [0, ", size_, ")");
  LARA_CHECK(x.size() == dim(), "grid node coordinates must have ", dim(), " entries, got ",
             x.size());
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const int n = nodes_[static_cast<std::size_t>(i)];
    const auto k = static_cast<int>(flat % n);
    flat /= n;
    // The last node is the bound itself, so no node falls outside the box by round-off.
    x(i) = k == n - 1 ? box_.high()(i) : box_.low()(i) + (box_.width()(i) * k) / (n - 1);
  }
}

Eigen::VectorXd RegularGrid::node(Eigen::Index flat) const {
  Eigen::VectorXd x(dim());
  node(flat, x);
  return x;
}

void RegularGrid::locate(const Eigen::Ref<const Eigen::VectorXd>& x, GridCell& out) const {
  check_vector(x, dim(), "grid point");
  Eigen::Index base = 0;
  for (Eigen::Index i = 0; i < dim(); ++i) {
    const int cells = nodes_[static_cast<std::size_t>(i)] - 1;
    double t = (x(i) - box_.low()(i)) * inv_spacing_(i);
    const double nearest = std::round(t);
    if (std::abs(t - nearest) <= snap_tolerance) t = nearest;
    if (t < 0.0) t = 0.0;
    if (t > cells) t = cells;
    int cell = static_cast<int>(std::floor(t));
    if (cell > cells - 1) cell = cells - 1;  // the upper bound belongs to the last cell
    out.fraction[static_cast<std::size_t>(i)] = t - cell;
    base += cell * strides_[static_cast<std::size_t>(i)];
  }
  out.base = base;
}

void RegularGrid::corners(const Eigen::Ref<const Eigen::VectorXd>& x, GridCorners& out) const {
  GridCell cell;
  locate(x, cell);
  detail::multilinear_weights(cell.fraction.data(), dim(), out.weight.data());
  out.count = corner_count();
  for (int c = 0; c < out.count; ++c) {
    out.index[static_cast<std::size_t>(c)] = cell.base + corner_offsets_[static_cast<std::size_t>(c)];
  }
}

double RegularGrid::interpolate(const Eigen::Ref<const Eigen::VectorXd>& values,
                                const Eigen::Ref<const Eigen::VectorXd>& x) const {
  LARA_CHECK(values.size() == size_, "grid values must have one entry per node (", size_,
             "), got ", values.size());
  GridCorners c;
  corners(x, c);
  return interpolate(values, c);
}

}  // namespace lara
