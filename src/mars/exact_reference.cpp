// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/mars/exact_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/solution_cache.hpp"
#include "lara/learn/registry.hpp"
#include "lara/mars/automata.hpp"

namespace lara {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// p > 0 ? p v : 0, so that an impossible branch with an unreachable (infinite) value adds 0.
double term(double p, double v) { return p > 0 ? p * v : 0.0; }

}  // namespace

void MarsReferenceParams::validate() const { validate_params(*this); }

std::string mars_reference_requirement(const MarsRoverMission& m) {
  if (m.sites.size() != 2) return detail::concat("needs exactly two sites, the mission has ", m.sites.size());
  if (m.detector.curve != DetectionCurve::Quadratic || m.detector.false_positive != 0.0)
    return "needs a detector without false reports (detector.curve = \"quadratic\", detector.false_positive = 0)";
  return "";
}

MarsExactReference::MarsExactReference(const MarsRoverMission& mission, const Eigen::Vector2d& start,
                                       const MarsReferenceParams& params)
    : mission_(mission), params_(params), way_([&] {
        params.validate();
        if (const std::string why = mars_reference_requirement(mission); !why.empty())
          throw std::invalid_argument("the exact reference " + why);
        return MarsWayMap(mission, params.cell);
      }()) {
  const double dt = mission_.decision_interval;
  moves_.assign(static_cast<std::size_t>(way_.nodes()), {});
  for (int a = 0; a < way_.nodes(); ++a) {
    const Eigen::Vector2d p = way_.position(a);
    for (const MarsWayMap::Move& m : way_.moves(a)) {
      const Eigen::Vector2d q = way_.position(m.to);
      for (int level = 1; level <= params_.speed_levels; ++level) {
        const double v = level == params_.speed_levels ? mission_.max_speed : mission_.max_speed * level / params_.speed_levels;
        Transition t{m.to, mission_.energy_per_metre * m.length + mission_.energy_per_second * m.length / v, v, 1.0, 1.0};
        const int looks = static_cast<int>(std::floor(m.length / (v * dt) + 1e-9));
        for (int l = 1; l <= looks; ++l) {
          const Eigen::Vector2d x = p + (q - p) * (l * v * dt / m.length);
          t.silent0 *= 1.0 - detection_probability(mission_.detector, (x - mission_.sites[0]).norm());
          t.silent1 *= 1.0 - detection_probability(mission_.detector, (x - mission_.sites[1]).norm());
        }
        moves_[static_cast<std::size_t>(a)].push_back(t);
      }
    }
  }
  start_ = way_.nearest(start);
  prior_ = mission_.priors[0] / (mission_.priors[0] + mission_.priors[1]);
  LARA_CHECK(std::isfinite(way_.via_at(0, start_)) && std::isfinite(way_.via_at(1, start_)),
             "the exact reference finds no way from the start to both sites and the base at reference.cell ",
             detail::format_number(params_.cell));
  solve();
}

double MarsExactReference::interpolate(int node, double b) const {
  const int points = params_.belief_points;
  const double x = std::clamp(b, 0.0, 1.0) * (points - 1);
  const int i = std::min(static_cast<int>(x), points - 2);
  const double w = x - i;
  const double* v = value_.data() + static_cast<std::size_t>(node) * points;
  return (1.0 - w) * v[i] + w * v[i + 1];
}

double MarsExactReference::continuation(int node, double b) const {
  switch (way_.touched(node)) {
    case 0: return term(b, way_.home_at(node)) + term(1.0 - b, way_.via_at(1, node));
    case 1: return term(1.0 - b, way_.home_at(node)) + term(b, way_.via_at(0, node));
    default: return interpolate(node, b);
  }
}

double MarsExactReference::q_value(const Transition& t, double b) const {
  const double found0 = b * (1.0 - t.silent0), found1 = (1.0 - b) * (1.0 - t.silent1);
  const double silent = b * t.silent0 + (1.0 - b) * t.silent1;
  double q = t.cost + term(found0, way_.via_at(0, t.to)) + term(found1, way_.via_at(1, t.to));
  if (silent > 0) q += silent * continuation(t.to, b * t.silent0 / silent);
  return q;
}

void MarsExactReference::solve() {
  const int points = params_.belief_points;
  const auto n = static_cast<std::size_t>(way_.nodes());
  value_.assign(n * static_cast<std::size_t>(points), kInf);
  for (std::size_t a = 0; a < n; ++a) {
    for (int i = 0; i < points; ++i) {
      const double b = static_cast<double>(i) / (points - 1);
      // The full-information value, a lower bound: value iteration rises from it.
      value_[a * points + i] = term(b, way_.via_at(0, static_cast<int>(a))) + term(1.0 - b, way_.via_at(1, static_cast<int>(a)));
    }
  }
  for (sweeps_ = 1; sweeps_ <= params_.max_sweeps; ++sweeps_) {
    double change = 0.0;
    // Alternate the sweep's direction so that values travel both ways along the grid.
    const bool forward = sweeps_ % 2 == 1;
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t a = forward ? step : n - 1 - step;
      if (!std::isfinite(value_[a * points]) || !std::isfinite(value_[a * points + points - 1])) continue;
      for (int i = 1; i < points - 1; ++i) {
        const double b = static_cast<double>(i) / (points - 1);
        double best = kInf;
        for (const Transition& t : moves_[a]) best = std::min(best, q_value(t, b));
        double& v = value_[a * points + i];
        if (std::isfinite(best)) change = std::max(change, std::abs(best - v));
        v = best;
      }
    }
    if (change <= params_.tolerance) return;
  }
  throw std::runtime_error(detail::concat("the exact reference did not converge within reference.max_sweeps = ",
                                          params_.max_sweeps, " sweeps"));
}

