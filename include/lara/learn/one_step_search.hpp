// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// One-step search over continuous actions (SPEC section 5; thesis ch. 4.1): the agent scores
/// a set of candidate actions with its action-value estimate and picks one, greedily or with
/// exploration.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/check.hpp"
#include "lara/core/params.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"

namespace lara {

/// How the candidates are generated.
enum class CandidateKind {
  Grid,    ///< K evenly spaced values per action dimension (K^m candidates), bounds included
  Random,  ///< K actions drawn uniformly from the action box at every decision
};

/// How a candidate is chosen from its score.
enum class ExplorationKind {
  Greedy,         ///< the best score (ties broken at random)
  EpsilonGreedy,  ///< a uniformly random candidate with probability epsilon, else greedy
  Boltzmann,      ///< candidate i with probability proportional to exp(score_i / temperature)
};

template <>
struct EnumNames<CandidateKind> {
  static constexpr std::array<std::pair<CandidateKind, const char*>, 2> values{
      {{CandidateKind::Grid, "grid"}, {CandidateKind::Random, "random"}}};
};
template <>
struct EnumNames<ExplorationKind> {
  static constexpr std::array<std::pair<ExplorationKind, const char*>, 3> values{
      {{ExplorationKind::Greedy, "greedy"}, {ExplorationKind::EpsilonGreedy, "epsilon-greedy"},
       {ExplorationKind::Boltzmann, "boltzmann"}}};
};

/// "grid"/"random", "greedy"/"epsilon-greedy"/"boltzmann"; parse_* throw naming `field`.
const char* to_string(CandidateKind kind) noexcept;
const char* to_string(ExplorationKind kind) noexcept;
CandidateKind parse_candidate_kind(const std::string& name, const char* field = "search.candidates");
ExplorationKind parse_exploration_kind(const std::string& name, const char* field = "search.exploration");

/// Parameters of the search; validated by OneStepSearch's constructor. Fields and limits: the
/// table below. The refinement (greedy choices only) is a pattern search that tries +-step
/// along every action dimension, keeps improvements and halves the step after a pass without
/// one; the step starts at half the candidate spacing.
struct ActionSearchParams {
  CandidateKind candidates = CandidateKind::Grid;
  int count = 9;
  int refine_iterations = 0;
  ExplorationKind exploration = ExplorationKind::EpsilonGreedy;
  double epsilon = 0.0;
  double temperature = 1.0;
};

template <>
struct ParamTraits<ActionSearchParams> {
  static constexpr const char* name = "search";
  static auto fields() {
    using P = ActionSearchParams;
    return std::make_tuple(
        field("candidates", &P::candidates).doc("a grid of count values per action dimension, or count random actions per decision"),
        field("count", &P::count).min(1).max(100000).doc("K: grid values per dimension (>= 2), or random samples"),
        field("refine_iterations", &P::refine_iterations).min(0).max(64)
            .doc("passes of local pattern search around the best candidate (greedy choices); 0 = off"),
        field("exploration", &P::exploration).doc("how a candidate is chosen from its score"),
        field("epsilon", &P::epsilon).min(0).max(1).doc("epsilon-greedy: probability of a uniformly random candidate"),
        field("temperature", &P::temperature).above(0).max(1e12).unit("score").doc("Boltzmann temperature"));
  }
  /// A grid needs two values per dimension.
  static void check(const ActionSearchParams& p);
};

/// Candidate generation and selection. Holds preallocated scratch, so `select` does not
/// allocate; not thread-safe (one per agent).
class OneStepSearch {
 public:
  OneStepSearch(BoxSpace actions, const ActionSearchParams& params);

  const ActionSearchParams& params() const noexcept { return params_; }
  const BoxSpace& actions() const noexcept { return actions_; }
  /// The candidates, one per column (fixed for grid candidates; redrawn at every decision for
  /// random ones).
  const Eigen::MatrixXd& candidates() const noexcept { return candidates_; }
  /// Candidates scored per decision (before refinement).
  int candidate_count() const noexcept { return static_cast<int>(candidates_.cols()); }
  /// Multiplies epsilon and the temperature from now on (a fading exploration schedule sets
  /// it between trials); 1 by default. A temperature scaled below 1e-300 chooses greedily.
  void set_exploration_scale(double scale);
  double exploration_scale() const noexcept { return scale_; }
  /// The column of candidates() that the last select() chose, or -1 when the refinement moved
  /// the action away from every candidate (or nothing was selected yet).
  int last_choice() const noexcept { return last_choice_; }

