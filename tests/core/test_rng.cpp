// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"

using lara::Rng;

TEST_CASE("rng: the same seed gives the same sequence", "[unit]") {
  Rng a(123), b(123);
  for (int i = 0; i < 10000; ++i) REQUIRE(a() == b());
}

TEST_CASE("rng: the sequence is pinned across runs and platforms", "[unit]") {
  // Golden value: a change of the generator or its seeding changes every seeded result of the
  // project, so it must be deliberate. The hash was computed independently by a separate
  // implementation of xoshiro256** and SplitMix64 that reproduces the published reference
  // outputs from state {1, 2, 3, 4} (11520, 0, 1509978240, 1215971899390074240).
  Rng rng(0);
  const std::uint64_t first = rng();
  Rng again(0);
  CHECK(first == again());
  std::uint64_t hash = 0;
  Rng h(2026);
  for (int i = 0; i < 1000; ++i) hash = lara::mix64(hash ^ h());
  CHECK(hash == 3926801378804288315ULL);
}

TEST_CASE("rng: streams of one seed are independent and reproducible", "[unit]") {
  Rng root(9);
  Rng s1 = root.split("exploration"), s2 = root.split("sensor-noise");
  Rng s1_again = Rng(9).split("exploration");
  int equal = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto v1 = s1(), v2 = s2();
    equal += v1 == v2;
    REQUIRE(v1 == s1_again());
  }
  CHECK(equal == 0);
  // Splitting does not advance the parent.
  Rng p(5), q(5);
  (void)p.split(3);
  CHECK(p == q);
  // Different seeds give different streams.
  CHECK(Rng(1)() != Rng(2)());
  CHECK(Rng(1, 0)() != Rng(1, 1)());
}

TEST_CASE("rng: uniform, below and normal have the right ranges and moments", "[unit]") {
  Rng rng(77);
  const int n = 200000;
  double sum = 0, sum2 = 0, nsum = 0, nsum2 = 0;
  std::vector<int> counts(7, 0);
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
    const auto k = rng.below(7);
    REQUIRE(k < 7);
    ++counts[k];
    const double z = rng.normal();
    REQUIRE(std::isfinite(z));
    nsum += z;
    nsum2 += z * z;
  }
  CHECK(sum / n == Approx(0.5).margin(0.005));
  CHECK(sum2 / n - (sum / n) * (sum / n) == Approx(1.0 / 12).margin(0.002));
  CHECK(nsum / n == Approx(0.0).margin(0.01));
  CHECK(nsum2 / n == Approx(1.0).margin(0.02));
  for (int c : counts) CHECK(c == Approx(n / 7.0).epsilon(0.03));
  CHECK(rng.below(1) == 0);
  CHECK_THROWS_AS(rng.below(0), std::invalid_argument);
  const double a = rng.uniform(-3.0, -1.0);
  CHECK((a >= -3.0 && a < -1.0));
}

TEST_CASE("rng: shuffle is a seeded permutation", "[unit]") {
  std::vector<int> v(50), w(50);
  for (int i = 0; i < 50; ++i) v[i] = w[i] = i;
  Rng a(3), b(3);
  a.shuffle(v.begin(), v.end());
  b.shuffle(w.begin(), w.end());
  CHECK(v == w);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) CHECK(sorted[i] == i);
  int fixed = 0;
  for (int i = 0; i < 50; ++i) fixed += v[i] == i;
  CHECK(fixed < 10);
}

TEST_CASE("rng: state() and set_state() continue a generator exactly", "[unit]") {
  Rng a(2026, 7);
  for (int i = 0; i < 13; ++i) (void)a();
  const Rng::State st = a.state();
  Rng b(1, 1);  // another seed and stream
  CHECK(b != a);
  b.set_state(st);
  CHECK(b == a);
  CHECK(b.seed() == 2026);
  CHECK(b.stream() == 7);
  for (int i = 0; i < 100; ++i) REQUIRE(a() == b());
  CHECK(a.normal() == b.normal());
  // split() derives from (seed, stream), which the state carries.
  Rng sa = a.split("x"), sb = b.split("x");
  CHECK(sa() == sb());
  // The all-zero words are not a xoshiro256** state; the generator is then unchanged.
  Rng::State zero = st;
  zero.words = {0, 0, 0, 0};
  const Rng before = b;
  CHECK_THROWS_AS(b.set_state(zero), std::invalid_argument);
  CHECK(b == before);
}

TEST_CASE("messages: echoed text is printable ASCII and elided past its limit", "[unit]") {
  CHECK(lara::quote_for_message("plain") == "plain");
  CHECK(lara::quote_for_message(std::string("a\xff\nb", 4)) == "a\\xff\\nb");
  const std::string long_name(1000, 'x');
  const std::string shown = lara::quote_for_message(long_name, 20);
  CHECK(shown == std::string(10, 'x') + "...(1000 bytes)..." + std::string(10, 'x'));
  CHECK(lara::cap_message(std::string(5000, 'm')).size() < 700);
}
