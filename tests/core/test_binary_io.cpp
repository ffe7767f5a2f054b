// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cstdio>
#include <limits>
#include <stdexcept>

#include "lara/core/binary_io.hpp"

using namespace lara;
using Catch::Matchers::Contains;

namespace {
BinaryWriter sample_payload() {
  BinaryWriter w;
  w.u32(7);
  w.f64(-0.0);
  w.f64(std::numeric_limits<double>::quiet_NaN());
  w.str("cmac");
  w.f64s(std::vector<double>{1.5, -2.25, 1e300});
  w.i64(-42);
  return w;
}
}  // namespace

TEST_CASE("binary io: a payload round-trips bit for bit", "[unit]") {
  const std::string bytes = pack_binary("thing", 3, sample_payload());
  std::uint32_t version = 0;
  BinaryReader r = unpack_binary(bytes, "thing", 3, &version);
  CHECK(version == 3);
  CHECK(r.u32("a") == 7);
  const double negzero = r.f64("b");
  CHECK(negzero == 0.0);
  CHECK(std::signbit(negzero));
  CHECK(std::isnan(r.f64("c")));
  CHECK(r.str("d") == "cmac");
  CHECK(r.f64s("e") == std::vector<double>{1.5, -2.25, 1e300});
  CHECK(r.i64("f") == -42);
  CHECK_NOTHROW(r.expect_end());
  CHECK_THROWS_WITH(r.u8("g"), Contains("truncated: g needs 1 bytes, 0 left"));
}

TEST_CASE("binary io: every truncation and every flipped byte is detected", "[unit]") {
  const std::string bytes = pack_binary("thing", 1, sample_payload());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    CHECK_THROWS_AS(unpack_binary(bytes.substr(0, n), "thing", 1), std::runtime_error);
  }
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    CHECK_THROWS_AS(unpack_binary(bad, "thing", 1), std::runtime_error);
  }
}

TEST_CASE("binary io: wrong kind, newer version and trailing bytes are named", "[unit]") {
  const std::string bytes = pack_binary("tile-coder", 2, sample_payload());
  CHECK_THROWS_WITH(unpack_binary(bytes, "lookup-table", 2, nullptr, "f.bin"),
                    "f.bin: holds a 'tile-coder', expected a 'lookup-table'");
  CHECK_THROWS_WITH(unpack_binary(bytes, "tile-coder", 1),
                    Contains("format version 2 is not supported (this build reads up to 1)"));
  CHECK_THROWS_WITH(unpack_binary("hello world, not lara", "tile-coder", 1), Contains("bad magic"));
  BinaryReader r = unpack_binary(bytes, "tile-coder", 2);
  r.u32("a");
  CHECK_THROWS_WITH(r.expect_end(), Contains("unexpected trailing bytes"));
}

TEST_CASE("binary io: expect_equal names the field, both values and the owner", "[unit]") {
  const BinaryReader r(std::string(), "mem");
  CHECK_NOTHROW(r.expect_equal("tilings", 8u, 8u, "tile coder"));
  CHECK_THROWS_WITH(r.expect_equal("tilings", 8u, 4u, "tile coder"),
                    "mem: shape mismatch: the file's tilings is 8, this tile coder's is 4");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(r.expect_equal("sigma", nan, nan, "approximator"),
                    "mem: shape mismatch: the file's sigma is nan, this approximator's is nan");
  CHECK_THROWS_WITH(r.expect_equal("sigma", 0.1, 0.30000000000000004, "approximator"),
                    Contains("sigma is 0.10000000000000001, this approximator's is 0.30000000000000004"));
  CHECK_THROWS_WITH(r.fail_mismatch("offsets", 1, "uniform", "tile coder"),
                    "mem: shape mismatch: the file's offsets is 1, this tile coder's is uniform");
}

TEST_CASE("binary io: a corrupted array length does not allocate without bound", "[unit]") {
  BinaryWriter w;
  w.u64(std::uint64_t{1} << 60);  // claims 2^60 doubles
  BinaryReader r = unpack_binary(pack_binary("thing", 1, w), "thing", 1);
  CHECK_THROWS_WITH(r.f64s("values"), Contains("values claims"));
}

TEST_CASE("binary io: files are written atomically and errors name the path", "[unit]") {
  const std::string path = "lara_test_binary.bin";
  save_binary(path, "thing", 1, sample_payload());
  BinaryReader r = load_binary(path, "thing", 1);
  CHECK(r.u32("a") == 7);
  CHECK(r.source() == path);
  std::remove(path.c_str());
  CHECK_THROWS_WITH(load_binary("no-such-file.bin", "thing", 1),
                    "no-such-file.bin: cannot open for reading");
}
