// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Skewing functions: non-uniform preallocation of resolution (SPEC section 4; thesis ch. 4.3).
///
/// A skewing function is a per-dimension monotone, invertible map of [0, 1] onto itself that
/// fixes 0, 1 and a centre c. Every approximator first maps its input into the unit box by its
/// bounds and then through the skewing; tiles, cells, instance radii and initial case positions
/// are uniform in the *skewed* space, so a map that is steep near c gives finer resolution in
/// the original space near c (e.g. near the goal state).
///
/// Both non-identity maps are defined side by side: with L = c on the left of c and L = 1 - c
/// on the right, and u = |x - c| / L in [0, 1],
///
/// * power (strength p >= 1):  y = c +- L * u^(1/p); slope infinite at c, 1/p at the ends;
/// * sigmoid (strength k > 0): y = c +- L * asinh(k u) / asinh(k), the S-shaped inverse
///   hyperbolic sine; slope k / asinh(k) at c, k / (asinh(k) sqrt(1 + k^2)) at the ends;
///   twice continuously differentiable (infinitely when c = 0.5).
///
/// The identity is y = x.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lara/core/params.hpp"

namespace lara {

class BinaryWriter;
class BinaryReader;

/// The family of a skewing map (thesis ch. 4.3).
enum class SkewKind : std::uint8_t {
  identity = 0,  ///< y = x
  power = 1,     ///< power law around the centre, exponent 1/strength
  sigmoid = 2,   ///< asinh-shaped (S-shaped) map around the centre
};

template <>
struct EnumNames<SkewKind> {
  static constexpr std::array<std::pair<SkewKind, const char*>, 3> values{
      {{SkewKind::identity, "identity"}, {SkewKind::power, "power"}, {SkewKind::sigmoid, "sigmoid"}}};
};

/// "identity", "power" or "sigmoid".
const char* to_string(SkewKind kind) noexcept;

/// Parameters of one skewing map, validated by SkewMap's constructor.
/// Fields and limits: ParamTraits<SkewParams> below SkewMap.
struct SkewParams {
  SkewKind kind = SkewKind::identity;
  double centre = 0.5;
  double strength = 2.0;
};

/// One monotone, invertible map of [0, 1] onto itself (thesis ch. 4.3). Immutable; cheap to copy.
class SkewMap {
 public:
  /// Largest accepted power-law exponent (beyond it the inverse loses all precision near c).
  static constexpr double kMaxPowerStrength = 8.0;
  /// Largest accepted sigmoid gain.
  static constexpr double kMaxSigmoidStrength = 1000.0;

  /// The identity map.
  SkewMap() = default;
  /// Validates `params`: throws std::invalid_argument naming SkewParams.centre or
  /// SkewParams.strength and the value when out of range.
  explicit SkewMap(const SkewParams& params);
  /// The identity map.
  static SkewMap identity() { return SkewMap(); }
  /// Power law around `centre` with exponent `exponent` >= 1.
  static SkewMap power(double centre, double exponent);
  /// Sigmoid (asinh) map around `centre` with gain `strength` > 0.
  static SkewMap sigmoid(double centre, double strength);

  /// The family.
  SkewKind kind() const noexcept { return kind_; }
  /// The centre c in [0, 1].
  double centre() const noexcept { return centre_; }
  /// The strength (power: exponent p; sigmoid: gain k).
  double strength() const noexcept { return strength_; }
  /// The parameters this map was built from.
  SkewParams params() const noexcept { return {kind_, centre_, strength_}; }
  /// True for the identity (also a power law with exponent 1).
  bool is_identity() const noexcept {
    return kind_ == SkewKind::identity || (kind_ == SkewKind::power && strength_ == 1.0);
  }

  /// y = s(x) for x in [0, 1]; x outside is clamped into [0, 1] first. The result lies in [0, 1].
  double apply(double x) const noexcept;
  /// x = s^-1(y) for y in [0, 1] (clamped likewise).
  double inverse(double y) const noexcept;
  /// ds/dx at x (clamped); +inf at the centre of a power law with exponent > 1.
  double derivative(double x) const noexcept;

  /// Same family, centre and strength.
  friend bool operator==(const SkewMap& a, const SkewMap& b) noexcept {
    return a.kind_ == b.kind_ && a.centre_ == b.centre_ && a.strength_ == b.strength_;
  }
  /// Not operator==.
  friend bool operator!=(const SkewMap& a, const SkewMap& b) noexcept { return !(a == b); }

