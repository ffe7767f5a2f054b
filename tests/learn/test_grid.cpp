// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "lara/core/rng.hpp"
#include "lara/learn/grid.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

const double nan_value = std::numeric_limits<double>::quiet_NaN();

// An uneven 3-D grid: 4 x 3 x 5 nodes over [-1, 2] x [0, 1] x [-0.5, 0.5].
RegularGrid grid3() {
  return RegularGrid(BoxSpace(Eigen::Vector3d(-1.0, 0.0, -0.5), Eigen::Vector3d(2.0, 1.0, 0.5)),
                     std::vector<int>{4, 3, 5});
}

// A multilinear function of three variables: affine in each variable when the others are fixed.
double multilinear(const Eigen::VectorXd& x) {
  return 1.0 + 2.0 * x(0) - 3.0 * x(1) + 0.5 * x(2) + 4.0 * x(0) * x(1) - x(1) * x(2) +
         0.7 * x(0) * x(1) * x(2);
}

Eigen::VectorXd node_values(const RegularGrid& grid, double (*f)(const Eigen::VectorXd&)) {
  Eigen::VectorXd values(grid.size());
  for (Eigen::Index k = 0; k < grid.size(); ++k) values(k) = f(grid.node(k));
  return values;
}

}  // namespace

TEST_CASE("grid: sizes, spacing and node coordinates", "[unit]") {
  const RegularGrid grid = grid3();
  CHECK(grid.dim() == 3);
  CHECK(grid.size() == 60);
  CHECK(grid.corner_count() == 8);
  CHECK(grid.spacing(0) == 1.0);
  CHECK(grid.spacing(1) == 0.5);
  CHECK(grid.spacing(2) == 0.25);
  CHECK(grid.stride(0) == 1);
  CHECK(grid.stride(1) == 4);
  CHECK(grid.stride(2) == 12);
  CHECK(grid.node(0) == Eigen::Vector3d(-1.0, 0.0, -0.5));
  CHECK(grid.node(59) == Eigen::Vector3d(2.0, 1.0, 0.5));
  // Dimension 0 runs fastest.
  CHECK(grid.node(1) == Eigen::Vector3d(0.0, 0.0, -0.5));
  CHECK(grid.node(4) == Eigen::Vector3d(-1.0, 0.5, -0.5));
  // The upper bound is hit exactly even when (high - low) / (n - 1) is not representable.
  const RegularGrid thirds(BoxSpace::cube(1, 0.1, 0.7), 4);
  CHECK(thirds.node(3)(0) == 0.7);
  for (Eigen::Index k = 0; k < thirds.size(); ++k) CHECK(thirds.box().contains(thirds.node(k)));
}

TEST_CASE("grid: flat index and multi-index round-trip", "[unit]") {
  const RegularGrid grid = grid3();
  Eigen::VectorXi multi(3);
  for (Eigen::Index k = 0; k < grid.size(); ++k) {
    grid.multi_index(k, multi);
    for (Eigen::Index i = 0; i < 3; ++i) {
      CHECK(multi(i) >= 0);
      CHECK(multi(i) < grid.nodes(i));
    }
    CHECK(grid.flat_index(multi) == k);
    CHECK(multi(0) + 4 * multi(1) + 12 * multi(2) == k);
  }
}

TEST_CASE("grid: interpolation is exact at the nodes", "[unit]") {
  const RegularGrid grid = grid3();
  Rng rng(7);
  Eigen::VectorXd values(grid.size());
  for (Eigen::Index k = 0; k < grid.size(); ++k) values(k) = rng.uniform(-10.0, 10.0);
  GridCorners corners;
  for (Eigen::Index k = 0; k < grid.size(); ++k) {
    CHECK(grid.interpolate(values, grid.node(k)) == values(k));
    // At a node all the weight sits on that node.
    grid.corners(grid.node(k), corners);
    double on_node = 0.0;
    for (int c = 0; c < corners.count; ++c) {
      if (corners.index[static_cast<std::size_t>(c)] == k) on_node += corners.weight[static_cast<std::size_t>(c)];
    }
    CHECK(on_node == 1.0);
  }
}

TEST_CASE("grid: interpolation reproduces multilinear functions", "[unit]") {
  const RegularGrid grid = grid3();
  const Eigen::VectorXd values = node_values(grid, multilinear);
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd x = grid.box().sample(rng);
    CHECK(grid.interpolate(values, x) == Approx(multilinear(x)).margin(1e-12));
  }
  // In 1-D it is linear interpolation: halfway between nodes 1 and 2.
  const RegularGrid line(BoxSpace::cube(1, 0.0, 4.0), 5);
  const Eigen::VectorXd v = (Eigen::VectorXd(5) << 0.0, 1.0, 4.0, 9.0, 16.0).finished();
  CHECK(line.interpolate(v, Eigen::VectorXd::Constant(1, 1.5)) == Approx(2.5));
  CHECK(line.interpolate(v, Eigen::VectorXd::Constant(1, 3.75)) == Approx(9.0 + 0.75 * 7.0));
}

TEST_CASE("grid: weights are non-negative, sum to one and name cell corners", "[unit]") {
  const RegularGrid grid = grid3();
  Rng rng(3);
  GridCorners corners;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd x = grid.box().sample(rng);
    grid.corners(x, corners);
    REQUIRE(corners.count == 8);
    double sum = 0.0;
    for (int c = 0; c < corners.count; ++c) {
      const auto k = static_cast<std::size_t>(c);
      CHECK(corners.weight[k] >= 0.0);
      CHECK(corners.weight[k] <= 1.0);
      REQUIRE(corners.index[k] >= 0);
      REQUIRE(corners.index[k] < grid.size());
      // Every corner is within one spacing of x in each dimension.
      const Eigen::VectorXd node = grid.node(corners.index[k]);
      for (Eigen::Index i = 0; i < 3; ++i) CHECK(std::abs(node(i) - x(i)) <= grid.spacing(i) + 1e-12);
      sum += corners.weight[k];
    }
    CHECK(sum == Approx(1.0).margin(1e-14));
  }
}

