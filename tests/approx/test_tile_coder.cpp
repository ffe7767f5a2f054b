// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "lara/approx/cmac.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/approx/tile_coder.hpp"
#include "lara/core/rng.hpp"

using namespace lara;
using Catch::Matchers::Contains;

// Every member of a non-precompiled instantiation must compile (STYLE: tests instantiate each
// class template).
template class lara::TileCoder<1>;
template class lara::TileCoder<5>;

namespace {

TileCoderParams make_params(int tilings, std::vector<int> resolution, TileOffsets offsets,
                            TileStorage storage = TileStorage::dense, std::uint32_t hash_size = 65536) {
  TileCoderParams p;
  p.tilings = tilings;
  p.resolution = std::move(resolution);
  p.offsets = offsets;
  p.storage = storage;
  p.hash_size = hash_size;
  return p;
}

// The documented formula, computed independently of the tile coder: clamp q into the box, scale
// to the unit box (BoxSpace::to_unit), skew (Skewing::apply), then for tiling t:
// c_d = floor(u_d n_d + o_{t,d}), key = t N + sum_d c_d prod_{e<d} (n_e + 1).
std::vector<std::uint64_t> oracle_keys(const BoxSpace& box, const Skewing& skew, const TileCoderParams& p,
                                       const Eigen::VectorXd& q) {
  const Eigen::Index n = box.dim();
  Eigen::VectorXd u(n);
  box.to_unit(box.clamped(q), u);
  skew.resolved(n).apply(u);
  std::vector<std::uint64_t> n_d(static_cast<std::size_t>(n));
  std::uint64_t N = 1;
  for (Eigen::Index d = 0; d < n; ++d) {
    n_d[static_cast<std::size_t>(d)] = static_cast<std::uint64_t>(p.resolution.size() == 1 ? p.resolution[0]
                                                                                          : p.resolution[static_cast<std::size_t>(d)]);
    N *= n_d[static_cast<std::size_t>(d)] + 1;
  }
  const auto T = static_cast<std::uint64_t>(p.tilings);
  std::vector<std::uint64_t> keys;
  for (std::uint64_t t = 0; t < T; ++t) {
    std::uint64_t key = t * N, stride = 1;
    for (Eigen::Index d = 0; d < n; ++d) {
      const auto dd = static_cast<std::uint64_t>(d);
      const double o = static_cast<double>(p.offsets == TileOffsets::uniform ? t : (t * (2 * dd + 1)) % T) /
                       static_cast<double>(T);
      const double c = std::floor(u(d) * static_cast<double>(n_d[static_cast<std::size_t>(d)]) + o);
      REQUIRE(c >= 0.0);
      REQUIRE(c <= static_cast<double>(n_d[static_cast<std::size_t>(d)]));
      key += static_cast<std::uint64_t>(c) * stride;
      stride *= n_d[static_cast<std::size_t>(d)] + 1;
    }
    keys.push_back(key);
  }
  return keys;
}

std::uint32_t oracle_slot(std::uint64_t key, std::uint32_t m) {
  // floor((mix64(key) >> 32) * M / 2^32), written with a division to differ from the code.
  const long double h = static_cast<long double>(mix64(key) >> 32);
  return static_cast<std::uint32_t>(std::floor(h * static_cast<long double>(m) / 4294967296.0L));
}

// Points inside, outside, on the bounds and on tile boundaries.
std::vector<Eigen::VectorXd> probe_points(const BoxSpace& box, Rng& rng, int count) {
  std::vector<Eigen::VectorXd> qs;
  qs.push_back(box.low());
  qs.push_back(box.high());
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q = box.sample(rng);
    if (i % 5 == 1) q(0) = box.high()(0) + 1.0;
    if (i % 5 == 2) q(q.size() - 1) = box.low()(q.size() - 1) - 2.0;
    if (i % 5 == 3) {  // a multiple of 1/16 of the width: lands on tile edges
      for (Eigen::Index d = 0; d < q.size(); ++d) {
        q(d) = box.low()(d) + static_cast<double>(rng.below(17)) / 16.0 * box.width()(d);
      }
    }
    qs.push_back(q);
  }
  return qs;
}

}  // namespace

