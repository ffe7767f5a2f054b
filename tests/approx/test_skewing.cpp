// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "lara/approx/input_map.hpp"
#include "lara/approx/skewing.hpp"
#include "lara/core/binary_io.hpp"
#include "lara/core/rng.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {

// Every non-identity map family at several centres (including the edges) and strengths.
std::vector<SkewMap> maps() {
  std::vector<SkewMap> out;
  for (double c : {0.0, 0.2, 0.5, 0.77, 1.0}) {
    for (double p : {1.0, 1.5, 2.0, 4.0, 8.0}) out.push_back(SkewMap::power(c, p));
    for (double k : {0.01, 1.0, 5.0, 50.0, 1000.0}) out.push_back(SkewMap::sigmoid(c, k));
  }
  return out;
}

std::string describe(const SkewMap& m) {
  return std::string(to_string(m.kind())) + "(c=" + std::to_string(m.centre()) + ", s=" + std::to_string(m.strength()) + ")";
}

// Sample points of [0, 1]: a fine grid, the centre's neighbourhood and random points.
std::vector<double> points(double centre) {
  std::vector<double> xs;
  for (int i = 0; i <= 2000; ++i) xs.push_back(i / 2000.0);
  for (double h : {1e-12, 1e-9, 1e-6, 1e-3}) {
    xs.push_back(std::max(0.0, centre - h));
    xs.push_back(std::min(1.0, centre + h));
  }
  Rng rng(5);
  for (int i = 0; i < 2000; ++i) xs.push_back(rng.uniform());
  return xs;
}

}  // namespace

TEST_CASE("skewing: parameters are validated with the field and value named", "[unit]") {
  CHECK_THROWS_WITH(SkewMap::power(1.5, 2.0), Contains("skew.centre") && Contains("1.5"));
  CHECK_THROWS_WITH(SkewMap::sigmoid(-0.1, 2.0), Contains("skew.centre"));
  CHECK_THROWS_WITH(SkewMap::power(0.5, 0.5), Contains("skew.strength") && Contains("0.5"));
  CHECK_THROWS_WITH(SkewMap::power(0.5, 9.0), Contains("skew.strength"));
  CHECK_THROWS_WITH(SkewMap::sigmoid(0.5, 0.0), Contains("skew.strength"));
  CHECK_THROWS_WITH(SkewMap::sigmoid(0.5, 2000.0), Contains("skew.strength"));
  CHECK_THROWS_AS(SkewMap::sigmoid(std::nan(""), 2.0), std::invalid_argument);
  CHECK_THROWS_AS(SkewMap(SkewParams{SkewKind::identity, 0.5, std::numeric_limits<double>::infinity()}),
                  std::invalid_argument);
  CHECK_THROWS_WITH(SkewMap(SkewParams{static_cast<SkewKind>(7), 0.5, 2.0}), Contains("skew.kind"));
  CHECK_NOTHROW(SkewMap::power(0.0, 1.0));
  CHECK_NOTHROW(SkewMap::sigmoid(1.0, 1000.0));
}

TEST_CASE("skewing: the identity is the identity, clamped to [0, 1]", "[unit]") {
  const SkewMap id;
  CHECK(id.is_identity());
  CHECK(SkewMap::power(0.3, 1.0).is_identity());
  CHECK_FALSE(SkewMap::power(0.3, 1.01).is_identity());
  CHECK_FALSE(SkewMap::sigmoid(0.3, 0.01).is_identity());
  for (double x : {0.0, 0.25, 0.5, 1.0}) {
    CHECK(id.apply(x) == x);
    CHECK(id.inverse(x) == x);
    CHECK(id.derivative(x) == 1.0);
  }
  CHECK(id.apply(-3.0) == 0.0);
  CHECK(id.apply(4.0) == 1.0);
}

