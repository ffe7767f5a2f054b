// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// A trajectory recorder: the states, sensations, actions and rewards of one trial.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/space.hpp"

namespace lara {

/// Records x_0..x_T, z_0..z_T, u_0..u_{T-1} and r_1..r_T of one trial in contiguous storage.
/// `begin` clears it; the episode loop calls `record_start` once and `record_step` per decision.
class TrajectoryRecorder {
 public:
  /// Clears the record and fixes the dimensions (names come from the spaces, for CSV headers).
  void begin(const BoxSpace& states, const BoxSpace& observations, const BoxSpace& actions);
  void record_start(const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& z);
  /// Appends the action taken, the reward received and the state and sensation reached.
  void record_step(const Eigen::Ref<const Eigen::VectorXd>& u, double reward,
                   const Eigen::Ref<const Eigen::VectorXd>& x_next,
                   const Eigen::Ref<const Eigen::VectorXd>& z_next);

  /// Number of decisions recorded (T).
  int steps() const noexcept { return static_cast<int>(rewards_.size()); }
  /// Row t of the states (t in [0, T]).
  Eigen::Map<const Eigen::VectorXd> state(int t) const;
  Eigen::Map<const Eigen::VectorXd> observation(int t) const;
  Eigen::Map<const Eigen::VectorXd> action(int t) const;
  double reward(int t) const { return rewards_.at(static_cast<std::size_t>(t)); }
  /// States as a (T+1) x n matrix (a copy), for analysis and plotting.
  Eigen::MatrixXd states() const;
  Eigen::MatrixXd actions() const;

  /// Writes one CSV row per time t = 0..T: `t,<state names>,<observation names as z_...>,
  /// <action names>,reward` where u_t and r_{t+1} follow x_t (empty on the last row). The file is
  /// written to a temporary name and renamed, so it is either complete or absent.
  void write_csv(const std::string& path) const;

 private:
  Eigen::Index nx_ = 0, nz_ = 0, nu_ = 0;
  std::vector<std::string> header_;
  std::vector<double> states_, observations_, actions_, rewards_;
};

}  // namespace lara
