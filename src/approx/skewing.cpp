// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/skewing.hpp"

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {

const char* to_string(SkewKind kind) noexcept { return enum_name(kind); }

void ParamTraits<SkewParams>::check(const SkewParams& p) {
  LARA_CHECK(std::string(enum_name(p.kind)) != "?", "skew.kind must be identity, power or sigmoid, got ",
             static_cast<int>(p.kind));
  if (p.kind == SkewKind::power) {
    LARA_CHECK(p.strength >= 1.0 && p.strength <= SkewMap::kMaxPowerStrength,
               "skew.strength of a power skewing (the exponent) must be in [1, ", SkewMap::kMaxPowerStrength,
               "], got ", p.strength);
  } else if (p.kind == SkewKind::sigmoid) {
    LARA_CHECK(p.strength > 0.0 && p.strength <= SkewMap::kMaxSigmoidStrength,
               "skew.strength of a sigmoid skewing (the gain) must be in (0, ", SkewMap::kMaxSigmoidStrength,
               "], got ", p.strength);
  }
}

SkewMap::SkewMap(const SkewParams& params)
    : kind_(params.kind), centre_(params.centre), strength_(params.strength) {
  validate_params(params);
  left_ = centre_;
  right_ = 1.0 - centre_;
  inv_power_ = kind_ == SkewKind::power ? 1.0 / strength_ : 1.0;
  asinh_k_ = kind_ == SkewKind::sigmoid ? std::asinh(strength_) : 1.0;
}

SkewMap SkewMap::power(double centre, double exponent) {
  return SkewMap(SkewParams{SkewKind::power, centre, exponent});
}

SkewMap SkewMap::sigmoid(double centre, double strength) {
  return SkewMap(SkewParams{SkewKind::sigmoid, centre, strength});
}

Skewing Skewing::uniform(Eigen::Index n, const SkewMap& map) {
  LARA_CHECK(n >= 0, "Skewing dimension must be non-negative, got ", n);
  return Skewing(std::vector<SkewMap>(static_cast<std::size_t>(n), map));
}

bool Skewing::is_identity() const noexcept {
  for (const SkewMap& m : maps_) {
    if (!m.is_identity()) return false;
  }
  return true;
}

Skewing Skewing::resolved(Eigen::Index n) const {
  if (maps_.empty()) return identity(n);
  LARA_CHECK(dim() == n, "Skewing must have one map per input dimension (", n, "), got ", dim());
  return *this;
}

void Skewing::apply(Eigen::Ref<Eigen::VectorXd> u) const {
  LARA_CHECK(maps_.empty() || u.size() == dim(), "Skewing::apply: point must have ", dim(),
             " entries, got ", u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = maps_.empty() ? std::min(1.0, std::max(0.0, u(i))) : (*this)[i].apply(u(i));
}

void Skewing::inverse(Eigen::Ref<Eigen::VectorXd> y) const {
  LARA_CHECK(maps_.empty() || y.size() == dim(), "Skewing::inverse: point must have ", dim(),
             " entries, got ", y.size());
  for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = maps_.empty() ? std::min(1.0, std::max(0.0, y(i))) : (*this)[i].inverse(y(i));
}

void Skewing::write(BinaryWriter& out) const {
  out.u32(static_cast<std::uint32_t>(maps_.size()));
  for (const SkewMap& m : maps_) {
    out.u8(static_cast<std::uint8_t>(m.kind()));
    out.f64(m.centre());
    out.f64(m.strength());
  }
}

Skewing Skewing::read(BinaryReader& in) {
  const std::uint32_t n = in.u32("skewing dimension");
  if (n > in.remaining() / 17) in.fail("truncated or corrupt: skewing claims " + std::to_string(n) + " maps");
  std::vector<SkewMap> maps;
  maps.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    SkewParams p;
    p.kind = static_cast<SkewKind>(in.u8("skewing kind"));
    p.centre = in.f64("skewing centre");
    p.strength = in.f64("skewing strength");
    try {
      maps.emplace_back(p);
    } catch (const std::invalid_argument& e) {
      in.fail(std::string("corrupt skewing of dimension ") + std::to_string(i) + ": " + e.what());
    }
  }
  return Skewing(std::move(maps));
}

}  // namespace lara
