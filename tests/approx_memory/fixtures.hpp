// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// What the instance- and case-based tests share: the boxes and the skewing they learn over, the
// map into the unit cube, and the brute-force distances and neighbour order their answers are
// checked against. `A` is InstanceBased or CaseBased (size() and unit_position(slot)).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/approx/approximator.hpp"
#include "lara/approx/skewing.hpp"
#include "lara/core/space.hpp"

namespace lara::test {

/// A 3-D box with sides of different lengths, so that the unit-cube map matters.
inline BoxSpace box3() { return BoxSpace(Eigen::Vector3d(-1.0, 0.0, -5.0), Eigen::Vector3d(2.0, 49.0, 5.0)); }
/// [-1, 1]^2, the battery's fitting domain.
inline BoxSpace square() { return BoxSpace::cube(2, -1.0, 1.0); }
/// A non-identity skewing of box3(): power, sigmoid and identity maps.
inline Skewing mixed_skew() {
  return Skewing({SkewMap::power(0.3, 2.0), SkewMap::sigmoid(0.5, 5.0), SkewMap::identity()});
}

/// q in the approximator's unit cube (through its skewing).
inline Eigen::VectorXd to_unit(const Approximator& a, const Eigen::VectorXd& q) {
  Eigen::VectorXd u(a.input_dim());
  a.input_map().map(q, u.data());
  return u;
}

/// sum_i (a_i - b_i)^2, accumulated in index order.
inline double squared_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) s += (a(i) - b(i)) * (a(i) - b(i));
  return s;
}

/// (squared distance to u, index) of every point, nearest first and ties by index: the order
/// in which the approximators must find the k nearest.
inline std::vector<std::pair<double, std::uint32_t>> nearest_first(const Eigen::VectorXd& u,
                                                                   const std::vector<Eigen::VectorXd>& points) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::uint32_t i = 0; i < points.size(); ++i) all.emplace_back(squared_distance(u, points[i]), i);
  std::sort(all.begin(), all.end());
  return all;
}

/// The unit-cube positions of the stored cases, in slot order.
template <class A>
std::vector<Eigen::VectorXd> unit_positions(const A& a) {
  std::vector<Eigen::VectorXd> points;
  for (std::uint32_t i = 0; i < a.size(); ++i) points.push_back(a.unit_position(i));
  return points;
}

/// The squared distance from u to the nearest stored case (infinity when there is none).
template <class A>
double nearest_squared_distance(const A& a, const Eigen::VectorXd& u) {
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < a.size(); ++i) best = std::min(best, squared_distance(u, a.unit_position(i)));
  return best;
}

}  // namespace lara::test
