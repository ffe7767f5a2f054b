// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Box spaces: the bounded sets of states, actions and observations (SPEC section 1; thesis
/// ch. 2). Approximators map their inputs into the unit box through a BoxSpace before skewing.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"

namespace lara {

/// The box [low_0, high_0] x ... x [low_{n-1}, high_{n-1}] in R^n, with optional names for the
/// dimensions (used in error messages and CSV headers). Immutable after construction.
class BoxSpace {
 public:
  /// An empty (zero-dimensional) space.
  BoxSpace() = default;
  /// Checks that `low` and `high` have the same size, are finite and that low <= high
  /// element-wise; `names`, when given, has one entry per dimension.
  BoxSpace(Eigen::VectorXd low, Eigen::VectorXd high, std::vector<std::string> names = {});
  /// The cube [low, high]^n.
  static BoxSpace cube(Eigen::Index n, double low, double high);

  Eigen::Index dim() const noexcept { return low_.size(); }
  const Eigen::VectorXd& low() const noexcept { return low_; }
  const Eigen::VectorXd& high() const noexcept { return high_; }
  /// high - low.
  const Eigen::VectorXd& width() const noexcept { return width_; }
  /// The name of dimension i ("x[i]" when none was given).
  std::string name(Eigen::Index i) const;

  /// True when x has dim() finite entries, each within its bounds.
  bool contains(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Throws std::invalid_argument naming `field` unless x has dim() finite entries. (Inline:
  /// every decision validates its vectors, and the passing check is a few instructions.)
  void validate(const Eigen::Ref<const Eigen::VectorXd>& x, const char* field) const {
    bool ok = x.size() == low_.size();
    for (Eigen::Index i = 0; ok && i < x.size(); ++i) ok = std::isfinite(x(i));
    if (!ok) fail_validate(x, field);
  }
  /// validate(x) and also require x to lie inside the box.
  void validate_inside(const Eigen::Ref<const Eigen::VectorXd>& x, const char* field) const;

  /// Clamps x into the box in place (x must have dim() entries; NaN stays NaN).
  void clamp(Eigen::Ref<Eigen::VectorXd> x) const {
    LARA_ASSERT(x.size() == dim());
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (x(i) < low_(i)) x(i) = low_(i);
      else if (x(i) > high_(i)) x(i) = high_(i);
    }
  }
  /// The clamped copy of x.
  Eigen::VectorXd clamped(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// Affine map of the box onto [0, 1]^n: y_i = (x_i - low_i) / width_i, no clamping; a
  /// degenerate dimension (width 0) maps to 0.5.
  void to_unit(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const;
  /// The inverse map of to_unit: x_i = low_i + y_i * width_i.
  void from_unit(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> x) const;

  /// A point drawn uniformly from the box.
  Eigen::VectorXd sample(Rng& rng) const;

  friend bool operator==(const BoxSpace& a, const BoxSpace& b);
  friend bool operator!=(const BoxSpace& a, const BoxSpace& b) { return !(a == b); }

 private:
  // The error of validate() (never returns).
  [[noreturn]] void fail_validate(const Eigen::Ref<const Eigen::VectorXd>& x, const char* field) const;

  Eigen::VectorXd low_, high_, width_, inv_width_;
  std::vector<std::string> names_;
};

/// The Cartesian product a x b (e.g. the joint state-action space of Q(s, u)).
BoxSpace product(const BoxSpace& a, const BoxSpace& b);

}  // namespace lara
