// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// A seedable random number generator with independent streams (SPEC section 1: everything
/// random takes an explicit seed; the same seed gives bit-identical results in C++ and Python).
///
/// The generator is xoshiro256** (period 2^256 - 1), seeded through SplitMix64 from a
/// (seed, stream) pair, so that each component (exploration, sensor noise, start states, ...)
/// draws from its own stream and adding draws in one never shifts another. The distributions
/// are implemented here rather than taken from <random>, whose algorithms differ between
/// standard libraries; the numbers are therefore the same on every platform with IEEE doubles.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

namespace lara {

/// Mixes a 64-bit value (SplitMix64's finaliser); a good hash for seed derivation.
constexpr std::uint64_t mix64(std::uint64_t z) noexcept {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Derives the seed of sub-stream `stream` of `base`; used for per-replication seeds.
constexpr std::uint64_t derive_seed(std::uint64_t base, std::uint64_t stream) noexcept {
  return mix64(mix64(base) ^ mix64(stream + 0x632BE59BD9B4E019ULL));
}

/// A stable stream id for a component name (FNV-1a), e.g. `stream_id("exploration")`.
constexpr std::uint64_t stream_id(std::string_view name) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return h;
}

/// xoshiro256** with platform-independent distributions. Satisfies
/// UniformRandomBitGenerator, so it also works with <algorithm> (e.g. std::shuffle is not
/// portable across standard libraries; prefer `shuffle` below).
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds stream `stream` of `seed`; distinct (seed, stream) pairs give independent sequences.
  explicit Rng(std::uint64_t seed = 0, std::uint64_t stream = 0) noexcept;

  /// An independent generator for sub-stream `stream` of this generator's seed (does not
  /// advance this generator).
  Rng split(std::uint64_t stream) const noexcept;
  /// The same, with the stream named (`split("sensor-noise")`).
  Rng split(std::string_view name) const noexcept { return split(stream_id(name)); }

  std::uint64_t seed() const noexcept { return seed_; }
  std::uint64_t stream() const noexcept { return stream_; }

  /// The complete state of a generator: the four xoshiro256** words (what its future draws
  /// depend on) and the (seed, stream) it was made from (what split() derives from).
  struct State {
    std::array<std::uint64_t, 4> words{};
    std::uint64_t seed = 0;
    std::uint64_t stream = 0;
  };
  /// The current state; `set_state(state())` on any generator makes it continue this one's
  /// sequence exactly (for saving agents).
  State state() const noexcept;
  /// Replaces the state by one taken with state(). Throws std::invalid_argument when all four
  /// words are zero (xoshiro256**'s one invalid state, which no seeding produces).
  void set_state(const State& state);
  /// Whether `words` can be a generator state (not all zero).
  static bool valid_state(const std::array<std::uint64_t, 4>& words) noexcept {
    return (words[0] | words[1] | words[2] | words[3]) != 0;
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }
  /// The next 64 random bits.
  result_type operator()() noexcept;

  /// Uniform in [0, 1), 53 random bits.
  double uniform() noexcept { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), unbiased (rejection); std::invalid_argument for n = 0.
  std::uint64_t below(std::uint64_t n);
  /// Standard normal deviate (Box–Muller, one value per call, no hidden cache).
  double normal() noexcept;
  /// Normal deviate with the given mean and standard deviation.
  double normal(double mean, double stddev) noexcept { return mean + stddev * normal(); }
  /// True with probability p.
  bool bernoulli(double p) noexcept { return uniform() < p; }

  /// Fisher–Yates shuffle of [first, last) with this generator (portable, unlike std::shuffle).
  template <class It>
  void shuffle(It first, It last) noexcept {
    for (auto n = last - first; n > 1; --n) {
      auto j = static_cast<decltype(n)>(below(static_cast<std::uint64_t>(n)));
      auto tmp = std::move(first[n - 1]);
      first[n - 1] = std::move(first[j]);
      first[j] = std::move(tmp);
    }
  }

  /// Generators compare equal when their future sequences are equal.
  friend bool operator==(const Rng& a, const Rng& b) noexcept;
  friend bool operator!=(const Rng& a, const Rng& b) noexcept { return !(a == b); }

 private:
  std::uint64_t s_[4];
  std::uint64_t seed_;
  std::uint64_t stream_;
};

}  // namespace lara
