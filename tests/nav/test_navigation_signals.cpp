// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The SINS input signals D, A, R, G (navigation_signals.hpp) from scripted sensations whose
// answers are worked out by hand.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "lara/nav/navigation_signals.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The rover world's observation order (rover_world.hpp) with `rays` range rays and no sites.
// max_speed 2 m/s and a decision interval of 0.5 s make a full-speed step exactly 1 m, so the
// scripted positions below are whole numbers and the signals come out exact.
RoverObservationLayout layout_with(Eigen::Index rays) {
  RoverObservationLayout l;
  l.position = 0;
  l.heading = 2;
  l.velocity = 3;
  l.goal = 5;
  l.bump = 7;
  l.carrying = 8;
  l.rays = 9;
  l.ray_count = rays;
  l.detections = 9 + rays;
  l.site_count = 0;
  l.size = 9 + rays;
  l.rover_radius = 0.25;
  l.max_speed = 2.0;
  for (Eigen::Index i = 0; i < rays; ++i) l.ray_offsets.push_back(2 * kPi * static_cast<double>(i) / static_cast<double>(rays));
  return l;
}

constexpr double kDt = 0.5;

// A sensation at estimated position p with the goal at `goal` (world frame) and the given ranges
// (the layout's ray count of them; 5 m, free, when empty).
Eigen::VectorXd sensation(const RoverObservationLayout& l, const Eigen::Vector2d& p, const Eigen::Vector2d& goal,
                          const std::vector<double>& ranges = {}) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(l.size);
  z(l.position) = p.x();
  z(l.position + 1) = p.y();
  z(l.goal) = goal.x() - p.x();
  z(l.goal + 1) = goal.y() - p.y();
  for (Eigen::Index i = 0; i < l.ray_count; ++i) {
    z(l.rays + i) = ranges.empty() ? 5.0 : ranges[static_cast<std::size_t>(i)];
  }
  return z;
}

NavigationSignalParams window_of(int n) {
  NavigationSignalParams p;
  p.window = n;
  return p;
}

}  // namespace

TEST_CASE("navigation signals: straight at full speed gives A = 1 and R = 1", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt, window_of(4));
  tracker.begin();
  const Eigen::Vector2d far_goal(100.0, 0.0);
  for (int t = 0; t <= 8; ++t) {
    const NavigationSignals& s = tracker.update(sensation(l, Eigen::Vector2d(t, 0.0), far_goal));
    INFO("decision " << t);
    if (t == 0) {
      CHECK(s.absolute_motion == 0.0);
      CHECK(s.relative_motion == 0.0);
      CHECK(s.goal_motion == 0.0);
    } else {
      CHECK(s.absolute_motion == 1.0);
      CHECK(s.relative_motion == 1.0);
      CHECK(s.goal_motion == 1.0);  // straight at the goal: 1 m closer per metre of reach
    }
    CHECK(s.obstacle_density == 0.0);  // every ray reads 5 m
  }
  CHECK(tracker.signals().vector() == Eigen::Vector4d(0.0, 1.0, 1.0, 1.0));

  // Diagonally at full speed: steps of (0.6, 0.8), exactly 1 m long.
  tracker.begin();
  for (int t = 0; t <= 5; ++t) tracker.update(sensation(l, Eigen::Vector2d(0.6 * t, 0.8 * t), far_goal));
  CHECK(tracker.signals().absolute_motion == Approx(1.0).margin(1e-12));
  CHECK(tracker.signals().relative_motion == Approx(1.0).margin(1e-12));
  // At half speed along x: A = 1/2, R still 1.
  tracker.begin();
  for (int t = 0; t <= 6; ++t) tracker.update(sensation(l, Eigen::Vector2d(0.5 * t, 0.0), far_goal));
  CHECK(tracker.signals().absolute_motion == 0.5);
  CHECK(tracker.signals().relative_motion == 1.0);
  CHECK(tracker.signals().goal_motion == 0.5);
}

TEST_CASE("navigation signals: standing still gives A = 0, R = 0 and G = 0", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt, window_of(3));
  tracker.begin();
  for (int t = 0; t < 6; ++t) {
    const NavigationSignals& s = tracker.update(sensation(l, Eigen::Vector2d(3.0, 4.0), Eigen::Vector2d(10.0, 4.0)));
    CHECK(s.absolute_motion == 0.0);
    CHECK(s.relative_motion == 0.0);
    CHECK(s.goal_motion == 0.0);
  }
  // A jitter below a thousandth of the reach (3 steps x 1 m) is not motion: R stays 0.
  tracker.begin();
  for (int t = 0; t < 6; ++t) {
    tracker.update(sensation(l, Eigen::Vector2d(3.0 + (t % 2) * 1e-4, 4.0), Eigen::Vector2d(10.0, 4.0)));
  }
  CHECK(tracker.signals().relative_motion == 0.0);
  CHECK(tracker.signals().absolute_motion == Approx(1e-4 / 3.0).margin(1e-15));
}

