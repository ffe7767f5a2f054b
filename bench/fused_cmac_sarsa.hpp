// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The baselines of bench_learn's headline ratios: CMAC SARSA(lambda) trials of the double
// integrator and of the pendulum swing-up, each written as one function over plain arrays with
// every operation of lara's agent, environment and episode loop in the same order, so that they
// produce the same rewards to the last bit (bench_learn checks the checksums before timing).
//
//   learner: Q over (x0, x1, u) with 8 tilings, asymmetric offsets, dense parameters starting
//     at 0; K forces evenly spaced over the action range, greedy with ties broken by the
//     agent's generator; replacing traces, lambda 0.9, gamma 1, alpha 0.5 (per tiling 0.5 / 8),
//     traces cut below 1e-3; the truncated last state bootstraps Q(s', u').
//   double integrator (DoubleIntegratorPlant): RK4, 4 sub-steps of 0.0125 s, start (1, 0),
//     reward -(p^2 + u^2) * 0.05, -50 and the end of the trial when |p| or |v| leaves 1, at most
//     200 decisions; 8 x 8 x 4 tiles, 9 forces in [-1, 1].
//   pendulum swing-up (PendulumPlant): RK4, 2 sub-steps of 0.025 s of
//     theta'' = 9.81 sin(theta) - 0.01 theta' + tau, then theta wrapped into (-pi, pi] and
//     theta' clipped to 4 pi; start hanging at rest; reward -(theta^2 + 0.01 tau^2) * 0.05;
//     400 decisions; 10 x 10 x 4 tiles over [-pi, pi] x [-4 pi, 4 pi] x [-3, 3], 5 torques.
//
// It is written for the benchmark only: nothing in the library calls it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lara/core/rng.hpp"

