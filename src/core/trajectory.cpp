// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/trajectory.hpp"

#include <ostream>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"

namespace lara {
namespace {

void append(std::vector<double>& dst, const Eigen::Ref<const Eigen::VectorXd>& v) {
  dst.insert(dst.end(), v.data(), v.data() + v.size());
}

Eigen::MatrixXd as_rows(const std::vector<double>& data, Eigen::Index cols) {
  const Eigen::Index rows = cols ? static_cast<Eigen::Index>(data.size()) / cols : 0;
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      data.data(), rows, cols);
}

}  // namespace

void TrajectoryRecorder::begin(const BoxSpace& states, const BoxSpace& observations,
                               const BoxSpace& actions) {
  nx_ = states.dim();
  nz_ = observations.dim();
  nu_ = actions.dim();
  header_.clear();
  header_.push_back("t");
  for (Eigen::Index i = 0; i < nx_; ++i) header_.push_back(states.name(i));
  for (Eigen::Index i = 0; i < nz_; ++i) header_.push_back("z_" + observations.name(i));
  for (Eigen::Index i = 0; i < nu_; ++i) header_.push_back(actions.name(i));
  header_.push_back("reward");
  states_.clear();
  observations_.clear();
  actions_.clear();
  rewards_.clear();
}

void TrajectoryRecorder::record_start(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& z) {
  LARA_ASSERT(x.size() == nx_ && z.size() == nz_ && states_.empty());
  append(states_, x);
  append(observations_, z);
}

void TrajectoryRecorder::record_step(const Eigen::Ref<const Eigen::VectorXd>& u, double reward,
                                     const Eigen::Ref<const Eigen::VectorXd>& x_next,
                                     const Eigen::Ref<const Eigen::VectorXd>& z_next) {
  LARA_ASSERT(u.size() == nu_ && x_next.size() == nx_ && z_next.size() == nz_);
  append(actions_, u);
  rewards_.push_back(reward);
  append(states_, x_next);
  append(observations_, z_next);
}

Eigen::Map<const Eigen::VectorXd> TrajectoryRecorder::state(int t) const {
  LARA_CHECK(t >= 0 && t <= steps(), "trajectory time ", t, " is outside [0, ", steps(), "]");
  return {states_.data() + t * nx_, nx_};
}

Eigen::Map<const Eigen::VectorXd> TrajectoryRecorder::observation(int t) const {
  LARA_CHECK(t >= 0 && t <= steps(), "trajectory time ", t, " is outside [0, ", steps(), "]");
  return {observations_.data() + t * nz_, nz_};
}

Eigen::Map<const Eigen::VectorXd> TrajectoryRecorder::action(int t) const {
  LARA_CHECK(t >= 0 && t < steps(), "trajectory action time ", t, " is outside [0, ", steps(), ")");
  return {actions_.data() + t * nu_, nu_};
}

Eigen::MatrixXd TrajectoryRecorder::states() const { return as_rows(states_, nx_); }
Eigen::MatrixXd TrajectoryRecorder::actions() const { return as_rows(actions_, nu_); }

void TrajectoryRecorder::write_csv(const std::string& path) const {
  write_file_atomic(path, [&](std::ostream& out) {
    out.precision(17);
    for (std::size_t i = 0; i < header_.size(); ++i) out << (i ? "," : "") << header_[i];
    out << '\n';
    const int T = steps();
    for (int t = 0; t <= T; ++t) {
      out << t;
      for (Eigen::Index i = 0; i < nx_; ++i) out << ',' << states_[t * nx_ + i];
      for (Eigen::Index i = 0; i < nz_; ++i) out << ',' << observations_[t * nz_ + i];
      for (Eigen::Index i = 0; i < nu_; ++i) {
        out << ',';
        if (t < T) out << actions_[t * nu_ + i];
      }
      out << ',';
      if (t < T) out << rewards_[static_cast<std::size_t>(t)];
      out << '\n';
    }
  });
}

}  // namespace lara
