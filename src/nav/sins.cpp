// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/nav/sins.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

void SinsParams::validate() const { validate_params(*this); }

void ParamTraits<SinsParams>::check(const SinsParams& p) {
  const auto levels = [](const std::vector<double>& v, const char* name) {
    LARA_CHECK(!v.empty() && v.size() <= 16, "sins.", name, " must hold 1 to 16 entries, got ", v.size());
    LARA_CHECK(*std::max_element(v.begin(), v.end()) > 0, "sins.", name, " needs a positive entry");
  };
  levels(p.goal_levels, "goal_levels");
  levels(p.obstacle_levels, "obstacle_levels");
  levels(p.sphere_levels, "sphere_levels");
  levels(p.noise_levels, "noise_levels");
}

std::vector<MotorSchemaParams> sins_candidates(const SinsParams& p) {
  std::vector<MotorSchemaParams> out;
  for (const double g : p.goal_levels) {
    for (const double o : p.obstacle_levels) {
      for (const double s : p.sphere_levels) {
        for (const double n : p.noise_levels) out.push_back(MotorSchemaParams{g, o, s, n, p.noise_persistence});
      }
    }
  }
  return out;
}

namespace {

CasePerceptionParams perception_params(const SinsParams& p) {
  CasePerceptionParams c = p.cases;
  if (p.inputs == SinsInputs::Current) c.window = 1;
  return c;
}

Eigen::Index input_dim(const SinsParams& p) { return p.inputs == SinsInputs::HistoryParameters ? 8 : 4; }

double largest(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

SinsAgent::SinsAgent(const RoverObservationLayout& layout, double decision_interval, const SinsParams& params,
                     std::uint64_t seed)
    : params_((params.validate(), params)),
      candidates_(sins_candidates(params_)),
      scale_(largest(params_.goal_levels), largest(params_.obstacle_levels), largest(params_.sphere_levels),
             largest(params_.noise_levels)),
      controller_(layout, candidates_.front(), Rng(seed, stream_id("noise"))),
      signals_(layout, decision_interval, params_.signals),
      perception_(input_dim(params_), 4, static_cast<int>(candidates_.size()), perception_params(params_)),
      rng_(seed, stream_id("selection")),
      dt_(decision_interval),
      layout_(layout) {}

void SinsAgent::add_reward(double task_reward, const ConstVectorRef& z) {
  if (params_.reward == SinsReward::Task) {
    reward_ += task_reward;
    return;
  }
  const double d = Eigen::Vector2d(z(layout_.goal), z(layout_.goal + 1)).norm();
  reward_ += std::max(0.0, closest_ - d) - params_.time_penalty * dt_ - params_.collision_penalty * z(layout_.bump);
  closest_ = std::min(closest_, d);
}

Eigen::VectorXd SinsAgent::normalised(int candidate) const {
  const MotorSchemaParams& m = candidates_[static_cast<std::size_t>(candidate)];
  return Eigen::Vector4d(m.goal_gain, m.obstacle_gain, m.sphere_of_influence, m.noise_gain).cwiseQuotient(scale_);
}

Eigen::VectorXd SinsAgent::input_of(const NavigationSignals& s) const {
  Eigen::VectorXd in(input_dim(params_));
  in.head<4>() = s.vector();
  if (params_.inputs == SinsInputs::HistoryParameters) {
    const MotorSchemaParams& m = controller_.params();
    in.tail<4>() = Eigen::Vector4d(m.goal_gain, m.obstacle_gain, m.sphere_of_influence, m.noise_gain).cwiseQuotient(scale_);
  }
  return in;
}

int SinsAgent::select(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::Index best = 0;
  q.maxCoeff(&best);
  if (!learning_ || params_.selection == SinsSelection::Greedy) return static_cast<int>(best);
  const auto n = static_cast<std::uint64_t>(q.size());
  if (params_.selection == SinsSelection::EpsilonGreedy) {
    if (rng_.uniform() < params_.epsilon) return static_cast<int>(rng_.below(n));
    return static_cast<int>(best);
  }
  // Boltzmann: exp((q - max) / T), drawn by inverse transform.
  const double top = q(best);
  Eigen::VectorXd w = ((q.array() - top) / params_.temperature).exp();
  double u = rng_.uniform() * w.sum();
  for (Eigen::Index a = 0; a < w.size(); ++a) {
    u -= w(a);
    if (u < 0) return static_cast<int>(a);
  }
  return static_cast<int>(best);
}

double SinsAgent::period_reward() const {
  const bool stalled = signals_.signals().absolute_motion < params_.stall_threshold;
  return reward_ - (stalled ? params_.stall_penalty : 0.0);
}

void SinsAgent::update(double target) {
  const double delta = target - perception_.values(c_, j_)(action_);
  const double h = params_.alpha_half_life;
  const double alpha = h > 0 ? params_.alpha * h / (h + static_cast<double>(trials_ - 1)) : params_.alpha;
  for (const Trace& t : traces_) perception_.values(t.c, t.j)(t.a) += alpha * delta * t.e;
}

void SinsAgent::choose(const ConstVectorRef& /*z*/) {
  const CaseMatch observed = perception_.observe(input_of(signals_.signals()), learning_);
  const int k = static_cast<int>(candidates_.size());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(k, params_.cases.initial_value);
  if (observed.case_index >= 0) {
    // An extending match has no values yet: those of the case's last position.
    const int j = std::min(observed.position, perception_.case_length(observed.case_index) - 1);
    q = perception_.values(observed.case_index, j);
  }
  const int a = select(q);
  const Eigen::VectorXd out = normalised(a);
  if (learning_) {
    switch (perception_.learn(out)) {
      case CaseEvent::Created: ++created_; break;
      case CaseEvent::Extended: ++extended_; break;
      case CaseEvent::Adapted: ++adapted_; break;
      case CaseEvent::None: break;
    }
  } else {
    perception_.record(out);
  }
  const CaseMatch& now = perception_.match();
  const int c = now.case_index;
  const int j = c >= 0 ? std::min(now.position, perception_.case_length(c) - 1) : -1;
  if (learning_ && c_ >= 0 && c >= 0) {
    update(period_reward() + params_.gamma * perception_.values(c, j)(a));
  }
  if (learning_ && c >= 0) {
    const double decay = params_.gamma * params_.lambda;
    for (Trace& t : traces_) t.e *= decay;
    traces_.erase(std::remove_if(traces_.begin(), traces_.end(),
                                 [&](const Trace& t) { return t.e < 1e-3 || (t.c == c && t.j == j && t.a == a); }),
                  traces_.end());
    traces_.push_back(Trace{c, j, a, 1.0});
    if (traces_.size() > 64) traces_.erase(traces_.begin());
  }
  c_ = c;
  j_ = j;
  action_ = a;
  reward_ = 0.0;
  age_ = 0;
  controller_.set_params(candidates_[static_cast<std::size_t>(a)]);
}

void SinsAgent::start(const ConstVectorRef& z, VectorRef u) {
  in_trial_ = true;
  ++trials_;
  learning_ = params_.learning_trials < 0 || trials_ <= params_.learning_trials;
  controller_.restart();
  signals_.begin();
  perception_.begin();
  traces_.clear();
  c_ = j_ = action_ = -1;
  reward_ = 0.0;
  closest_ = Eigen::Vector2d(z(layout_.goal), z(layout_.goal + 1)).norm();
  signals_.update(z);
  choose(z);
  controller_.act(z, u);
}

void SinsAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  add_reward(reward, z);
  signals_.update(z);
  if (++age_ >= params_.period) choose(z);
  controller_.act(z, u);
}

void SinsAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  in_trial_ = false;
  add_reward(reward, z);
  if (params_.reward == SinsReward::RecordProgress && outcome == Outcome::Terminated) reward_ += params_.goal_reward;
  signals_.update(z);
  if (!learning_ || c_ < 0) return;
  // Truncation bootstraps from the greedy value of the last position chosen at.
  const double future = outcome == Outcome::Terminated ? 0.0 : params_.gamma * perception_.values(c_, j_).maxCoeff();
  update(period_reward() + future);
  traces_.clear();
}