TEST_CASE("tile coder: tile indices equal the direct formula", "[unit]") {
  Rng rng(11);
  struct Case {
    BoxSpace box;
    Skewing skew;
    TileCoderParams params;
  };
  const std::vector<Case> cases{
      {BoxSpace::cube(1, -3.0, 4.0), Skewing(), make_params(1, {7}, TileOffsets::uniform)},
      {BoxSpace::cube(2, 0.0, 49.0), Skewing(), make_params(8, {10, 4}, TileOffsets::uniform)},
      {BoxSpace::cube(2, -1.0, 1.0), Skewing::uniform(2, SkewMap::power(0.5, 3.0)), make_params(8, {8}, TileOffsets::asymmetric)},
      {BoxSpace(Eigen::Vector3d(-1, 0, -5), Eigen::Vector3d(2, 1, 5)),
       Skewing({SkewMap::sigmoid(0.2, 9.0), SkewMap::identity(), SkewMap::power(0.9, 2.0)}),
       make_params(16, {5, 3, 9}, TileOffsets::asymmetric)},
      {BoxSpace::cube(4, 0.0, 0.3), Skewing(), make_params(3, {2, 5, 1, 4}, TileOffsets::asymmetric)},
  };
  for (const Case& c : cases) {
    const Cmac cmac(c.box, c.params, c.skew);
    INFO(cmac.name());
    std::vector<std::uint32_t> tiles(static_cast<std::size_t>(c.params.tilings));
    int mismatches = 0;
    for (const Eigen::VectorXd& q : probe_points(c.box, rng, 500)) {
      cmac.tiles(q, tiles.data());
      const std::vector<std::uint64_t> keys = oracle_keys(c.box, c.skew, c.params, q);
      for (std::size_t t = 0; t < keys.size(); ++t) {
        if (tiles[t] != keys[t]) ++mismatches;
        if (keys[t] >= cmac.parameter_count()) ++mismatches;
      }
    }
    CHECK(mismatches == 0);
  }
}

TEST_CASE("tile coder: hashed slots equal the documented hash of the tile key", "[unit]") {
  Rng rng(12);
  const BoxSpace box = BoxSpace::cube(3, -2.0, 2.0);
  for (std::uint32_t m : {1u, 97u, 4096u, 1000003u}) {
    const TileCoderParams p = make_params(8, {12}, TileOffsets::asymmetric, TileStorage::hashed, m);
    TileCoder<3> coder(box, p);
    std::uint32_t tiles[8];
    int mismatches = 0;
    for (const Eigen::VectorXd& q : probe_points(box, rng, 300)) {
      coder.tiles(q, tiles);
      const std::vector<std::uint64_t> keys = oracle_keys(box, Skewing(), p, q);
      for (int t = 0; t < 8; ++t) {
        if (tiles[t] != oracle_slot(keys[static_cast<std::size_t>(t)], m)) ++mismatches;
        if (tiles[t] >= m) ++mismatches;
      }
    }
    CHECK(mismatches == 0);
    CHECK(coder.parameter_count() == m);
  }
}

TEST_CASE("tile coder: offsets follow the uniform and the 1, 3, 5, ... displacement", "[unit]") {
  const BoxSpace box = BoxSpace::cube(3, 0.0, 1.0);
  const TileCoder<3> uni(box, make_params(8, {4}, TileOffsets::uniform));
  const TileCoder<3> asym(box, make_params(8, {4}, TileOffsets::asymmetric));
  for (int t = 0; t < 8; ++t) {
    for (int d = 0; d < 3; ++d) {
      CHECK(uni.offset(t, d) == t / 8.0);
      CHECK(asym.offset(t, d) == static_cast<double>((t * (2 * d + 1)) % 8) / 8.0);
    }
  }
  CHECK(asym.offset(1, 2) == 5.0 / 8.0);
  CHECK(asym.offset(3, 1) == 1.0 / 8.0);  // 9 mod 8, wrapped
  CHECK_THROWS_AS(asym.offset(8, 0), std::invalid_argument);
  CHECK_THROWS_AS(asym.offset(0, 3), std::invalid_argument);
}

