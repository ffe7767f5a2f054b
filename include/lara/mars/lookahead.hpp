// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// One-step lookahead of the Mars rover through its motion and its belief dynamics (thesis
/// ch. 7): the decision of the active agent and of the exact reference's policy.
///
/// From the internal state (position estimate p, beliefs b), a move goes `step` metres along
/// one of `headings` evenly spaced directions at one of `speed_levels` speeds (max speed times
/// 1/n, ..., 1). It costs energy_per_metre step + energy_per_second step / v and looks at the
/// sites once per decision interval on the way. What the lookahead distinguishes is which
/// sites reported at least once during the move: given the rock at site j, site k reports with
/// r_kj = 1 - prod_looks (1 - P(f_k = 1 | j)), independently over sites, so the outcome S (a
/// set of sites) has probability sum_j b_j prod_k [k in S ? r_kj : 1 - r_kj] and leads to the
/// Bayes posterior b'(S). Outcomes of probability below 1e-15 are skipped: with a detector
/// that makes no false reports only "none" and "site j alone" remain. A move ending within
/// touching distance of site k settles it: with probability b'_k the rock is picked up there
/// and the rest is the way home; otherwise site k is ruled out. Moves that end in a known
/// obstacle, or closer to a wall than the rover's radius plus 5 cm, are not candidates.
///
/// Q(p, b, move) = cost + sum_S P(S) W(p', b'(S)), W the value after contact; the lookahead
/// returns the move of least Q. The value function is a template argument with
///     double value(const Eigen::Vector2d& p, const Eigen::VectorXd& b) const;  // energy to go
///     double home(const Eigen::Vector2d& p) const;  // energy to go, carrying the rock
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "lara/core/params.hpp"
#include "lara/mars/way_map.hpp"
#include "lara/sim/mars_rover.hpp"

namespace lara {

/// The lookahead's moves. Fields, units and limits: the table below.
struct MarsLookaheadParams {
  double step = 0.5;
  int headings = 32;
  int speed_levels = 2;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

template <>
struct ParamTraits<MarsLookaheadParams> {
  static constexpr const char* name = "lookahead";
  static auto fields() {
    using P = MarsLookaheadParams;
    return std::make_tuple(
        field("step", &P::step).above(0).max(100).unit("m").doc("length of a lookahead move"),
        field("headings", &P::headings).min(3).max(1024).doc("evenly spaced directions of the candidate moves"),
        field("speed_levels", &P::speed_levels).min(1).max(16).doc("moves go at max speed times 1/n, 2/n, ..., 1"));
  }
};

/// Energy from p at full speed straight to touching site k, then straight to touching the base
/// (the complete-knowledge cost in open terrain; obstacles ignored).
double straight_known_energy(const MarsRoverMission& m, const Eigen::Vector2d& p, int site);
/// Energy from p at full speed straight to touching the base.
double straight_home_energy(const MarsRoverMission& m, const Eigen::Vector2d& p);
/// sum_k b_k straight_known_energy(m, p, k): the value of complete knowledge, a lower bound.
double complete_knowledge_energy(const MarsRoverMission& m, const Eigen::Vector2d& p, const Eigen::VectorXd& b);

/// The lookahead of the file comment.
class MarsLookahead {
 public:
  /// At most 12 sites (4096 outcomes per move).
  MarsLookahead(const MarsRoverMission& mission, const MarsLookaheadParams& params = {});

  /// The chosen move: its end point, speed and Q.
  struct Choice {
    Eigen::Vector2d to = Eigen::Vector2d::Zero();
    double speed = 0.0;
    double q = std::numeric_limits<double>::infinity();  ///< infinite: no candidate move
  };

  /// The move of least Q from (p, b) under `value`.
  template <class Value>
  Choice best(const Eigen::Vector2d& p, const Eigen::VectorXd& b, const Value& value) const;

  /// The parameters.
  const MarsLookaheadParams& params() const noexcept { return params_; }

