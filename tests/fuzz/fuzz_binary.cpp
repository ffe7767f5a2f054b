// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Fuzzes every binary save-file reader (binary_targets.hpp). Input: one selector byte, then a
// container as to_bytes() writes it. The low 7 bits of the selector pick the loader; unless
// its high bit is set, the harness first rewrites the checksum of every container it finds in
// the bytes (the innermost first, so nested ones count), so that mutations reach the payload
// parsers instead of stopping at the checksum; with the bit set the bytes go in as they are.
// A rejection (a std::exception) is fine; a crash, a sanitizer report, an abort from an
// inconsistent load, a hang or an unbounded allocation is a bug.
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "binary_targets.hpp"
#include "rejection.hpp"
#include "lara/core/binary_io.hpp"

namespace {

std::uint64_t read_le(const std::string& b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t{static_cast<unsigned char>(b[at + i])} << (8 * i);
  return v;
}

void fix_checksums(std::string& b) {
  static constexpr char kMagic[8] = {'L', 'A', 'R', 'A', 'b', 'i', 'n', '\0'};
  std::vector<std::size_t> starts;
  for (std::size_t at = b.find(kMagic, 0, 8); at != std::string::npos; at = b.find(kMagic, at + 1, 8)) {
    starts.push_back(at);
  }
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) {
    const std::size_t start = *it;
    std::size_t at = start + 8 + 4;  // magic, container version
    if (b.size() < at + 4) continue;
    const std::uint64_t kind_length = read_le(b, at, 4);
    if (kind_length > b.size()) continue;
    at += 4 + kind_length + 4;  // kind, kind version
    if (b.size() < at + 8) continue;
    const std::uint64_t payload = read_le(b, at, 8);
    at += 8;
    if (payload > b.size() || b.size() - at < payload + 8) continue;
    const std::size_t end = at + payload;
    const std::uint64_t sum = lara::fnv1a64(std::string_view(b).substr(start, end - start));
    for (int i = 0; i < 8; ++i) b[end + i] = static_cast<char>((sum >> (8 * i)) & 0xFF);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::vector<lara::fuzz::BinaryTarget>& targets = lara::fuzz::binary_targets();
  const lara::fuzz::BinaryTarget& target = targets[(data[0] & 0x7F) % targets.size()];
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 0x80) == 0) fix_checksums(bytes);
  try {
    target.load(bytes);
  } catch (const std::exception& e) {
    lara::fuzz::show_rejection(e);  // the documented rejection
  }
  return 0;
}
