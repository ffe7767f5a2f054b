// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world's Box2D physics: building the world, the velocity servo, stepping and the
// contact listener that counts collisions.
#include <algorithm>
#include <cmath>

#include "rover_world_impl.hpp"

namespace lara {
namespace {

using detail::kPi;
using detail::make_tag;
using detail::Tag;
using detail::tag_index;
using detail::tag_kind;

b2Vec2 to_b2(const Eigen::Vector2d& p) {
  return b2Vec2(static_cast<float>(p.x()), static_cast<float>(p.y()));
}

}  // namespace

void RoverWorld::Impl::build_world(const Eigen::VectorXd& s) {
  rover = nullptr;
  rover_fixture = nullptr;
  world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  world->SetContactListener(this);

  // One static body at the origin holds the walls, obstacles and sensor regions, so every
  // shape's world coordinates are its local ones (what the analytic caster assumes).
  b2BodyDef terrain_def;
  b2Body* terrain = world->CreateBody(&terrain_def);
  const float friction = static_cast<float>(params.rover.friction);
  const b2Vec2 corners[4] = {
      b2Vec2(static_cast<float>(layout.lower.x()), static_cast<float>(layout.lower.y())),
      b2Vec2(static_cast<float>(layout.upper.x()), static_cast<float>(layout.lower.y())),
      b2Vec2(static_cast<float>(layout.upper.x()), static_cast<float>(layout.upper.y())),
      b2Vec2(static_cast<float>(layout.lower.x()), static_cast<float>(layout.upper.y()))};
  for (int i = 0; i < 4; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(corners[i], corners[(i + 1) % 4]);
    b2FixtureDef def;
    def.shape = &edge;
    def.friction = friction;
    def.restitution = 0.0f;
    def.userData.pointer = make_tag(Tag::Wall, static_cast<std::size_t>(i));
    terrain->CreateFixture(&def);
  }
  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
    b2CircleShape circle;
    circle.m_p = to_b2(layout.obstacles[i].center);
    circle.m_radius = static_cast<float>(layout.obstacles[i].radius);
    b2FixtureDef def;
    def.shape = &circle;
    def.friction = friction;
    def.restitution = 0.0f;
    def.userData.pointer = make_tag(Tag::Obstacle, i);
    terrain->CreateFixture(&def);
  }
  for (std::size_t k = 0; k < layout.sites.size(); ++k) {
    b2CircleShape circle;
    circle.m_p = to_b2(layout.sites[k].center);
    circle.m_radius = static_cast<float>(layout.sites[k].radius);
    b2FixtureDef def;
    def.shape = &circle;
    def.isSensor = true;
    def.userData.pointer = make_tag(Tag::Site, k);
    terrain->CreateFixture(&def);
  }
  {
    b2CircleShape circle;
    circle.m_p = to_b2(layout.base.center);
    circle.m_radius = static_cast<float>(layout.base.radius);
    b2FixtureDef def;
    def.shape = &circle;
    def.isSensor = true;
    def.userData.pointer = make_tag(Tag::Base);
    terrain->CreateFixture(&def);
  }

  const RoverParams& r = params.rover;
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position.Set(static_cast<float>(s(RoverStateIndex::x)),
                   static_cast<float>(s(RoverStateIndex::y)));
  def.angle = static_cast<float>(s(RoverStateIndex::heading));
  def.linearVelocity.Set(static_cast<float>(s(RoverStateIndex::vx)),
                         static_cast<float>(s(RoverStateIndex::vy)));
  const bool holonomic = r.drive == DriveKind::Holonomic;
  def.angularVelocity = holonomic ? 0.0f : static_cast<float>(s(RoverStateIndex::omega));
  def.fixedRotation = holonomic;
  def.allowSleep = false;  // a sleeping rover would ignore a later command's first step
  rover = world->CreateBody(&def);
  b2CircleShape disc;
  disc.m_radius = static_cast<float>(r.radius);
  b2FixtureDef fixture;
  fixture.shape = &disc;
  fixture.density = static_cast<float>(r.mass / (kPi * r.radius * r.radius));
  fixture.friction = friction;
  fixture.restitution = 0.0f;
  fixture.userData.pointer = make_tag(Tag::Rover);
  rover_fixture = rover->CreateFixture(&fixture);
}

void RoverWorld::Impl::drive(const Eigen::Vector2d& u) {
  const RoverParams& r = params.rover;
  const b2Vec2 v = rover->GetLinearVelocity();
  Eigen::Vector2d target;
  if (r.drive == DriveKind::Holonomic) {
    target = u;
    const double speed = target.norm();
    if (speed > r.max_speed) target *= r.max_speed / speed;
  } else {
    const double theta = rover->GetAngle();
    target = u(0) * Eigen::Vector2d(std::cos(theta), std::sin(theta));
    const double alpha = std::clamp((u(1) - rover->GetAngularVelocity()) / h,
                                    -r.max_angular_acceleration, r.max_angular_acceleration);
    rover->ApplyTorque(static_cast<float>(rover->GetInertia() * alpha), true);
  }
  Eigen::Vector2d a = (target - Eigen::Vector2d(v.x, v.y)) / h;
  const double an = a.norm();
  if (an > r.max_acceleration) a *= r.max_acceleration / an;
  const double m = rover->GetMass();
  rover->ApplyForceToCenter(b2Vec2(static_cast<float>(m * a.x()), static_cast<float>(m * a.y())),
                            true);
}

void RoverWorld::Impl::run_substeps(const Eigen::Vector2d& u) {
  for (substep = 0; substep < params.physics.substeps; ++substep) {
    drive(u);
    world->Step(static_cast<float>(h), params.physics.velocity_iterations,
                params.physics.position_iterations);
    check_sensors();
  }
  substep = 0;
}

void RoverWorld::Impl::BeginContact(b2Contact* contact) {
  const b2Fixture* a = contact->GetFixtureA();
  const b2Fixture* b = contact->GetFixtureB();
  if (a->IsSensor() || b->IsSensor()) return;
  const b2Fixture* other = nullptr;
  if (a == rover_fixture)
    other = b;
  else if (b == rover_fixture)
    other = a;
  else
    return;
  b2WorldManifold manifold;
  contact->GetWorldManifold(&manifold);
  const b2Vec2 v = rover->GetLinearVelocity();
  CollisionEvent e;
  e.time = (static_cast<double>(steps) * params.physics.substeps + substep) * h;
  e.point = Eigen::Vector2d(manifold.points[0].x, manifold.points[0].y);
  e.impact_speed = std::abs(static_cast<double>(v.x) * manifold.normal.x +
                            static_cast<double>(v.y) * manifold.normal.y);
  e.obstacle = tag_kind(other) == Tag::Obstacle ? tag_index(other) : -1;
  events.push_back(e);
}

}  // namespace lara
