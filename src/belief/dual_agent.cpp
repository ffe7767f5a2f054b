// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/belief/dual_agent.hpp"

#include <algorithm>
#include <cmath>

#include "lara/core/check.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

BoxSpace DualAgent::value_box(const UnknownMassProblem& problem) {
  const BoxSpace belief = make_mass_belief(problem)->state_space();
  const Eigen::Index n = belief.dim();
  Eigen::VectorXd low(n + 1), high(n + 1);
  low << belief.low(), 0.0;
  high << belief.high(), 1.0;
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < n; ++i) names.push_back(belief.name(i));
  names.push_back("t / N");
  return BoxSpace(low, high, std::move(names));
}

KnownMassValues::KnownMassValues(const UnknownMassProblem& problem, int nodes, int masses)
    : hypotheses_(problem.mass.prior == MassPrior::Hypotheses), rule_(gauss_hermite(7)),
      horizon_(problem.task.time_limit) {
  BeliefDpParams grid;
  grid.position_nodes = grid.velocity_nodes = nodes;
  grid.belief_nodes = 2;
  UnknownMassProblem pair = problem;
  pair.mass.prior = MassPrior::Hypotheses;
  if (hypotheses_) {
    auto program = solve_hypotheses(pair, grid);
    thetas_ = {1.0 / problem.mass.light_mass, 1.0 / problem.mass.heavy_mass};
    slices_ = {{program, 1.0}, {program, 0.0}};
    return;
  }
  LARA_CHECK(masses >= 2 && masses % 2 == 0, "dual.prior_masses must be even and at least 2, got ", masses);
  const auto [theta_low, theta_high] = inverse_mass_range(problem.mass);
  for (int k = 0; k < masses; ++k) thetas_.push_back(theta_high - (theta_high - theta_low) * k / (masses - 1));
  for (int k = 0; k < masses; k += 2) {
    pair.mass.light_mass = 1.0 / thetas_[k];
    pair.mass.heavy_mass = 1.0 / thetas_[k + 1];
    auto program = solve_hypotheses(pair, grid);
    slices_.push_back({program, 1.0});
    slices_.push_back({program, 0.0});
  }
}

double KnownMassValues::slice_value(const Slice& slice, double p, double v, int t) const {
  return slice.program->value(Eigen::Vector3d(p, v, slice.belief), t);
}

double KnownMassValues::at_theta(double theta, double p, double v, int t) const {
  // thetas_ descend: find k with thetas_[k] >= theta >= thetas_[k + 1].
  const std::size_t n = thetas_.size();
  if (theta >= thetas_.front()) return slice_value(slices_.front(), p, v, t);
  if (theta <= thetas_.back()) return slice_value(slices_.back(), p, v, t);
  std::size_t k = 0;
  while (k + 2 < n && theta < thetas_[k + 1]) ++k;
  const double f = (thetas_[k] - theta) / (thetas_[k] - thetas_[k + 1]);
  return (1.0 - f) * slice_value(slices_[k], p, v, t) + f * slice_value(slices_[k + 1], p, v, t);
}

