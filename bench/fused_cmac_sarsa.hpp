// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The baseline of bench_learn's headline ratio: the CMAC SARSA(lambda) double-integrator trial
// of bench_learn's `full_step/cmac` written as one function over plain arrays, with every
// operation of lara's agent, environment and episode loop in the same order, so that it
// produces the same rewards to the last bit (bench_learn checks the checksum before timing):
//
//   double integrator: RK4, 4 sub-steps of 0.0125 s, start (1, 0), reward -(p^2 + u^2) * 0.05,
//     -50 and the end of the trial when |p| or |v| leaves 1, at most 200 decisions;
//   Q over (p, v, u) in [-1, 1]^3: 8 tilings of 8 x 8 x 4 tiles, asymmetric offsets,
//     dense parameters starting at 0;
//   9 forces evenly spaced in [-1, 1], greedy with ties broken by the agent's generator;
//   replacing traces, lambda 0.9, gamma 1, alpha 0.5 (per tiling 0.5 / 8), traces cut below
//     1e-3; the truncated last state bootstraps Q(s', u').
//
// It is written for the benchmark only: nothing in the library calls it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lara/core/rng.hpp"

namespace lara::bench {

class FusedCmacSarsa {
 public:
  static constexpr int kTilings = 8;
  static constexpr int kForces = 9;
  static constexpr int kLimit = 200;

  explicit FusedCmacSarsa(std::uint64_t seed) : rng_(seed, stream_id("sarsa")) {
    for (int t = 0; t < kTilings; ++t) {
      for (int d = 0; d < 3; ++d) {
        const auto step = static_cast<std::uint64_t>((t * (2 * d + 1)) % kTilings);
        offset_[t][d] = static_cast<double>(step) / static_cast<double>(kTilings);
      }
    }
    theta_.assign(static_cast<std::size_t>(kTilings) * kTilesPerTiling, 0.0);
    slot_.assign(theta_.size(), -1);
    index_.reserve(1 << 12);
    trace_.reserve(1 << 12);
    for (int j = 0; j < kForces; ++j) {
      force_[j] = -1.0 + 2.0 * static_cast<double>(j) / (kForces - 1);
      const double u = unit(force_[j], -1.0, kInvForceWidth);
      for (int t = 0; t < kTilings; ++t) {
        share_[t][j] = static_cast<std::uint64_t>(static_cast<std::int64_t>(u * kRes[2] + offset_[t][2])) * kStride[2];
      }
    }
  }

