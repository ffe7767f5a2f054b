// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The versioned binary container used by every save/load in lara (approximators, the case
/// memory, agents).
///
/// Layout, all integers little-endian, doubles as their IEEE-754 bit patterns:
///
/// | bytes | field |
/// |---|---|
/// | 8 | magic "LARAbin\0" |
/// | 4 | container version (kContainerVersion) |
/// | 4 + n | kind: u32 length, then n bytes (e.g. "tile-coder") |
/// | 4 | kind version (the object's own format version) |
/// | 8 | payload length in bytes |
/// | ... | payload |
/// | 8 | FNV-1a 64 checksum of everything before it |
///
/// A reader checks all of it before handing out the payload, so that a truncated, corrupted,
/// foreign or newer file raises std::runtime_error naming the path and the problem. Loaders
/// parse into temporaries and only then replace the object's state, so a failed load leaves
/// the object unchanged.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lara/core/check.hpp"

namespace lara {

/// The container's own version.
inline constexpr std::uint32_t kContainerVersion = 1;

/// Appends values to a payload.
class BinaryWriter {
 public:
  void u8(std::uint8_t v) { buffer_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);
  void str(std::string_view s);
  /// A length-prefixed array of doubles.
  void f64s(const double* data, std::size_t n);
  void f64s(const std::vector<double>& v) { f64s(v.data(), v.size()); }
  void vec(const Eigen::Ref<const Eigen::VectorXd>& v) { f64s(v.data(), static_cast<std::size_t>(v.size())); }
  const std::string& bytes() const noexcept { return buffer_; }

 private:
  std::string buffer_;
};

/// Reads values from a payload; every read is bounds-checked and names `what` when the payload
/// ends early.
class BinaryReader {
 public:
  /// Reads from `payload` (copied); `source` names it in error messages (a path, "bytes").
  BinaryReader(std::string payload, std::string source);
  std::uint8_t u8(const char* what);
  std::uint32_t u32(const char* what);
  std::uint64_t u64(const char* what);
  std::int64_t i64(const char* what) { return static_cast<std::int64_t>(u64(what)); }
  double f64(const char* what);
  std::string str(const char* what);
  std::vector<double> f64s(const char* what);
  Eigen::VectorXd vec(const char* what);
  /// Bytes not yet read.
  std::size_t remaining() const noexcept { return payload_.size() - pos_; }
  /// Throws unless the whole payload was read (a longer payload is corrupt, not compatible).
  void expect_end() const;
  /// Throws std::runtime_error "<source>: <message>".
  [[noreturn]] void fail(const std::string& message) const;
  /// The check of a loader whose object must have the file's shape: unless
  /// `file_value == own_value` (so NaN never matches), fails with "shape mismatch: the file's
  /// <field> is <file_value>, this <owner>'s is <own_value>", e.g. field "tilings", owner
  /// "tile coder". Both values have one type, so that the comparison is the one meant.
  template <class T>
  void expect_equal(std::string_view field, const T& file_value, const T& own_value,
                    std::string_view owner) const {
    if (!(file_value == own_value)) fail_mismatch(field, file_value, own_value, owner);
  }
  /// Fails with expect_equal's message, for a check whose compared values are not the ones to
  /// show (an enumeration stored as a byte, a range). Values are streamed as LARA_CHECK's are.
  template <class F, class O>
  [[noreturn]] void fail_mismatch(std::string_view field, const F& file_value, const O& own_value,
                                  std::string_view owner) const {
    fail(detail::concat("shape mismatch: the file's ", field, " is ", file_value, ", this ", owner, "'s is ",
                        own_value));
  }
  const std::string& source() const noexcept { return source_; }

 private:
  void need(std::size_t n, const char* what) const;
  std::string payload_, source_;
  std::size_t pos_ = 0;
};

/// Wraps a payload in the container (header and checksum) and returns the bytes.
std::string pack_binary(std::string_view kind, std::uint32_t kind_version, const BinaryWriter& payload);
/// Checks a container and returns a reader over its payload together with the kind version
/// found; `max_version` is the newest kind version the caller understands.
BinaryReader unpack_binary(std::string bytes, std::string_view kind, std::uint32_t max_version,
                           std::uint32_t* version_found = nullptr, std::string source = "bytes");

/// pack_binary, written atomically to `path`.
void save_binary(const std::string& path, std::string_view kind, std::uint32_t kind_version,
                 const BinaryWriter& payload);
/// Reads `path` and unpack_binary's it; errors name the path.
BinaryReader load_binary(const std::string& path, std::string_view kind, std::uint32_t max_version,
                         std::uint32_t* version_found = nullptr);

/// FNV-1a 64 of a byte string.
std::uint64_t fnv1a64(std::string_view bytes) noexcept;

}  // namespace lara