TEST_CASE("navigation signals: oscillating back and forth has no net motion but a path", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  const Eigen::Vector2d goal(10.0, 0.0);
  SECTION("an even window ends where it began: A = 0 and R = 0") {
    NavigationSignalTracker tracker(l, kDt, window_of(4));
    tracker.begin();
    for (int t = 0; t <= 8; ++t) tracker.update(sensation(l, Eigen::Vector2d(t % 2, 0.0), goal));
    // x: ..., 0, 1, 0, 1, 0: net 0 over a path of 4 m.
    CHECK(tracker.signals().absolute_motion == 0.0);
    CHECK(tracker.signals().relative_motion == 0.0);
    CHECK(tracker.signals().goal_motion == 0.0);
  }
  SECTION("an odd window: net 1 m over a path of 3 m") {
    NavigationSignalTracker tracker(l, kDt, window_of(3));
    tracker.begin();
    for (int t = 0; t <= 7; ++t) tracker.update(sensation(l, Eigen::Vector2d(t % 2, 0.0), goal));
    // The window holds x = 0, 1, 0, 1 (t = 4..7): net 1, path 3, reach 3.
    CHECK(tracker.signals().absolute_motion == 1.0 / 3.0);
    CHECK(tracker.signals().relative_motion == 1.0 / 3.0);
    CHECK(tracker.signals().goal_motion == 1.0 / 3.0);  // goal distance 10 -> 9
  }
}

TEST_CASE("navigation signals: circling", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  const int n = 12;  // decisions per revolution
  const double r = 0.5 / std::sin(kPi / n);  // chord 1 m: full speed
  const auto on_circle = [&](int t) {
    return Eigen::Vector2d(r * std::cos(2 * kPi * t / n), r * std::sin(2 * kPi * t / n));
  };
  const Eigen::Vector2d centre_goal(0.0, 0.0);  // the goal at the centre: the distance never changes

  SECTION("a window of one revolution: back where it was") {
    NavigationSignalTracker tracker(l, kDt, window_of(n));
    tracker.begin();
    for (int t = 0; t <= 2 * n; ++t) tracker.update(sensation(l, on_circle(t), centre_goal));
    CHECK(tracker.signals().absolute_motion == Approx(0.0).margin(1e-12));
    CHECK(tracker.signals().relative_motion == Approx(0.0).margin(1e-12));
    CHECK(tracker.signals().goal_motion == Approx(0.0).margin(1e-12));
  }
  SECTION("a window of half a revolution: the diameter over half the polygon") {
    NavigationSignalTracker tracker(l, kDt, window_of(n / 2));
    tracker.begin();
    for (int t = 0; t <= n + 3; ++t) tracker.update(sensation(l, on_circle(t), centre_goal));
    // net = 2 r, path = (n / 2) chords of 1 m, reach = (n / 2) m.
    const double expected = 2 * r / (n / 2);
    CHECK(tracker.signals().absolute_motion == Approx(expected).epsilon(1e-12));
    CHECK(tracker.signals().relative_motion == Approx(expected).epsilon(1e-12));
    CHECK(expected == Approx(0.6440).epsilon(1e-3));  // 1 / (6 sin 15 deg), well below 1
  }
}

TEST_CASE("navigation signals: straight to the goal gives G = +1, straight away G = -1", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt, window_of(5));
  const Eigen::Vector2d goal(3.0, 24.0);
  // Towards the goal at full speed along y (the goal is straight ahead: x equal).
  tracker.begin();
  for (int t = 0; t <= 6; ++t) tracker.update(sensation(l, Eigen::Vector2d(3.0, t), goal));
  CHECK(tracker.signals().goal_motion == 1.0);
  // Straight away from it.
  tracker.begin();
  for (int t = 0; t <= 6; ++t) tracker.update(sensation(l, Eigen::Vector2d(3.0, -t), goal));
  CHECK(tracker.signals().goal_motion == -1.0);
  CHECK(tracker.signals().absolute_motion == 1.0);
  // Across, past the goal at (0, 4): from x = -3 to 3 along y = 0 at full speed. A = 1, and G
  // is the distance change only, which is small and here negative.
  tracker.begin();
  for (int t = -3; t <= 3; ++t) tracker.update(sensation(l, Eigen::Vector2d(t, 0.0), Eigen::Vector2d(0.0, 4.0)));
  // The window of 5 steps goes from x = -2 (distance sqrt 20) to x = 3 (distance 5).
  CHECK(tracker.signals().goal_motion == Approx((std::sqrt(20.0) - 5.0) / 5.0).epsilon(1e-14));
  CHECK(tracker.signals().absolute_motion == 1.0);
  // A goal vector that jumps (a teleport of the estimate) is clamped to [-1, 1].
  tracker.begin();
  tracker.update(sensation(l, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 50.0)));
  tracker.update(sensation(l, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 1.0)));
  CHECK(tracker.signals().goal_motion == 1.0);
}

