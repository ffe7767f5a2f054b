// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/way_map.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "lara/core/check.hpp"
#include "lara/core/params.hpp"

namespace lara {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kWallMargin = 0.05;  // metres beyond the rover's radius (Box2D's edge skin is 0.01)
// The 8 neighbours and the 8 knight's moves.
constexpr int kOffsets[16][2] = {{1, 0}, {-1, 0}, {0, 1},   {0, -1},  {1, 1}, {1, -1},  {-1, 1}, {-1, -1},
                                 {2, 1}, {2, -1}, {-2, 1}, {-2, -1}, {1, 2}, {1, -2}, {-1, 2}, {-1, -2}};

}  // namespace

bool rover_may_stand(const MarsRoverMission& m, const Eigen::Vector2d& p) {
  const double margin = m.rover_radius + kWallMargin;
  if ((p - m.lower).minCoeff() < margin || (m.upper - p).minCoeff() < margin) return false;
  for (const Disc& o : m.obstacles)
    if ((p - o.center).norm() < o.radius + m.rover_radius) return false;
  return true;
}

MarsWayMap::MarsWayMap(const MarsRoverMission& mission, double cell) : mission_(mission), cell_(cell) {
  LARA_CHECK(cell > 0 && std::isfinite(cell), "way map: the cell must be a positive number of metres, got ",
             detail::format_number(cell));
  const double gx = std::floor((mission_.upper.x() - mission_.lower.x()) / cell) + 1;
  const double gy = std::floor((mission_.upper.y() - mission_.lower.y()) / cell) + 1;
  LARA_CHECK(gx * gy <= 4e6, "way map: a cell of ", detail::format_number(cell), " m makes a grid of ", gx, " x ", gy,
             " nodes (at most 4e6)");
  nx_ = static_cast<int>(gx);
  ny_ = static_cast<int>(gy);
  grid_.assign(static_cast<std::size_t>(nx_) * ny_, -1);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const Eigen::Vector2d p = mission_.lower + cell * Eigen::Vector2d(i, j);
      if (!rover_may_stand(mission_, p)) continue;
      grid_[static_cast<std::size_t>(j) * nx_ + i] = static_cast<int>(position_.size());
      position_.push_back(p);
    }
  }
  LARA_CHECK(!position_.empty(), "way map: no free grid node at a cell of ", detail::format_number(cell), " m");
  const std::size_t n = position_.size();
  moves_.assign(n, {});
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const int a = grid_[static_cast<std::size_t>(j) * nx_ + i];
      if (a < 0) continue;
      for (const auto& o : kOffsets) {
        const int ti = i + o[0], tj = j + o[1];
        if (ti < 0 || tj < 0 || ti >= nx_ || tj >= ny_) continue;
        const int b = grid_[static_cast<std::size_t>(tj) * nx_ + ti];
        if (b < 0) continue;
        const Eigen::Vector2d p = position(a), q = position(b);
        const double length = (q - p).norm();
        const int checks = static_cast<int>(std::ceil(length / 0.1));
        bool clear = true;
        for (int c = 1; c < checks && clear; ++c) clear = rover_may_stand(mission_, p + (q - p) * (static_cast<double>(c) / checks));
        if (clear) moves_[static_cast<std::size_t>(a)].push_back(Move{b, length});
      }
    }
  }
  const std::size_t sites = mission_.sites.size();
  touch_.assign(n, -1);
  std::vector<bool> at_base(n, false);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t k = 0; k < sites; ++k)
      if ((position_[a] - mission_.sites[k]).norm() <= mission_.site_radii[k] + mission_.rover_radius)
        touch_[a] = static_cast<int>(k);
    at_base[a] = (position_[a] - mission_.base).norm() <= mission_.base_radius + mission_.rover_radius;
  }

  const double per_metre = mission_.energy_per_metre + mission_.energy_per_second / mission_.max_speed;
  // Dijkstra over the (symmetric) moves from sources holding their values.
  auto dijkstra = [&](std::vector<double>& dist) {
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::size_t a = 0; a < n; ++a)
      if (std::isfinite(dist[a])) queue.emplace(dist[a], static_cast<int>(a));
    while (!queue.empty()) {
      const auto [d, a] = queue.top();
      queue.pop();
      if (d > dist[static_cast<std::size_t>(a)]) continue;
      for (const Move& m : moves(a)) {
        const double next = d + per_metre * m.length;
        if (next < dist[static_cast<std::size_t>(m.to)]) {
          dist[static_cast<std::size_t>(m.to)] = next;
          queue.emplace(next, m.to);
        }
      }
    }
  };
  home_.assign(n, kInf);
  for (std::size_t a = 0; a < n; ++a)
    if (at_base[a]) home_[a] = 0.0;
  dijkstra(home_);
  via_.assign(sites, std::vector<double>(n, kInf));
  for (std::size_t k = 0; k < sites; ++k) {
    for (std::size_t a = 0; a < n; ++a)
      if (touch_[a] == static_cast<int>(k)) via_[k][a] = home_[a];
    dijkstra(via_[k]);
  }
}

int MarsWayMap::nearest(const Eigen::Vector2d& p) const {
  int best = 0;
  double best_d = kInf;
  for (std::size_t a = 0; a < position_.size(); ++a) {
    const double d = (position_[a] - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(a);
    }
  }
  return best;
}

double MarsWayMap::via(int site, const Eigen::Vector2d& p) const {
  LARA_CHECK(site >= 0 && static_cast<std::size_t>(site) < via_.size(), "way map: site ", site, " is not below ",
             via_.size());
  return bilinear(p, [&](int node) { return via_at(site, node); });
}

double MarsWayMap::home(const Eigen::Vector2d& p) const {
  return bilinear(p, [&](int node) { return home_at(node); });
}

}  // namespace lara
