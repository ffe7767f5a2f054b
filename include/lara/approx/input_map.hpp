// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The map of an approximator's input q into the skewed unit box (SPEC section 4; thesis
/// ch. 4.2-4.3): validate, scale by the bounds, clamp, skew. Every approximator — and the
/// non-virtual TileCoder<D> — goes through this one map, so they agree on it exactly.
#pragma once

#include <cmath>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "lara/approx/skewing.hpp"
#include "lara/core/space.hpp"

namespace lara {

/// Largest input dimension of an approximator. Points of the unit box live on the stack in a
/// buffer of this size (UnitPoint), which keeps predictions allocation-free.
inline constexpr Eigen::Index kMaxInputDim = 64;

/// A point of the skewed unit box, stored inline (no heap allocation) for up to kMaxInputDim
/// dimensions; it binds to `Eigen::Ref<const Eigen::VectorXd>` without a copy.
using UnitPoint = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxInputDim, 1>;

/// q -> u = skew((clamp(q, low, high) - low) / (high - low)), per dimension.
///
/// Inputs outside the bounds are clamped: each coordinate is replaced by the nearest bound, so
/// the approximator answers for the nearest point of the box. A degenerate dimension (low ==
/// high) maps to 0.5 before skewing, as in BoxSpace::to_unit. Immutable; const methods are
/// thread-safe.
class InputMap {
 public:
  /// An empty map (dimension 0); only useful as a placeholder to assign to.
  InputMap() = default;
  /// The map over `bounds` with `skewing` (dimension 0 for the identity, or one map per
  /// dimension). Throws std::invalid_argument unless 1 <= bounds.dim() <= kMaxInputDim and the
  /// skewing's dimension is 0 or bounds.dim().
  InputMap(BoxSpace bounds, const Skewing& skewing);

  /// Number of inputs.
  Eigen::Index dim() const noexcept { return bounds_.dim(); }
  /// The input box.
  const BoxSpace& bounds() const noexcept { return bounds_; }
  /// The skewing, expanded to dim() maps.
  const Skewing& skewing() const noexcept { return skewing_; }

  /// Throws std::invalid_argument unless q has dim() entries, all finite. The message reads
  /// "<owner> <op>: q must have 3 entries, got 2" or "<owner> <op>: q[1] must be finite, got nan
  /// in [...]".
  void validate(const Eigen::Ref<const Eigen::VectorXd>& q, std::string_view owner,
                const char* op) const {
    bool ok = q.size() == dim();
    for (Eigen::Index i = 0; ok && i < q.size(); ++i) ok = std::isfinite(q(i));
    if (!ok) fail_input(q, owner, op);
  }

  /// Coordinate d of the map, for a finite x: the scaled, clamped and skewed value in [0, 1].
  double map_coord(Eigen::Index d, double x) const noexcept {
    // Clamp in the input space first, so that q and bounds().clamped(q) map to the same bits
    // (scaling by a rounded 1/width need not send `high` to exactly 1).
    x = x < low_[d] ? low_[d] : (x > high_[d] ? high_[d] : x);
    const double u = inv_width_[d] > 0.0 ? (x - low_[d]) * inv_width_[d] : 0.5;
    return skewing_[d].apply(u);  // apply() also clamps into [0, 1]
  }
  /// Maps an already validated q into u[0..dim()).
  void map(const Eigen::Ref<const Eigen::VectorXd>& q, double* u) const noexcept {
    for (Eigen::Index d = 0; d < dim(); ++d) u[d] = map_coord(d, q(d));
  }
  /// validate(q) and map(q) into `u` (resized to dim(); never allocates).
  void map_checked(const Eigen::Ref<const Eigen::VectorXd>& q, UnitPoint& u, std::string_view owner,
                   const char* op) const {
    validate(q, owner, op);
    u.resize(dim());
    map(q, u.data());
  }
  /// The inverse map of a point of the skewed unit box back into the input box.
  Eigen::VectorXd unmap(const Eigen::Ref<const Eigen::VectorXd>& u) const;

  /// Appends the map (dimension, low, high, skewing) to a payload: the common header of every
  /// approximator file.
  void write(BinaryWriter& out) const;
  /// Reads a header written by write() and throws std::runtime_error (through in.fail) unless
  /// it equals this map: the dimension, each bound and each skewing map are compared and the
  /// first difference is named. Does not modify anything but the reader's position.
  void expect_same(BinaryReader& in) const;

  /// Equal bounds and skewing.
  friend bool operator==(const InputMap& a, const InputMap& b) {
    return a.bounds_ == b.bounds_ && a.skewing_ == b.skewing_;
  }

 private:
  [[noreturn]] void fail_input(const Eigen::Ref<const Eigen::VectorXd>& q, std::string_view owner,
                               const char* op) const;

  BoxSpace bounds_;
  Skewing skewing_;
  Eigen::VectorXd low_, high_, inv_width_;
};

}  // namespace lara