TEST_CASE("tile coder: the extra tile per dimension is used at the top of the box", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  const TileCoder<2> coder(box, make_params(4, {5}, TileOffsets::uniform));
  std::uint32_t tiles[4];
  coder.tiles(Eigen::Vector2d(1.0, 1.0), tiles);
  // Tiling 0 is not displaced, so u = 1 falls in tile 5 of 0..5 in both dimensions.
  CHECK(tiles[0] == 5 + 5 * 6);
  coder.tiles(Eigen::Vector2d(0.0, 0.0), tiles);
  CHECK(tiles[0] == 0);
  CHECK(tiles[3] == 3 * 36);  // tiling 3, displaced by 3/4 < 1 tile: still tile (0, 0)
  CHECK(coder.parameter_count() == 4 * 36);
}

TEST_CASE("tile coder: collisions count distinct tiles that found their slot taken", "[unit]") {
  Rng rng(13);
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  const TileCoderParams p = make_params(4, {9}, TileOffsets::asymmetric, TileStorage::hashed, 61);
  Cmac cmac(box, p);
  // The oracle: slot -> first tile that claimed it; the set of tiles that found it taken.
  std::map<std::uint32_t, std::uint64_t> owner;
  std::set<std::uint64_t> collided;
  ActiveSet set;
  for (int i = 0; i < 400; ++i) {
    const Eigen::VectorXd q = box.sample(rng);
    // predict and active_set must not claim anything.
    const std::size_t size_before = cmac.size();
    cmac.predict(q);
    cmac.active_set(q, set);
    CHECK(cmac.size() == size_before);
    cmac.visit(q);
    cmac.visit(q);  // a repeated visit changes nothing
    for (std::uint64_t key : oracle_keys(box, Skewing(), p, q)) {
      const std::uint32_t s = oracle_slot(key, 61);
      const auto it = owner.find(s);
      if (it == owner.end()) owner.emplace(s, key);
      else if (it->second != key) collided.insert(key);
    }
  }
  CHECK(cmac.size() == owner.size());
  CHECK(cmac.collisions() == collided.size());
  CHECK(cmac.collisions() > 0);  // 4 * 100 tiles cannot fit 61 slots
  CHECK(cmac.size() <= 61);
  for (const auto& [s, key] : owner) CHECK(cmac.coder().slot_keys()[s] == key);
  // Dense storage never collides and is fully in use.
  Cmac dense(box, make_params(4, {9}, TileOffsets::asymmetric));
  dense.visit(Eigen::Vector2d(0.5, 0.5));
  CHECK(dense.collisions() == 0);
  CHECK(dense.size() == dense.capacity());
}

TEST_CASE("tile coder: weights are 1, step size 1/T, initial value spread over the tilings", "[unit]") {
  const BoxSpace box = BoxSpace::cube(3, -1.0, 1.0);
  TileCoderParams p = make_params(8, {6}, TileOffsets::asymmetric);
  p.initial_value = 2.5;
  Cmac cmac(box, p);
  CHECK(cmac.step_size_scale() == 1.0 / 8.0);
  CHECK(cmac.max_active_size() == 8);
  const Eigen::Vector3d q(0.1, -0.4, 0.9);
  CHECK(cmac.predict(q) == Approx(2.5).epsilon(1e-15));
  CHECK(cmac.parameter(0) == 2.5 / 8.0);
  ActiveSet set;
  cmac.active_set(q, set);
  CHECK(set.size() == 8);
  for (double w : set.weight) CHECK(w == 1.0);
  // alpha = 1 with the 1/T scale moves f(q) all the way to the target.
  cmac.update(set, 1.0 * cmac.step_size_scale() * (7.0 - cmac.predict(q)));
  CHECK(cmac.predict(q) == Approx(7.0).epsilon(1e-14));
}