double MarsExactReference::expected_energy() const { return interpolate(start_, prior_); }

double MarsExactReference::expected_energy(const Eigen::Vector2d& position, double b) const {
  return interpolate(way_.nearest(position), b);
}

double MarsExactReference::known_energy(int site, const Eigen::Vector2d& position) const {
  LARA_CHECK(site >= -1 && site <= 1, "known_energy: site must be 0, 1 or -1 (the base), got ", site);
  const int node = way_.nearest(position);
  return site < 0 ? way_.home_at(node) : way_.via_at(site, node);
}

double MarsExactReference::value(const Eigen::Vector2d& position, const Eigen::VectorXd& b) const {
  LARA_CHECK(b.size() == 2, "the exact reference's value takes beliefs over 2 sites, got ", b.size());
  return way_.bilinear(position, [&](int node) { return interpolate(node, b(0)); });
}

double MarsExactReference::home(const Eigen::Vector2d& position) const { return way_.home(position); }

void MarsDpAgentParams::validate() const { validate_params(*this); }

MarsDpAgent::MarsDpAgent(std::shared_ptr<const MarsExactReference> reference, const MarsRoverMission& mission,
                         const RoverObservationLayout& layout, const MarsDpAgentParams& params, std::uint64_t seed)
    : reference_(std::move(reference)), mission_(mission), layout_(layout), params_(params),
      beliefs_(mission, layout, SiteBeliefParams{params.contact_radius, true}), lookahead_(mission, params.lookahead),
      controller_(layout, params.schemas, Rng(seed, stream_id("noise"))), sensed_(layout.size) {
  params_.validate();
}

void MarsDpAgent::act(const ConstVectorRef& z, VectorRef u) {
  LARA_CHECK(z.size() == layout_.size, "mars-dp: the observation has ", z.size(), " entries, expected ", layout_.size);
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
      const MarsLookahead::Choice c = lookahead_.best(p, b, *reference_);
      if (std::isfinite(c.q)) held_.hold(c, params_.lookahead.step, mission_.decision_interval);
      else held_.clear();
    }
    if (std::isfinite(held_.choice().q)) {
      target = held_.choice().to;
      speed = held_.choice().speed;
    }
    held_.advance();
  }
  drive_to(controller_, layout_, z, target, speed, sensed_, u);
}

void MarsDpAgent::start(const ConstVectorRef& z, VectorRef u) {
  beliefs_.reset();
  held_.clear();
  controller_.restart();
  act(z, u);
}

void MarsDpAgent::step(double /*reward*/, const ConstVectorRef& z, VectorRef u) { act(z, u); }

void MarsDpAgent::end(double /*reward*/, const ConstVectorRef& /*z*/, Outcome /*outcome*/) {}

std::shared_ptr<const MarsExactReference> shared_mars_reference(const Scenario& s, const MarsReferenceParams& p) {
  const MarsRoverMission* mission = s.find<MarsRoverMission>();
  LARA_CHECK(mission, "the exact reference needs the Mars-rover mission (problem mars-rover)");
  LARA_CHECK(s.config, "the exact reference needs a scenario made by make_problem (its configuration is the cache key)");
  static SolutionCache<MarsExactReference> cache;
  return cache.get(s.config->canonical + " " + format_params(p), [&] {
    const Eigen::VectorXd x0 = [&] {
      Scenario scratch = s.remake();
      Eigen::VectorXd x(scratch.environment->state_space().dim());
      Rng rng(0);
      scratch.task->initial_state(rng, x);
      return x;
    }();
    return std::make_shared<const MarsExactReference>(*mission, Eigen::Vector2d(x0(RoverStateIndex::x), x0(RoverStateIndex::y)), p);
  });
}

}  // namespace lara

LARA_REGISTRATION(agent_mars_dp) {
  register_agent(AgentEntry::of<MarsDpAgentParams>(
      "mars-dp",
      "Mars rover: the exact reference's optimal policy over a grid of positions and beliefs (two sites, no false "
      "reports)",
      [](const Scenario& s) {
        if (std::string why = mars_agent_requirement(s); !why.empty()) return why;
        return mars_reference_requirement(*s.find<MarsRoverMission>());
      },
      [](const MarsDpAgentParams& p, const Scenario& s, std::uint64_t seed) {
        return std::make_unique<MarsDpAgent>(shared_mars_reference(s, p.reference), *s.find<MarsRoverMission>(),
                                             *s.find<RoverObservationLayout>(), p, seed);
      }));
}