TEST_CASE("skewing: maps fix 0, the centre and 1, and are strictly monotone", "[unit]") {
  for (const SkewMap& m : maps()) {
    INFO(describe(m));
    CHECK(m.apply(0.0) == 0.0);
    CHECK(m.apply(1.0) == 1.0);
    CHECK(m.apply(m.centre()) == m.centre());
    CHECK(m.inverse(0.0) == 0.0);
    CHECK(m.inverse(1.0) == 1.0);
    int not_increasing = 0;
    double previous = -1.0;
    for (int i = 0; i <= 4000; ++i) {
      const double y = m.apply(i / 4000.0);
      if (!(y > previous) || y < 0.0 || y > 1.0) ++not_increasing;
      previous = y;
    }
    CHECK(not_increasing == 0);
  }
}

TEST_CASE("skewing: inverse(apply(x)) == x to 1e-12, and apply(inverse(y)) == y within its conditioning",
          "[unit]") {
  for (const SkewMap& m : maps()) {
    INFO(describe(m));
    double worst_x = 0.0, worst_y = 0.0;
    for (double x : points(m.centre())) {
      worst_x = std::max(worst_x, std::abs(m.inverse(m.apply(x)) - x));
      // y -> x -> y loses what the rounding of x, magnified by the slope s'(x), loses: bound
      // it by 1e-12 plus that (the power law's slope is unbounded at the centre).
      const double back = m.inverse(x);
      const double slope = m.derivative(back);
      const double allowed = 1e-12 + (std::isfinite(slope) ? 4.0 * slope * 1.2e-16 : 1.0);
      if (std::abs(m.apply(back) - x) > allowed) worst_y = std::max(worst_y, std::abs(m.apply(back) - x));
    }
    CHECK(worst_x <= 1e-12);
    CHECK(worst_y == 0.0);
  }
}

TEST_CASE("skewing: resolution is finer near the centre", "[unit]") {
  for (const SkewMap& m : maps()) {
    if (m.is_identity() || m.centre() == 0.0 || m.centre() == 1.0) continue;
    INFO(describe(m));
    const double c = m.centre();
    const double h = 0.02;  // one cell of width h in the skewed space
    // The width in the original space of the skewed cell next to the centre, against the
    // one at the ends.
    const double near_right = m.inverse(c + h * (1.0 - c)) - c;
    const double far_right = 1.0 - m.inverse(1.0 - h * (1.0 - c));
    const double near_left = c - m.inverse(c - h * c);
    const double far_left = m.inverse(h * c);
    CHECK(near_right < far_right);
    CHECK(near_left < far_left);
    // The slope at the centre exceeds the slope at the ends.
    CHECK(m.derivative(c) > m.derivative(0.0));
    CHECK(m.derivative(c) > m.derivative(1.0));
  }
  // Documented slopes of the sigmoid: k / asinh(k) at the centre.
  const SkewMap s = SkewMap::sigmoid(0.5, 10.0);
  CHECK(s.derivative(0.5) == Approx(10.0 / std::asinh(10.0)));
  CHECK(s.derivative(1.0) == Approx(10.0 / (std::asinh(10.0) * std::sqrt(101.0))));
  CHECK(std::isinf(SkewMap::power(0.5, 2.0).derivative(0.5)));
}

TEST_CASE("skewing: the derivative matches central differences", "[unit]") {
  for (const SkewMap& m : maps()) {
    INFO(describe(m));
    for (double x = 0.013; x < 1.0; x += 0.0917) {
      if (std::abs(x - m.centre()) < 1e-3) continue;
      const double h = 1e-7;
      const double fd = (m.apply(x + h) - m.apply(x - h)) / (2.0 * h);
      CHECK(m.derivative(x) == Approx(fd).epsilon(1e-5));
    }
  }
}

TEST_CASE("skewing: the power law and sigmoid follow their documented formulas", "[unit]") {
  const SkewMap p = SkewMap::power(0.2, 2.0);
  CHECK(p.apply(0.2 + 0.8 * 0.25) == Approx(0.2 + 0.8 * 0.5));   // u = 1/4 -> sqrt(u) = 1/2
  CHECK(p.apply(0.2 - 0.2 * 0.09) == Approx(0.2 - 0.2 * 0.3));   // u = 0.09 -> 0.3
  const SkewMap s = SkewMap::sigmoid(0.6, 3.0);
  CHECK(s.apply(0.6 + 0.4 * 0.5) == Approx(0.6 + 0.4 * std::asinh(1.5) / std::asinh(3.0)));
  CHECK(s.apply(0.6 - 0.6 * 0.5) == Approx(0.6 - 0.6 * std::asinh(1.5) / std::asinh(3.0)));
}

