// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/approx/tile_coder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lara/core/binary_io.hpp"
#include "lara/core/check.hpp"

namespace lara {
namespace {


}  // namespace

const char* to_string(TileOffsets offsets) noexcept { return enum_name(offsets); }

const char* to_string(TileStorage storage) noexcept { return enum_name(storage); }

TileCoderBase::TileCoderBase(BoxSpace bounds, TileCoderParams params, const Skewing& skewing)
    : map_(std::move(bounds), skewing), params_(std::move(params)) {
  const auto dims = static_cast<std::size_t>(map_.dim());
  validate_params(params_);
  LARA_CHECK(params_.resolution.size() == 1 || params_.resolution.size() == dims,
             "tile_coder.resolution must have 1 or ", dims, " entries, got ", params_.resolution.size());
  if (params_.resolution.size() == 1) params_.resolution.assign(dims, params_.resolution.front());
  LARA_CHECK(std::string(enum_name(params_.offsets)) != "?", "tile_coder.offsets must be uniform or asymmetric, got ",
             static_cast<int>(params_.offsets));
  LARA_CHECK(std::string(enum_name(params_.storage)) != "?", "tile_coder.storage must be dense or hashed, got ",
             static_cast<int>(params_.storage));
  tilings_ = params_.tilings;
  hashed_ = params_.storage == TileStorage::hashed;

  // N = prod (n_d + 1); every key must stay below kEmptySlot, so T * N <= 2^64 - 1.
  const auto T = static_cast<std::uint64_t>(tilings_);
  const std::uint64_t max_tiles = std::numeric_limits<std::uint64_t>::max() / T;
  std::uint64_t n_tiles = 1;
  for (std::size_t d = 0; d < dims; ++d) {
    const int n = params_.resolution[d];
    const auto width = static_cast<std::uint64_t>(n) + 1;
    LARA_CHECK(n_tiles <= max_tiles / width, "tile_coder.resolution: ", tilings_,
               " tilings of prod(n_d + 1) tiles overflow 64-bit tile keys (at dimension ", d, ")");
    stride_[d] = n_tiles;
    scale_[d] = static_cast<double>(n);
    n_tiles *= width;
  }
  tiles_per_tiling_ = n_tiles;
  if (!hashed_) {
    LARA_CHECK(n_tiles <= kMaxDenseParameters / T, "tile_coder: dense storage needs ", tilings_,
               " x ", n_tiles, " parameters, more than kMaxDenseParameters = ", kMaxDenseParameters,
               "; lower the resolution or use storage = hashed");
  }

  offsets_.resize(T * dims);
  for (std::uint64_t t = 0; t < T; ++t) {
    for (std::size_t d = 0; d < dims; ++d) {
      const std::uint64_t step = params_.offsets == TileOffsets::uniform ? t : (t * (2 * d + 1)) % T;
      offsets_[t * dims + d] = static_cast<double>(step) / static_cast<double>(T);
    }
  }

  const double start = params_.initial_value / static_cast<double>(tilings_);
  if (hashed_) {
    theta_.assign(params_.hash_size, start);
    keys_.assign(params_.hash_size, kEmptySlot);
  } else {
    theta_.assign(static_cast<std::size_t>(T * n_tiles), start);
  }
}

double TileCoderBase::offset(int t, Eigen::Index d) const {
  LARA_CHECK(t >= 0 && t < tilings_, "TileCoder offset: tiling ", t, " is not in [0, ", tilings_, ")");
  LARA_CHECK(d >= 0 && d < map_.dim(), "TileCoder offset: dimension ", d, " is not in [0, ", map_.dim(), ")");
  return offsets_[static_cast<std::size_t>(t) * static_cast<std::size_t>(map_.dim()) + static_cast<std::size_t>(d)];
}

double TileCoderBase::parameter(std::uint32_t index) const {
  LARA_CHECK(index < theta_.size(), "tile-coder parameter: index ", index, " is not below parameter_count() = ",
             theta_.size());
  return theta_[index];
}

void TileCoderBase::update(const ActiveSet& set, double alpha_delta) {
  LARA_CHECK(set.index.size() == set.weight.size(), "tile-coder update: the set has ", set.index.size(),
             " indices but ", set.weight.size(), " weights");
  update(set.index.data(), set.weight.data(), set.index.size(), alpha_delta);
}

void TileCoderBase::update(const std::uint32_t* index, const double* weight, std::size_t n, double alpha_delta) {
  LARA_CHECK(std::isfinite(alpha_delta), "tile-coder update: alpha_delta must be finite, got ", alpha_delta);
  std::uint32_t largest = 0;
  for (std::size_t i = 0; i < n; ++i) largest = index[i] > largest ? index[i] : largest;
  LARA_CHECK(n == 0 || largest < theta_.size(), "tile-coder update: index ", largest,
             " is not below parameter_count() = ", theta_.size());
  update_unchecked(index, weight, n, alpha_delta);
}

void TileCoderBase::claim(const std::uint64_t* keys) {
  for (int t = 0; t < tilings_; ++t) {
    const std::uint64_t key = keys[t];
    std::uint64_t& held = keys_[slot(key)];
    if (held == key) continue;
    if (held == kEmptySlot) {
      held = key;
      ++used_;
    } else if (collided_.find(key) == collided_.end()) {
      collided_.insert(key);
    }
  }
}

std::string TileCoderBase::name() const {
  std::string s = "cmac(" + std::to_string(tilings_) + " tilings, " + to_string(params_.offsets) + ", ";
  s += hashed_ ? "hashed " + std::to_string(params_.hash_size) : std::string("dense");
  s += ", ";
  for (std::size_t d = 0; d < params_.resolution.size(); ++d) {
    s += (d ? "x" : "") + std::to_string(params_.resolution[d]);
  }
  return s + (map_.skewing().is_identity() ? ")" : ", skewed)");
}

void TileCoderBase::write_state(BinaryWriter& out) const {
  out.u32(static_cast<std::uint32_t>(tilings_));
  out.u8(static_cast<std::uint8_t>(params_.offsets));
  out.u8(static_cast<std::uint8_t>(params_.storage));
  out.u32(hashed_ ? params_.hash_size : 0);
  out.u32(static_cast<std::uint32_t>(params_.resolution.size()));
  for (int n : params_.resolution) out.u32(static_cast<std::uint32_t>(n));
  out.f64(params_.initial_value);
  out.f64s(theta_);
  if (!hashed_) return;
  out.u64(used_);
  out.u64(keys_.size());
  for (std::uint64_t k : keys_) out.u64(k);
  // Sorted, so that equal states give equal bytes whatever the set's iteration order.
  std::vector<std::uint64_t> collided(collided_.begin(), collided_.end());
  std::sort(collided.begin(), collided.end());
  out.u64(collided.size());
  for (std::uint64_t k : collided) out.u64(k);
}

TileCoderBase::State TileCoderBase::parse_state(BinaryReader& in) const {
  const char* const owner = "tile coder";
  in.expect_equal("tilings", in.u32("tilings"), static_cast<std::uint32_t>(tilings_), owner);
  // Enumerations are stored as bytes; the message shows the file's byte and this coder's name.
  const std::uint8_t offsets = in.u8("offsets");
  if (offsets != static_cast<std::uint8_t>(params_.offsets)) {
    in.fail_mismatch("offsets", static_cast<int>(offsets), to_string(params_.offsets), owner);
  }
  const std::uint8_t storage = in.u8("storage");
  if (storage != static_cast<std::uint8_t>(params_.storage)) {
    in.fail_mismatch("storage", static_cast<int>(storage), to_string(params_.storage), owner);
  }
  in.expect_equal("hash_size", in.u32("hash size"), hashed_ ? params_.hash_size : 0u, owner);
  const std::uint32_t dims = in.u32("resolution count");
  in.expect_equal("resolution count", std::size_t{dims}, params_.resolution.size(), owner);
  for (std::uint32_t d = 0; d < dims; ++d) {
    in.expect_equal(detail::concat("resolution[", d, "]"), in.u32("resolution"),
                    static_cast<std::uint32_t>(params_.resolution[d]), owner);
  }
  in.expect_equal("initial_value", in.f64("initial value"), params_.initial_value, owner);

  State s;
  s.theta = in.f64s("parameters");
  if (s.theta.size() != theta_.size()) {
    in.fail("corrupt: " + std::to_string(s.theta.size()) + " parameters, expected " + std::to_string(theta_.size()));
  }
  for (double v : s.theta) {
    if (!std::isfinite(v)) in.fail("corrupt: a parameter is not finite");
  }
  if (!hashed_) return s;

  const std::uint64_t total_keys = static_cast<std::uint64_t>(tilings_) * tiles_per_tiling_;
  const std::uint64_t used = in.u64("used slots");
  const std::uint64_t n_keys = in.u64("slot count");
  if (n_keys != keys_.size()) in.fail("corrupt: " + std::to_string(n_keys) + " slot keys for " + std::to_string(keys_.size()) + " slots");
  if (n_keys > in.remaining() / 8) in.fail("truncated: slot keys");
  s.keys.resize(keys_.size());
  std::uint64_t claimed = 0;
  for (std::size_t i = 0; i < s.keys.size(); ++i) {
    const std::uint64_t k = in.u64("slot key");
    if (k != kEmptySlot) {
      if (k >= total_keys || slot(k) != i) in.fail("corrupt: slot " + std::to_string(i) + " holds a tile that does not hash to it");
      ++claimed;
    }
    s.keys[i] = k;
  }
  if (claimed != used) in.fail("corrupt: " + std::to_string(used) + " used slots recorded, " + std::to_string(claimed) + " found");
  s.used = static_cast<std::size_t>(used);
  const std::uint64_t n_collided = in.u64("collision count");
  if (n_collided > in.remaining() / 8) in.fail("truncated or corrupt: collision list");
  s.collided.reserve(static_cast<std::size_t>(n_collided));
  std::uint64_t previous = 0;
  for (std::uint64_t i = 0; i < n_collided; ++i) {
    const std::uint64_t k = in.u64("collided tile");
    const std::uint64_t holder = s.keys[slot(k)];
    if (k >= total_keys || (i > 0 && k <= previous) || holder == kEmptySlot || holder == k) {
      in.fail("corrupt: collision list entry " + std::to_string(i));
    }
    s.collided.insert(k);
    previous = k;
  }
  return s;
}

void TileCoderBase::install(State&& state) noexcept {
  theta_.swap(state.theta);
  keys_.swap(state.keys);
  collided_.swap(state.collided);
  used_ = state.used;
}

std::string TileCoderBase::to_bytes() const {
  BinaryWriter out;
  map_.write(out);
  write_state(out);
  return pack_binary(kKind, kFormatVersion, out);
}

void TileCoderBase::from_bytes(const std::string& bytes) {
  BinaryReader in = unpack_binary(bytes, kKind, kFormatVersion, nullptr, "bytes");
  map_.expect_same(in);
  State s = parse_state(in);
  in.expect_end();
  install(std::move(s));
}

void TileCoderBase::save(const std::string& path) const {
  BinaryWriter out;
  map_.write(out);
  write_state(out);
  save_binary(path, kKind, kFormatVersion, out);
}

void TileCoderBase::load(const std::string& path) {
  BinaryReader in = load_binary(path, kKind, kFormatVersion);
  map_.expect_same(in);
  State s = parse_state(in);
  in.expect_end();
  install(std::move(s));
}

template class TileCoder<2>;
template class TileCoder<3>;
template class TileCoder<4>;
template class TileCoder<Eigen::Dynamic>;

}  // namespace lara
