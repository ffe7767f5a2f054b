// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Definitions of TileCoder<D>; included by tile_coder.hpp (include that instead). The hot
/// members are `inline` so that they stay inlinable for the extern-template instantiations.
#pragma once

#include "lara/approx/tile_coder.hpp"
#include "lara/core/check.hpp"

namespace lara {

template <int D>
TileCoder<D>::TileCoder(BoxSpace bounds, TileCoderParams params, const Skewing& skewing)
    : TileCoderBase(std::move(bounds), std::move(params), skewing) {
  LARA_CHECK(D == Eigen::Dynamic || map_.dim() == D, "TileCoder<", D, ">: bounds must have ", D,
             " dimensions, got ", map_.dim());
}

template <int D>
double TileCoder<D>::predict(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  map_.validate(q, "tile-coder", "predict");
  double u[kBuffer];
  map_.map(q, u);
  return predict_unit(u);
}

template <int D>
void TileCoder<D>::tiles(const Eigen::Ref<const Eigen::VectorXd>& q, std::uint32_t* out) const {
  map_.validate(q, "tile-coder", "tiles");
  double u[kBuffer];
  map_.map(q, u);
  tiles_unit(u, out);
}

template <int D>
void TileCoder<D>::active_set(const Eigen::Ref<const Eigen::VectorXd>& q, ActiveSet& out) const {
  map_.validate(q, "tile-coder", "active_set");
  double u[kBuffer];
  map_.map(q, u);
  const auto n = static_cast<std::size_t>(tilings_);
  std::uint32_t tiles[kMaxTilings];
  tiles_unit(u, tiles);
  out.clear();
  out.index.insert(out.index.end(), tiles, tiles + n);
  out.weight.insert(out.weight.end(), n, 1.0);
}

template <int D>
void TileCoder<D>::visit(const Eigen::Ref<const Eigen::VectorXd>& q) {
  map_.validate(q, "tile-coder", "visit");
  double u[kBuffer];
  map_.map(q, u);
  visit_unit(u);
}

template <int D>
template <class F>
inline decltype(auto) TileCoder<D>::with_dim(F&& f) const noexcept {
  if constexpr (D != Eigen::Dynamic) {
    return f(std::integral_constant<int, D>{});
  } else {
    switch (map_.dim()) {
      case 1: return f(std::integral_constant<int, 1>{});
      case 2: return f(std::integral_constant<int, 2>{});
      case 3: return f(std::integral_constant<int, 3>{});
      case 4: return f(std::integral_constant<int, 4>{});
      default: return f(std::integral_constant<int, Eigen::Dynamic>{});
    }
  }
}

template <int D>
template <int N>
inline double TileCoder<D>::predict_n(const double* u) const noexcept {
  const double* theta = theta_.data();
  const double* off = offsets_.data();
  const auto stride = static_cast<std::size_t>(dim());
  double sum = 0.0;
  if (hashed_) {
    for (int t = 0; t < tilings_; ++t, off += stride) sum += theta[slot(key_of<N>(t, u, off))];
  } else {
    for (int t = 0; t < tilings_; ++t, off += stride) sum += theta[key_of<N>(t, u, off)];
  }
  return sum;
}

template <int D>
template <int N>
inline void TileCoder<D>::keys_n(const double* u, std::uint64_t* out) const noexcept {
  const double* off = offsets_.data();
  const auto stride = static_cast<std::size_t>(dim());
  for (int t = 0; t < tilings_; ++t, off += stride) out[t] = key_of<N>(t, u, off);
}

template <int D>
template <int N>
inline void TileCoder<D>::tiles_n(const double* u, std::uint32_t* out) const noexcept {
  const double* off = offsets_.data();
  const auto stride = static_cast<std::size_t>(dim());
  if (hashed_) {
    for (int t = 0; t < tilings_; ++t, off += stride) out[t] = slot(key_of<N>(t, u, off));
  } else {
    for (int t = 0; t < tilings_; ++t, off += stride) out[t] = static_cast<std::uint32_t>(key_of<N>(t, u, off));
  }
}

template <int D>
inline double TileCoder<D>::predict_unit(const double* u) const noexcept {
  return with_dim([&](auto n) { return this->template predict_n<decltype(n)::value>(u); });
}

template <int D>
inline void TileCoder<D>::keys_unit(const double* u, std::uint64_t* out) const noexcept {
  with_dim([&](auto n) { this->template keys_n<decltype(n)::value>(u, out); });
}

template <int D>
inline void TileCoder<D>::tiles_unit(const double* u, std::uint32_t* out) const noexcept {
  with_dim([&](auto n) { this->template tiles_n<decltype(n)::value>(u, out); });
}

template <int D>
void TileCoder<D>::visit_unit(const double* u) {
  if (!hashed_) return;
  std::uint64_t keys[kMaxTilings];
  keys_unit(u, keys);
  claim(keys);
}

}  // namespace lara
