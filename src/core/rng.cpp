// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/rng.hpp"

#include <cmath>

#include "lara/core/check.hpp"

namespace lara {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }

}  // namespace

Rng::Rng(std::uint64_t seed, std::uint64_t stream) noexcept : seed_(seed), stream_(stream) {
  // SplitMix64 walk from the derived seed fills the 256-bit state; it is never all zero.
  std::uint64_t z = derive_seed(seed, stream);
  for (auto& word : s_) {
    z += 0x9E3779B97F4A7C15ULL;
    word = mix64(z);
  }
}

Rng Rng::split(std::uint64_t stream) const noexcept {
  return Rng(derive_seed(seed_, stream_), stream);
}

Rng::State Rng::state() const noexcept {
  State st;
  for (int i = 0; i < 4; ++i) st.words[static_cast<std::size_t>(i)] = s_[i];
  st.seed = seed_;
  st.stream = stream_;
  return st;
}

void Rng::set_state(const State& state) {
  LARA_CHECK(valid_state(state.words), "rng state: the four xoshiro256** words are all zero");
  for (int i = 0; i < 4; ++i) s_[i] = state.words[static_cast<std::size_t>(i)];
  seed_ = state.seed;
  stream_ = state.stream;
}

Rng::result_type Rng::operator()() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

std::uint64_t Rng::below(std::uint64_t n) {
  LARA_CHECK(n >= 1, "Rng.below: n must be at least 1, got ", n);
  if (n == 1) return 0;
  // Reject the lowest (2^64 mod n) values so that every residue is equally likely.
  const std::uint64_t threshold = (0 - n) % n;
  std::uint64_t x = (*this)();
  while (x < threshold) x = (*this)();
  return x % n;
}

double Rng::normal() noexcept {
  // 1 - uniform() lies in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

bool operator==(const Rng& a, const Rng& b) noexcept {
  return a.s_[0] == b.s_[0] && a.s_[1] == b.s_[1] && a.s_[2] == b.s_[2] && a.s_[3] == b.s_[3];
}

}  // namespace lara
