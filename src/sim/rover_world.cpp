// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Box2D rover world: construction, reset and step orchestration, and the state vector.
// The physics, sensors and mission live in rover_physics.cpp, rover_sensors.cpp and
// rover_mission.cpp over the private Impl of rover_world_impl.hpp; Box2D is included from src/
// only, so RoverWorld's header shows none of it.
#include "lara/sim/rover_world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "lara/core/check.hpp"
#include "rover_world_impl.hpp"

namespace lara {
namespace {

using detail::kPi;
using detail::kTwoPi;

constexpr double kMaxCollisions = 1e6;

}  // namespace

void RoverWorldParams::validate() const { validate_params(*this, ""); }

void ParamTraits<RoverWorldParams>::check(const RoverWorldParams& p) {
  // Box2D moves a body at most 2 m per step (b2_maxTranslation).
  LARA_CHECK(p.rover.max_speed * p.physics.decision_interval / p.physics.substeps < 2.0, "rover.max_speed ",
             p.rover.max_speed, " moves more than 2 m per physics step of ",
             p.physics.decision_interval / p.physics.substeps, " s");
}

namespace {
const RoverWorldParams& validated(const RoverWorldParams& p) {
  p.validate();
  return p;
}
}  // namespace

// ---------------------------------------------------------------------------------------------

RoverWorld::Impl::Impl(WorldLayout l, const RoverWorldParams& p)
    : layout(std::move(l)), params(validated(p)), caster(layout) {
  layout.validate(params.rover.radius);
  h = params.physics.decision_interval / params.physics.substeps;
  const double lo_v = -2.0 * params.rover.max_speed, hi_v = 2.0 * params.rover.max_speed;
  const double n_sites = static_cast<double>(layout.sites.size());
  Eigen::VectorXd lo(RoverStateIndex::size), hi(RoverStateIndex::size);
  lo << layout.lower.x(), layout.lower.y(), -4 * kPi, lo_v, lo_v, -4 * kPi, 0.0, -1.0, 0.0;
  hi << layout.upper.x(), layout.upper.y(), 4 * kPi, hi_v, hi_v, 4 * kPi, kMaxCollisions,
      n_sites - 1.0, 2.0;
  if (hi(RoverStateIndex::rock_site) < -1.0) hi(RoverStateIndex::rock_site) = -1.0;
  states = BoxSpace(lo, hi, {"x", "y", "heading", "vx", "vy", "omega", "collisions",
                             "rock_site", "rock_state"});
  const RoverParams& r = params.rover;
  if (r.drive == DriveKind::Holonomic) {
    actions = BoxSpace(Eigen::Vector2d::Constant(-r.max_speed),
                       Eigen::Vector2d::Constant(r.max_speed), {"vx_cmd", "vy_cmd"});
  } else {
    actions = BoxSpace(Eigen::Vector2d(-r.max_speed, -r.max_turn_rate),
                       Eigen::Vector2d(r.max_speed, r.max_turn_rate), {"v_cmd", "omega_cmd"});
  }

  init_sensors();

  Rng rng(0);
  Eigen::VectorXd x0 = start_state(0.0, -1);
  reset(x0, rng);
}

Eigen::VectorXd RoverWorld::Impl::start_state(double heading, int site) const {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(RoverStateIndex::size);
  s(RoverStateIndex::x) = layout.start.x();
  s(RoverStateIndex::y) = layout.start.y();
  s(RoverStateIndex::heading) = heading;
  s(RoverStateIndex::rock_site) = site;
  s(RoverStateIndex::rock_state) = static_cast<double>(RockState::OnSite);
  return s;
}

void RoverWorld::Impl::reset(const ConstVectorRef& s, Rng& rng) {
  check_vector(s, RoverStateIndex::size, "state");
  const double px = s(RoverStateIndex::x), py = s(RoverStateIndex::y);
  const double rr = params.rover.radius;
  LARA_CHECK(px - rr >= layout.lower.x() && px + rr <= layout.upper.x() &&
                 py - rr >= layout.lower.y() && py + rr <= layout.upper.y(),
             "state position (", px, ", ", py, ") must lie inside the bounds by the rover radius ",
             rr);
  const double c = s(RoverStateIndex::collisions);
  LARA_CHECK(c >= 0 && c <= kMaxCollisions && c == std::floor(c),
             "state[collisions] must be a whole number in [0, 1e6], got ", c);
  const double site = s(RoverStateIndex::rock_site);
  LARA_CHECK(site == std::floor(site) && site >= -1 &&
                 site < static_cast<double>(layout.sites.size()),
             "state[rock_site] must be -1 or a site index below ", layout.sites.size(), ", got ",
             site);
  const double rock_state = s(RoverStateIndex::rock_state);
  LARA_CHECK(rock_state == 0 || rock_state == 1 || rock_state == 2,
             "state[rock_state] must be 0 (on site), 1 (carried) or 2 (delivered), got ",
             rock_state);

  build_world(s);
  steps = 0;
  substep = 0;
  collisions_at_reset = c;
  events.clear();
  events_before_step = 0;
  rock_site = static_cast<int>(site);
  rock = static_cast<RockState>(static_cast<int>(rock_state));
  ray_rng = rng.split("rays");
  detector_rng = rng.split("detector");
  odometry_rng = rng.split("odometry");
  heading_error = 0.0;
  update_state();
  odometry << x(RoverStateIndex::x), x(RoverStateIndex::y), x(RoverStateIndex::heading);
  odometry_velocity = x.segment<2>(RoverStateIndex::vx);
}

void RoverWorld::Impl::update_state() {
  const b2Vec2 p = rover->GetPosition();
  const b2Vec2 v = rover->GetLinearVelocity();
  x(RoverStateIndex::x) = p.x;
  x(RoverStateIndex::y) = p.y;
  x(RoverStateIndex::heading) = rover->GetAngle();
  x(RoverStateIndex::vx) = v.x;
  x(RoverStateIndex::vy) = v.y;
  x(RoverStateIndex::omega) = rover->GetAngularVelocity();
  x(RoverStateIndex::collisions) =
      std::min(kMaxCollisions, collisions_at_reset + static_cast<double>(events.size()));
  x(RoverStateIndex::rock_site) = rock_site;
  x(RoverStateIndex::rock_state) = static_cast<double>(rock);
}

void RoverWorld::Impl::step(const ConstVectorRef& u_in) {
  actions.validate(u_in, "action");
  const Eigen::Vector2d u = actions.clamped(u_in);
  const double px = x(RoverStateIndex::x), py = x(RoverStateIndex::y);
  events_before_step = events.size();
  run_substeps(u);
  ++steps;
  update_state();
  update_odometry(x(RoverStateIndex::x) - px, x(RoverStateIndex::y) - py);
  if (!x.allFinite()) {
    throw std::domain_error(detail::concat("RoverWorld.step: the state became non-finite: ", format_vector(x),
                                           " under the action ", format_vector(u)));
  }
}

// ---------------------------------------------------------------------------------------------

RoverWorld::RoverWorld(WorldLayout layout, const RoverWorldParams& params)
    : impl_(std::make_unique<Impl>(std::move(layout), params)) {}
RoverWorld::~RoverWorld() = default;
RoverWorld::RoverWorld(RoverWorld&&) noexcept = default;
RoverWorld& RoverWorld::operator=(RoverWorld&&) noexcept = default;

const BoxSpace& RoverWorld::state_space() const { return impl_->states; }
const BoxSpace& RoverWorld::action_space() const { return impl_->actions; }
const BoxSpace& RoverWorld::observation_space() const { return impl_->observations; }
void RoverWorld::reset(const ConstVectorRef& x, Rng& rng) { impl_->reset(x, rng); }
const Eigen::VectorXd& RoverWorld::state() const { return impl_->x; }
void RoverWorld::step(const ConstVectorRef& u) { impl_->step(u); }
void RoverWorld::observe(VectorRef z) { impl_->observe(z); }
double RoverWorld::decision_interval() const { return impl_->params.physics.decision_interval; }

const WorldLayout& RoverWorld::layout() const noexcept { return impl_->layout; }
const RoverWorldParams& RoverWorld::params() const noexcept { return impl_->params; }
const RoverObservationLayout& RoverWorld::observation_layout() const noexcept {
  return impl_->obs;
}
Eigen::VectorXd RoverWorld::start_state(double heading, int rock_site) const {
  LARA_CHECK(std::isfinite(heading), "heading must be finite, got ", heading);
  LARA_CHECK(rock_site >= -1 && rock_site < static_cast<int>(impl_->layout.sites.size()),
             "rock_site must be -1 or a site index below ", impl_->layout.sites.size(), ", got ",
             rock_site);
  return impl_->start_state(heading, rock_site);
}

double RoverWorld::time() const noexcept {
  return static_cast<double>(impl_->steps) * impl_->params.physics.decision_interval;
}
const std::vector<CollisionEvent>& RoverWorld::collisions() const noexcept {
  return impl_->events;
}

}  // namespace lara
