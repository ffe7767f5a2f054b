// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/learn/sarsa.hpp"

#include <algorithm>
#include <limits>

#include <cmath>
#include <stdexcept>

#include "agent_io.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/core/check.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

void SarsaParams::validate() const { validate_params(*this); }

// ---- the paths of the decision loop ------------------------------------------------------------

// Q behind the virtual interface: any approximator, grid or random candidates, refinement.
struct SarsaAgent::GenericPath {
  GenericPath(Approximator& approximator, const OneStepSearch& search) : q(approximator) {
    q_in.resize(q.input_dim());
    q_sa.resize(q.input_dim());
    active.reserve(q.max_active_size());
    if (search.params().candidates == CandidateKind::Grid) grid = q.prepare_tails(search.candidates());
  }

  double choose(OneStepSearch& search, Rng& rng, const ConstVectorRef& z, VectorRef u, bool explore) {
    const Eigen::Index nz = z.size();
    q_in.head(nz) = z;
    return search.select_batched(
        [this, &z](const Eigen::MatrixXd& candidates, double* values) {
          if (grid) {
            q.predict_prepared(z, *grid, values);
          } else {
            q.predict_tails(z, candidates, values);
          }
        },
        [this, nz](const Eigen::Ref<const Eigen::VectorXd>& cand) {
          q_in.tail(q_in.size() - nz) = cand;
          return q.predict(q_in);
        },
        rng, u, explore);
  }
  // The pair (z, u): validated and mapped once for the visit, its active set and its value;
  // mapped also when not learning (set_learning(true) may come next). Its value is taken with
  // the active set: Q does not change between here and the TD error that uses it (the next
  // step's search only reads Q), so it is the value that error would otherwise recompute.
  void begin_pair(const ConstVectorRef& z, const ConstVectorRef& u, bool learning, EligibilityTraces& traces,
                  TraceKind kind) {
    q_sa << z, u;
    q.map_input(q_sa, u_sa);
    has_value = learning;
    if (!learning) return;
    value = q.visit_evaluate_mapped(u_sa, active);
    traces.mark(active, kind);
  }
  double pair_value() const { return has_value ? value : q.predict_mapped(u_sa); }
  double* linear_parameters() noexcept { return q.linear_parameters(); }

  Approximator& q;
  std::unique_ptr<PreparedTails> grid;  // the fixed grid of candidates, prepared for q
  Eigen::VectorXd q_in;                 // scratch [z; u] for the refinement
  Eigen::VectorXd q_sa;                 // the current pair (s, u)
  UnitPoint u_sa;                       // q_sa mapped by q
  ActiveSet active;
  double value = 0.0;                   // Q(u_sa), when has_value
  bool has_value = false;
};

// A dense CMAC over a fixed grid of candidates, refinement off. The scoring keeps the head's
// share of every tiling's key (TileCoder::head_keys) and the chosen column, so the pair's T
// tiles are base[t] + share(t, chosen): the integers tiles_unit() would compute, without
// mapping the pair again. Its value sums the same parameters in the same (tiling) order as
// predict_unit, so every number equals GenericPath's bit for bit.
struct SarsaAgent::DenseCmacPath {
  static bool applies(const Approximator& q, const ActionSearchParams& search) {
    const auto* cmac = dynamic_cast<const Cmac*>(&q);
    return cmac != nullptr && !cmac->coder().hashed() && search.candidates == CandidateKind::Grid &&
           search.refine_iterations == 0;
  }

  DenseCmacPath(Cmac& q, const OneStepSearch& search, Eigen::Index head)
      : cmac(q), coder(q.coder()), head_dim(head), count(search.candidate_count()),
        shares(static_cast<std::size_t>(coder.tilings()) * static_cast<std::size_t>(search.candidate_count())) {
    coder.tail_key_shares(head_dim, search.candidates(), shares.data());
  }

