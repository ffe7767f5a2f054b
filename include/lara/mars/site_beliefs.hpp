// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The Mars rover's internal state (thesis ch. 7): its position estimate plus one belief per
/// target site, the probability that the rock lies there. The rock is at exactly one site, so
/// the beliefs sum to 1. `SiteBeliefs` updates them by Bayes' rule from what the rover senses:
///
/// * **Detections.** Given the rock at site j, the flags f_k of one observation are
///   independent, f_k = 1 with probability p(d_k) (the detector's `detection_probability`)
///   when k = j and q(d_k) (`false_report_probability`) otherwise, d_k the distance from the
///   position estimate to site k. The posterior is b'_j proportional to b_j prod_k P(f_k | j).
///   Sites beyond the horizon contribute 1 to every likelihood (they report nothing).
/// * **Contact.** A site whose centre is within `contact_radius` of the position estimate
///   while the rover does not carry the rock is empty: the rover touched it, and touching the
///   rock's site picks the rock up. Its belief becomes 0.
/// * **Carrying.** At the first observation that the rover carries the rock, the belief
///   becomes 1 at the site nearest the position estimate (where it was picked up), and stays
///   there while it carries the rock.
///
/// An observation that the model calls impossible (every posterior weight 0: a detection at a
/// site already ruled out with a detector that makes no false reports, or every site ruled out
/// by contact after odometry drift) restarts the beliefs from the priors, so that the rover
/// searches again rather than holding undefined numbers.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "lara/core/params.hpp"
#include "lara/sim/mars_rover.hpp"
#include "lara/sim/rover_world.hpp"

namespace lara {

/// Belief-update parameters. Fields, units and limits: the table below.
struct SiteBeliefParams {
  double contact_radius = 0.4;
  bool detections = true;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<SiteBeliefParams> {
  static constexpr const char* name = "beliefs";
  static auto fields() {
    using P = SiteBeliefParams;
    return std::make_tuple(
        field("contact_radius", &P::contact_radius).above(0).unit("m")
            .doc("a site within this of the position estimate, the rock not carried, is empty"),
        field("detections", &P::detections).doc("update from the detector's flags (false: from contact only)"));
  }
};

/// The beliefs over the sites of one mission, updated from rover observations.
class SiteBeliefs {
 public:
  /// Copies what it needs of the mission (sites, priors, detector) and the observation layout.
  SiteBeliefs(const MarsRoverMission& mission, const RoverObservationLayout& layout, const SiteBeliefParams& params = {});

  /// Back to the priors (the start of a trial).
  void reset();
  /// Bayes' rule for one rover observation z (the file comment).
  void update(const ConstVectorRef& z);
  /// The same from its parts: the position estimate, whether the rock is carried and one flag
  /// (0 or 1) per site.
  void update(const Eigen::Vector2d& position, bool carrying, const Eigen::Ref<const Eigen::VectorXd>& flags);

  /// One belief per site, summing to 1.
  const Eigen::VectorXd& beliefs() const noexcept { return beliefs_; }
  /// The normalised priors.
  const Eigen::VectorXd& priors() const noexcept { return priors_; }
  /// True once the rover carries the rock.
  bool carrying() const noexcept { return carrying_; }
  /// How often an impossible observation restarted the beliefs since the last reset.
  int restarts() const noexcept { return restarts_; }

  /// The posterior of `beliefs` after one observation of the flags at the given distances from
  /// the sites, without contact or carrying (a pure function of the detector model).
  static Eigen::VectorXd posterior(const Eigen::VectorXd& beliefs, const TargetDetectorParams& detector,
                                   const Eigen::VectorXd& distances, const Eigen::VectorXd& flags);

 private:
  // Replaces beliefs_ by w / sum(w), or restarts from the priors when the sum is 0.
  void normalise(Eigen::VectorXd& w);

  std::vector<Eigen::Vector2d> sites_;
  TargetDetectorParams detector_;
  RoverObservationLayout layout_;
  SiteBeliefParams params_;
  Eigen::VectorXd priors_, beliefs_, distances_, flags_;
  bool carrying_ = false;
  int restarts_ = 0;
};

}  // namespace lara
