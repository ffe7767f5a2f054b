// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The navigation task and the Mars-rover mission in the rover world.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "lara/core/episode.hpp"
#include "lara/learn/reactive_agent.hpp"
#include "lara/sim/rover_tasks.hpp"
#include "lara/sim/rover_world.hpp"

using namespace lara;
using Catch::Matchers::Contains;
using S = RoverStateIndex;

namespace {

RoverWorldParams noiseless() {
  RoverWorldParams p;
  p.rays.noise_stddev = 0.0;
  p.odometry.scale_stddev = 0.0;
  p.odometry.heading_drift_stddev = 0.0;
  return p;
}

// Empty 20 x 20 world: start and base at (2, 2), goal at (14, 2), two sites.
WorldLayout mission_world() {
  WorldLayout w;
  w.start = Eigen::Vector2d(2.0, 2.0);
  w.base = Disc{w.start, 1.0};
  w.goal = Eigen::Vector2d(14.0, 2.0);
  w.sites.push_back(TargetSite{Eigen::Vector2d(10.0, 4.0), 0.5, 0.3});
  w.sites.push_back(TargetSite{Eigen::Vector2d(10.0, 16.0), 0.5, 0.9});
  return w;
}

// Drives through the waypoints at full speed using the (noise-free) odometry in z.
ReactiveAgent waypoint_agent(const RoverObservationLayout& o, std::vector<Eigen::Vector2d> points) {
  auto index = std::make_shared<std::size_t>(0);
  return ReactiveAgent("waypoints", [o, points, index](const ConstVectorRef& z, VectorRef u) {
    const Eigen::Vector2d p(z(o.position), z(o.position + 1));
    while (*index + 1 < points.size() && (points[*index] - p).norm() < 0.2) ++*index;
    const Eigen::Vector2d d = points[*index] - p;
    const double n = d.norm();
    if (n > 1e-9)
      u = d * (std::min(1.0, n) / n);
    else
      u.setZero();
  });
}

}  // namespace

TEST_CASE("navigation task: start, reward terms and terminal region", "[unit][box2d]") {
  static_assert(is_task_v<NavigationTask>);
  RoverWorld env(mission_world(), noiseless());
  NavigationTaskParams p;
  NavigationTask task(env, p);
  Eigen::VectorXd x0(S::size);
  Rng rng(0);
  task.initial_state(rng, x0);
  CHECK(x0 == env.start_state());
  CHECK(task.time_limit() == 600);
  CHECK(task.goal() == Eigen::Vector2d(14.0, 2.0));

  Eigen::VectorXd x = x0, x1 = x0;
  x(S::x) = 4.0;
  x1(S::x) = 4.1;
  const Eigen::Vector2d u(1.0, 0.0);
  CHECK(task.reward(x, u, x1) == Approx(0.1 - 0.1 * 0.1));
  x1(S::collisions) = 2.0;
  CHECK(task.reward(x, u, x1) == Approx(0.1 - 0.01 - 2.0));
  CHECK_FALSE(task.is_terminal(x1));
  x1(S::x) = 13.6;  // 0.4 m from the goal
  x1(S::collisions) = 0.0;
  CHECK(task.is_terminal(x1));
  CHECK(task.reward(x, u, x1) == Approx((10.0 - 0.4) - 0.01 + 10.0));

  p.goal_radius = 0.0;
  CHECK_THROWS_WITH(NavigationTask(env, p), Contains("navigation_task.goal_radius"));
  p = NavigationTaskParams{};
  p.time_limit = 0;
  CHECK_THROWS_WITH(NavigationTask(env, p), Contains("navigation_task.time_limit") && Contains("0"));
}

TEST_CASE("navigation task: driving at the goal terminates, standing still truncates",
          "[unit][box2d]") {
  RoverWorld env(mission_world(), noiseless());
  NavigationTask task(env);
  const RoverObservationLayout o = env.observation_layout();
  ReactiveAgent straight("straight", [o](const ConstVectorRef& z, VectorRef u) {
    const Eigen::Vector2d g(z(o.goal), z(o.goal + 1));
    u = g.normalized();
  });
  Rng rng(1);
  const EpisodeResult r = run_episode(env, task, straight, rng);
  CHECK(r.outcome == Outcome::Terminated);
  // 11.5 m at 1 m/s after a 0.5 s ramp: about 120 decisions.
  CHECK(r.steps >= 118);
  CHECK(r.steps <= 122);
  // Progress 11.5 m, time penalty, goal reward.
  CHECK(r.total_reward == Approx(task.distance_to_goal(env.start_state()) -
                                 task.distance_to_goal(env.state()) - 0.01 * r.steps + 10.0));

  ReactiveAgent zero = ReactiveAgent::zero();
  const EpisodeResult still = run_episode(env, task, zero, rng);
  CHECK(still.outcome == Outcome::Truncated);
  CHECK(still.steps == 600);
  CHECK(still.total_reward == Approx(-0.01 * 600));
}

