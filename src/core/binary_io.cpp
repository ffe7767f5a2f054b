// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/binary_io.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lara/core/atomic_file.hpp"

namespace lara {
namespace {

constexpr char kMagic[8] = {'L', 'A', 'R', 'A', 'b', 'i', 'n', '\0'};
// Arrays longer than this are refused before any allocation: a corrupted length must not
// make the reader allocate without bound.
constexpr std::uint64_t kMaxArray = std::uint64_t{1} << 36;

std::uint64_t to_bits(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

double from_bits(std::uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return h;
}

void BinaryWriter::u32(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) buffer_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void BinaryWriter::u64(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) buffer_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void BinaryWriter::f64(double v) { u64(to_bits(v)); }

void BinaryWriter::str(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size()));
  buffer_.append(s.data(), s.size());
}

void BinaryWriter::f64s(const double* data, std::size_t n) {
  u64(n);
  for (std::size_t i = 0; i < n; ++i) f64(data[i]);
}

BinaryReader::BinaryReader(std::string payload, std::string source)
    : payload_(std::move(payload)), source_(std::move(source)) {}

void BinaryReader::fail(const std::string& message) const {
  throw std::runtime_error(source_ + ": " + message);
}

void BinaryReader::need(std::size_t n, const char* what) const {
  if (remaining() < n) {
    fail(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
         std::to_string(remaining()) + " left");
  }
}

std::uint8_t BinaryReader::u8(const char* what) {
  need(1, what);
  return static_cast<std::uint8_t>(payload_[pos_++]);
}

std::uint32_t BinaryReader::u32(const char* what) {
  need(4, what);
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{static_cast<unsigned char>(payload_[pos_++])} << (8 * i);
  return v;
}

std::uint64_t BinaryReader::u64(const char* what) {
  need(8, what);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{static_cast<unsigned char>(payload_[pos_++])} << (8 * i);
  return v;
}

double BinaryReader::f64(const char* what) { return from_bits(u64(what)); }

std::string BinaryReader::str(const char* what) {
  const std::uint32_t n = u32(what);
  need(n, what);
  std::string s = payload_.substr(pos_, n);
  pos_ += n;
  return s;
}

std::vector<double> BinaryReader::f64s(const char* what) {
  const std::uint64_t n = u64(what);
  if (n > kMaxArray || n * 8 > remaining()) {
    fail(std::string("truncated or corrupt: ") + what + " claims " + std::to_string(n) +
         " values, " + std::to_string(remaining()) + " bytes left");
  }
  std::vector<double> v(static_cast<std::size_t>(n));
  for (auto& x : v) x = f64(what);
  return v;
}

Eigen::VectorXd BinaryReader::vec(const char* what) {
  const std::vector<double> v = f64s(what);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void BinaryReader::expect_end() const {
  if (remaining() != 0) fail("corrupt: " + std::to_string(remaining()) + " unexpected trailing bytes");
}

std::string pack_binary(std::string_view kind, std::uint32_t kind_version, const BinaryWriter& payload) {
  BinaryWriter out;
  std::string bytes(kMagic, sizeof kMagic);
  out.u32(kContainerVersion);
  out.str(kind);
  out.u32(kind_version);
  out.u64(payload.bytes().size());
  bytes += out.bytes();
  bytes += payload.bytes();
  BinaryWriter sum;
  sum.u64(fnv1a64(bytes));
  bytes += sum.bytes();
  return bytes;
}

BinaryReader unpack_binary(std::string bytes, std::string_view kind, std::uint32_t max_version,
                           std::uint32_t* version_found, std::string source) {
  BinaryReader whole(bytes, source);
  if (bytes.size() < sizeof kMagic + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    whole.fail("not a lara binary file (bad magic)");
  }
  for (std::size_t i = 0; i < sizeof kMagic; ++i) whole.u8("magic");
  const std::uint32_t container = whole.u32("container version");
  if (container != kContainerVersion) {
    whole.fail("container version " + std::to_string(container) + " is not supported (expected " +
               std::to_string(kContainerVersion) + ")");
  }
  const std::string found_kind = whole.str("kind");
  if (found_kind != kind) {
    whole.fail("holds a '" + quote_for_message(found_kind) + "', expected a '" + std::string(kind) + "'");
  }
  const std::uint32_t version = whole.u32("kind version");
  if (version == 0 || version > max_version) {
    whole.fail("'" + quote_for_message(found_kind) + "' format version " + std::to_string(version) +
               " is not supported (this build reads up to " + std::to_string(max_version) + ")");
  }
  const std::uint64_t length = whole.u64("payload length");
  if (whole.remaining() < 8 || length != whole.remaining() - 8) {
    whole.fail("truncated or corrupt: payload length " + std::to_string(length) + " but " +
               std::to_string(whole.remaining()) + " bytes follow the header");
  }
  const std::size_t header = bytes.size() - whole.remaining();
  BinaryReader tail(bytes.substr(bytes.size() - 8), source);
  const std::uint64_t stored = tail.u64("checksum");
  if (stored != fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8))) {
    whole.fail("corrupt: checksum mismatch");
  }
  if (version_found) *version_found = version;
  return BinaryReader(bytes.substr(header, static_cast<std::size_t>(length)), std::move(source));
}

void save_binary(const std::string& path, std::string_view kind, std::uint32_t kind_version,
                 const BinaryWriter& payload) {
  write_text_atomic(path, pack_binary(kind, kind_version, payload));
}

BinaryReader load_binary(const std::string& path, std::string_view kind, std::uint32_t max_version,
                         std::uint32_t* version_found) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::ostringstream content;
  content << in.rdbuf();
  return unpack_binary(content.str(), kind, max_version, version_found, path);
}

}  // namespace lara
