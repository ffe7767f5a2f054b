// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// A brute-force case memory: the oracle every CaseMemory result is compared with.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "lara/memory/case_memory.hpp"

namespace lara_test {

class BruteForceMemory {
 public:
  void insert(lara::CaseId id, const Eigen::VectorXd& p) { points_[id] = p; }
  void remove(lara::CaseId id) { points_.erase(id); }
  bool contains(lara::CaseId id) const { return points_.count(id) != 0; }
  std::size_t size() const { return points_.size(); }
  const std::map<lara::CaseId, Eigen::VectorXd>& points() const { return points_; }

  // The documented distance: sum_i (q_i - p_i)^2 accumulated in index order.
  static double squared_distance(const Eigen::VectorXd& q, const Eigen::VectorXd& p) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double diff = q(i) - p(i);
      sum += diff * diff;
    }
    return sum;
  }

  std::vector<lara::Neighbor> all_sorted(const Eigen::VectorXd& q) const {
    std::vector<lara::Neighbor> out;
    for (const auto& [id, p] : points_) out.push_back({id, squared_distance(q, p)});
    std::sort(out.begin(), out.end(), [](const lara::Neighbor& a, const lara::Neighbor& b) {
      return a.squared_distance < b.squared_distance ||
             (a.squared_distance == b.squared_distance && a.id < b.id);
    });
    return out;
  }

  std::vector<lara::Neighbor> k_nearest(const Eigen::VectorXd& q, std::size_t k) const {
    std::vector<lara::Neighbor> out = all_sorted(q);
    if (out.size() > k) out.resize(k);
    return out;
  }

  std::vector<lara::Neighbor> radius_search(const Eigen::VectorXd& q, double radius) const {
    std::vector<lara::Neighbor> out = all_sorted(q);
    const double r2 = radius * radius;
    out.erase(std::remove_if(out.begin(), out.end(),
                             [r2](const lara::Neighbor& n) { return n.squared_distance > r2; }),
              out.end());
    return out;
  }

 private:
  std::map<lara::CaseId, Eigen::VectorXd> points_;
};

}  // namespace lara_test
