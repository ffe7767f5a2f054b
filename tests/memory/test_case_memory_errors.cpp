// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Bad input to the case memory: each error names the field and the value, and changes nothing.
#include <catch2/catch.hpp>

#include <limits>

#include "lara/memory/case_memory.hpp"

using lara::CaseMemory;
using lara::CaseMemoryParams;
using Catch::Matchers::Contains;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("case memory errors: bad points are rejected and change nothing", "[unit]") {
  CaseMemory<3> m;
  m.insert(1, Eigen::Vector3d(0, 0, 0));
  const std::string before = m.to_bytes();

  CHECK_THROWS_WITH(m.insert(2, Eigen::Vector2d(1, 2)), "CaseMemory::insert: point must have 3 entries, got 2");
  CHECK_THROWS_WITH(m.insert(2, Eigen::Vector3d(1, kNaN, 2)),
                    "CaseMemory::insert: point[1] must be finite, got nan in [1, nan, 2]");
  CHECK_THROWS_WITH(m.insert(2, Eigen::Vector3d(kInf, 0, 2)), Contains("point[0] must be finite, got inf"));
  CHECK_THROWS_WITH(m.insert(1, Eigen::Vector3d(1, 1, 1)),
                    "CaseMemory::insert: id 1 is already stored (move changes a stored point)");
  CHECK_THROWS_WITH(m.move(1, Eigen::Vector3d(1, 1, -kInf)), Contains("CaseMemory::move: point[2] must be finite"));
  CHECK_THROWS_WITH(m.move(1, Eigen::VectorXd::Zero(4)), "CaseMemory::move: point must have 3 entries, got 4");
  CHECK_THROWS_WITH(m.move(7, Eigen::Vector3d(1, 1, 1)), "CaseMemory::move: id 7 is not stored");
  CHECK_THROWS_WITH(m.remove(7), "CaseMemory::remove: id 7 is not stored");
  CHECK_THROWS_WITH(m.point(18446744073709551615ull), "CaseMemory::point: id 18446744073709551615 is not stored");
  CHECK_THROWS_AS(m.insert(2, Eigen::Vector2d(1, 2)), std::invalid_argument);
  CHECK(m.to_bytes() == before);
  CHECK(m.size() == 1);
  CHECK_FALSE(m.contains(2));
  CHECK_NOTHROW(m.verify_structure());
}

TEST_CASE("case memory errors: bad queries", "[unit]") {
  lara::DynamicCaseMemory m(2);
  m.insert(1, Eigen::Vector2d(0, 0));
  CHECK_THROWS_WITH(m.k_nearest(Eigen::Vector3d(0, 0, 0), 1), "CaseMemory::k_nearest: query must have 2 entries, got 3");
  CHECK_THROWS_WITH(m.k_nearest(Eigen::Vector2d(kNaN, 0), 1), Contains("CaseMemory::k_nearest: query[0] must be finite"));
  CHECK_THROWS_WITH(m.radius_search(Eigen::Vector2d(0, kInf), 1.0), Contains("CaseMemory::radius_search: query[1]"));
  CHECK_THROWS_WITH(m.radius_search(Eigen::Vector2d(0, 0), -0.5),
                    "CaseMemory::radius_search: radius must be finite and >= 0, got -0.5");
  CHECK_THROWS_WITH(m.radius_search(Eigen::Vector2d(0, 0), kNaN), Contains("radius must be finite and >= 0, got nan"));
  CHECK_THROWS_WITH(m.radius_search(Eigen::Vector2d(0, 0), kInf), Contains("got inf"));
  // An empty memory still validates its queries.
  lara::DynamicCaseMemory empty(2);
  CHECK_THROWS_AS(empty.k_nearest(Eigen::Vector3d(0, 0, 0), 1), std::invalid_argument);
  CHECK_THROWS_AS(empty.radius_search(Eigen::Vector2d(0, 0), -1.0), std::invalid_argument);
}

TEST_CASE("case memory errors: bad construction parameters name the field", "[unit]") {
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{1, 0.75, 0.5}),
                    "case_memory.leaf_size must be in [2, 1024], got 1");
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{2000, 0.75, 0.5}),
                    "case_memory.leaf_size must be in [2, 1024], got 2000");
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{8, 0.5, 0.5}), "case_memory.balance must be in (0.5, 1), got 0.5");
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{8, 1.0, 0.5}), "case_memory.balance must be in (0.5, 1), got 1");
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{8, 0.75, 0.0}),
                    "case_memory.rebuild_fraction must be > 0, got 0");
  CHECK_THROWS_WITH(CaseMemory<3>(CaseMemoryParams{8, 0.75, kInf}), Contains("rebuild_fraction must be finite"));
  CHECK_THROWS_WITH(lara::DynamicCaseMemory(0), "CaseMemory: dim must lie in [1, 1048576], got 0");
  CHECK_THROWS_WITH(CaseMemory<3>(4), "CaseMemory<3>: dim must be 3, got 4");
  CHECK_NOTHROW(CaseMemory<3>(3));
}
