// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/lookahead.hpp"

#include <cmath>

#include "lara/core/check.hpp"

namespace lara {

LearnedTransitionModel::LearnedTransitionModel(BoxSpace states, BoxSpace actions, const LearnedModelParams& params)
    : states_(std::move(states)), actions_(std::move(actions)), joint_(product(states_, actions_)), params_(params),
      memory_(joint_.dim()) {
  LARA_CHECK(params_.k >= 1 && params_.k <= 64, "learned_model.k must be in [1, 64], got ", params_.k);
  LARA_CHECK(std::isfinite(params_.sigma) && params_.sigma > 0, "learned_model.sigma must be positive, got ",
             params_.sigma);
  LARA_CHECK(std::isfinite(params_.rho) && params_.rho >= 0, "learned_model.rho must be non-negative, got ",
             params_.rho);
  LARA_CHECK(params_.max_cases >= 1, "learned_model.max_cases must be at least 1");
  LARA_CHECK(std::isfinite(params_.reach) && params_.reach > 0, "learned_model.reach must be positive, got ",
             params_.reach);
  q_.resize(joint_.dim());
  unit_.resize(joint_.dim());
  neighbors_.reserve(static_cast<std::size_t>(params_.k));
}

void LearnedTransitionModel::key(const ConstVectorRef& x, const ConstVectorRef& u) {
  q_ << x, u;
  joint_.clamp(q_);
  joint_.to_unit(q_, unit_);
}

bool LearnedTransitionModel::predict(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef x_next,
                                     ModelOutcome& out) {
  if (memory_.empty()) return false;
  key(x, u);
  memory_.k_nearest(unit_, static_cast<std::size_t>(params_.k), neighbors_);
  // Weights relative to the nearest neighbour: the same normalised kernel, without underflow.
  const double d0 = neighbors_.front().squared_distance, inv = 1.0 / (params_.sigma * params_.sigma);
  if (d0 > params_.reach * params_.reach) return false;
  double total = 0.0, reward = 0.0, terminal = 0.0;
  x_next = x;
  Eigen::Index n = x.size();
  for (const Neighbor& nb : neighbors_) total += std::exp(-(nb.squared_distance - d0) * inv);
  for (const Neighbor& nb : neighbors_) {
    const double w = std::exp(-(nb.squared_distance - d0) * inv) / total;
    const auto id = static_cast<std::size_t>(nb.id);
    for (Eigen::Index i = 0; i < n; ++i) x_next(i) += w * delta_[id](i);
    reward += w * reward_[id];
    terminal += w * terminal_[id];
  }
  out.reward = reward;
  out.terminal = terminal > 0.5;
  return true;
}

void LearnedTransitionModel::observe(const ConstVectorRef& x, const ConstVectorRef& u, double reward,
                                     const ConstVectorRef& x_next, bool terminal) {
  check_vector(x, states_.dim(), "model state");
  check_vector(u, actions_.dim(), "model action");
  check_vector(x_next, states_.dim(), "model next state");
  check_finite(reward, "model reward");
  key(x, u);
  const Eigen::VectorXd change = x_next - x;
  if (!memory_.empty()) {
    memory_.k_nearest(unit_, 1, neighbors_);
    const bool close = neighbors_.front().squared_distance <= params_.rho * params_.rho;
    if (close || memory_.size() >= params_.max_cases) {
      // Refine the nearest remembered transition with a running mean.
      const auto id = static_cast<std::size_t>(neighbors_.front().id);
      const double c = ++count_[id];
      delta_[id] += (change - delta_[id]) / c;
      reward_[id] += (reward - reward_[id]) / c;
      terminal_[id] += ((terminal ? 1.0 : 0.0) - terminal_[id]) / c;
      return;
    }
  }
  const CaseId id = delta_.size();
  memory_.insert(id, unit_);
  delta_.push_back(change);
  reward_.push_back(reward);
  terminal_.push_back(terminal ? 1.0 : 0.0);
  count_.push_back(1.0);
}

LookaheadAgent::LookaheadAgent(std::unique_ptr<Approximator> v, std::unique_ptr<TransitionModel> model,
                               BoxSpace observations, BoxSpace actions, const LookaheadParams& params,
                               std::uint64_t seed)
    : v_(std::move(v)), model_(std::move(model)), observations_(std::move(observations)),
      actions_(std::move(actions)), params_(params), search_(actions_, params.search),
      rng_(seed, stream_id("lookahead")) {
  LARA_CHECK(v_ != nullptr && model_ != nullptr, "lookahead: the value function and the model are required");
  LARA_CHECK(std::isfinite(params_.alpha) && params_.alpha > 0 && params_.alpha <= 1,
             "lookahead.alpha must be in (0, 1], got ", params_.alpha);
  LARA_CHECK(params_.gamma >= 0 && params_.gamma <= 1, "lookahead.gamma must be in [0, 1], got ", params_.gamma);
  LARA_CHECK(params_.horizon >= 1 && params_.horizon <= 1000, "lookahead.horizon must be in [1, 1000], got ",
             params_.horizon);
  LARA_CHECK(v_->input_dim() == observations_.dim(), "lookahead: the value function takes ", v_->input_dim(),
             " inputs; the observations have ", observations_.dim());
  z_prev_.resize(observations_.dim());
  u_prev_.resize(actions_.dim());
  x_next_.resize(observations_.dim());
  x_ahead_.resize(observations_.dim());
  active_.reserve(v_->max_active_size());
}

double LookaheadAgent::score(const ConstVectorRef& z, const ConstVectorRef& u, double here) {
  double total = 0.0, discount = 1.0;
  x_ahead_ = z;
  for (int h = 0; h < params_.horizon; ++h) {
    ModelOutcome o;
    if (!model_->predict(x_ahead_, u, x_next_, o)) {
      // Nothing known from the start: no preference (V(z)); later: bootstrap where it stops.
      return h == 0 ? here : total + discount * v_->predict(x_ahead_);
    }
    total += discount * o.reward;
    if (o.terminal) return total;
    discount *= params_.gamma;
    x_ahead_ = x_next_;
  }
  return total + discount * v_->predict(x_ahead_);
}

void LookaheadAgent::act(const ConstVectorRef& z, VectorRef u) {
  observations_.validate(z, "observation");
  const double here = v_->predict(z);
  const double best = search_.select(
      [&](const Eigen::Ref<const Eigen::VectorXd>& cand) { return score(z, cand, here); }, rng_, u);
  // Real-time DP: back V(z) up toward the value of the chosen lookahead.
  v_->visit(z);
  const double f = v_->evaluate(z, active_);
  v_->update(active_, params_.alpha * v_->step_size_scale() * (best - f));
  z_prev_ = z;
  u_prev_ = u;
}

void LookaheadAgent::start(const ConstVectorRef& z, VectorRef u) { act(z, u); }

void LookaheadAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  model_->observe(z_prev_, u_prev_, reward, z, false);
  act(z, u);
}

void LookaheadAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  model_->observe(z_prev_, u_prev_, reward, z, outcome == Outcome::Terminated);
}

}  // namespace lara
