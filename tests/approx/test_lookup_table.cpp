// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "lara/approx/lookup_table.hpp"
#include "lara/core/rng.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {
LookupTableParams table(std::vector<int> resolution, double initial = 0.0) {
  LookupTableParams p;
  p.resolution = std::move(resolution);
  p.initial_value = initial;
  return p;
}
}  // namespace

TEST_CASE("lookup table: the cell equals the direct formula", "[unit]") {
  Rng rng(21);
  const BoxSpace box(Eigen::Vector3d(-1, 0, -5), Eigen::Vector3d(2, 49, 5));
  const Skewing skew({SkewMap::sigmoid(0.3, 4.0), SkewMap::identity(), SkewMap::power(0.6, 3.0)});
  const std::vector<int> n{7, 3, 11};
  const LookupTable lut(box, table(n), skew);
  int mismatches = 0;
  for (int i = 0; i < 2000; ++i) {
    Eigen::VectorXd q = box.sample(rng);
    if (i % 4 == 1) q(1) = 60.0;   // outside: clamped to the top
    if (i % 4 == 2) q = box.low();
    if (i % 4 == 3) q = box.high();
    // c_d = min(floor(u_d n_d), n_d - 1), index = sum_d c_d prod_{e<d} n_e.
    Eigen::VectorXd u(3);
    box.to_unit(box.clamped(q), u);
    skew.apply(u);
    std::uint32_t index = 0, stride = 1;
    for (int d = 0; d < 3; ++d) {
      const auto c = static_cast<std::uint32_t>(std::min(std::floor(u(d) * n[d]), n[d] - 1.0));
      index += c * stride;
      stride *= static_cast<std::uint32_t>(n[d]);
    }
    if (lut.cell(q) != index) ++mismatches;
  }
  CHECK(mismatches == 0);
  CHECK(lut.cell(box.high()) == lut.parameter_count() - 1);
  CHECK(lut.cell(box.low()) == 0);
  CHECK(lut.parameter_count() == 7 * 3 * 11);
  CHECK(lut.size() == lut.capacity());
}

TEST_CASE("lookup table: one cell with weight 1, step size 1, initial value", "[unit]") {
  LookupTable lut(BoxSpace::cube(2, 0.0, 1.0), table({4}, -1.5));
  CHECK(lut.name() == "lookup-table(4x4)");
  CHECK(lut.step_size_scale() == 1.0);
  const Eigen::Vector2d q(0.3, 0.8);
  CHECK(lut.predict(q) == -1.5);
  ActiveSet set;
  lut.active_set(q, set);
  REQUIRE(set.size() == 1);
  CHECK(set.index[0] == 1 + 3 * 4);
  CHECK(set.weight[0] == 1.0);
  lut.update(set, 4.0 - lut.predict(q));  // alpha = 1: straight to the target
  CHECK(lut.predict(q) == 4.0);
  CHECK(lut.predict(Eigen::Vector2d(0.49, 0.76)) == 4.0);  // same cell
  CHECK(lut.predict(Eigen::Vector2d(0.51, 0.8)) == -1.5);  // next cell
}

TEST_CASE("lookup table: skewing makes cells finer near the centre", "[unit]") {
  const LookupTable lut(BoxSpace::cube(1, -1.0, 1.0), table({16}), Skewing::uniform(1, SkewMap::power(0.5, 2.0)));
  const auto cells = [&](double from, double to) {
    std::set<std::uint32_t> seen;
    for (int i = 0; i <= 1000; ++i) seen.insert(lut.cell(Eigen::Matrix<double, 1, 1>(from + (to - from) * i / 1000.0)));
    return seen.size();
  };
  CHECK(cells(-0.1, 0.1) > 2 * cells(0.8, 1.0));
}

TEST_CASE("lookup table: parameters are validated, naming the field", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  CHECK_THROWS_WITH(LookupTable(box, table({3, 3, 3})), Contains("lookup_table.resolution must have 1 or 2 entries"));
  CHECK_THROWS_WITH(LookupTable(box, table({3, 0})), Contains("lookup_table.resolution entry 1 must be >= 1, got 0"));
  CHECK_THROWS_WITH(LookupTable(box, table({1 << 15})), Contains("cells"));
  CHECK_THROWS_WITH(LookupTable(box, table({4}, std::nan(""))), Contains("lookup_table.initial_value"));
  CHECK_THROWS_WITH(LookupTable(BoxSpace::cube(0, 0.0, 1.0)), Contains("input dimension"));
  CHECK_THROWS_WITH(LookupTable(box, table({4}), Skewing::identity(1)), Contains("one map per input dimension"));
}

TEST_CASE("lookup table: loading another resolution names it", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  LookupTable a(box, table({4, 5}));
  const LookupTable b(box, table({4, 6}));
  CHECK_THROWS_WITH(a.from_bytes(b.to_bytes()), Contains("shape mismatch: the file's resolution[1] is 6, this lookup table's is 5"));
  const LookupTable c(box, table({4, 5}, 1.0));
  CHECK_THROWS_WITH(a.from_bytes(c.to_bytes()), Contains("initial_value"));
}