  double choose(OneStepSearch& search, Rng& rng, const ConstVectorRef& z, VectorRef u, bool explore) {
    const InputMap& map = coder.input_map();
    for (Eigen::Index d = 0; d < head_dim; ++d) u_head[d] = map.map_coord(d, z(d));
    coder.head_keys(u_head, head_dim, base);
    const double value = search.select_batched(
        [this](const Eigen::MatrixXd& /*candidates*/, double* values) {
          coder.predict_keyed(base, shares.data(), count, values);
        },
        [this](const Eigen::Ref<const Eigen::VectorXd>& cand) {  // unused: no refinement
          double point[kMaxInputDim];
          for (Eigen::Index d = 0; d < head_dim; ++d) point[d] = u_head[d];
          for (Eigen::Index d = head_dim; d < coder.dim(); ++d) point[d] = coder.input_map().map_coord(d, cand(d - head_dim));
          return coder.predict_unit(point);
        },
        rng, u, explore);
    chosen = search.last_choice();
    return value;
  }
  void begin_pair(const ConstVectorRef& /*z*/, const ConstVectorRef& /*u*/, bool learning, EligibilityTraces& traces,
                  TraceKind kind) {
    LARA_ASSERT(chosen >= 0);  // a grid candidate: applies() rules out the refinement
    const int tilings = coder.tilings();
    const auto column = static_cast<std::size_t>(chosen);
    for (int t = 0; t < tilings; ++t) {
      pair[t] = static_cast<std::uint32_t>(base[t] + shares[static_cast<std::size_t>(t) * static_cast<std::size_t>(count) + column]);
    }
    if (!learning) return;
    switch (tilings) {  // unrolled for the common tiling counts
      case 8: return traces.mark_ones_n<8>(pair, 8, kind);
      case 16: return traces.mark_ones_n<16>(pair, 16, kind);
      default: return traces.mark_ones(pair, static_cast<std::size_t>(tilings), kind);
    }
  }
  double pair_value() const noexcept {
    const double* theta = coder.parameters().data();
    double sum = 0.0;
    for (int t = 0; t < coder.tilings(); ++t) sum += theta[pair[t]];
    return sum;
  }
  double* linear_parameters() noexcept { return cmac.linear_parameters(); }

  Cmac& cmac;
  const TileCoder<Eigen::Dynamic>& coder;
  Eigen::Index head_dim, count;
  std::vector<std::uint64_t> shares;  // share(t, j) at [t * count + j]
  double u_head[kMaxInputDim] = {};
  std::uint64_t base[TileCoderBase::kMaxTilings] = {};
  std::uint32_t pair[TileCoderBase::kMaxTilings] = {};  // the current pair's tiles
  int chosen = 0;
};

template <class F>
decltype(auto) SarsaAgent::on_path(F&& f) {
  if (cmac_) return f(*cmac_);
  return f(*generic_);
}

SarsaAgent::SarsaAgent(std::unique_ptr<Approximator> q, BoxSpace observations, BoxSpace actions,
                       const SarsaParams& params, std::uint64_t seed, Loop loop)
    : q_(std::move(q)), observations_(std::move(observations)), actions_(std::move(actions)),
      params_(params), search_(actions_, params.search), rng_(seed, stream_id("sarsa")) {
  params_.validate();
  LARA_CHECK(q_ != nullptr, "sarsa: the approximator is missing");
  const Eigen::Index n = observations_.dim() + actions_.dim();
  LARA_CHECK(q_->input_dim() == n, "sarsa: the approximator takes ", q_->input_dim(),
             " inputs; observations (", observations_.dim(), ") + actions (", actions_.dim(), ") need ", n);
  u_next_.resize(actions_.dim());
  if (loop == Loop::Compiled && DenseCmacPath::applies(*q_, params_.search)) {
    cmac_ = std::make_unique<DenseCmacPath>(static_cast<Cmac&>(*q_), search_, observations_.dim());
  } else {
    generic_ = std::make_unique<GenericPath>(*q_, search_);
  }
  traces_.reserve(q_->parameter_count());
}

