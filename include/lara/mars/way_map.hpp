// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The known ways of a Mars-rover map (thesis ch. 7): a grid of free positions and, from each,
/// the least energy at full speed to touch each site and go on home, and to go home, around
/// the known obstacles. The exact reference plans over this grid, and the active agent's
/// complete-knowledge value reads it among obstacles.
///
/// Nodes lie every `cell` metres from the walls' lower corner, kept the rover's radius plus
/// 5 cm from the walls and the rover's radius from every obstacle. From each node the moves go
/// to the 16 nodes of the 8 neighbours and the 8 knight's moves (paths at most 2.7 % longer
/// than straight ones) whose segment stays free (checked every 0.1 m). A node touches a site
/// within site radius + rover radius of its centre and the base within base radius + rover
/// radius. The energies come from Dijkstra at (energy_per_metre + energy_per_second /
/// max_speed) per metre: home from the base's nodes outwards, then "via site k" from site k's
/// nodes starting at their energy home. Between nodes, values are bilinear over the free
/// nodes of the cell around the point (renormalised), else the nearest node's.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "lara/sim/mars_rover.hpp"

namespace lara {

/// True where the rover may stand by the map: its radius plus 5 cm from the walls and its
/// radius from every known obstacle.
bool rover_may_stand(const MarsRoverMission& mission, const Eigen::Vector2d& p);

/// The grid and its known ways (the file comment).
class MarsWayMap {
 public:
  /// One move from a node.
  struct Move {
    int to;         ///< node index
    double length;  ///< metres
  };

  /// Builds the grid and the ways; throws std::invalid_argument for a cell that is not
  /// positive or makes more than 4e6 nodes, or a map without a free node.
  MarsWayMap(const MarsRoverMission& mission, double cell);

  /// Energy from `p` to touch `site` and then the base (infinite where no way leads).
  double via(int site, const Eigen::Vector2d& p) const;
  /// Energy from `p` to touch the base.
  double home(const Eigen::Vector2d& p) const;

  /// Node count.
  int nodes() const noexcept { return static_cast<int>(position_.size()); }
  /// Node position, metres.
  const Eigen::Vector2d& position(int node) const { return position_[static_cast<std::size_t>(node)]; }
  /// The free moves from a node.
  const std::vector<Move>& moves(int node) const { return moves_[static_cast<std::size_t>(node)]; }
  /// The site a node touches, or -1.
  int touched(int node) const { return touch_[static_cast<std::size_t>(node)]; }
  /// Energy from a node to touch `site` then the base.
  double via_at(int site, int node) const { return via_[static_cast<std::size_t>(site)][static_cast<std::size_t>(node)]; }
  /// Energy from a node to touch the base.
  double home_at(int node) const { return home_[static_cast<std::size_t>(node)]; }
  /// The node nearest p.
  int nearest(const Eigen::Vector2d& p) const;
  /// sum_c w_c f(c) over the free nodes of the grid cell around p, the bilinear weights
  /// renormalised over those where f is finite; f(nearest(p)) when there are none.
  template <class F>
  double bilinear(const Eigen::Vector2d& p, const F& f) const;

 private:
  MarsRoverMission mission_;
  double cell_;
  int nx_ = 0, ny_ = 0;
  std::vector<int> grid_;  // node per grid point, -1 when blocked
  std::vector<Eigen::Vector2d> position_;
  std::vector<std::vector<Move>> moves_;
  std::vector<int> touch_;
  std::vector<std::vector<double>> via_;  // per site, per node
  std::vector<double> home_;
};

template <class F>
double MarsWayMap::bilinear(const Eigen::Vector2d& p, const F& f) const {
  const Eigen::Vector2d g = (p - mission_.lower) / cell_;
  const int i0 = static_cast<int>(std::floor(g.x())), j0 = static_cast<int>(std::floor(g.y()));
  const double wx = g.x() - i0, wy = g.y() - j0;
  double total = 0.0, weight = 0.0;
  for (int di = 0; di < 2; ++di) {
    for (int dj = 0; dj < 2; ++dj) {
      const int i = i0 + di, j = j0 + dj;
      if (i < 0 || j < 0 || i >= nx_ || j >= ny_) continue;
      const int node = grid_[static_cast<std::size_t>(j) * nx_ + i];
      if (node < 0) continue;
      const double v = f(node);
      if (!std::isfinite(v)) continue;
      const double w = (di ? wx : 1.0 - wx) * (dj ? wy : 1.0 - wy);
      total += w * v;
      weight += w;
    }
  }
  if (weight > 1e-12) return total / weight;
  return f(nearest(p));
}

}  // namespace lara
