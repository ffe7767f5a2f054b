// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/check.hpp"

namespace lara {
namespace {

// Printable ASCII kept, everything else as \xNN; a newline or tab in a message as \n, \t.
std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto b = static_cast<unsigned char>(c);
    if (b >= 0x20 && b < 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      static const char* const hex = "0123456789abcdef";
      out += "\\x";
      out += hex[b >> 4];
      out += hex[b & 15];
    }
  }
  return out;
}

std::string elide_middle(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  const std::size_t keep = max_chars / 2;
  return std::string(text.substr(0, keep)) + "...(" + std::to_string(text.size()) + " bytes)..." +
         std::string(text.substr(text.size() - keep));
}

}  // namespace

std::string quote_for_message(std::string_view text, std::size_t max_chars) {
  return escape(elide_middle(text, max_chars));
}

std::string cap_message(std::string_view message, std::size_t max_chars) {
  return elide_middle(escape(message), max_chars);
}

}  // namespace lara