namespace {

void write_stream(BinaryWriter& out, const Rng::State& s) {
  for (const std::uint64_t w : s.words) out.u64(w);
  out.u64(s.seed);
  out.u64(s.stream);
}

Rng::State read_stream(BinaryReader& in, const char* what) {
  Rng::State s;
  for (std::uint64_t& w : s.words) w = in.u64(what);
  s.seed = in.u64(what);
  s.stream = in.u64(what);
  if (!Rng::valid_state(s.words)) in.fail(detail::concat(what, ": all four generator words are zero"));
  return s;
}

}  // namespace

BinaryWriter SinsAgent::write_state() const {
  LARA_CHECK(!in_trial_, "sins: save the agent between trials (after end()), not during one");
  BinaryWriter out;
  out.u32(static_cast<std::uint32_t>(candidates_.size()));
  out.i64(trials_);
  out.i64(created_);
  out.i64(extended_);
  out.i64(adapted_);
  write_stream(out, rng_.state());
  write_stream(out, controller_.noise_state());
  perception_.write(out);
  return out;
}

void SinsAgent::read_state(BinaryReader in, std::uint32_t version) {
  in.expect_equal("candidate count", in.u32("candidate count"), static_cast<std::uint32_t>(candidates_.size()),
                  "SINS agent");
  const std::int64_t trials = in.i64("trials"), created = in.i64("created"), extended = in.i64("extended"),
                     adapted = in.i64("adapted");
  if (trials < 0 || created < 0 || extended < 0 || adapted < 0) in.fail("negative trial or event counts");
  // Far beyond any run, and far enough below the type's maximum that counting on cannot overflow.
  constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;
  if (trials > kMaxCount || created > kMaxCount || extended > kMaxCount || adapted > kMaxCount) {
    in.fail(detail::concat("trial or event counts above 2^53: ", trials, ", ", created, ", ", extended, ", ", adapted));
  }
  const Rng::State selection = read_stream(in, "selection stream"), noise = read_stream(in, "noise stream");
  // The agent's format versions 1 and 2 hold the library's versions 1 and 2.
  CasePerception library = CasePerception::read(in, version);
  in.expect_end();
  in.expect_equal("input size", library.input_dim(), perception_.input_dim(), "SINS agent");
  in.expect_equal("output size", library.output_dim(), perception_.output_dim(), "SINS agent");
  in.expect_equal("values per position", library.values_per_position(), perception_.values_per_position(),
                  "SINS agent");
  // Commit: nothing below throws.
  trials_ = trials;
  created_ = created;
  extended_ = extended;
  adapted_ = adapted;
  rng_.set_state(selection);
  controller_.set_noise_state(noise);
  perception_ = std::move(library);
  traces_.clear();
}

std::string SinsAgent::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void SinsAgent::from_bytes(const std::string& bytes) {
  LARA_CHECK(!in_trial_, "sins: load into the agent between trials, not during one");
  std::uint32_t version = 0;
  BinaryReader in = unpack_binary(bytes, kKind, kFormatVersion, &version);
  read_state(std::move(in), version);
}

void SinsAgent::save(const std::string& path) const { save_binary(path, kKind, kFormatVersion, write_state()); }

void SinsAgent::load(const std::string& path) {
  LARA_CHECK(!in_trial_, "sins: load into the agent between trials, not during one");
  std::uint32_t version = 0;
  BinaryReader in = load_binary(path, kKind, kFormatVersion, &version);
  read_state(std::move(in), version);
}

}  // namespace lara

LARA_REGISTRATION(agent_sins) {
  register_agent(AgentEntry::of<SinsParams>(
      "sins",
      "the self-improving navigation system: motor schemas whose parameters case-based perception chooses by "
      "values learnt with SARSA(lambda) (thesis ch. 5)",
      rover_agent_requirement,
      [](const SinsParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<SinsAgent>(*s.find<RoverObservationLayout>(), s.environment->decision_interval(), p, seed);
      }));
}
