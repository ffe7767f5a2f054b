// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/one_step_search.hpp"

namespace lara {

const char* to_string(CandidateKind kind) noexcept {
  return kind == CandidateKind::Grid ? "grid" : "random";
}

const char* to_string(ExplorationKind kind) noexcept {
  switch (kind) {
    case ExplorationKind::Greedy: return "greedy";
    case ExplorationKind::EpsilonGreedy: return "epsilon-greedy";
    case ExplorationKind::Boltzmann: return "boltzmann";
  }
  return "unknown";
}

CandidateKind parse_candidate_kind(const std::string& name, const char* field) {
  if (name == "grid") return CandidateKind::Grid;
  if (name == "random") return CandidateKind::Random;
  LARA_CHECK(false, field, " must be grid or random; got '", name, "'");
  return CandidateKind::Grid;
}

ExplorationKind parse_exploration_kind(const std::string& name, const char* field) {
  for (auto k : {ExplorationKind::Greedy, ExplorationKind::EpsilonGreedy, ExplorationKind::Boltzmann}) {
    if (name == to_string(k)) return k;
  }
  LARA_CHECK(false, field, " must be greedy, epsilon-greedy or boltzmann; got '", name, "'");
  return ExplorationKind::Greedy;
}

OneStepSearch::OneStepSearch(BoxSpace actions, const ActionSearchParams& params)
    : actions_(std::move(actions)), params_(params) {
  const Eigen::Index m = actions_.dim();
  LARA_CHECK(m >= 1, "search: the action space must have at least one dimension");
  LARA_CHECK(params_.count >= (params_.candidates == CandidateKind::Grid ? 2 : 1),
             "search.count must be at least ", params_.candidates == CandidateKind::Grid ? 2 : 1,
             " for ", to_string(params_.candidates), " candidates, got ", params_.count);
  LARA_CHECK(params_.refine_iterations >= 0 && params_.refine_iterations <= 64,
             "search.refine_iterations must be in [0, 64], got ", params_.refine_iterations);
  LARA_CHECK(params_.epsilon >= 0.0 && params_.epsilon <= 1.0, "search.epsilon must be in [0, 1], got ",
             params_.epsilon);
  LARA_CHECK(std::isfinite(params_.temperature) && params_.temperature > 0.0,
             "search.temperature must be positive, got ", params_.temperature);
  Eigen::Index n = params_.count;
  if (params_.candidates == CandidateKind::Grid) {
    n = 1;
    for (Eigen::Index d = 0; d < m; ++d) {
      n *= params_.count;
      LARA_CHECK(n <= 1000000, "search: count^", m, " = ", n, "+ grid candidates is too many");
    }
  }
  candidates_.resize(m, n);
  if (params_.candidates == CandidateKind::Grid) {
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index rest = i;
      for (Eigen::Index d = 0; d < m; ++d) {
        const Eigen::Index k = rest % params_.count;
        rest /= params_.count;
        candidates_(d, i) = actions_.low()(d) + actions_.width()(d) * static_cast<double>(k) / (params_.count - 1);
      }
    }
  }
  values_.resize(static_cast<std::size_t>(n));
  ties_.reserve(static_cast<std::size_t>(n));
  trial_.resize(m);
  step_.resize(m);
}

void OneStepSearch::fill_random(Rng& rng) {
  for (Eigen::Index i = 0; i < candidates_.cols(); ++i) {
    for (Eigen::Index d = 0; d < candidates_.rows(); ++d) {
      candidates_(d, i) = rng.uniform(actions_.low()(d), actions_.high()(d));
    }
  }
}

}  // namespace lara