TEST_CASE("grid: locate finds the cell and the fractions across it", "[unit]") {
  const RegularGrid grid = grid3();
  GridCell cell;
  // x = (0.25, 0.75, 0.3): cells (1, 1, 3) of spacings (1, 0.5, 0.25), fractions (0.25, 0.5, 0.2).
  grid.locate(Eigen::Vector3d(0.25, 0.75, 0.3), cell);
  CHECK(cell.base == 1 + 4 * 1 + 12 * 3);
  CHECK(cell.fraction[0] == Approx(0.25));
  CHECK(cell.fraction[1] == Approx(0.5));
  CHECK(cell.fraction[2] == Approx(0.2));
  // The upper bound lies in the last cell, all the way across it.
  grid.locate(Eigen::Vector3d(2.0, 1.0, 0.5), cell);
  CHECK(cell.base == 2 + 4 * 1 + 12 * 3);
  CHECK(cell.fraction[0] == 1.0);
  CHECK(cell.fraction[1] == 1.0);
  CHECK(cell.fraction[2] == 1.0);
  // Corner c is base + corner_offset(c): bit i of c steps one node along dimension i.
  CHECK(grid.corner_offset(0) == 0);
  CHECK(grid.corner_offset(1) == 1);
  CHECK(grid.corner_offset(2) == 4);
  CHECK(grid.corner_offset(7) == 1 + 4 + 12);
}

TEST_CASE("grid: points outside the box are clamped into it", "[unit]") {
  const RegularGrid grid = grid3();
  const Eigen::VectorXd values = node_values(grid, multilinear);
  const Eigen::Vector3d outside(5.0, -3.0, 0.2);
  const Eigen::Vector3d clamped(2.0, 0.0, 0.2);
  CHECK(grid.interpolate(values, outside) == Approx(multilinear(clamped)).margin(1e-12));
  const Eigen::Vector3d far_low(-100.0, -100.0, -100.0);
  CHECK(grid.interpolate(values, far_low) == values(0));
  GridCorners corners;
  grid.corners(outside, corners);
  double sum = 0.0;
  for (int c = 0; c < corners.count; ++c) sum += corners.weight[static_cast<std::size_t>(c)];
  CHECK(sum == Approx(1.0).margin(1e-14));
}

TEST_CASE("grid: bad input is rejected naming the field", "[unit]") {
  const BoxSpace box2 = BoxSpace::cube(2, 0.0, 1.0);
  CHECK_THROWS_AS(RegularGrid(box2, std::vector<int>{3, 1}), std::invalid_argument);
  CHECK_THROWS_WITH(RegularGrid(box2, std::vector<int>{3, 1}),
                    Contains("grid.nodes[1] (x[1]) must be at least 2, got 1"));
  CHECK_THROWS_WITH(RegularGrid(box2, std::vector<int>{3}),
                    Contains("grid.nodes must have 2 entries"));
  CHECK_THROWS_WITH(RegularGrid(box2, 0), Contains("grid.nodes[0] (x[0]) must be at least 2, got 0"));
  CHECK_THROWS_WITH(RegularGrid(BoxSpace(Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 1)), 3),
                    Contains("grid.box must have positive width"));
  CHECK_THROWS_WITH(RegularGrid(BoxSpace::cube(7, 0.0, 1.0), 2),
                    Contains("grid.box must have 1 to 6 dimensions, got 7"));
  CHECK_THROWS_WITH(RegularGrid(BoxSpace(), 2), Contains("grid.box must have 1 to 6 dimensions, got 0"));
  CHECK_THROWS_WITH(RegularGrid(BoxSpace::cube(3, 0.0, 1.0), 2000), Contains("grid.nodes: more than"));

  const RegularGrid grid(box2, 3);
  const Eigen::VectorXd values = Eigen::VectorXd::Zero(grid.size());
  GridCorners corners;
  CHECK_THROWS_AS(grid.corners(Eigen::Vector2d(0.5, nan_value), corners), std::invalid_argument);
  CHECK_THROWS_WITH(grid.corners(Eigen::Vector2d(0.5, nan_value), corners),
                    Contains("grid point[1] must be finite"));
  CHECK_THROWS_WITH(grid.interpolate(values, Eigen::Vector3d(0.5, 0.5, 0.5)),
                    Contains("grid point must have 2 entries, got 3"));
  CHECK_THROWS_WITH(grid.interpolate(Eigen::VectorXd::Zero(4), Eigen::Vector2d(0.5, 0.5)),
                    Contains("grid values must have one entry per node (9), got 4"));
  CHECK_THROWS_WITH(grid.node(9), Contains("grid node index 9 is outside [0, 9)"));
  CHECK_THROWS_WITH(grid.multi_index(-1), Contains("grid node index -1 is outside [0, 9)"));
  CHECK_THROWS_WITH(grid.flat_index(Eigen::Vector2i(0, 3)), Contains("grid multi-index[1] = 3"));
  CHECK_THROWS_WITH(grid.flat_index(Eigen::Vector3i(0, 0, 0)),
                    Contains("grid multi-index must have 2 entries, got 3"));
}