TEST_CASE("mission: the rock is picked up at its site and delivered at the base",
          "[unit][box2d]") {
  static_assert(is_task_v<RoverMissionTask>);
  RoverWorld env(mission_world(), noiseless());
  RoverMissionTaskParams p;
  p.rock_site = 1;
  RoverMissionTask task(env, p);
  const RoverObservationLayout o = env.observation_layout();
  const WorldLayout& w = env.layout();
  // Visit the empty site first, then the rock's, then come home.
  ReactiveAgent agent = waypoint_agent(o, {w.sites[0].center, w.sites[1].center, w.base.center});
  Rng rng(5);
  TrajectoryRecorder rec;
  EpisodeOptions options;
  options.recorder = &rec;
  const EpisodeResult r = run_episode(env, task, agent, rng, options);
  REQUIRE(r.outcome == Outcome::Terminated);
  CHECK(env.state()(S::rock_state) == static_cast<double>(RockState::Delivered));

  int picked = -1, delivered = -1, near_empty_site = -1, bonuses = 0;
  for (int t = 0; t <= rec.steps(); ++t) {
    const auto x = rec.state(t);
    const Eigen::Vector2d pos(x(S::x), x(S::y));
    if (near_empty_site < 0 && (pos - w.sites[0].center).norm() < 0.5) near_empty_site = t;
    if (picked < 0 && x(S::rock_state) == 1.0) picked = t;
    if (delivered < 0 && x(S::rock_state) == 2.0) delivered = t;
    CHECK(x(S::rock_site) == 1.0);
    const auto z = rec.observation(t);
    CHECK(z(o.carrying) == (x(S::rock_state) == 1.0 ? 1.0 : 0.0));
    if (t < rec.steps() && rec.reward(t) > 1.0) ++bonuses;
  }
  // The empty site was visited before the pick-up and left the rock where it was.
  REQUIRE(near_empty_site >= 0);
  REQUIRE(picked > near_empty_site);
  REQUIRE(delivered == rec.steps());
  CHECK(delivered > picked);
  // At pick-up the rover touches the rock's site: centre distance <= rover + site radius.
  const auto at_pick = rec.state(picked);
  CHECK((Eigen::Vector2d(at_pick(S::x), at_pick(S::y)) - w.sites[1].center).norm() <= 0.76);
  const auto at_drop = rec.state(delivered);
  CHECK((Eigen::Vector2d(at_drop(S::x), at_drop(S::y)) - w.base.center).norm() <= 1.26);
  CHECK(bonuses == 2);  // pick-up and delivery, each rewarded once
  CHECK(rec.reward(picked - 1) > 4.0);
  CHECK(rec.reward(delivered - 1) > 19.0);

  // The detector saw the rock on the way to its site (p(d) > 0 inside 3 m).
  int seen = 0;
  for (int t = 0; t < picked; ++t) seen += rec.observation(t)(o.detections + 1) > 0.5;
  CHECK(seen > 3);
  for (int t = 0; t <= rec.steps(); ++t) CHECK(rec.observation(t)(o.detections + 0) == 0.0);
}

TEST_CASE("mission: a site without the rock gives nothing, the time limit truncates",
          "[unit][box2d]") {
  RoverWorld env(mission_world(), noiseless());
  RoverMissionTaskParams p;
  p.rock_site = 0;
  p.time_limit = 400;
  RoverMissionTask task(env, p);
  const WorldLayout& w = env.layout();
  ReactiveAgent agent = waypoint_agent(env.observation_layout(), {w.sites[1].center, w.base.center});
  Rng rng(6);
  const EpisodeResult r = run_episode(env, task, agent, rng);
  CHECK(r.outcome == Outcome::Truncated);
  CHECK(r.steps == 400);
  CHECK(env.state()(S::rock_state) == 0.0);
  // Reward: time and energy only (about 2 x 15 m driven).
  CHECK(r.total_reward < -0.1 * 40.0);
  CHECK(r.total_reward > -0.1 * 40.0 - 0.1 * 40.0);
}

TEST_CASE("mission: the rock's site is drawn from the priors", "[unit][box2d]") {
  RoverWorld env(mission_world(), noiseless());
  RoverMissionTask task(env);
  REQUIRE(task.site_priors().size() == 2);
  CHECK(task.site_priors()[0] == Approx(0.25));
  Rng rng(8);
  Eigen::VectorXd x0(S::size);
  int first = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    task.initial_state(rng, x0);
    REQUIRE((x0(S::rock_site) == 0.0 || x0(S::rock_site) == 1.0));
    CHECK(x0(S::rock_state) == 0.0);
    first += x0(S::rock_site) == 0.0;
  }
  CHECK(std::abs(first / double(n) - 0.25) < 4 * std::sqrt(0.25 * 0.75 / n));

  WorldLayout empty = mission_world();
  empty.sites.clear();
  RoverWorld no_sites(empty);
  CHECK_THROWS_WITH(RoverMissionTask(no_sites), Contains("at least one target site"));
  RoverMissionTaskParams bad;
  bad.rock_site = 2;
  CHECK_THROWS_WITH(RoverMissionTask(env, bad), Contains("rock_site") && Contains("2"));
  WorldLayout zero_priors = mission_world();
  for (TargetSite& s : zero_priors.sites) s.prior = 0.0;
  RoverWorld zp(zero_priors);
  CHECK_THROWS_WITH(RoverMissionTask(zp), Contains("priors"));
}