TEST_CASE("navigation signals: D is the fraction of rays with clearance below density_radius", "[unit]") {
  const RoverObservationLayout l = layout_with(8);
  NavigationSignalParams p = window_of(3);
  p.density_radius = 2.0;
  NavigationSignalTracker tracker(l, kDt, p);
  tracker.begin();
  // Clearance = range - 0.25: 0.75, 1.75, 1.99 blocked; 2.0 exactly is not below; the rest free.
  const std::vector<double> ranges{1.0, 2.0, 2.24, 2.25, 2.26, 5.0, 5.0, 4.0};
  const NavigationSignals& s = tracker.update(sensation(l, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 5.0), ranges));
  CHECK(s.obstacle_density == 3.0 / 8.0);
  // D looks at the current rays only, not the window.
  tracker.update(sensation(l, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 5.0), std::vector<double>(8, 0.0)));
  CHECK(tracker.signals().obstacle_density == 1.0);
  tracker.update(sensation(l, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 5.0), std::vector<double>(8, 5.0)));
  CHECK(tracker.signals().obstacle_density == 0.0);
  // A larger density radius counts more rays: clearance below 4.5 -> ranges below 4.75.
  p.density_radius = 4.5;
  NavigationSignalTracker wide(l, kDt, p);
  CHECK(wide.update(sensation(l, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 5.0), ranges)).obstacle_density ==
        6.0 / 8.0);
  // No rays: D = 0.
  const RoverObservationLayout blind = layout_with(0);
  NavigationSignalTracker none(blind, kDt, p);
  CHECK(none.update(sensation(blind, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, 5.0))).obstacle_density == 0.0);
}

TEST_CASE("navigation signals: the window is shorter at the start of a trial", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt, window_of(4));
  tracker.begin();
  const Eigen::Vector2d goal(10.0, 0.0);
  // One full-speed step from x = 0 to 1, then standing at 1.
  const double xs[] = {0.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  // n = min(steps, 4); net = 1 while x = 0 is in the window; reach = n m.
  const double a[] = {0.0, 1.0, 1.0 / 2, 1.0 / 3, 1.0 / 4, 0.0};
  const double rel[] = {0.0, 1.0, 1.0, 1.0, 1.0, 0.0};
  for (int t = 0; t < 6; ++t) {
    const NavigationSignals& s = tracker.update(sensation(l, Eigen::Vector2d(xs[t], 0.0), goal));
    INFO("decision " << t);
    CHECK(s.absolute_motion == a[t]);
    CHECK(s.relative_motion == rel[t]);
    CHECK(s.goal_motion == a[t]);
  }
}

TEST_CASE("navigation signals: begin forgets the motion history", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt, window_of(4));
  const Eigen::Vector2d goal(50.0, 0.0);
  for (int t = 0; t <= 4; ++t) tracker.update(sensation(l, Eigen::Vector2d(t, 0.0), goal));
  REQUIRE(tracker.signals().absolute_motion == 1.0);
  tracker.begin();
  CHECK(tracker.signals().vector() == Eigen::Vector4d::Zero());
  // A new trial far away: no step is counted across the jump.
  const NavigationSignals& s = tracker.update(sensation(l, Eigen::Vector2d(30.0, 7.0), goal));
  CHECK(s.absolute_motion == 0.0);
  CHECK(s.relative_motion == 0.0);
  CHECK(s.goal_motion == 0.0);
  // The next step is measured on its own: half speed, n = 1.
  tracker.update(sensation(l, Eigen::Vector2d(30.5, 7.0), goal));
  CHECK(tracker.signals().absolute_motion == 0.5);
  CHECK(tracker.signals().relative_motion == 1.0);
  // Without begin, the jump would have counted (checked on a second tracker).
  NavigationSignalTracker no_begin(l, kDt, window_of(4));
  no_begin.update(sensation(l, Eigen::Vector2d(4.0, 0.0), goal));
  no_begin.update(sensation(l, Eigen::Vector2d(30.0, 7.0), goal));
  CHECK(no_begin.signals().absolute_motion == 1.0);  // clamped
}

TEST_CASE("navigation signals: bad sensations and parameters are refused", "[unit]") {
  const RoverObservationLayout l = layout_with(4);
  NavigationSignalTracker tracker(l, kDt);
  CHECK(tracker.params().window == 10);
  CHECK_THROWS_WITH(tracker.update(Eigen::VectorXd::Zero(l.size - 1)),
                    Contains("sensation must have 13 entries") && Contains("got 12"));
  CHECK_THROWS_AS(NavigationSignalTracker(l, 0.0), std::invalid_argument);
  CHECK_THROWS_WITH(NavigationSignalTracker(l, std::nan("")), Contains("decision_interval"));
  CHECK_THROWS_WITH(NavigationSignalTracker(l, kDt, window_of(0)), Contains("window"));
  NavigationSignalParams p;
  p.density_radius = 0.0;
  CHECK_THROWS_WITH(NavigationSignalTracker(l, kDt, p), Contains("density_radius"));
}