 private:
  static double clamp01(double x) noexcept { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

  SkewKind kind_ = SkewKind::identity;
  double centre_ = 0.5;
  double strength_ = 1.0;
  double left_ = 0.5;       // L on the left of the centre: c
  double right_ = 0.5;      // L on the right of the centre: 1 - c
  double inv_power_ = 1.0;  // power: 1 / p
  double asinh_k_ = 1.0;    // sigmoid: asinh(k)
};

template <>
struct ParamTraits<SkewParams> {
  static constexpr const char* name = "skew";
  static auto fields() {
    using P = SkewParams;
    return std::make_tuple(
        field("kind", &P::kind).doc("the family of the map"),
        field("centre", &P::centre).min(0).max(1).doc("the fixed point where resolution is finest, in the unit interval"),
        field("strength", &P::strength).doc("power: the exponent, in [1, 8] (1 is the identity); sigmoid: the gain, in (0, 1000]; identity: ignored"));
  }
  /// The strength's range depends on the kind.
  static void check(const SkewParams& p);
};

/// A skewing of every input dimension: one SkewMap per dimension (thesis ch. 4.3). A
/// default-constructed Skewing has dimension 0 and means "identity in every dimension"; an
/// approximator given one expands it to its input dimension.
class Skewing {
 public:
  /// The identity, of any dimension (dim() == 0).
  Skewing() = default;
  /// One map per dimension.
  explicit Skewing(std::vector<SkewMap> maps) : maps_(std::move(maps)) {}
  /// The same map in each of `n` dimensions.
  static Skewing uniform(Eigen::Index n, const SkewMap& map);
  /// The identity in each of `n` dimensions.
  static Skewing identity(Eigen::Index n) { return uniform(n, SkewMap()); }

  /// Number of dimensions (0: the identity of any dimension).
  Eigen::Index dim() const noexcept { return static_cast<Eigen::Index>(maps_.size()); }
  /// The map of dimension i.
  const SkewMap& operator[](Eigen::Index i) const noexcept { return maps_[static_cast<std::size_t>(i)]; }
  const std::vector<SkewMap>& maps() const noexcept { return maps_; }
  /// True when every map is the identity.
  bool is_identity() const noexcept;
  /// This skewing expanded to `n` dimensions: the identity when dim() == 0, else itself;
  /// throws std::invalid_argument when dim() is neither 0 nor n.
  Skewing resolved(Eigen::Index n) const;

  /// Applies the maps in place to a point of the unit box (entries clamped into [0, 1]).
  void apply(Eigen::Ref<Eigen::VectorXd> u) const;
  /// Inverts the maps in place.
  void inverse(Eigen::Ref<Eigen::VectorXd> y) const;

  /// Appends the maps to a binary payload (u32 count, then kind u8, centre f64, strength f64).
  void write(BinaryWriter& out) const;
  /// Reads what write() wrote; a malformed map raises std::runtime_error naming the source.
  static Skewing read(BinaryReader& in);

  /// The same maps (a dimension-0 identity differs from an explicit identity of n maps).
  friend bool operator==(const Skewing& a, const Skewing& b) noexcept { return a.maps_ == b.maps_; }
  /// Not operator==.
  friend bool operator!=(const Skewing& a, const Skewing& b) noexcept { return !(a == b); }

 private:
  std::vector<SkewMap> maps_;
};

// ---- inline definitions: these run once per input coordinate in every prediction ------------

inline double SkewMap::apply(double x) const noexcept {
  x = clamp01(x);
  if (kind_ == SkewKind::identity) return x;
  // Side fraction u in [0, 1]; the ends are returned exactly so that 0 and 1 stay fixed.
  const bool right = x >= centre_;
  const double side = right ? right_ : left_;
  if (side <= 0.0) return centre_;
  const double u = (right ? x - centre_ : centre_ - x) / side;
  if (u >= 1.0) return right ? 1.0 : 0.0;
  const double v = kind_ == SkewKind::power ? std::pow(u, inv_power_) : std::asinh(strength_ * u) / asinh_k_;
  return right ? std::min(1.0, centre_ + side * v) : std::max(0.0, centre_ - side * v);
}

inline double SkewMap::inverse(double y) const noexcept {
  y = clamp01(y);
  if (kind_ == SkewKind::identity) return y;
  const bool right = y >= centre_;
  const double side = right ? right_ : left_;
  if (side <= 0.0) return centre_;
  const double v = (right ? y - centre_ : centre_ - y) / side;
  if (v >= 1.0) return right ? 1.0 : 0.0;
  const double u = kind_ == SkewKind::power ? std::pow(v, strength_) : std::sinh(asinh_k_ * v) / strength_;
  return right ? std::min(1.0, centre_ + side * u) : std::max(0.0, centre_ - side * u);
}

inline double SkewMap::derivative(double x) const noexcept {
  x = clamp01(x);
  if (kind_ == SkewKind::identity) return 1.0;
  if (x == centre_) {  // the same from both sides (and defined when one side is empty)
    if (kind_ == SkewKind::sigmoid) return strength_ / asinh_k_;
    return inv_power_ == 1.0 ? 1.0 : std::numeric_limits<double>::infinity();
  }
  const bool right = x > centre_;
  const double side = right ? right_ : left_;
  const double u = (right ? x - centre_ : centre_ - x) / side;
  if (kind_ == SkewKind::power) return inv_power_ * std::pow(u, inv_power_ - 1.0);
  const double ku = strength_ * u;
  return strength_ / (asinh_k_ * std::sqrt(1.0 + ku * ku));
}

}  // namespace lara
