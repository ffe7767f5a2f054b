// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/lookahead.hpp"

#include <cmath>
#include <stdexcept>

#include "agent_io.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

LearnedTransitionModel::LearnedTransitionModel(BoxSpace states, BoxSpace actions, const LearnedModelParams& params)
    : states_(std::move(states)), actions_(std::move(actions)), joint_(product(states_, actions_)), params_(params),
      memory_(joint_.dim()) {
  validate_params(params_);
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
  validate_params(params_);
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
      [&](const Eigen::Ref<const Eigen::VectorXd>& cand) { return score(z, cand, here); }, rng_, u, learning_);
  if (learning_) {
    // Real-time DP: back V(z) up toward the value of the chosen lookahead.
    v_->visit(z);
    const double f = v_->evaluate(z, active_);
    v_->update(active_, params_.alpha * v_->step_size_scale() * (best - f));
  }
  z_prev_ = z;
  u_prev_ = u;
}

void LookaheadAgent::start(const ConstVectorRef& z, VectorRef u) {
  in_trial_ = true;
  act(z, u);
}

void LookaheadAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(in_trial_, "lookahead: step() before start() of a trial (or after its end())");
  if (learning_) model_->observe(z_prev_, u_prev_, reward, z, false);
  act(z, u);
}

void LookaheadAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  LARA_CHECK(in_trial_, "lookahead: end() before start() of a trial (or after its end())");
  in_trial_ = false;
  if (learning_) model_->observe(z_prev_, u_prev_, reward, z, outcome == Outcome::Terminated);
}

// ---- persistence --------------------------------------------------------------------------------

BinaryWriter LearnedTransitionModel::write_state() const {
  BinaryWriter out;
  detail::write_box(out, states_);
  detail::write_box(out, actions_);
  out.i64(params_.k);
  out.f64(params_.sigma);
  out.f64(params_.rho);
  out.u64(params_.max_cases);
  out.f64(params_.reach);
  out.u64(delta_.size());
  for (std::size_t i = 0; i < delta_.size(); ++i) {
    out.vec(delta_[i]);
    out.f64(reward_[i]);
    out.f64(terminal_[i]);
    out.f64(count_[i]);
  }
  out.str(memory_.to_bytes());
  return out;
}

void LearnedTransitionModel::read_state(BinaryReader in) {
  detail::expect_box(in, states_, "model states");
  detail::expect_box(in, actions_, "model actions");
  detail::expect_i64(in, params_.k, "learned_model.k");
  detail::expect_f64(in, params_.sigma, "learned_model.sigma");
  detail::expect_f64(in, params_.rho, "learned_model.rho");
  in.expect_equal("learned_model.max_cases", in.u64("learned_model.max_cases"), std::uint64_t{params_.max_cases},
                  "model");
  detail::expect_f64(in, params_.reach, "learned_model.reach");
  const std::uint64_t n = in.u64("case count");
  if (n > params_.max_cases) in.fail(detail::concat("corrupt: ", n, " cases exceed max_cases = ", params_.max_cases));
  std::vector<Eigen::VectorXd> delta;
  std::vector<double> reward, terminal, count;
  for (std::uint64_t i = 0; i < n; ++i) {
    Eigen::VectorXd d = in.vec("case state change");
    const double r = in.f64("case reward"), t = in.f64("case terminal frequency"), c = in.f64("case count");
    if (d.size() != states_.dim() || !d.allFinite()) {
      in.fail(detail::concat("corrupt: case ", i, " has a state change of ", d.size(), " entries or not finite"));
    }
    if (!std::isfinite(r) || !(t >= 0.0 && t <= 1.0) || !(c >= 1.0 && std::isfinite(c))) {
      in.fail(detail::concat("corrupt: case ", i, " has reward ", r, ", terminal frequency ", t, ", count ", c));
    }
    delta.push_back(std::move(d));
    reward.push_back(r);
    terminal.push_back(t);
    count.push_back(c);
  }
  const std::string memory_bytes = in.str("case memory");
  in.expect_end();
  CaseMemory<Eigen::Dynamic> memory(joint_.dim());
  try {
    memory = CaseMemory<Eigen::Dynamic>::from_bytes(memory_bytes);
  } catch (const std::runtime_error& e) {
    in.fail(std::string("case memory: ") + e.what());
  }
  in.expect_equal("case memory dimension", memory.dim(), joint_.dim(), "model");
  if (memory.size() != n) in.fail(detail::concat("corrupt: the case memory holds ", memory.size(), " points for ", n, " cases"));
  const std::vector<CaseId> ids = memory.ids();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] != i) in.fail(detail::concat("corrupt: the case memory's ids are not 0..", n - 1, " (id ", ids[i], ")"));
  }
  memory_ = std::move(memory);
  delta_.swap(delta);
  reward_.swap(reward);
  terminal_.swap(terminal);
  count_.swap(count);
}

std::string LearnedTransitionModel::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void LearnedTransitionModel::from_bytes(const std::string& bytes) {
  read_state(unpack_binary(bytes, kKind, kFormatVersion, nullptr, "bytes"));
}

void LearnedTransitionModel::save(const std::string& path) const {
  save_binary(path, kKind, kFormatVersion, write_state());
}

void LearnedTransitionModel::load(const std::string& path) { read_state(load_binary(path, kKind, kFormatVersion)); }

