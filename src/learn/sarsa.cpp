// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/sarsa.hpp"

#include <algorithm>
#include <limits>

#include <cmath>
#include <stdexcept>

#include "agent_io.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

void SarsaParams::validate() const { validate_params(*this); }

SarsaAgent::SarsaAgent(std::unique_ptr<Approximator> q, BoxSpace observations, BoxSpace actions,
                       const SarsaParams& params, std::uint64_t seed)
    : q_(std::move(q)), observations_(std::move(observations)), actions_(std::move(actions)),
      params_(params), search_(actions_, params.search), rng_(seed, stream_id("sarsa")) {
  params_.validate();
  LARA_CHECK(q_ != nullptr, "sarsa: the approximator is missing");
  const Eigen::Index n = observations_.dim() + actions_.dim();
  LARA_CHECK(q_->input_dim() == n, "sarsa: the approximator takes ", q_->input_dim(),
             " inputs; observations (", observations_.dim(), ") + actions (", actions_.dim(), ") need ", n);
  q_in_.resize(n);
  q_sa_.resize(n);
  u_next_.resize(actions_.dim());
  active_.reserve(q_->max_active_size());
  if (params_.search.candidates == CandidateKind::Grid) grid_ = q_->prepare_tails(search_.candidates());
  traces_.reserve(q_->parameter_count());
}

double SarsaAgent::value(const ConstVectorRef& z, const ConstVectorRef& u) const {
  Eigen::VectorXd q(q_in_.size());
  q << z, u;
  return q_->predict(q);
}

double SarsaAgent::choose(const ConstVectorRef& z, VectorRef u, bool explore) {
  observations_.validate(z, "observation");
  const Eigen::Index nz = observations_.dim();
  q_in_.head(nz) = z;
  return search_.select_batched(
      [this, &z](const Eigen::MatrixXd& candidates, double* values) {
        if (grid_) {
          q_->predict_prepared(z, *grid_, values);
        } else {
          q_->predict_tails(z, candidates, values);
        }
      },
      [this, nz](const Eigen::Ref<const Eigen::VectorXd>& cand) {
        q_in_.tail(q_in_.size() - nz) = cand;
        return q_->predict(q_in_);
      },
      rng_, u, explore);
}

double SarsaAgent::greedy_action(const ConstVectorRef& z, VectorRef u) { return choose(z, u, false); }

void SarsaAgent::begin_pair(const ConstVectorRef& z, const ConstVectorRef& u) {
  q_sa_ << z, u;
  q_->map_input(q_sa_, u_sa_);  // also when not learning: set_learning(true) may come next
  if (!learning_) return;
  q_->visit_mapped(u_sa_);
  q_->active_set_mapped(u_sa_, active_);
  traces_.mark(active_, params_.traces);
}

void SarsaAgent::apply(double delta) {
  q_->update(traces_.indices(), traces_.values(), traces_.size(), alpha_ * q_->step_size_scale() * delta);
}

double SarsaAgent::scheduled_alpha() const noexcept {
  const double t = static_cast<double>(learning_trials_);
  return params_.alpha_decay > 0.0 ? params_.alpha * params_.alpha_decay / (params_.alpha_decay + t) : params_.alpha;
}

double SarsaAgent::current_alpha() const noexcept { return in_trial_ ? alpha_ : scheduled_alpha(); }

void SarsaAgent::start(const ConstVectorRef& z, VectorRef u) {
  traces_.clear();
  in_trial_ = true;
  // The schedules change between trials only (a trial's updates share one step size).
  alpha_ = scheduled_alpha();
  if (params_.exploration_half_life > 0.0) {
    search_.set_exploration_scale(
        std::exp2(-static_cast<double>(learning_trials_) / params_.exploration_half_life));
  }
  choose(z, u, learning_);
  begin_pair(z, u);
}

void SarsaAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(in_trial_, "sarsa: step() before start() of a trial (or after its end())");
  const double q_next = choose(z, u, learning_);
  if (learning_) {
    // Q(s, u) with the parameters as they are now (earlier updates may have moved it).
    const double delta = reward + params_.gamma * q_next - q_->predict_mapped(u_sa_);
    const double alpha_delta = alpha_ * q_->step_size_scale() * delta;
    const double factor = params_.gamma * params_.lambda;
    if (double* theta = q_->linear_parameters()) {
      // The traces' indices come from q_'s own active sets, so only the increment needs the
      // check update() would make.
      LARA_CHECK(std::isfinite(alpha_delta), "sarsa: the TD update is not finite (delta = ", delta, ")");
      traces_.apply_and_decay(theta, alpha_delta, factor, params_.trace_cutoff);
    } else {
      q_->update_and_decay(traces_.indices(), traces_.mutable_values(), traces_.size(), alpha_delta, factor);
      traces_.drop_below(params_.trace_cutoff);
    }
  }
  begin_pair(z, u);
}

void SarsaAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  LARA_CHECK(in_trial_, "sarsa: end() before start() of a trial (or after its end())");
  in_trial_ = false;
  if (!learning_) return;
  ++learning_trials_;
  double target = reward;
  if (outcome == Outcome::Truncated) {
    // The time limit is not part of the task's state: the last state keeps its value.
    target += params_.gamma * choose(z, u_next_, true);
  }
  apply(target - q_->predict_mapped(u_sa_));
  traces_.clear();
}

// ---- persistence --------------------------------------------------------------------------------

BinaryWriter SarsaAgent::write_state() const {
  LARA_CHECK(!in_trial_, "sarsa: cannot save during a trial (after start(), before end()): its eligibility "
             "traces and current state-action pair are not saved");
  BinaryWriter out;
  detail::write_box(out, observations_);
  detail::write_box(out, actions_);
  out.f64(params_.alpha);
  out.f64(params_.gamma);
  out.f64(params_.lambda);
  out.i64(static_cast<std::int64_t>(params_.traces));
  out.f64(params_.trace_cutoff);
  out.f64(params_.alpha_decay);
  out.f64(params_.exploration_half_life);
  detail::write_search(out, params_.search);
  out.u8(learning_ ? 1 : 0);
  out.i64(learning_trials_);
  detail::write_rng(out, rng_);
  out.str(q_->to_bytes());
  return out;
}

void SarsaAgent::read_state(BinaryReader in, std::uint32_t version) {
  detail::expect_box(in, observations_, "observations");
  detail::expect_box(in, actions_, "actions");
  detail::expect_f64(in, params_.alpha, "sarsa.alpha");
  detail::expect_f64(in, params_.gamma, "sarsa.gamma");
  detail::expect_f64(in, params_.lambda, "sarsa.lambda");
  detail::expect_i64(in, static_cast<std::int64_t>(params_.traces), "sarsa.traces");
  detail::expect_f64(in, params_.trace_cutoff, "sarsa.trace_cutoff");
  // Version 1 predates the schedules: it is an agent with constant alpha and exploration.
  const double alpha_decay = version >= 2 ? in.f64("sarsa.alpha_decay") : 0.0;
  in.expect_equal("sarsa.alpha_decay", alpha_decay, params_.alpha_decay, "agent");
  const double half_life = version >= 2 ? in.f64("sarsa.exploration_half_life") : 0.0;
  in.expect_equal("sarsa.exploration_half_life", half_life, params_.exploration_half_life, "agent");
  detail::expect_search(in, params_.search, "sarsa.search");
  const bool learning = detail::read_flag(in, "learning flag");
  const std::int64_t learning_trials = version >= 2 ? in.i64("learning trials") : 0;
  if (learning_trials < 0) in.fail("learning trials: " + std::to_string(learning_trials) + " is negative");
  const Rng::State rng = detail::read_rng(in);
  const std::string q_bytes = in.str("Q approximator");
  in.expect_end();
  // Q last: from_bytes leaves it unchanged when it throws, so nothing changes unless everything
  // parsed. Q stays the same object (the Python binding hands out references to it, and the
  // agent's lock is its lock), so the grid prepared for it stays valid: the shape is the same.
  try {
    q_->from_bytes(q_bytes);
  } catch (const std::runtime_error& e) {
    in.fail(std::string("Q approximator: ") + e.what());
  }
  // Commit (nothing below throws: the state was validated by read_rng).
  rng_.set_state(rng);
  learning_ = learning;
  learning_trials_ = learning_trials;
  traces_.clear();
  in_trial_ = false;
}

std::string SarsaAgent::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void SarsaAgent::from_bytes(const std::string& bytes) {
  std::uint32_t version = 0;
  BinaryReader in = unpack_binary(bytes, kKind, kFormatVersion, &version, "bytes");
  read_state(std::move(in), version);
}

void SarsaAgent::save(const std::string& path) const { save_binary(path, kKind, kFormatVersion, write_state()); }

void SarsaAgent::load(const std::string& path) {
  std::uint32_t version = 0;
  BinaryReader in = load_binary(path, kKind, kFormatVersion, &version);
  read_state(std::move(in), version);
}

std::optional<double> SarsaAgent::state_value(const ConstVectorRef& z) const {
  const RegularGrid grid(actions_, 21);
  Eigen::VectorXd u(actions_.dim());
  double best = -std::numeric_limits<double>::infinity();
  for (Eigen::Index a = 0; a < grid.size(); ++a) {
    grid.node(a, u);
    best = std::max(best, value(z, u));
  }
  return best;
}

}  // namespace lara

LARA_REGISTRATION(agent_sarsa) {
  register_agent(AgentEntry::of<SarsaAgentParams>(
      "sarsa", "gradient-descent SARSA(lambda) over Q(z, u) with one-step search (adaptive; thesis ch. 4)", nullptr,
      [](const SarsaAgentParams& p, const Scenario& s, std::uint64_t seed) {
        const Environment& env = *s.environment;
        auto q = make_approximator(p.approximator, product(env.observation_space(), env.action_space()),
                                   derive_seed(seed, stream_id("approximator")));
        return std::make_unique<SarsaAgent>(std::move(q), env.observation_space(), env.action_space(), p.learning,
                                            seed);
      }));
}
