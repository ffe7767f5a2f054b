// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/active_agent.hpp"

#include <algorithm>
#include <cmath>

#include "lara/approx/case_based.hpp"
#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/learn/registry.hpp"

namespace lara {

ApproximatorSpec active_rover_approximator_default() {
  CaseBasedParams p;
  p.cases = 10000;
  p.k = 8;
  p.sigma = 0.03;
  return ApproximatorSpec{"case-based", p, {}, std::nullopt};
}

void ActiveRoverParams::validate() const { validate_params(*this); }

BoxSpace ActiveRoverAgent::value_box(const MarsRoverMission& m) {
  const auto n = static_cast<Eigen::Index>(m.sites.size());
  Eigen::VectorXd low = Eigen::VectorXd::Zero(2 + n - 1), high = Eigen::VectorXd::Ones(2 + n - 1);
  low.head<2>() = m.lower;
  high.head<2>() = m.upper;
  return BoxSpace(low, high);
}

ApproximatorSpec ActiveRoverAgent::value_spec(const MarsRoverMission& mission, const ActiveRoverParams& params) {
  ApproximatorSpec spec = params.approximator;
  if (spec.skewing.kind != SkewKind::identity || params.belief_skew == 1.0) return spec;
  const BoxSpace box = value_box(mission);
  spec.skewing.kind = SkewKind::power;
  spec.skewing.centre.assign(static_cast<std::size_t>(box.dim()), 0.0);
  spec.skewing.strength.assign(static_cast<std::size_t>(box.dim()), params.belief_skew);
  for (std::size_t i = 0; i < 2; ++i) {
    spec.skewing.centre[i] = box.low()(static_cast<Eigen::Index>(i));  // any centre: strength 1 is uniform
    spec.skewing.strength[i] = 1.0;
  }
  return spec;
}

ActiveRoverAgent::ActiveRoverAgent(const MarsRoverMission& mission, const RoverObservationLayout& layout,
                                   const ActiveRoverParams& params, std::unique_ptr<Approximator> value,
                                   std::uint64_t seed)
    : mission_(mission), layout_(layout), params_(params), value_(std::move(value)),
      beliefs_(mission, layout, SiteBeliefParams{params.contact_radius, true}), lookahead_(mission, params.lookahead),
      controller_(layout, params.schemas, Rng(seed, stream_id("noise"))), sensed_(layout.size) {
  params_.validate();
  LARA_CHECK(value_, "active-rover needs an approximator");
  const BoxSpace box = value_box(mission_);
  LARA_CHECK(value_->input_dim() == box.dim(), "active-rover: the approximator takes ", value_->input_dim(),
             " inputs, the internal state has ", box.dim());
  input_.resize(box.dim());
  const bool grid = params_.ways == KnownWays::Grid || (params_.ways == KnownWays::Auto && !mission_.obstacles.empty());
  if (grid) way_ = std::make_unique<const MarsWayMap>(mission_, params_.way_cell);
}

double ActiveRoverAgent::known(const Eigen::Vector2d& p, const Eigen::VectorXd& b) const {
  if (!way_) return complete_knowledge_energy(mission_, p, b);
  double total = 0.0;
  for (Eigen::Index k = 0; k < b.size(); ++k)
    if (b(k) > 0) total += b(k) * way_->via(static_cast<int>(k), p);
  return total;
}

void ActiveRoverAgent::input(const Eigen::Vector2d& p, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
  x.head<2>() = p;
  x.tail(x.size() - 2) = b.head(b.size() - 1);
}

double ActiveRoverAgent::value(const Eigen::Vector2d& p, const Eigen::VectorXd& b) const {
  input(p, b, input_);
  // The price of not knowing is never negative: a local linear case extrapolated below 0
  // would otherwise attract the rover to where nothing was learnt.
  return known(p, b) + std::clamp(value_->predict(input_), 0.0, params_.max_price);
}

double ActiveRoverAgent::home(const Eigen::Vector2d& p) const {
  return way_ ? way_->home(p) : straight_home_energy(mission_, p);
}

bool ActiveRoverAgent::set_learning(bool on) {
  learning_ = on;
  return true;
}

std::optional<double> ActiveRoverAgent::state_value(const ConstVectorRef& z) const {
  LARA_CHECK(z.size() == layout_.size, "active-rover: the observation has ", z.size(), " entries, expected ", layout_.size);
  const Eigen::Vector2d p(z(layout_.position), z(layout_.position + 1));
  if (beliefs_.carrying()) return home(p);
  return value(p, beliefs_.beliefs());
}

std::size_t ActiveRoverAgent::memory_size() const { return value_->size(); }

void ActiveRoverAgent::learn(const Eigen::Vector2d& p, const Eigen::VectorXd& b, double q) {
  // Real-time DP: A(s) towards the lookahead's target minus the known part of V, clipped.
  input(p, b, input_);
  value_->visit(input_);
  const double f = value_->evaluate(input_, active_);
  const double error = std::clamp(q - known(p, b), 0.0, params_.max_price) - f;
  // Normalised step: A at this state moves by alpha * error exactly, however large the
  // active set's weights (the local gradients' features grow with the distance to a case).
  double norm2 = 0.0;
  for (double w : active_.weight) norm2 += w * w;
  if (norm2 > 0) value_->update(active_, params_.alpha * error / norm2);
}

void ActiveRoverAgent::act(const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(z.size() == layout_.size, "active-rover: the observation has ", z.size(), " entries, expected ", layout_.size);
  beliefs_.update(z);
  const Eigen::Vector2d p(z(layout_.position), z(layout_.position + 1));
  const Eigen::VectorXd& b = beliefs_.beliefs();
  Eigen::Index likely = 0;
  b.maxCoeff(&likely);
  Eigen::Vector2d target = beliefs_.carrying() ? mission_.base : mission_.sites[static_cast<std::size_t>(likely)];
  double speed = mission_.max_speed;
  if (beliefs_.carrying() || b(likely) >= 1.0) {
    held_.clear();
  } else {
    const bool reported = (z.segment(layout_.detections, layout_.site_count).array() > 0.5).any();
    if (held_.due(p, reported)) {
      const MarsLookahead::Choice c = lookahead_.best(p, b, *this);
      if (std::isfinite(c.q)) {
        held_.hold(c, params_.lookahead.step, mission_.decision_interval);
        if (learning_) learn(p, b, c.q);
      } else {
        held_.clear();
      }
    }
    if (std::isfinite(held_.choice().q)) {
      target = held_.choice().to;
      speed = held_.choice().speed;
    }
    held_.advance();
  }
  drive_to(controller_, layout_, z, target, speed, sensed_, u);
}

void ActiveRoverAgent::start(const ConstVectorRef& z, VectorRef u) {
  beliefs_.reset();
  held_.clear();
  controller_.restart();
  act(z, u);
}

void ActiveRoverAgent::step(double /*reward: the lookahead's model prices energy*/, const ConstVectorRef& z, VectorRef u) {
  act(z, u);
}

void ActiveRoverAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

}  // namespace lara

LARA_REGISTRATION(agent_active_rover) {
  register_agent(AgentEntry::of<ActiveRoverParams>(
      "active-rover",
      "Mars rover: learns V over (position estimate, beliefs) and looks ahead through motion and belief dynamics, "
      "detouring to confirm or rule out sites (active learning)",
      mars_agent_requirement,
      [](const ActiveRoverParams& p, const Scenario& s, std::uint64_t seed) {
        const MarsRoverMission& mission = *s.find<MarsRoverMission>();
        auto value = make_approximator(ActiveRoverAgent::value_spec(mission, p), ActiveRoverAgent::value_box(mission),
                                       derive_seed(seed, stream_id("approximator")));
        return std::make_unique<ActiveRoverAgent>(mission, *s.find<RoverObservationLayout>(), p, std::move(value), seed);
      }));
}
