// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Saving and loading the case memory: bit-exact round trips, and every kind of bad file
// rejected with a clear error while the memory stays as it was.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "lara/core/binary_io.hpp"
#include "lara/core/rng.hpp"
#include "lara/memory/case_memory.hpp"

using lara::CaseId;
using lara::CaseMemory;
using lara::CaseMemoryParams;
using Catch::Matchers::Contains;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lara_test_memory_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A memory with awkward values: signed zero, a subnormal, huge magnitudes, extreme ids, and a
// history of removals and moves.
CaseMemory<3> awkward_memory() {
  CaseMemory<3> m(CaseMemoryParams{3, 0.7, 0.25});
  lara::Rng rng(5);
  for (CaseId id = 0; id < 400; ++id) m.insert(id * 3, Eigen::Vector3d(rng.uniform(), rng.normal(), rng.uniform(-1, 1)));
  for (CaseId id = 0; id < 400; id += 7) m.remove(id * 3);
  for (CaseId id = 1; id < 400; id += 5) if (id % 7 != 0) m.move(id * 3, Eigen::Vector3d(rng.uniform(), 0.0, -rng.uniform()));
  m.insert(std::numeric_limits<CaseId>::max(), Eigen::Vector3d(-0.0, 4.9406564584124654e-324, 1e300));
  m.insert(1, Eigen::Vector3d(-1e-300, -0.0, 0.1));
  return m;
}

lara::BinaryWriter payload(std::uint64_t dim, std::uint64_t leaf_size, double balance, double fraction,
                           std::uint64_t count) {
  lara::BinaryWriter w;
  w.u64(dim);
  w.u64(leaf_size);
  w.f64(balance);
  w.f64(fraction);
  w.u64(count);
  return w;
}

// Loading `bytes` from a file fails with a message containing `what`, and leaves the memory as
// it was.
template <class Memory>
void expect_rejected(Memory& memory, const std::string& bytes, const std::string& what) {
  const std::string path = temp_path("bad.bin");
  write_file(path, bytes);
  const std::string before = memory.to_bytes();
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(memory.dim(), 0.3);
  const auto near_before = memory.k_nearest(q, 5);
  CHECK_THROWS_WITH(memory.load(path), Contains(what));
  CHECK_THROWS_AS(memory.load(path), std::runtime_error);
  CHECK(memory.to_bytes() == before);
  CHECK(memory.k_nearest(q, 5) == near_before);
  CHECK_NOTHROW(memory.verify_structure());
  std::filesystem::remove(path);
}

}  // namespace

TEST_CASE("case memory io: save and load round-trip bit for bit", "[unit]") {
  const CaseMemory<3> original = awkward_memory();
  const std::string path = temp_path("roundtrip.bin");
  original.save(path);
  CHECK(read_file(path) == original.to_bytes());

  CaseMemory<3> loaded;
  loaded.insert(77, Eigen::Vector3d(1, 2, 3));  // replaced by the load
  loaded.load(path);
  REQUIRE_NOTHROW(loaded.verify_structure());
  CHECK(loaded.size() == original.size());
  CHECK_FALSE(loaded.contains(77));
  CHECK(loaded.params().leaf_size == 3);
  CHECK(loaded.params().balance == 0.7);
  CHECK(loaded.params().rebuild_fraction == 0.25);
  CHECK(loaded.ids() == original.ids());
  for (const CaseId id : original.ids()) {
    const Eigen::Vector3d a = original.point(id), b = loaded.point(id);
    for (int j = 0; j < 3; ++j) REQUIRE(same_bits(a(j), b(j)));
  }
  CHECK(std::signbit(loaded.point(std::numeric_limits<CaseId>::max())(0)));
  lara::Rng rng(8);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d q(rng.uniform(), rng.normal(), rng.uniform(-1, 1));
    REQUIRE(loaded.k_nearest(q, 9) == original.k_nearest(q, 9));
    REQUIRE(loaded.radius_search(q, 0.3) == original.radius_search(q, 0.3));
  }
  // Saving what was loaded gives the same file: the format is canonical (points in id order).
  const std::string again = temp_path("roundtrip2.bin");
  loaded.save(again);
  CHECK(read_file(again) == read_file(path));
  std::filesystem::remove(path);
  std::filesystem::remove(again);
}

TEST_CASE("case memory io: to_bytes and from_bytes, fixed and dynamic", "[unit]") {
  const CaseMemory<3> original = awkward_memory();
  const std::string bytes = original.to_bytes();
  const CaseMemory<3> copy = CaseMemory<3>::from_bytes(bytes);
  CHECK(copy.to_bytes() == bytes);

  // A dynamic memory takes the dimension from the bytes, and writes the same bytes.
  const lara::DynamicCaseMemory dynamic = lara::DynamicCaseMemory::from_bytes(bytes);
  CHECK(dynamic.dim() == 3);
  CHECK(dynamic.to_bytes() == bytes);
  CHECK(dynamic.k_nearest(Eigen::Vector3d(0.5, 0, 0), 4) == original.k_nearest(Eigen::Vector3d(0.5, 0, 0), 4));

  CHECK_THROWS_WITH(CaseMemory<2>::from_bytes(bytes),
                    "bytes: shape mismatch: the file's dimension is 3, this case memory's is 2");
  const lara::DynamicCaseMemory empty(4);
  const lara::DynamicCaseMemory empty_copy = lara::DynamicCaseMemory::from_bytes(empty.to_bytes());
  CHECK(empty_copy.dim() == 4);
  CHECK(empty_copy.empty());
}