SarsaAgent::~SarsaAgent() = default;
// The paths refer to *q_, which a move leaves where it is.
SarsaAgent::SarsaAgent(SarsaAgent&&) = default;
SarsaAgent& SarsaAgent::operator=(SarsaAgent&&) = default;

double SarsaAgent::value(const ConstVectorRef& z, const ConstVectorRef& u) const {
  Eigen::VectorXd q(q_->input_dim());
  q << z, u;
  return q_->predict(q);
}

template <class Path>
double SarsaAgent::choose_on(Path& path, const ConstVectorRef& z, VectorRef u, bool explore) {
  observations_.validate(z, "observation");
  return path.choose(search_, rng_, z, u, explore);
}

double SarsaAgent::greedy_action(const ConstVectorRef& z, VectorRef u) {
  return on_path([&](auto& path) { return choose_on(path, z, u, false); });
}

double SarsaAgent::scheduled_alpha() const noexcept {
  const double t = static_cast<double>(learning_trials_);
  return params_.alpha_decay > 0.0 ? params_.alpha * params_.alpha_decay / (params_.alpha_decay + t) : params_.alpha;
}

double SarsaAgent::current_alpha() const noexcept { return in_trial_ ? alpha_ : scheduled_alpha(); }

void SarsaAgent::begin_trial() {
  traces_.clear();
  in_trial_ = true;
  // The schedules change between trials only (a trial's updates share one step size).
  alpha_ = scheduled_alpha();
  if (params_.exploration_half_life > 0.0) {
    search_.set_exploration_scale(
        std::exp2(-static_cast<double>(learning_trials_) / params_.exploration_half_life));
  }
}

template <class Path>
void SarsaAgent::start_on(Path& path, const ConstVectorRef& z, VectorRef u) {
  begin_trial();
  choose_on(path, z, u, learning_);
  path.begin_pair(z, u, learning_, traces_, params_.traces);
}

template <class Path>
void SarsaAgent::step_on(Path& path, double reward, const ConstVectorRef& z, VectorRef u) {
  const double q_next = choose_on(path, z, u, learning_);
  if (learning_) {
    // Q(s, u) with the parameters as they are now (earlier updates may have moved it).
    const double delta = reward + params_.gamma * q_next - path.pair_value();
    const double alpha_delta = alpha_ * q_->step_size_scale() * delta;
    const double factor = params_.gamma * params_.lambda;
    if (double* theta = path.linear_parameters()) {
      // The traces' indices come from q_'s own active sets, so only the increment needs the
      // check update() would make.
      LARA_CHECK(std::isfinite(alpha_delta), "sarsa: the TD update is not finite (delta = ", delta, ")");
      traces_.apply_and_decay(theta, alpha_delta, factor, params_.trace_cutoff);
    } else {
      q_->update(traces_.indices(), traces_.values(), traces_.size(), alpha_delta);
      traces_.decay(factor, params_.trace_cutoff);
    }
  }
  path.begin_pair(z, u, learning_, traces_, params_.traces);
}

template <class Path>
void SarsaAgent::end_on(Path& path, double reward, const ConstVectorRef& z, Outcome outcome) {
  in_trial_ = false;
  if (!learning_) return;
  ++learning_trials_;
  double target = reward;
  if (outcome == Outcome::Truncated) {
    // The time limit is not part of the task's state: the last state keeps its value.
    target += params_.gamma * choose_on(path, z, u_next_, true);
  }
  q_->update(traces_.indices(), traces_.values(), traces_.size(),
             alpha_ * q_->step_size_scale() * (target - path.pair_value()));
  traces_.clear();
}

void SarsaAgent::start(const ConstVectorRef& z, VectorRef u) {
  on_path([&](auto& path) { start_on(path, z, u); });
}

void SarsaAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(in_trial_, "sarsa: step() before start() of a trial (or after its end())");
  on_path([&](auto& path) { step_on(path, reward, z, u); });
}

void SarsaAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  LARA_CHECK(in_trial_, "sarsa: end() before start() of a trial (or after its end())");
  on_path([&](auto& path) { end_on(path, reward, z, outcome); });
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