namespace lara::bench {

// Clamped into [low, high], then scaled into [0, 1] (and clamped there, as the identity skew does).
inline double fused_unit(double x, double low, double high, double inv_width) {
  x = x < low ? low : (x > high ? high : x);
  const double u = (x - low) * inv_width;
  return u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
}

struct DoubleIntegratorPlant {
  static constexpr int kForces = 9;
  static constexpr int kLimit = 200;
  static constexpr double kRes[3] = {8.0, 8.0, 4.0};
  static constexpr double kLow[3] = {-1.0, -1.0, -1.0}, kHigh[3] = {1.0, 1.0, 1.0};
  static void start(double& p, double& v) {
    p = 1.0;
    v = 0.0;
  }
  // One decision under force u: advances (p, v), returns the reward, sets `terminal`.
  static double step(double& p, double& v, double u, bool& terminal) {
    constexpr double kH = 0.05 / 4;
    const double p0 = p;
    // RK4 of p' = v, v' = u in the integrator's order of operations (only the velocity of the
    // intermediate states is read).
    const double a = std::clamp(u, -1.0, 1.0) / 1.0;
    for (int s = 0; s < 4; ++s) {
      const double k1p = v, k1v = a;
      const double k2p = v + (0.5 * kH) * k1v, k2v = a;
      const double k3p = v + (0.5 * kH) * k2v, k3v = a;
      const double k4p = v + kH * k3v, k4v = a;
      p += (kH / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
      v += (kH / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    terminal = !(std::abs(p) <= 1.0 && std::abs(v) <= 1.0);
    return terminal ? -50.0 : -(1.0 * p0 * p0 + 1.0 * u * u) * 0.05;
  }
};

struct PendulumPlant {
  static constexpr double kPi = 3.14159265358979323846;
  static constexpr int kForces = 5;
  static constexpr int kLimit = 400;
  static constexpr double kRes[3] = {10.0, 10.0, 4.0};
  static constexpr double kLow[3] = {-kPi, -4.0 * kPi, -3.0}, kHigh[3] = {kPi, 4.0 * kPi, 3.0};
  static double wrap(double theta) {
    double t = std::fmod(theta + kPi, 2.0 * kPi);
    if (t <= 0.0) t += 2.0 * kPi;
    return t - kPi;
  }
  static double acceleration(double theta, double omega, double tau) {
    return (1.0 * 9.81 * 1.0 * std::sin(theta) - 0.01 * omega + tau) / 1.0;
  }
  static void start(double& theta, double& omega) {
    theta = wrap(kPi);
    omega = std::clamp(0.0, -4.0 * kPi, 4.0 * kPi);
  }
  static double step(double& theta, double& omega, double u, bool& terminal) {
    constexpr double kH = 0.05 / 2;
    const double reward = -(wrap(theta) * wrap(theta) + 0.01 * u * u) * 0.05;
    const double tau = std::clamp(u, -3.0, 3.0);
    double th = theta, om = omega;
    for (int s = 0; s < 2; ++s) {
      const double k1t = om, k1o = acceleration(th, om, tau);
      const double t2t = th + (0.5 * kH) * k1t, t2o = om + (0.5 * kH) * k1o;
      const double k2t = t2o, k2o = acceleration(t2t, t2o, tau);
      const double t3t = th + (0.5 * kH) * k2t, t3o = om + (0.5 * kH) * k2o;
      const double k3t = t3o, k3o = acceleration(t3t, t3o, tau);
      const double t4t = th + kH * k3t, t4o = om + kH * k3o;
      const double k4t = t4o, k4o = acceleration(t4t, t4o, tau);
      th += (kH / 6.0) * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
      om += (kH / 6.0) * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
    }
    theta = wrap(th);
    omega = std::clamp(om, -4.0 * kPi, 4.0 * kPi);
    terminal = false;
    return reward;
  }
};

template <class Plant>
class FusedCmacSarsa {
 public:
  static constexpr int kTilings = 8;
  static constexpr int kForces = Plant::kForces;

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
    const double width = Plant::kHigh[2] - Plant::kLow[2];
    for (int j = 0; j < kForces; ++j) {
      force_[j] = Plant::kLow[2] + width * static_cast<double>(j) / (kForces - 1);
      const double u = unit(2, force_[j]);
      for (int t = 0; t < kTilings; ++t) {
        share_[t][j] = static_cast<std::uint64_t>(static_cast<std::int64_t>(u * Plant::kRes[2] + offset_[t][2])) * kStride[2];
      }
    }
  }

  // One learning trial; adds its decisions to *steps and returns its total reward.
  double trial(long long* steps) {
    double x0 = 0.0, x1 = 0.0;
    Plant::start(x0, x1);
    clear_traces();
    double u = 0.0;
    choose(x0, x1, &u);
    begin_pair(x0, x1, u);
    double total = 0.0;
    for (int t = 0;; ++t) {
      bool terminal = false;
      const double r = Plant::step(x0, x1, u, terminal);
      total += r;
      ++*steps;
      if (terminal) {
        finish(r - q_pair());
        break;
      }
      if (t + 1 >= Plant::kLimit) {
        double next = 0.0;
        finish(r + 1.0 * choose(x0, x1, &next) - q_pair());
        break;
      }
      const double q_next = choose(x0, x1, &u);
      const double delta = r + 1.0 * q_next - q_pair();
      apply_and_decay(kAlpha * (1.0 / kTilings) * delta, 1.0 * kLambda);
      begin_pair(x0, x1, u);
    }
    return total;
  }

 private:
  static constexpr double kAlpha = 0.5, kLambda = 0.9, kCutoff = 1e-3;
  static constexpr std::uint64_t kStride[3] = {
      1, static_cast<std::uint64_t>(Plant::kRes[0]) + 1,
      (static_cast<std::uint64_t>(Plant::kRes[0]) + 1) * (static_cast<std::uint64_t>(Plant::kRes[1]) + 1)};
  static constexpr std::uint64_t kTilesPerTiling = kStride[2] * (static_cast<std::uint64_t>(Plant::kRes[2]) + 1);

  static constexpr double kInvWidth[3] = {1.0 / (Plant::kHigh[0] - Plant::kLow[0]),
                                          1.0 / (Plant::kHigh[1] - Plant::kLow[1]),
                                          1.0 / (Plant::kHigh[2] - Plant::kLow[2])};
  static double unit(int d, double x) { return fused_unit(x, Plant::kLow[d], Plant::kHigh[d], kInvWidth[d]); }
  void head_keys(double x0, double x1, std::uint64_t* base) const {
    const double u0 = unit(0, x0), u1 = unit(1, x1);
    for (int t = 0; t < kTilings; ++t) {
      std::uint64_t key = static_cast<std::uint64_t>(t) * kTilesPerTiling;
      key += static_cast<std::uint64_t>(static_cast<std::int64_t>(u0 * Plant::kRes[0] + offset_[t][0])) * kStride[0];
      key += static_cast<std::uint64_t>(static_cast<std::int64_t>(u1 * Plant::kRes[1] + offset_[t][1])) * kStride[1];
      base[t] = key;
    }
  }
  // The greedy force at (x0, x1) into *u; returns its value.
  double choose(double x0, double x1, double* u) {
    std::uint64_t base[kTilings];
    head_keys(x0, x1, base);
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
  void begin_pair(double x0, double x1, double u) {
    head_keys(x0, x1, pair_);
    const double uu = unit(2, u);
    for (int t = 0; t < kTilings; ++t) {
      pair_[t] += static_cast<std::uint64_t>(static_cast<std::int64_t>(uu * Plant::kRes[2] + offset_[t][2])) * kStride[2];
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