TEST_CASE("case memory io: truncated and corrupted files are rejected, the memory unchanged", "[unit]") {
  CaseMemory<2> small;
  small.insert(3, Eigen::Vector2d(0.25, 0.5));
  small.insert(9, Eigen::Vector2d(-1.0, 2.0));
  const std::string bytes = small.to_bytes();

  CaseMemory<2> target;
  for (CaseId id = 0; id < 40; ++id) target.insert(id, Eigen::Vector2d(0.01 * id, 1.0 - 0.02 * id));
  const std::string before = target.to_bytes();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    INFO("prefix of " << n << " bytes");
    CHECK_THROWS_AS(CaseMemory<2>::from_bytes(bytes.substr(0, n)), std::runtime_error);
  }
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    INFO("byte " << i << " flipped");
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x04);
    CHECK_THROWS_AS(CaseMemory<2>::from_bytes(bad), std::runtime_error);
  }
  expect_rejected(target, bytes.substr(0, bytes.size() - 3), "truncated or corrupt");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x01);
  expect_rejected(target, flipped, "checksum mismatch");
  expect_rejected(target, "", "bad magic");
  CHECK(target.to_bytes() == before);

  const std::string missing = temp_path("does-not-exist.bin");
  CHECK_THROWS_WITH(target.load(missing), Contains("cannot open"));
  CHECK(target.to_bytes() == before);
}

TEST_CASE("case memory io: wrong kind, newer version and other dimension are named", "[unit]") {
  CaseMemory<2> target;
  target.insert(1, Eigen::Vector2d(0.1, 0.2));
  lara::BinaryWriter w = payload(2, 8, 0.75, 0.5, 0);

  expect_rejected(target, lara::pack_binary("case-memory", 2, w),
                  "'case-memory' format version 2 is not supported (this build reads up to 1)");
  expect_rejected(target, lara::pack_binary("tile-coder", 1, w), "holds a 'tile-coder', expected a 'case-memory'");

  CaseMemory<3> three;
  three.insert(5, Eigen::Vector3d(1, 2, 3));
  expect_rejected(target, three.to_bytes(), "shape mismatch: the file's dimension is 3, this case memory's is 2");
  lara::DynamicCaseMemory dynamic(2);
  dynamic.insert(8, Eigen::Vector2d(0.5, 0.5));
  expect_rejected(dynamic, three.to_bytes(), "dimension is 3, this case memory's is 2");
}

TEST_CASE("case memory io: a well-formed container with a bad payload is rejected", "[unit]") {
  lara::DynamicCaseMemory target(2);
  target.insert(1, Eigen::Vector2d(0.1, 0.2));
  const auto pack = [](const lara::BinaryWriter& w) { return lara::pack_binary("case-memory", 1, w); };
  const auto point = [](lara::BinaryWriter& w, CaseId id, double x, double y) {
    w.u64(id);
    w.f64(x);
    w.f64(y);
  };
  {
    lara::BinaryWriter w = payload(2, 8, 0.75, 0.5, 2);
    point(w, 4, 0.0, 1.0);
    point(w, 6, std::numeric_limits<double>::quiet_NaN(), 1.0);
    expect_rejected(target, pack(w), "corrupt: point 1 (id 6) has coordinate nan");
  }
  {
    lara::BinaryWriter w = payload(2, 8, 0.75, 0.5, 2);
    point(w, 4, 0.0, 1.0);
    point(w, 4, 0.5, 1.0);
    expect_rejected(target, pack(w), "corrupt: ids are not strictly increasing at point 1 (id 4)");
  }
  {
    lara::BinaryWriter w = payload(2, 8, 0.75, 0.5, 3);  // claims 3 points, holds 1
    point(w, 4, 0.0, 1.0);
    expect_rejected(target, pack(w), "truncated or corrupt: 3 points need");
  }
  {
    lara::BinaryWriter w = payload(2, 8, 0.75, 0.5, 1);
    point(w, 4, 0.0, 1.0);
    w.u8(0);  // one trailing byte
    expect_rejected(target, pack(w), "truncated or corrupt: 1 points need");
  }
  expect_rejected(target, pack(payload(2, 0, 0.75, 0.5, 0)), "corrupt: case_memory.leaf_size must be in [2, 1024], got 0");
  expect_rejected(target, pack(payload(2, 8, 1.5, 0.5, 0)), "corrupt: case_memory.balance must be in (0.5, 1), got 1.5");
  expect_rejected(target, pack(payload(2, 8, 0.75, -1, 0)), "rebuild_fraction must be > 0, got -1");
  expect_rejected(target, pack(payload(0, 8, 0.75, 0.5, 0)), "corrupt: dimension 0");
  lara::BinaryWriter short_header;
  short_header.u64(2);
  expect_rejected(target, pack(short_header), "truncated: leaf_size needs 8 bytes");
}