 private:
  // Per-site report probabilities of one move from p to q at speed v: hit(k) given the rock at
  // k, miss(k) given it elsewhere.
  void report_probabilities(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double v) const;

  MarsRoverMission mission_;
  MarsLookaheadParams params_;
  std::vector<Eigen::Vector2d> directions_;
  mutable Eigen::VectorXd hit_, miss_, posterior_, settled_;
};

/// A lookahead move being driven: held until its end point is within 0.1 m of the position
/// estimate, until the decisions it should take (step / (speed dt), rounded up, plus one) have
/// passed, or until a site reports, so that the rover decides at the moves' ends as the
/// lookahead assumes (re-deciding every decision let two moves alternate in a narrow gap).
class HeldMove {
 public:
  /// True when a new move is due at position estimate p (`reported`: a site reported now).
  bool due(const Eigen::Vector2d& p, bool reported) const {
    return left_ <= 0 || reported || (p - choice_.to).norm() < 0.1;
  }
  /// Holds `choice` from now on.
  void hold(const MarsLookahead::Choice& choice, double step, double dt) {
    choice_ = choice;
    left_ = static_cast<int>(std::ceil(step / (choice.speed * dt) - 1e-9)) + 1;
  }
  /// One decision has passed.
  void advance() noexcept { --left_; }
  /// Forgets the move (the start of a trial, a known site).
  void clear() noexcept {
    left_ = 0;
    choice_ = MarsLookahead::Choice{};
  }
  /// The move held (q infinite: none).
  const MarsLookahead::Choice& choice() const noexcept { return choice_; }

 private:
  MarsLookahead::Choice choice_;
  int left_ = 0;
};

template <class Value>
MarsLookahead::Choice MarsLookahead::best(const Eigen::Vector2d& p, const Eigen::VectorXd& b, const Value& value) const {
  const auto n = static_cast<Eigen::Index>(mission_.sites.size());
  const double length = params_.step;
  Choice choice;
  for (const Eigen::Vector2d& dir : directions_) {
    const Eigen::Vector2d q = p + length * dir;
    if (!rover_may_stand(mission_, q) || !rover_may_stand(mission_, p + 0.5 * length * dir)) continue;
    for (int level = 1; level <= params_.speed_levels; ++level) {
      const double v = level == params_.speed_levels ? mission_.max_speed : mission_.max_speed * level / params_.speed_levels;
      double total = mission_.energy_per_metre * length + mission_.energy_per_second * length / v;
      report_probabilities(p, q, v);
      for (std::uint32_t outcome = 0; outcome < (1u << n); ++outcome) {
        // P(S) and the unnormalised posterior b_j P(S | j).
        double mass = 0.0;
        for (Eigen::Index j = 0; j < n; ++j) {
          double like = b(j);
          for (Eigen::Index k = 0; k < n && like > 0; ++k) {
            const double r = k == j ? hit_(k) : miss_(k);
            like *= (outcome >> k) & 1u ? r : 1.0 - r;
          }
          posterior_(j) = like;
          mass += like;
        }
        if (mass < 1e-15) continue;
        posterior_ /= mass;
        // Contact settles a touched site: the rock is there with its posterior, else the site
        // is ruled out.
        double w = 0.0, rest = 1.0;
        for (Eigen::Index k = 0; k < n; ++k) {
          const auto ks = static_cast<std::size_t>(k);
          if ((q - mission_.sites[ks]).norm() > mission_.site_radii[ks] + mission_.rover_radius) continue;
          if (posterior_(k) > 0) w += posterior_(k) * value.home(q);
          rest -= posterior_(k);
          posterior_(k) = 0.0;
        }
        if (rest > 1e-15) {
          settled_ = posterior_ / posterior_.sum();
          w += rest * value.value(q, settled_);
        }
        total += mass * w;
      }
      if (total < choice.q) choice = Choice{q, v, total};
    }
  }
  return choice;
}

}  // namespace lara
