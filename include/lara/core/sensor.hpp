// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Imperfect perception for any environment (SPEC section 1): a sensor that keeps some
/// entries of the inner environment's sensation and adds Gaussian noise to them.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "lara/core/environment.hpp"

namespace lara {

/// An environment whose sensation is z = H(x)[keep] + N(0, diag(noise^2)): a partial and/or
/// noisy view of `inner`. Dynamics, state and actions are the inner environment's. The noise
/// draws from the trial's generator given to reset() (sub-stream "sensor"), so the same seed
/// gives the same noise. Keeps a reference to `inner`, which must outlive it (or owns it).
class PartialSensor final : public Environment {
 public:
  /// `keep`: indices into inner.observation_space(), distinct, in range, at least one;
  /// `noise`: one standard deviation >= 0 per kept entry, or empty for none. Throws
  /// std::invalid_argument naming the field.
  PartialSensor(Environment& inner, std::vector<int> keep, std::vector<double> noise = {});
  /// The same, owning `inner`.
  PartialSensor(std::unique_ptr<Environment> inner, std::vector<int> keep, std::vector<double> noise = {});
  /// The environment behind the sensor.
  Environment& inner() noexcept { return inner_; }
  const Environment& inner() const noexcept { return inner_; }
  /// The kept entries of the inner sensation.
  const std::vector<int>& kept() const noexcept { return keep_; }
  const BoxSpace& state_space() const override { return inner_.state_space(); }
  const BoxSpace& action_space() const override { return inner_.action_space(); }
  /// The kept entries of the inner observation space (noise may take z slightly beyond it).
  const BoxSpace& observation_space() const override { return observations_; }
  void reset(const ConstVectorRef& x, Rng& rng) override;
  const Eigen::VectorXd& state() const override { return inner_.state(); }
  void step(const ConstVectorRef& u) override { inner_.step(u); }
  void observe(VectorRef z) override;
  double decision_interval() const override { return inner_.decision_interval(); }

 private:
  std::unique_ptr<Environment> owned_;  // set by the owning constructor
  Environment& inner_;
  std::vector<int> keep_;
  std::vector<double> noise_;
  BoxSpace observations_;
  Eigen::VectorXd full_;
  Rng rng_;
};

}  // namespace lara