TEST_CASE("tile coder: learning generalises to shared tiles only", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  Cmac cmac(box, make_params(8, {10}, TileOffsets::asymmetric));
  const Eigen::Vector2d q(0.5, 0.5);
  ActiveSet set;
  cmac.active_set(q, set);
  cmac.update(set, 0.125);
  CHECK(cmac.predict(q) == Approx(1.0));
  const double near = cmac.predict(Eigen::Vector2d(0.53, 0.51));
  CHECK(near > 0.0);
  CHECK(near < 1.0);
  CHECK(cmac.predict(Eigen::Vector2d(0.75, 0.5)) == 0.0);  // 2.5 tile widths away
  CHECK(cmac.predict(Eigen::Vector2d(0.1, 0.9)) == 0.0);
}

TEST_CASE("tile coder: skewing concentrates tiles near the centre", "[unit]") {
  const BoxSpace box = BoxSpace::cube(1, 0.0, 1.0);
  const auto distinct_tiles = [](const TileCoder<1>& coder, double from, double to) {
    std::set<std::uint32_t> seen;
    std::uint32_t tile[1];
    for (int i = 0; i <= 1000; ++i) {
      coder.tiles(Eigen::Matrix<double, 1, 1>(from + (to - from) * i / 1000.0), tile);
      seen.insert(tile[0]);
    }
    return seen.size();
  };
  const TileCoderParams p = make_params(1, {20}, TileOffsets::uniform);
  const TileCoder<1> plain(box, p);
  const TileCoder<1> skewed(box, p, Skewing::uniform(1, SkewMap::power(0.5, 2.0)));
  CHECK(distinct_tiles(plain, 0.45, 0.55) == distinct_tiles(plain, 0.0, 0.1));
  CHECK(distinct_tiles(skewed, 0.45, 0.55) > 2 * distinct_tiles(skewed, 0.0, 0.1));
}

TEST_CASE("tile coder: TileCoder<D> and Cmac agree bit for bit and share files", "[unit]") {
  Rng rng(14);
  const BoxSpace box(Eigen::Vector3d(-1, 0, -5), Eigen::Vector3d(2, 1, 5));
  const Skewing skew({SkewMap::power(0.4, 2.0), SkewMap::identity(), SkewMap::sigmoid(0.5, 3.0)});
  for (TileStorage storage : {TileStorage::dense, TileStorage::hashed}) {
    const TileCoderParams p = make_params(8, {7, 5, 6}, TileOffsets::asymmetric, storage, 1024);
    TileCoder<3> fast(box, p, skew);
    TileCoder<Eigen::Dynamic> dynamic(box, p, skew);
    Cmac cmac(box, p, skew);
    ActiveSet a, b, c;
    int differing = 0;
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d q = box.sample(rng) + Eigen::Vector3d(0.0, rng.uniform(-0.2, 0.2), 0.0);
      fast.visit(q);
      dynamic.visit(q);
      cmac.visit(q);
      fast.active_set(q, a);
      dynamic.active_set(q, b);
      cmac.active_set(q, c);
      if (a.index != c.index || b.index != c.index || a.weight != c.weight) ++differing;
      const double target = std::sin(q.sum());
      const double fa = fast.predict(q), fb = dynamic.predict(q), fc = cmac.predict(q);
      if (fa != fc || fb != fc) ++differing;
      fast.update(a, 0.3 / 8 * (target - fa));
      dynamic.update(b, 0.3 / 8 * (target - fb));
      cmac.update(c, 0.3 / 8 * (target - fc));
    }
    CHECK(differing == 0);
    CHECK(fast.to_bytes() == cmac.to_bytes());
    CHECK(dynamic.to_bytes() == cmac.to_bytes());
    CHECK(fast.collisions() == cmac.collisions());
    TileCoder<3> loaded(box, p, skew);
    loaded.from_bytes(cmac.to_bytes());
    CHECK(loaded.to_bytes() == cmac.to_bytes());
    Cmac back(box, p, skew);
    back.from_bytes(fast.to_bytes());
    CHECK(back.to_bytes() == fast.to_bytes());
  }
}

