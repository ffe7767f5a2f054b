// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "lara/core/space.hpp"

using lara::BoxSpace;
using Catch::Matchers::Contains;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

BoxSpace pv_box() {
  return BoxSpace(Eigen::Vector2d(-1.0, -2.0), Eigen::Vector2d(1.0, 2.0), {"p", "v"});
}
}  // namespace

TEST_CASE("box space clamps each dimension to its bounds", "[unit]") {
  const BoxSpace box = pv_box();
  Eigen::VectorXd x(2);
  x << 3.0, -5.0;
  box.clamp(x);
  CHECK(x(0) == 1.0);
  CHECK(x(1) == -2.0);
  x << 0.25, 1.5;
  CHECK(box.clamped(x) == x);
  CHECK(box.contains(x));
  x << 1.0000001, 0.0;
  CHECK_FALSE(box.contains(x));
}

TEST_CASE("box space maps to the unit box and back", "[unit]") {
  const BoxSpace box = pv_box();
  Eigen::VectorXd x(2), y(2), back(2);
  x << -1.0, 2.0;
  box.to_unit(x, y);
  CHECK(y(0) == 0.0);
  CHECK(y(1) == 1.0);
  x << 0.5, -1.0;
  box.to_unit(x, y);
  CHECK(y(0) == Approx(0.75));
  CHECK(y(1) == Approx(0.25));
  box.from_unit(y, back);
  CHECK(back(0) == Approx(0.5));
  CHECK(back(1) == Approx(-1.0));
}

TEST_CASE("box space maps a degenerate dimension to the middle of the unit interval", "[unit]") {
  const BoxSpace box(Eigen::Vector2d(0.0, 3.0), Eigen::Vector2d(1.0, 3.0));
  Eigen::VectorXd y(2);
  box.to_unit(Eigen::Vector2d(0.5, 3.0), y);
  CHECK(y(1) == 0.5);
}

TEST_CASE("box space rejects NaN, infinity and a wrong dimension, naming the field", "[unit]") {
  const BoxSpace box = pv_box();
  CHECK_THROWS_WITH(box.validate(Eigen::Vector2d(0.0, kNaN), "state"),
                    Contains("state[1] must be finite") && Contains("nan"));
  CHECK_THROWS_WITH(box.validate(Eigen::Vector2d(kInf, 0.0), "state"),
                    Contains("state[0] must be finite") && Contains("inf"));
  CHECK_THROWS_WITH(box.validate(Eigen::Vector3d(0.0, 0.0, 0.0), "action"),
                    Contains("action must have 2 entries, got 3"));
  CHECK_THROWS_WITH(box.validate_inside(Eigen::Vector2d(0.0, 2.5), "start"),
                    Contains("start[1] (v) = 2.5 is outside [-2, 2]"));
  CHECK_NOTHROW(box.validate_inside(Eigen::Vector2d(1.0, -2.0), "start"));
  CHECK_FALSE(box.contains(Eigen::Vector2d(kNaN, 0.0)));
}

TEST_CASE("box space construction validates its bounds", "[unit]") {
  CHECK_THROWS_WITH(BoxSpace(Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(1.0, 0.0)),
                    Contains("low 1 exceeds high 0"));
  CHECK_THROWS_WITH(BoxSpace(Eigen::Vector2d(kNaN, 0.0), Eigen::Vector2d(1.0, 1.0)),
                    Contains("BoxSpace.low[0] must be finite"));
  CHECK_THROWS_WITH(BoxSpace(Eigen::Vector2d(0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.0)),
                    Contains("BoxSpace.high must have 2 entries, got 3"));
  CHECK_THROWS_WITH(BoxSpace(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0), {"only-one"}),
                    Contains("BoxSpace.names must have 2 entries, got 1"));
}

TEST_CASE("box space product concatenates bounds and names", "[unit]") {
  const BoxSpace u(Eigen::VectorXd::Constant(1, -3.0), Eigen::VectorXd::Constant(1, 3.0), {"u"});
  const BoxSpace joint = lara::product(pv_box(), u);
  REQUIRE(joint.dim() == 3);
  CHECK(joint.low()(2) == -3.0);
  CHECK(joint.high()(1) == 2.0);
  CHECK(joint.name(0) == "p");
  CHECK(joint.name(2) == "u");
}

TEST_CASE("box space samples stay inside and follow the seed", "[unit]") {
  const BoxSpace box = pv_box();
  lara::Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::VectorXd xa = box.sample(a);
    CHECK(box.contains(xa));
    CHECK(xa == box.sample(b));
  }
}