TEST_CASE("skewing: a Skewing applies one map per dimension and checks its dimension", "[unit]") {
  const Skewing sk({SkewMap::power(0.5, 2.0), SkewMap::identity(), SkewMap::sigmoid(0.1, 4.0)});
  CHECK(sk.dim() == 3);
  CHECK_FALSE(sk.is_identity());
  CHECK(Skewing().is_identity());
  CHECK(Skewing::identity(4).is_identity());
  Eigen::VectorXd u(3);
  u << 0.75, 0.3, 0.05;
  Eigen::VectorXd y = u;
  sk.apply(y);
  CHECK(y(0) == sk[0].apply(0.75));
  CHECK(y(1) == 0.3);
  CHECK(y(2) == sk[2].apply(0.05));
  sk.inverse(y);
  CHECK((y - u).cwiseAbs().maxCoeff() <= 1e-12);
  Eigen::VectorXd two = Eigen::VectorXd::Zero(2);
  CHECK_THROWS_WITH(sk.apply(two), Contains("3 entries"));
  CHECK(Skewing().resolved(5).dim() == 5);
  CHECK_THROWS_WITH(sk.resolved(2), Contains("one map per input dimension"));
}

TEST_CASE("skewing: binary round trip and corrupt maps", "[unit]") {
  const Skewing sk({SkewMap::power(0.25, 3.0), SkewMap::sigmoid(0.5, 7.5)});
  BinaryWriter w;
  sk.write(w);
  BinaryReader r(w.bytes(), "mem");
  CHECK(Skewing::read(r) == sk);
  BinaryWriter bad;
  bad.u32(1);
  bad.u8(1);
  bad.f64(0.5);
  bad.f64(0.5);  // a power exponent below 1
  BinaryReader rb(bad.bytes(), "mem");
  CHECK_THROWS_WITH(Skewing::read(rb), Contains("mem: corrupt skewing of dimension 0"));
}

TEST_CASE("input map: scales by the bounds, clamps, skews, and unmaps", "[unit]") {
  const BoxSpace box(Eigen::Vector2d(-2.0, 10.0), Eigen::Vector2d(2.0, 20.0));
  const InputMap map(box, Skewing({SkewMap::identity(), SkewMap::power(0.5, 2.0)}));
  double u[2];
  map.map(Eigen::Vector2d(1.0, 12.5), u);
  CHECK(u[0] == 0.75);
  CHECK(u[1] == Approx(0.5 - 0.5 * std::sqrt(0.5)));
  map.map(Eigen::Vector2d(-7.0, 99.0), u);
  CHECK(u[0] == 0.0);
  CHECK(u[1] == 1.0);
  const Eigen::VectorXd q = map.unmap(Eigen::Vector2d(0.75, 0.5 - 0.5 * std::sqrt(0.5)));
  CHECK(q(0) == Approx(1.0));
  CHECK(q(1) == Approx(12.5));
  // A degenerate dimension maps to 0.5.
  const InputMap flat(BoxSpace(Eigen::Vector2d(0.0, 3.0), Eigen::Vector2d(1.0, 3.0)), Skewing());
  flat.map(Eigen::Vector2d(0.5, 3.0), u);
  CHECK(u[1] == 0.5);
  CHECK_THROWS_WITH(InputMap(BoxSpace::cube(0, 0.0, 1.0), Skewing()), Contains("input dimension"));
  CHECK_THROWS_WITH(InputMap(BoxSpace::cube(65, 0.0, 1.0), Skewing()), Contains("input dimension"));
  CHECK_THROWS_WITH(map.validate(Eigen::Vector3d::Zero(), "thing", "predict"),
                    Contains("thing predict: q must have 2 entries, got 3"));
  CHECK_THROWS_WITH(map.validate(Eigen::Vector2d(0.0, std::nan("")), "thing", "predict"),
                    Contains("thing predict: q[1] (x[1]) must be finite, got nan"));
}
