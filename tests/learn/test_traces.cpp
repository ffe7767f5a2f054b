// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "lara/learn/traces.hpp"

using namespace lara;

TEST_CASE("traces: replacing keeps the largest weight, accumulating adds", "[unit]") {
  ActiveSet a;
  a.push_back(3, 1.0);
  a.push_back(5, 0.5);
  a.push_back(3, 0.25);  // a repeated index
  EligibilityTraces rep, acc;
  rep.reserve(10);
  acc.reserve(10);
  rep.mark(a, TraceKind::Replacing);
  acc.mark(a, TraceKind::Accumulating);
  CHECK(rep.trace(3) == 1.0);
  CHECK(acc.trace(3) == 1.25);
  CHECK(rep.trace(5) == 0.5);
  rep.decay(0.5, 0.0);
  acc.decay(0.5, 0.0);
  rep.mark(a, TraceKind::Replacing);
  acc.mark(a, TraceKind::Accumulating);
  CHECK(rep.trace(3) == 1.0);     // replaced, not 0.5 + 1
  CHECK(acc.trace(3) == 0.625 + 1.25);
  CHECK(rep.size() == 2);
}

TEST_CASE("traces: decay drops traces below the cut-off and keeps lookups consistent", "[unit]") {
  ActiveSet a;
  for (std::uint32_t i = 0; i < 6; ++i) a.push_back(i, 1.0 / (i + 1));
  EligibilityTraces t;
  t.reserve(4);  // grows on demand
  t.mark(a, TraceKind::Replacing);
  t.decay(0.5, 0.11);  // keeps 0.5, 0.25, 0.1667, 0.125; drops 0.1, 0.0833
  CHECK(t.size() == 4);
  CHECK(t.trace(4) == 0.0);
  CHECK(t.trace(3) == Approx(0.125));
  for (std::size_t k = 0; k < t.size(); ++k) CHECK(t.trace(t.indices()[k]) == t.values()[k]);
  t.clear();
  CHECK(t.size() == 0);
  CHECK(t.trace(0) == 0.0);
  CHECK(parse_trace_kind("accumulating") == TraceKind::Accumulating);
  CHECK_THROWS_WITH(parse_trace_kind("dutch"), Catch::Matchers::Contains("'dutch'"));
}

TEST_CASE("traces: apply_and_decay equals update, decay and drop in turn, bit for bit", "[unit]") {
  EligibilityTraces fused, plain;
  fused.reserve(64);
  plain.reserve(64);
  std::vector<double> theta_fused(64, 0.5), theta_plain(64, 0.5);
  for (int step = 0; step < 30; ++step) {
    ActiveSet a;
    for (std::uint32_t k = 0; k < 4; ++k) a.push_back((step * 7 + k * 13) % 64, 1.0 / (1 + k));
    fused.mark(a, TraceKind::Accumulating);
    plain.mark(a, TraceKind::Accumulating);
    const double alpha_delta = 0.1 * std::sin(step + 1.0);
    for (std::size_t k = 0; k < plain.size(); ++k) theta_plain[plain.indices()[k]] += alpha_delta * plain.values()[k];
    plain.decay(0.7, 0.02);
    fused.apply_and_decay(theta_fused.data(), alpha_delta, 0.7, 0.02);
    REQUIRE(fused.size() == plain.size());
    for (std::uint32_t i = 0; i < 64; ++i) REQUIRE(fused.trace(i) == plain.trace(i));
  }
  CHECK(theta_fused == theta_plain);
  CHECK(fused.size() > 0);
}
