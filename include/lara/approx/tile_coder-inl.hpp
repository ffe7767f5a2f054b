// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Definitions of TileCoder<D>; included by tile_coder.hpp (include that instead). The hot
/// members are `inline` so that they stay inlinable for the extern-template instantiations.
#pragma once

#include <algorithm>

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
template <int H, int T>
inline void TileCoder<D>::head_keys_n(const double* u_head, Eigen::Index head_dim, std::uint64_t* base) const noexcept {
  const Eigen::Index h = H == Eigen::Dynamic ? head_dim : H;
  const int tilings = T == Eigen::Dynamic ? tilings_ : T;
  const auto stride = static_cast<std::size_t>(dim());
  const double* off = offsets_.data();
  for (int t = 0; t < tilings; ++t, off += stride) {
    std::uint64_t key = static_cast<std::uint64_t>(t) * tiles_per_tiling_;
    for (Eigen::Index d = 0; d < h; ++d) {
      const auto k = static_cast<std::size_t>(d);
      key += static_cast<std::uint64_t>(static_cast<std::int64_t>(u_head[d] * scale_[k] + off[d])) * stride_[k];
    }
    base[t] = key;
  }
}

template <int D>
template <class F>
inline decltype(auto) TileCoder<D>::with_tilings(F&& f) const noexcept {
  switch (tilings_) {
    case 4: return f(std::integral_constant<int, 4>{});
    case 8: return f(std::integral_constant<int, 8>{});
    case 16: return f(std::integral_constant<int, 16>{});
    default: return f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

template <int D>
inline void TileCoder<D>::head_keys(const double* u_head, Eigen::Index head_dim, std::uint64_t* base) const noexcept {
  // Integer sums: the order of the terms does not change a key, so every version is exact.
  // Compiled for the common head dimensions and tiling counts, so that the loops unroll.
  with_tilings([&](auto tilings) {
    constexpr int kT = decltype(tilings)::value;
    switch (head_dim) {
      case 1: return this->template head_keys_n<1, kT>(u_head, head_dim, base);
      case 2: return this->template head_keys_n<2, kT>(u_head, head_dim, base);
      case 3: return this->template head_keys_n<3, kT>(u_head, head_dim, base);
      default: return this->template head_keys_n<Eigen::Dynamic, kT>(u_head, head_dim, base);
    }
  });
}

template <int D>
template <int N, bool Hashed>
inline void TileCoder<D>::predict_tails_n(const double* u_head, Eigen::Index head_dim,
                                          const Eigen::Ref<const Eigen::MatrixXd>& tails,
                                          double* out) const noexcept {
  const Eigen::Index n = N == Eigen::Dynamic ? map_.dim() : N;
  // The caller guarantees 0 <= head_dim <= n; saying so lets the compiler see the bounds.
  head_dim = std::clamp<Eigen::Index>(head_dim, 0, n);
  const auto stride = static_cast<std::size_t>(n);
  const double* theta = theta_.data();
  // The head's share of each tiling's key (the key is a sum over dimensions, see key_of).
  std::uint64_t base[kMaxTilings];
  head_keys(u_head, head_dim, base);
  const double* off = offsets_.data();
  // Candidates in chunks, tilings in the outer loop: each out[j] is still summed over the
  // tilings in order (the same bits as predict_unit), but the chunk's sums are independent
  // chains, so the additions overlap instead of waiting on each other.
  constexpr Eigen::Index kChunk = 32;
  double u[kChunk][kBuffer];
  double sum[kChunk];  // local, so that the compiler need not assume `out` aliases theta
  for (Eigen::Index first = 0; first < tails.cols(); first += kChunk) {
    const Eigen::Index count = std::min(kChunk, tails.cols() - first);
    for (Eigen::Index j = 0; j < count; ++j) {
      for (Eigen::Index d = head_dim; d < n; ++d) u[j][d] = map_.map_coord(d, tails(d - head_dim, first + j));
      sum[j] = 0.0;
    }
    const bool one_tail = n - head_dim == 1;  // the common case: one action dimension
    off = offsets_.data();
    for (int t = 0; t < tilings_; ++t, off += stride) {
      if (one_tail) {
        const Eigen::Index last = n - 1;
        const auto k = static_cast<std::size_t>(last);
        const double scale = scale_[k], o = off[last];
        const std::uint64_t step = stride_[k];
        for (Eigen::Index j = 0; j < count; ++j) {
          const std::uint64_t key =
              base[t] + static_cast<std::uint64_t>(static_cast<std::int64_t>(u[j][last] * scale + o)) * step;
          sum[j] += theta[Hashed ? slot(key) : key];
        }
        continue;
      }
      for (Eigen::Index j = 0; j < count; ++j) {
        std::uint64_t key = base[t];
        for (Eigen::Index d = head_dim; d < n; ++d) {
          const auto k = static_cast<std::size_t>(d);
          key += static_cast<std::uint64_t>(static_cast<std::int64_t>(u[j][d] * scale_[k] + off[d])) * stride_[k];
        }
        sum[j] += theta[Hashed ? slot(key) : key];
      }
    }
    for (Eigen::Index j = 0; j < count; ++j) out[first + j] = sum[j];
  }
}

template <int D>
void TileCoder<D>::tail_key_shares(Eigen::Index head_dim, const Eigen::Ref<const Eigen::MatrixXd>& tails,
                                   std::uint64_t* out) const noexcept {
  const Eigen::Index n = dim();
  const auto stride = static_cast<std::size_t>(n);
  for (Eigen::Index j = 0; j < tails.cols(); ++j) {
    const double* off = offsets_.data();
    for (int t = 0; t < tilings_; ++t, off += stride) {
      std::uint64_t share = 0;
      for (Eigen::Index d = head_dim; d < n; ++d) {
        const auto k = static_cast<std::size_t>(d);
        const double u = map_.map_coord(d, tails(d - head_dim, j));
        share += static_cast<std::uint64_t>(static_cast<std::int64_t>(u * scale_[k] + off[d])) * stride_[k];
      }
      out[static_cast<std::size_t>(t) * static_cast<std::size_t>(tails.cols()) + static_cast<std::size_t>(j)] = share;
    }
  }
}

template <int D>
template <bool Hashed, int T>
inline void TileCoder<D>::predict_keyed_as(const std::uint64_t* base, const std::uint64_t* shares, Eigen::Index count,
                                           double* out) const noexcept {
  // Each candidate's tilings summed in order (the same bits as predict_unit), four candidates
  // at a time: their sums are independent chains in registers, so the additions overlap
  // instead of waiting on each other (and nothing is staged in memory). With T fixed the
  // tiling loop unrolls.
  const int tilings = T == Eigen::Dynamic ? tilings_ : T;
  const double* theta = theta_.data();
  const auto stride = static_cast<std::size_t>(count);
  const auto at = [&](std::uint64_t key) { return theta[Hashed ? slot(key) : key]; };
  Eigen::Index j = 0;
  for (; j + 4 <= count; j += 4) {
    const std::uint64_t* share = shares + static_cast<std::size_t>(j);
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    for (int t = 0; t < tilings; ++t, share += stride) {
      const std::uint64_t b = base[t];
      s0 += at(b + share[0]);
      s1 += at(b + share[1]);
      s2 += at(b + share[2]);
      s3 += at(b + share[3]);
    }
    out[j] = s0;
    out[j + 1] = s1;
    out[j + 2] = s2;
    out[j + 3] = s3;
  }
  for (; j < count; ++j) {
    const std::uint64_t* share = shares + static_cast<std::size_t>(j);
    double sum = 0.0;
    for (int t = 0; t < tilings; ++t, share += stride) sum += at(base[t] + *share);
    out[j] = sum;
  }
}

template <int D>
inline void TileCoder<D>::predict_keyed(const std::uint64_t* base, const std::uint64_t* shares, Eigen::Index count,
                                        double* out) const noexcept {
  with_tilings([&](auto tilings) {
    constexpr int kT = decltype(tilings)::value;
    if (hashed_) {
      this->template predict_keyed_as<true, kT>(base, shares, count, out);
    } else {
      this->template predict_keyed_as<false, kT>(base, shares, count, out);
    }
  });
}

template <int D>
inline void TileCoder<D>::predict_shares_unit(const double* u_head, Eigen::Index head_dim, const std::uint64_t* shares,
                                              Eigen::Index count, double* out) const noexcept {
  std::uint64_t base[kMaxTilings];
  head_keys(u_head, head_dim, base);
  predict_keyed(base, shares, count, out);
}

template <int D>
inline void TileCoder<D>::predict_tails_unit(const double* u_head, Eigen::Index head_dim,
                                             const Eigen::Ref<const Eigen::MatrixXd>& tails,
                                             double* out) const noexcept {
  with_dim([&](auto n) {
    constexpr int kN = decltype(n)::value;
    if (hashed_) {
      this->template predict_tails_n<kN, true>(u_head, head_dim, tails, out);
    } else {
      this->template predict_tails_n<kN, false>(u_head, head_dim, tails, out);
    }
  });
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