  // One learning trial; adds its decisions to *steps and returns its total reward.
  double trial(long long* steps) {
    double p = 1.0, v = 0.0;
    clear_traces();
    double u = 0.0;
    choose(p, v, &u);
    begin_pair(p, v, u);
    double total = 0.0;
    for (int t = 0;; ++t) {
      const double p0 = p;
      // RK4 of p' = v, v' = u, in the integrator's order of operations.
      const double a = std::clamp(u, -1.0, 1.0) / 1.0;
      for (int s = 0; s < 4; ++s) {
        // Only the velocity of the intermediate states is read (p' = v).
        const double k1p = v, k1v = a;
        const double t2v = v + (0.5 * kH) * k1v;
        const double k2p = t2v, k2v = a;
        const double t3v = v + (0.5 * kH) * k2v;
        const double k3p = t3v, k3v = a;
        const double t4v = v + kH * k3v;
        const double k4p = t4v, k4v = a;
        p += (kH / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        v += (kH / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      }
      const bool out = !(std::abs(p) <= 1.0 && std::abs(v) <= 1.0);
      const double r = out ? -50.0 : -(1.0 * p0 * p0 + 1.0 * u * u) * 0.05;
      total += r;
      ++*steps;
      if (out) {
        finish(r - q_pair());
        break;
      }
      if (t + 1 >= kLimit) {
        double next = 0.0;
        finish(r + 1.0 * choose(p, v, &next) - q_pair());
        break;
      }
      const double q_next = choose(p, v, &u);
      const double delta = r + 1.0 * q_next - q_pair();
      apply_and_decay(kAlpha * (1.0 / kTilings) * delta, 1.0 * kLambda);
      begin_pair(p, v, u);
    }
    return total;
  }

 private:
  static constexpr double kH = 0.05 / 4;
  static constexpr double kAlpha = 0.5, kLambda = 0.9, kCutoff = 1e-3;
  static constexpr double kInvStateWidth = 1.0 / 2.0, kInvForceWidth = 1.0 / 2.0;
  static constexpr double kRes[3] = {8.0, 8.0, 4.0};
  static constexpr std::uint64_t kStride[3] = {1, 9, 81};
  static constexpr std::uint64_t kTilesPerTiling = 9 * 9 * 5;

  static double unit(double x, double low, double inv_width) {
    const double high = low + 1.0 / inv_width;
    x = x < low ? low : (x > high ? high : x);
    return std::min(1.0, std::max(0.0, (x - low) * inv_width));
  }
  void head_keys(double p, double v, std::uint64_t* base) const {
    const double up = unit(p, -1.0, kInvStateWidth), uv = unit(v, -1.0, kInvStateWidth);
    for (int t = 0; t < kTilings; ++t) {
      std::uint64_t key = static_cast<std::uint64_t>(t) * kTilesPerTiling;
      key += static_cast<std::uint64_t>(static_cast<std::int64_t>(up * kRes[0] + offset_[t][0])) * kStride[0];
      key += static_cast<std::uint64_t>(static_cast<std::int64_t>(uv * kRes[1] + offset_[t][1])) * kStride[1];
      base[t] = key;
    }
  }
  // The greedy force at (p, v) into *u; returns its value.
  double choose(double p, double v, double* u) {
    std::uint64_t base[kTilings];
    head_keys(p, v, base);
    double value[kForces] = {};
    for (int t = 0; t < kTilings; ++t) {
      for (int j = 0; j < kForces; ++j) value[j] += theta_[base[t] + share_[t][j]];
    }
    double best = -INFINITY;
    for (int j = 0; j < kForces; ++j) best = std::max(best, value[j]);
    int ties[kForces], n = 0;
    for (int j = 0; j < kForces; ++j) if (value[j] == best) ties[n++] = j;
    const int chosen = n == 1 ? ties[0] : ties[rng_.below(static_cast<std::uint64_t>(n))];
    *u = force_[chosen];
    return best;
  }
  void begin_pair(double p, double v, double u) {
    head_keys(p, v, pair_);
    const double uu = unit(u, -1.0, kInvForceWidth);
    for (int t = 0; t < kTilings; ++t) {
      pair_[t] += static_cast<std::uint64_t>(static_cast<std::int64_t>(uu * kRes[2] + offset_[t][2])) * kStride[2];
    }
    // Replacing traces: a live tile restarts at 0, then takes the weight 1.
    for (int t = 0; t < kTilings; ++t) {
      const auto i = static_cast<std::uint32_t>(pair_[t]);
      if (slot_[i] < 0) {
        slot_[i] = static_cast<std::int32_t>(index_.size());
        index_.push_back(i);
        trace_.push_back(0.0);
      } else {
        trace_[static_cast<std::size_t>(slot_[i])] = 0.0;
      }
    }
    for (int t = 0; t < kTilings; ++t) {
      double& e = trace_[static_cast<std::size_t>(slot_[pair_[t]])];
      e = std::max(e, 1.0);
    }
  }
  double q_pair() const {
    double sum = 0.0;
    for (int t = 0; t < kTilings; ++t) sum += theta_[pair_[t]];
    return sum;
  }
  void apply_and_decay(double alpha_delta, double factor) {
    std::size_t n = index_.size(), k = 0;
    while (k < n) {
      const std::uint32_t i = index_[k];
      const double e0 = trace_[k];
      theta_[i] += alpha_delta * e0;
      const double e = e0 * factor;
      if (!(std::abs(e) < kCutoff)) {
        trace_[k++] = e;
        continue;
      }
      slot_[i] = -1;
      if (k < --n) {
        index_[k] = index_[n];
        trace_[k] = trace_[n];
        slot_[index_[k]] = static_cast<std::int32_t>(k);
      }
    }
    index_.resize(n);
    trace_.resize(n);
  }
  // The last update of a trial (no decay), then the traces are dropped.
  void finish(double delta) {
    const double alpha_delta = kAlpha * (1.0 / kTilings) * delta;
    for (std::size_t k = 0; k < index_.size(); ++k) theta_[index_[k]] += alpha_delta * trace_[k];
    clear_traces();
  }
  void clear_traces() {
    for (std::uint32_t i : index_) slot_[i] = -1;
    index_.clear();
    trace_.clear();
  }

  Rng rng_;
  double offset_[kTilings][3];
  double force_[kForces];
  std::uint64_t share_[kTilings][kForces];
  std::uint64_t pair_[kTilings];
  std::vector<double> theta_;
  std::vector<std::uint32_t> index_;
  std::vector<double> trace_;
  std::vector<std::int32_t> slot_;
};

}  // namespace lara::bench