double KnownMassValues::expected(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const {
  if (t >= horizon_) return 0.0;
  if (hypotheses_) {
    const double b = std::clamp(s(2), 0.0, 1.0);
    return b * slice_value(slices_[0], s(0), s(1), t) + (1.0 - b) * slice_value(slices_[1], s(0), s(1), t);
  }
  double sum = 0.0;
  for (Eigen::Index j = 0; j < rule_.nodes.size(); ++j) {
    sum += rule_.weights(j) * at_theta(s(2) + s(3) * rule_.nodes(j), s(0), s(1), t);
  }
  return sum;
}

namespace {

// The problem whose prior the agent's belief starts from: the problem's own, or its P(light)
// replaced by DualParams::prior_light.
UnknownMassProblem planning_prior(UnknownMassProblem problem, const DualParams& params) {
  if (params.prior_light == 0.0) return problem;
  LARA_CHECK(problem.mass.prior == MassPrior::Hypotheses,
             "dual: prior_light = ", detail::format_number(params.prior_light),
             " needs the two-hypothesis prior; this problem's prior is Gaussian");
  problem.mass.prior_light = params.prior_light;
  return problem;
}

}  // namespace

DualAgent::DualAgent(const UnknownMassProblem& problem, std::unique_ptr<Approximator> v, const DualParams& params,
                     std::shared_ptr<const KnownMassValues> known)
    : problem_(problem), v_(std::move(v)), params_((validate_params(params), params)),
      belief_(make_mass_belief(planning_prior(problem, params))), rule_(gauss_legendre(params.quadrature)) {
  LARA_CHECK(v_, "dual: the value function is missing");
  learning_ = params_.learn;
  if (params_.prior_value == DualPriorValue::KnownMass) {
    LARA_CHECK(known && known->horizon() >= problem_.task.time_limit,
               "dual: prior_value = \"known-mass\" needs the known-mass optima over the time limit");
    known_ = std::move(known);
  }
  const BoxSpace box = value_box(problem_);
  LARA_CHECK(v_->input_dim() == box.dim(), "dual: V must take ", box.dim(), " inputs (p, v, belief, time), got ",
             v_->input_dim());
  forces_ = Eigen::VectorXd::LinSpaced(params_.forces, -problem_.force_bound, problem_.force_bound);
  scores_ = Eigen::VectorXd::Zero(params_.forces);
  node_weight_.resize(rule_.nodes.size());
  s_.resize(belief_->state_space().dim());
  s_next_.resize(s_.size());
  input_.resize(box.dim());
  scratch_.resize(box.dim());
}

double DualAgent::prior_at(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const {
  return known_ ? known_->expected(s, t) : 0.0;
}

double DualAgent::value_at(const Eigen::Ref<const Eigen::VectorXd>& s, int t) const {
  if (t >= problem_.task.time_limit) return 0.0;
  scratch_ << s, static_cast<double>(t) / problem_.task.time_limit;
  return v_->predict(scratch_) + prior_at(s, t);
}

double DualAgent::score(double u) {
  const MassUncertainty& m = problem_.mass;
  const double dt = problem_.decision_interval, sigma = m.velocity_noise;
  const double pb = problem_.position_bound, vb = problem_.velocity_bound;
  const DoubleIntegratorTaskParams& task = problem_.task;
  const int hold = std::min(params_.horizon, task.time_limit - t_);
  const double h = dt * u, steps = hold;
  const double action_cost = task.action_weight * u * u * dt;
  const double p0 = s_(0), v0 = s_(1);
  // Along the mean path given the summed velocity change S, v_k = v0 + k S / H and
  // p_k = p0 + Delta (k v0 + k^2 S / (2 H)): each bound of each step is an interval in S, so the
  // trial stays in the box over the hold exactly for S in [low, high].
  double low = -INFINITY, high = INFINITY;
  for (int k = 1; k <= hold; ++k) {
    const double vk = k / steps, pk = dt * k * k / (2.0 * steps), pc = p0 + dt * k * v0;
    low = std::max({low, (-vb - v0) / vk, (-pb - pc) / pk});
    high = std::min({high, (vb - v0) / vk, (pb - pc) / pk});
  }
  // The components of the predicted S: weight, mean, sd.
  struct Component {
    double weight, mean, sd;
  };
  Component parts[2];
  int count = 0;
  if (m.prior == MassPrior::Hypotheses) {
    const double b = std::clamp(s_(2), 0.0, 1.0);
    parts[count++] = {b, steps * h / m.light_mass, sigma * std::sqrt(steps)};
    parts[count++] = {1.0 - b, steps * h / m.heavy_mass, sigma * std::sqrt(steps)};
  } else {
    const double spread = steps * h * s_(3);
    parts[count++] = {1.0, steps * h * s_(2), std::sqrt(spread * spread + steps * sigma * sigma)};
  }
  constexpr double kTail = 6.0;  // standard deviations integrated on either side
  double total = 0.0;
  for (int c = 0; c < count; ++c) {
    const Component& part = parts[c];
    if (part.weight == 0.0) continue;
    const double za = std::max((low - part.mean) / part.sd, -kTail), zb = std::min((high - part.mean) / part.sd, kTail);
    // P(stay) = Phi(zb) - Phi(za); leaving is worth the exit reward (the running cost of the
    // decisions before it is left out: at most a hold's worth against the exit's 50).
    const double stay = za < zb ? 0.5 * (std::erfc(-zb / std::sqrt(2.0)) - std::erfc(-za / std::sqrt(2.0))) : 0.0;
    double expected = (1.0 - stay) * task.exit_reward;
    if (za < zb) {
      // The staying part by Gauss-Legendre on [za, zb] against the normal density, its weights
      // rescaled to sum to P(stay) exactly (a few nodes over a wide range misjudge the mass).
      double mass = 0.0;
      for (Eigen::Index j = 0; j < rule_.nodes.size(); ++j) {
        const double z = 0.5 * (za + zb) + 0.5 * (zb - za) * rule_.nodes(j);
        node_weight_(j) = rule_.weights(j) * std::exp(-0.5 * z * z);
        mass += node_weight_(j);
      }
      for (Eigen::Index j = 0; j < rule_.nodes.size(); ++j) {
        const double z = 0.5 * (za + zb) + 0.5 * (zb - za) * rule_.nodes(j);
        const double weight = stay * node_weight_(j) / mass;
        const double sum = part.mean + part.sd * z, dv = sum / steps;
        double p = p0, v = v0, rewards = 0.0;
        for (int k = 0; k < hold; ++k) {
          const double v_next = v + dv;
          rewards -= task.position_weight * p * p * dt + action_cost;
          p += dt * 0.5 * (v + v_next);
          v = v_next;
        }
        s_next_(0) = p, s_next_(1) = v;
        if (m.prior == MassPrior::Hypotheses) {
          s_next_(2) = posterior_light(s_(2), steps * h, sum, m.light_mass, m.heavy_mass, sigma * std::sqrt(steps));
        } else {
          const InverseMassBelief next = posterior_inverse_mass({s_(2), s_(3)}, steps * h, sum, sigma * std::sqrt(steps));
          s_next_(2) = next.mean, s_next_(3) = next.std;
        }
        expected += weight * (rewards + value_at(s_next_, t_ + hold));
      }
    }
    total += part.weight * expected;
  }
  return total;
}

void DualAgent::act(VectorRef u) {
  Eigen::Index best = 0;
  for (Eigen::Index a = 0; a < forces_.size(); ++a) {
    scores_(a) = score(forces_(a));
    if (scores_(a) > scores_(best)) best = a;
  }
  if (learning_) {
    // Real-time DP: V(s, t) toward the best score.
    input_ << s_, static_cast<double>(std::min(t_, problem_.task.time_limit)) / problem_.task.time_limit;
    v_->visit(input_);
    const double f = v_->evaluate(input_, active_) + prior_at(s_, t_);
    v_->update(active_, params_.alpha * v_->step_size_scale() * (scores_(best) - f));
  }
  u(0) = forces_(best);
  u_prev_ = u(0);
  ++t_;
}

void DualAgent::start(const ConstVectorRef& z, VectorRef u) {
  t_ = 0;
  in_trial_ = true;
  belief_->start(z, s_);
  act(u);
}

void DualAgent::step(double, const ConstVectorRef& z, VectorRef u) {
  belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
  act(u);
}

void DualAgent::end(double, const ConstVectorRef& z, Outcome) {
  in_trial_ = false;
  belief_->update(Eigen::VectorXd::Constant(1, u_prev_), z, s_);
}

// ---- persistence --------------------------------------------------------------------------------

namespace {

// The (key, value) rows of every field the agent plans with: the problem's but its true_mass
// (the environment's), and the agent's parameters but `learn` (only the starting value of the
// learning flag, which is saved itself) and an unset prior_light. Values are the shortest
// round-trip texts, so equal rows mean equal bits.
std::vector<ParamDoc> planning_rows(const UnknownMassProblem& problem, const DualParams& params) {
  std::vector<ParamDoc> rows;
  for (ParamDoc& row : describe_params(problem, "problem")) {
    if (row.key != "problem.true_mass") rows.push_back(std::move(row));
  }
  for (ParamDoc& row : describe_params(params, "dual")) {
    if (row.key == "dual.learn") continue;
    // Files saved before the key existed planned from the problem's prior: they have no row for
    // it, and neither does an agent that keeps that prior, so both still load.
    if (row.key == "dual.prior_light" && params.prior_light == 0.0) continue;
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

BinaryWriter DualAgent::write_state() const {
  LARA_CHECK(!in_trial_, "dual: save the agent between trials (after end()), not during one");
  BinaryWriter out;
  const std::vector<ParamDoc> rows = planning_rows(problem_, params_);
  out.u32(static_cast<std::uint32_t>(rows.size()));
  for (const ParamDoc& row : rows) {
    out.str(row.key);
    out.str(row.default_value);
  }
  out.u8(learning_ ? 1 : 0);
  out.str(v_->to_bytes());
  return out;
}

void DualAgent::read_state(BinaryReader in) {
  const std::vector<ParamDoc> rows = planning_rows(problem_, params_);
  in.expect_equal("planning field count", in.u32("planning field count"), static_cast<std::uint32_t>(rows.size()),
                  "dual agent");
  for (const ParamDoc& row : rows) {
    const std::string key = in.str("planning field name");
    in.expect_equal("planning field", key, row.key, "dual agent");
    in.expect_equal(row.key, in.str(row.key.c_str()), row.default_value, "dual agent");
  }
  const std::uint8_t flag = in.u8("learning flag");
  if (flag > 1) in.fail(detail::concat("learning flag: ", static_cast<int>(flag), " is neither 0 nor 1"));
  const std::string v_bytes = in.str("value function");
  in.expect_end();
  // V last: from_bytes leaves it unchanged when it throws, so nothing changes unless all parsed.
  try {
    v_->from_bytes(v_bytes);
  } catch (const std::runtime_error& e) {
    in.fail(std::string("value function: ") + e.what());
  }
  learning_ = flag == 1;
}

std::string DualAgent::to_bytes() const { return pack_binary(kKind, kFormatVersion, write_state()); }

void DualAgent::from_bytes(const std::string& bytes) {
  LARA_CHECK(!in_trial_, "dual: load into the agent between trials, not during one");
  read_state(unpack_binary(bytes, kKind, kFormatVersion));
}

void DualAgent::save(const std::string& path) const { save_binary(path, kKind, kFormatVersion, write_state()); }

void DualAgent::load(const std::string& path) {
  LARA_CHECK(!in_trial_, "dual: load into the agent between trials, not during one");
  read_state(load_binary(path, kKind, kFormatVersion));
}

std::optional<double> DualAgent::state_value(const ConstVectorRef& z) const {
  Eigen::VectorXd s = s_;
  s.head<2>() = z.head<2>();
  return value_at(s, t_);
}

}  // namespace lara

LARA_REGISTRATION(agent_dual) {
  lara::register_agent(lara::AgentEntry::of<lara::DualAgentParams>(
      "dual",
      "learns V over (p, v, belief, time) and looks ahead through the motion and the belief, probing where "
      "information pays (thesis ch. 6's dual learning agents)",
      lara::needs_unknown_mass, [](const lara::DualAgentParams& p, const lara::Scenario& s, std::uint64_t seed) {
        const auto& problem = *s.find<lara::UnknownMassProblem>();
        auto v = lara::make_approximator(p.approximator, lara::DualAgent::value_box(problem),
                                         lara::derive_seed(seed, lara::stream_id("approximator")));
        std::shared_ptr<const lara::KnownMassValues> known;
        if (p.planning.prior_value == lara::DualPriorValue::KnownMass) {
          known = std::make_shared<const lara::KnownMassValues>(problem, p.planning.prior_nodes, p.planning.prior_masses);
        }
        return std::make_unique<lara::DualAgent>(problem, std::move(v), p.planning, std::move(known));
      }));
}