  /// Scores every candidate with `score(u) -> double` (higher is better), chooses one under
  /// the exploration rule (or greedily when `explore` is false), refines a greedy choice when
  /// asked, and writes it into `u`. Returns the chosen action's score. `rng` draws the
  /// exploration, the random candidates and the tie-breaking.
  template <class Score>
  double select(const Score& score, Rng& rng, Eigen::Ref<Eigen::VectorXd> u, bool explore = true);
  /// The same, with the candidates scored in one call: `score_all(candidates, values)` writes
  /// the score of column i of the (action dim x candidate_count()) matrix into values[i], and
  /// must agree with `score` (still used by the refinement). Lets an approximator share the
  /// state's part of the work among the candidates (Approximator::predict_tails). Draws the
  /// same random numbers as select().
  template <class ScoreAll, class Score>
  double select_batched(const ScoreAll& score_all, const Score& score, Rng& rng, Eigen::Ref<Eigen::VectorXd> u,
                        bool explore = true);

 private:
  void fill_random(Rng& rng);
  BoxSpace actions_;
  ActionSearchParams params_;
  Eigen::MatrixXd candidates_;  // one candidate per column
  std::vector<double> values_;
  std::vector<int> ties_;
  Eigen::VectorXd trial_, step_;
  double scale_ = 1.0;
  int last_choice_ = -1;
};

template <class Score>
double OneStepSearch::select(const Score& score, Rng& rng, Eigen::Ref<Eigen::VectorXd> u, bool explore) {
  return select_batched(
      [&score](const Eigen::MatrixXd& candidates, double* values) {
        for (Eigen::Index i = 0; i < candidates.cols(); ++i) values[i] = score(candidates.col(i));
      },
      score, rng, u, explore);
}

template <class ScoreAll, class Score>
double OneStepSearch::select_batched(const ScoreAll& score_all, const Score& score, Rng& rng,
                                     Eigen::Ref<Eigen::VectorXd> u, bool explore) {
  LARA_ASSERT(u.size() == actions_.dim());
  if (params_.candidates == CandidateKind::Random) fill_random(rng);
  const int n = candidate_count();
  score_all(static_cast<const Eigen::MatrixXd&>(candidates_), values_.data());
  double best = -INFINITY;
  for (int i = 0; i < n; ++i) best = std::max(best, values_[static_cast<std::size_t>(i)]);
  int chosen = -1;
  const double epsilon = params_.epsilon * scale_;
  const double temperature = params_.temperature * scale_;
  if (explore && params_.exploration == ExplorationKind::EpsilonGreedy && epsilon > 0.0 &&
      rng.uniform() < epsilon) {
    chosen = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
  } else if (explore && params_.exploration == ExplorationKind::Boltzmann && temperature >= 1e-300) {
    double total = 0.0;
    for (int i = 0; i < n; ++i) total += std::exp((values_[static_cast<std::size_t>(i)] - best) / temperature);
    double pick = rng.uniform() * total;
    chosen = n - 1;
    for (int i = 0; i < n; ++i) {
      pick -= std::exp((values_[static_cast<std::size_t>(i)] - best) / temperature);
      if (pick < 0.0) {
        chosen = i;
        break;
      }
    }
  }
  // Element-wise copies: GCC 12 mis-sizes vectorised stores into a Ref here (-Wstringop-overflow).
  auto take = [&](int i) {
    for (Eigen::Index d = 0; d < u.size(); ++d) u(d) = candidates_(d, i);
    last_choice_ = i;
  };
  if (chosen >= 0) {
    take(chosen);
    return values_[static_cast<std::size_t>(chosen)];
  }
  // Greedy, with random tie-breaking (an untrained estimate ties everywhere).
  int* ties = ties_.data();  // n entries
  std::size_t tied = 0;
  for (int i = 0; i < n; ++i) if (values_[static_cast<std::size_t>(i)] == best) ties[tied++] = i;
  chosen = tied == 1 ? ties[0] : ties[rng.below(tied)];
  take(chosen);
  if (params_.refine_iterations > 0) {
    // Pattern search from the best candidate, inside the action box: each pass tries +-step
    // along every dimension; the step halves after a pass that found nothing better. It starts
    // at half the candidate spacing (grid) or half the typical spacing K^(-1/m) (random).
    const double per_dim = params_.candidates == CandidateKind::Grid
                               ? params_.count
                               : std::pow(static_cast<double>(n), 1.0 / static_cast<double>(u.size()));
    for (Eigen::Index d = 0; d < u.size(); ++d) step_(d) = 0.5 * actions_.width()(d) / std::max(1.0, per_dim - 1.0);
    for (int pass = 0; pass < params_.refine_iterations; ++pass) {
      bool improved = false;
      for (Eigen::Index d = 0; d < u.size(); ++d) {
        for (double sign : {1.0, -1.0}) {
          for (Eigen::Index e = 0; e < u.size(); ++e) trial_(e) = u(e);
          trial_(d) = std::clamp(u(d) + sign * step_(d), actions_.low()(d), actions_.high()(d));
          const double v = score(trial_);
          if (v > best) {
            best = v;
            for (Eigen::Index e = 0; e < u.size(); ++e) u(e) = trial_(e);
            improved = true;
            last_choice_ = -1;
            break;
          }
        }
      }
      if (!improved) step_ *= 0.5;
    }
  }
  return best;
}

}  // namespace lara
