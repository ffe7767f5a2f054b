// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The conformance battery (conformance.hpp) over every approximator of this area: the lookup
// table and the CMAC (dense with uniform and asymmetric offsets, hashed), with identity and
// non-identity skewing. The fit bounds are the RMSEs measured with these seeds plus ~25%.
#include <catch2/catch.hpp>

#include <memory>

#include "conformance.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/lookup_table.hpp"

using namespace lara;

namespace {

// A 3-D input with unequal widths, including a negative range.
// Width 49: 49 * (1 / 49) != 1 in doubles, which catches clamping after instead of before scaling.
BoxSpace box3() { return BoxSpace(Eigen::Vector3d(-1.0, 0.0, -5.0), Eigen::Vector3d(2.0, 49.0, 5.0)); }
BoxSpace square() { return BoxSpace::cube(2, -1.0, 1.0); }

Skewing mixed_skew() {
  return Skewing({SkewMap::power(0.3, 2.0), SkewMap::sigmoid(0.5, 5.0), SkewMap::identity()});
}

LookupTableParams table(std::vector<int> resolution) {
  LookupTableParams p;
  p.resolution = std::move(resolution);
  return p;
}

TileCoderParams tiles(int tilings, std::vector<int> resolution, TileOffsets offsets,
                      TileStorage storage = TileStorage::dense, std::uint32_t hash_size = 0) {
  TileCoderParams p;
  p.tilings = tilings;
  p.resolution = std::move(resolution);
  p.offsets = offsets;
  p.storage = storage;
  if (hash_size) p.hash_size = hash_size;
  return p;
}

}  // namespace

TEST_CASE("conformance: lookup table", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "lookup-table";
  spec.make = [] { return std::make_unique<LookupTable>(box3(), table({6, 5, 7})); };
  spec.make_other_shape = [] { return std::make_unique<LookupTable>(box3(), table({6, 5, 8})); };
  spec.weight_sum = 1.0;
  spec.make_fit = [] { return std::make_unique<LookupTable>(square(), table({20})); };
  spec.fit_rmse_bound = 0.11;  // measured 0.0886
  conformance::run(spec);
}

TEST_CASE("conformance: lookup table, skewed", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "lookup-table-skewed";
  spec.make = [] { return std::make_unique<LookupTable>(box3(), table({6, 5, 7}), mixed_skew()); };
  // Same resolution, identity skewing: the InputMap header differs.
  spec.make_other_shape = [] { return std::make_unique<LookupTable>(box3(), table({6, 5, 7})); };
  spec.weight_sum = 1.0;
  spec.make_fit = [] {
    return std::make_unique<LookupTable>(square(), table({20}), Skewing::uniform(2, SkewMap::sigmoid(0.5, 2.0)));
  };
  spec.fit_rmse_bound = 0.115;  // measured 0.0917
  conformance::run(spec);
}

TEST_CASE("conformance: cmac, dense, uniform offsets", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "cmac-dense-uniform";
  spec.make = [] { return std::make_unique<Cmac>(box3(), tiles(4, {4, 3, 5}, TileOffsets::uniform)); };
  spec.make_other_shape = [] { return std::make_unique<Cmac>(box3(), tiles(8, {4, 3, 5}, TileOffsets::uniform)); };
  spec.weight_sum = 4.0;
  spec.make_fit = [] { return std::make_unique<Cmac>(square(), tiles(8, {8}, TileOffsets::uniform)); };
  spec.fit_rmse_bound = 0.044;  // measured 0.0351
  conformance::run(spec);
}

TEST_CASE("conformance: cmac, dense, asymmetric offsets, skewed", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "cmac-dense-asymmetric";
  spec.make = [] { return std::make_unique<Cmac>(box3(), tiles(8, {5}, TileOffsets::asymmetric), mixed_skew()); };
  spec.make_other_shape = [] {
    return std::make_unique<Cmac>(box3(), tiles(8, {5}, TileOffsets::uniform), mixed_skew());
  };
  spec.weight_sum = 8.0;
  spec.make_fit = [] { return std::make_unique<Cmac>(square(), tiles(8, {8}, TileOffsets::asymmetric)); };
  spec.fit_rmse_bound = 0.040;  // measured 0.0324
  conformance::run(spec);
}

TEST_CASE("conformance: cmac, hashed into a small table (collisions)", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "cmac-hashed-small";
  spec.make = [] {
    return std::make_unique<Cmac>(box3(), tiles(8, {6}, TileOffsets::asymmetric, TileStorage::hashed, 257),
                                  Skewing::uniform(3, SkewMap::power(0.5, 1.5)));
  };
  spec.make_other_shape = [] {
    return std::make_unique<Cmac>(box3(), tiles(8, {6}, TileOffsets::asymmetric, TileStorage::hashed, 256),
                                  Skewing::uniform(3, SkewMap::power(0.5, 1.5)));
  };
  spec.weight_sum = 8.0;
  spec.make_fit = [] {
    return std::make_unique<Cmac>(square(), tiles(8, {8}, TileOffsets::asymmetric, TileStorage::hashed, 4096));
  };
  spec.fit_rmse_bound = 0.052;  // measured 0.0415 (4096 slots for 648 tiles)
  conformance::run(spec);
}

TEST_CASE("conformance: cmac, hashed into a roomy table", "[unit][conformance]") {
  conformance::Spec spec;
  spec.label = "cmac-hashed-roomy";
  spec.make = [] {
    return std::make_unique<Cmac>(box3(), tiles(4, {5, 4, 3}, TileOffsets::uniform, TileStorage::hashed, 1 << 14));
  };
  spec.make_other_shape = [] {
    return std::make_unique<Cmac>(box3(), tiles(4, {5, 4, 3}, TileOffsets::uniform, TileStorage::dense));
  };
  spec.weight_sum = 4.0;
  conformance::run(spec);
}
