// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/site_beliefs.hpp"

#include "lara/core/check.hpp"

namespace lara {

void SiteBeliefParams::validate() const { validate_params(*this); }

SiteBeliefs::SiteBeliefs(const MarsRoverMission& mission, const RoverObservationLayout& layout,
                         const SiteBeliefParams& params)
    : sites_(mission.sites), detector_(mission.detector), layout_(layout), params_(params) {
  params_.validate();
  const auto n = static_cast<Eigen::Index>(sites_.size());
  LARA_CHECK(n > 0, "beliefs need a mission with at least one site");
  LARA_CHECK(static_cast<Eigen::Index>(mission.priors.size()) == n, "beliefs: the mission has ", n, " sites but ",
             mission.priors.size(), " priors");
  LARA_CHECK(layout_.site_count == n, "beliefs: the observation reports ", layout_.site_count,
             " sites, the mission has ", n);
  priors_ = Eigen::Map<const Eigen::VectorXd>(mission.priors.data(), n);
  LARA_CHECK(priors_.allFinite() && priors_.minCoeff() >= 0 && priors_.sum() > 0,
             "beliefs: the priors must be finite, non-negative and not all 0");
  priors_ /= priors_.sum();
  distances_.resize(n);
  flags_.resize(n);
  reset();
}

void SiteBeliefs::reset() {
  beliefs_ = priors_;
  carrying_ = false;
  restarts_ = 0;
}

void SiteBeliefs::update(const ConstVectorRef& z) {
  LARA_CHECK(z.size() == layout_.size, "beliefs: the observation has ", z.size(), " entries, expected ",
             layout_.size);
  const Eigen::Vector2d p(z(layout_.position), z(layout_.position + 1));
  update(p, z(layout_.carrying) > 0.5, z.segment(layout_.detections, layout_.site_count));
}

Eigen::VectorXd SiteBeliefs::posterior(const Eigen::VectorXd& beliefs, const TargetDetectorParams& detector,
                                       const Eigen::VectorXd& distances, const Eigen::VectorXd& flags) {
  const Eigen::Index n = beliefs.size();
  LARA_CHECK(distances.size() == n && flags.size() == n, "posterior: ", n, " beliefs need as many distances and flags, got ",
             distances.size(), " and ", flags.size());
  Eigen::VectorXd w = beliefs;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double d = distances(k);
    if (d >= detector.horizon) continue;  // reports nothing whatever the rock's site
    const double hit = detection_probability(detector, d), miss = false_report_probability(detector, d);
    const bool flag = flags(k) > 0.5;
    // Hypothesis j = k: P(f_k | j) uses the detection curve; every other j the false reports.
    for (Eigen::Index j = 0; j < n; ++j) {
      const double p1 = j == k ? hit : miss;
      w(j) *= flag ? p1 : 1.0 - p1;
    }
  }
  return w;
}

void SiteBeliefs::update(const Eigen::Vector2d& position, bool carrying, const Eigen::Ref<const Eigen::VectorXd>& flags) {
  const Eigen::Index n = beliefs_.size();
  LARA_CHECK(flags.size() == n, "beliefs: ", flags.size(), " flags for ", n, " sites");
  LARA_CHECK(position.allFinite(), "beliefs: the position estimate must be finite, got (", position.x(), ", ",
             position.y(), ")");
  for (Eigen::Index k = 0; k < n; ++k) distances_(k) = (position - sites_[static_cast<std::size_t>(k)]).norm();
  if (carrying) {
    // Pinned once, where the rock was picked up; on the way home other sites come nearer.
    if (!carrying_) {
      Eigen::Index nearest = 0;
      distances_.minCoeff(&nearest);
      beliefs_.setZero();
      beliefs_(nearest) = 1.0;
      carrying_ = true;
    }
    return;
  }
  carrying_ = false;
  flags_ = flags;
  Eigen::VectorXd w = params_.detections ? posterior(beliefs_, detector_, distances_, flags_) : beliefs_;
  for (Eigen::Index k = 0; k < n; ++k)
    if (distances_(k) <= params_.contact_radius) w(k) = 0.0;
  normalise(w);
}

void SiteBeliefs::normalise(Eigen::VectorXd& w) {
  const double total = w.sum();
  if (total > 0 && std::isfinite(total)) {
    beliefs_ = w / total;
    return;
  }
  beliefs_ = priors_;
  ++restarts_;
}

}  // namespace lara
