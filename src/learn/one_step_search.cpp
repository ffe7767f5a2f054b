// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/one_step_search.hpp"

namespace lara {

const char* to_string(CandidateKind kind) noexcept { return enum_name(kind); }

const char* to_string(ExplorationKind kind) noexcept { return enum_name(kind); }

CandidateKind parse_candidate_kind(const std::string& name, const char* field) {
  return parse_enum<CandidateKind>(name, field);
}

ExplorationKind parse_exploration_kind(const std::string& name, const char* field) {
  return parse_enum<ExplorationKind>(name, field);
}

void ParamTraits<ActionSearchParams>::check(const ActionSearchParams& p) {
  LARA_CHECK(p.count >= (p.candidates == CandidateKind::Grid ? 2 : 1), "search.count must be at least ",
             p.candidates == CandidateKind::Grid ? 2 : 1, " for ", to_string(p.candidates), " candidates, got ",
             p.count);
}

OneStepSearch::OneStepSearch(BoxSpace actions, const ActionSearchParams& params)
    : actions_(std::move(actions)), params_(params) {
  const Eigen::Index m = actions_.dim();
  LARA_CHECK(m >= 1, "search: the action space must have at least one dimension");
  validate_params(params_);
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
  ties_.resize(static_cast<std::size_t>(n));
  trial_.resize(m);
  step_.resize(m);
}

void OneStepSearch::set_exploration_scale(double scale) {
  LARA_CHECK(std::isfinite(scale) && scale >= 0.0, "search: the exploration scale must be finite and >= 0, got ",
             scale);
  scale_ = scale;
}

void OneStepSearch::fill_random(Rng& rng) {
  for (Eigen::Index i = 0; i < candidates_.cols(); ++i) {
    for (Eigen::Index d = 0; d < candidates_.rows(); ++d) {
      candidates_(d, i) = rng.uniform(actions_.low()(d), actions_.high()(d));
    }
  }
}

}  // namespace lara
