// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/lookahead.hpp"

#include <algorithm>

#include "lara/core/check.hpp"

namespace lara {
namespace {

constexpr double kTwoPi = 6.283185307179586;

double full_speed_per_metre(const MarsRoverMission& m) { return m.energy_per_metre + m.energy_per_second / m.max_speed; }

}  // namespace

void MarsLookaheadParams::validate() const { validate_params(*this); }

double straight_home_energy(const MarsRoverMission& m, const Eigen::Vector2d& p) {
  return full_speed_per_metre(m) * std::max(0.0, (p - m.base).norm() - m.base_radius - m.rover_radius);
}

double straight_known_energy(const MarsRoverMission& m, const Eigen::Vector2d& p, int site) {
  const auto k = static_cast<std::size_t>(site);
  LARA_CHECK(site >= 0 && k < m.sites.size(), "straight_known_energy: site ", site, " is not below ", m.sites.size());
  const double touch = m.site_radii[k] + m.rover_radius;
  const double to_site = (p - m.sites[k]).norm();
  if (to_site <= touch) return straight_home_energy(m, p);
  // Touching happens `touch` metres short of the centre, on the way in.
  const Eigen::Vector2d at = m.sites[k] + touch * (p - m.sites[k]) / to_site;
  return full_speed_per_metre(m) * (to_site - touch) + straight_home_energy(m, at);
}

double complete_knowledge_energy(const MarsRoverMission& m, const Eigen::Vector2d& p, const Eigen::VectorXd& b) {
  double total = 0.0;
  for (Eigen::Index k = 0; k < b.size(); ++k)
    if (b(k) > 0) total += b(k) * straight_known_energy(m, p, static_cast<int>(k));
  return total;
}

MarsLookahead::MarsLookahead(const MarsRoverMission& mission, const MarsLookaheadParams& params)
    : mission_(mission), params_(params) {
  params_.validate();
  const auto n = static_cast<Eigen::Index>(mission_.sites.size());
  LARA_CHECK(n >= 1 && n <= 12, "the lookahead handles 1 to 12 sites, the mission has ", n);
  for (int h = 0; h < params_.headings; ++h) {
    const double a = kTwoPi * h / params_.headings;
    directions_.emplace_back(std::cos(a), std::sin(a));
  }
  hit_.resize(n);
  miss_.resize(n);
  posterior_.resize(n);
  settled_.resize(n);
}

void MarsLookahead::report_probabilities(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double v) const {
  const double length = (q - p).norm();
  const int looks = static_cast<int>(std::floor(length / (v * mission_.decision_interval) + 1e-9));
  hit_.setOnes();  // P(silent), turned into P(some report) below
  miss_.setOnes();
  for (int l = 1; l <= looks; ++l) {
    const Eigen::Vector2d x = p + (q - p) * (l * v * mission_.decision_interval / length);
    for (Eigen::Index k = 0; k < hit_.size(); ++k) {
      const double d = (x - mission_.sites[static_cast<std::size_t>(k)]).norm();
      hit_(k) *= 1.0 - detection_probability(mission_.detector, d);
      miss_(k) *= 1.0 - false_report_probability(mission_.detector, d);
    }
  }
  hit_ = 1.0 - hit_.array();
  miss_ = 1.0 - miss_.array();
}

}  // namespace lara