namespace {
// The model marker of a lookahead agent's payload.
constexpr std::uint8_t kKnownModel = 0, kLearnedModel = 1;
}  // namespace

BinaryWriter LookaheadAgent::write_state() const {
  LARA_CHECK(!in_trial_, "lookahead: cannot save during a trial (after start(), before end()): its previous "
             "decision is not saved");
  const auto* learned = dynamic_cast<const LearnedTransitionModel*>(model_.get());
  const bool known = dynamic_cast<const KnownTransitionModel*>(model_.get()) != nullptr;
  LARA_CHECK(learned != nullptr || known, "lookahead: only a KnownTransitionModel or a LearnedTransitionModel can be "
             "saved");
  BinaryWriter out;
  detail::write_box(out, observations_);
  detail::write_box(out, actions_);
  out.f64(params_.alpha);
  out.f64(params_.gamma);
  out.i64(params_.horizon);
  detail::write_search(out, params_.search);
  detail::write_rng(out, rng_);
  out.str(v_->to_bytes());
  out.u8(learned ? kLearnedModel : kKnownModel);
  if (learned) out.str(learned->to_bytes());
  return out;
}

void LookaheadAgent::read_state(BinaryReader in) {
  detail::expect_box(in, observations_, "observations");
  detail::expect_box(in, actions_, "actions");
  detail::expect_f64(in, params_.alpha, "lookahead.alpha");
  detail::expect_f64(in, params_.gamma, "lookahead.gamma");
  detail::expect_i64(in, params_.horizon, "lookahead.horizon");
  detail::expect_search(in, params_.search, "lookahead.search");
  const Rng::State rng = detail::read_rng(in);
  const std::string v_bytes = in.str("value function");
  const std::uint8_t marker = in.u8("model marker");
  if (marker != kKnownModel && marker != kLearnedModel) {
    in.fail(detail::concat("corrupt: model marker ", static_cast<int>(marker)));
  }
  std::string model_bytes;
  if (marker == kLearnedModel) model_bytes = in.str("learned model");
  in.expect_end();
  const auto* learned = dynamic_cast<const LearnedTransitionModel*>(model_.get());
  const bool known = dynamic_cast<const KnownTransitionModel*>(model_.get()) != nullptr;
  if (marker == kKnownModel && !known) {
    in.fail("model mismatch: the file's agent plans with a known model (not stored: it refers to a simulator); this "
            "agent needs a KnownTransitionModel to load it");
  }
  if (marker == kLearnedModel && learned == nullptr) {
    in.fail("model mismatch: the file holds a learned model; this agent does not have a LearnedTransitionModel");
  }
  // The model into a copy, V last (from_bytes leaves it unchanged when it throws), so that nothing
  // changes unless everything parsed. V stays the same object: the Python binding hands out
  // references to it, and the agent's lock is its lock.
  std::unique_ptr<LearnedTransitionModel> model;
  if (learned) {
    model = std::make_unique<LearnedTransitionModel>(learned->states(), learned->actions(), learned->params());
    try {
      model->from_bytes(model_bytes);
    } catch (const std::runtime_error& e) {
      in.fail(std::string("learned model: ") + e.what());
    }
  }
  try {
    v_->from_bytes(v_bytes);
  } catch (const std::runtime_error& e) {
    in.fail(std::string("value function: ") + e.what());
  }
  if (model) model_ = std::move(model);
  rng_.set_state(rng);
  in_trial_ = false;
}

std::string LookaheadAgent::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void LookaheadAgent::from_bytes(const std::string& bytes) {
  read_state(unpack_binary(bytes, kKind, kFormatVersion, nullptr, "bytes"));
}

void LookaheadAgent::save(const std::string& path) const { save_binary(path, kKind, kFormatVersion, write_state()); }

void LookaheadAgent::load(const std::string& path) { read_state(load_binary(path, kKind, kFormatVersion)); }

}  // namespace lara

LARA_REGISTRATION(agent_lookahead) {
  register_agent(AgentEntry::of<LookaheadAgentParams>(
      "lookahead",
      "looks ahead through a known or learned model and backs V(s) up on the states it visits (learning; "
      "thesis ch. 6)",
      needs_full_state, [](const LookaheadAgentParams& p, const Scenario& s, std::uint64_t seed) {
        const Environment& env = *s.environment;
        std::unique_ptr<TransitionModel> model;
        if (p.model.kind == ModelKind::Known) {
          if (const auto* fixed = s.find<NoStateReset>()) {
            throw std::invalid_argument("lookahead: model.kind = \"known\" steps a copy of the environment from the "
                                        "states it plans over, and " + fixed->why + "; use model.kind = \"learned\"");
          }
          // The model steps a scratch copy of the problem, never the trial's own environment.
          auto scratch = std::make_shared<Scenario>(s.remake());
          model = std::make_unique<KnownTransitionModel>(*scratch->environment, *scratch->task, scratch);
        } else {
          model = std::make_unique<LearnedTransitionModel>(env.state_space(), env.action_space(), p.model.learned);
        }
        auto v = make_approximator(p.approximator, env.observation_space(), derive_seed(seed, stream_id("approximator")));
        return std::make_unique<LookaheadAgent>(std::move(v), std::move(model), env.observation_space(),
                                                env.action_space(), p.planning, seed);
      }));
}