TEST_CASE("tile coder: a fixed-D coder rejects inputs of another size", "[unit]") {
  const TileCoder<3> coder(BoxSpace::cube(3, 0.0, 1.0));
  CHECK_THROWS_WITH(coder.predict(Eigen::Vector2d(0.1, 0.2)), Contains("q must have 3 entries, got 2"));
  CHECK_THROWS_WITH(coder.predict(Eigen::Vector3d(0.1, std::nan(""), 0.2)), Contains("q[1]"));
  CHECK_THROWS_WITH(TileCoder<3>(BoxSpace::cube(2, 0.0, 1.0)), Contains("TileCoder<3>: bounds must have 3 dimensions"));
}

TEST_CASE("tile coder: parameters are validated, naming the field", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  const auto with = [](auto change) {
    TileCoderParams p;
    change(p);
    return p;
  };
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.tilings = 0; })), Contains("tile_coder.tilings"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.tilings = 1025; })), Contains("tile_coder.tilings"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.resolution = {4, 4, 4}; })),
                    Contains("tile_coder.resolution must have 1 or 2 entries, got 3"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.resolution = {4, 0}; })),
                    Contains("tile_coder.resolution entry 1 must be in [1, 16777216], got 0"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.resolution = {}; })), Contains("tile_coder.resolution"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.initial_value = std::nan(""); })),
                    Contains("tile_coder.initial_value"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) {
                      p.storage = TileStorage::hashed;
                      p.hash_size = 0;
                    })),
                    Contains("tile_coder.hash_size"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.offsets = static_cast<TileOffsets>(9); })),
                    Contains("tile_coder.offsets"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.storage = static_cast<TileStorage>(9); })),
                    Contains("tile_coder.storage"));
  CHECK_THROWS_WITH(Cmac(box, with([](TileCoderParams& p) { p.resolution = {20000}; })),
                    Contains("use storage = hashed"));
  // Hashing has no size limit short of 64-bit keys.
  CHECK_NOTHROW(Cmac(box, with([](TileCoderParams& p) {
    p.resolution = {20000};
    p.storage = TileStorage::hashed;
    p.hash_size = 1024;
  })));
  CHECK_THROWS_WITH(Cmac(BoxSpace::cube(40, 0.0, 1.0), with([](TileCoderParams& p) {
                      p.resolution = {5000};
                      p.storage = TileStorage::hashed;
                    })),
                    Contains("overflow 64-bit tile keys"));
  CHECK_THROWS_WITH(Cmac(box, TileCoderParams{}, Skewing::identity(3)), Contains("one map per input dimension"));
}

TEST_CASE("tile coder: loading another shape names the field", "[unit]") {
  const BoxSpace box = BoxSpace::cube(2, 0.0, 1.0);
  const Cmac eight(box, make_params(8, {6}, TileOffsets::asymmetric));
  Cmac four(box, make_params(4, {6}, TileOffsets::asymmetric));
  CHECK_THROWS_WITH(four.from_bytes(eight.to_bytes()),
                    Contains("shape mismatch: the file's tilings is 8, this tile coder's is 4"));
  Cmac finer(box, make_params(8, {6, 7}, TileOffsets::asymmetric));
  CHECK_THROWS_WITH(finer.from_bytes(eight.to_bytes()), Contains("resolution[1] is 6, this tile coder's is 7"));
  Cmac wider(BoxSpace::cube(2, 0.0, 2.0), make_params(8, {6}, TileOffsets::asymmetric));
  CHECK_THROWS_WITH(wider.from_bytes(eight.to_bytes()), Contains("shape mismatch: the file's bounds of x[0]"));
  Cmac three(BoxSpace::cube(3, 0.0, 1.0), make_params(8, {6}, TileOffsets::asymmetric));
  CHECK_THROWS_WITH(three.from_bytes(eight.to_bytes()), Contains("input dimension is 2, this one's is 3"));
  CHECK_THROWS_WITH(three.from_bytes(LookupTable(BoxSpace::cube(3, 0.0, 1.0)).to_bytes()), Contains("expected a 'tile-coder'"));
}
