// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/params.hpp"

#include <cmath>

namespace lara::detail {

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

namespace {

bool has_lo(const ParamLimits& l) { return std::isfinite(l.lo); }
bool has_hi(const ParamLimits& l) { return std::isfinite(l.hi); }

std::string integer_text(std::int64_t v) { return std::to_string(v); }

}  // namespace

std::string number_range(const ParamLimits& l) {
  if (has_lo(l) && has_hi(l)) {
    return std::string(l.lo_open ? "(" : "[") + format_number(l.lo) + ", " + format_number(l.hi) +
           (l.hi_open ? ")" : "]");
  }
  if (has_lo(l)) return std::string(l.lo_open ? "> " : ">= ") + format_number(l.lo);
  if (has_hi(l)) return std::string(l.hi_open ? "< " : "<= ") + format_number(l.hi);
  return "";
}

std::string integer_range(const ParamLimits& l, std::int64_t type_lo, std::int64_t type_hi) {
  // A bound is shown when the table sets it (or the type is unsigned); the type's own range
  // otherwise goes without saying.
  const std::int64_t lo = std::max(l.int_lo, type_lo), hi = std::min(l.int_hi, type_hi);
  const bool bounded_lo = l.int_lo != std::numeric_limits<std::int64_t>::min() || type_lo == 0;
  const bool bounded_hi = l.int_hi != std::numeric_limits<std::int64_t>::max();
  if (bounded_lo && bounded_hi) return "[" + integer_text(lo) + ", " + integer_text(hi) + "]";
  if (bounded_lo) return ">= " + integer_text(lo);
  if (bounded_hi) return "<= " + integer_text(hi);
  return "";
}

std::string number_problem(double x, const ParamLimits& l) {
  const bool ok = std::isfinite(x) && (l.lo_open ? x > l.lo : x >= l.lo) && (l.hi_open ? x < l.hi : x <= l.hi);
  if (ok) return "";
  const std::string range = number_range(l);
  const bool interval = has_lo(l) && has_hi(l);
  std::string rule = range.empty() ? "" : (interval ? "in " : "") + range;
  if (!std::isfinite(x)) rule = "finite" + (rule.empty() ? "" : " and " + rule);
  return "must be " + rule + ", got " + format_number(x);
}

std::string integer_problem(long double x, const ParamLimits& l, std::int64_t type_lo, std::int64_t type_hi) {
  const std::int64_t lo = std::max(l.int_lo, type_lo), hi = std::min(l.int_hi, type_hi);
  if (x >= static_cast<long double>(lo) && x <= static_cast<long double>(hi)) return "";
  // Both ends are shown when the value breaks the one the range text would leave out.
  std::string range = integer_range(l, type_lo, type_hi);
  if (range.empty() || (range[0] == '>' && x > static_cast<long double>(hi)) ||
      (range[0] == '<' && x < static_cast<long double>(lo))) {
    range = "[" + integer_text(lo) + ", " + integer_text(hi) + "]";
  }
  char got[64];
  std::snprintf(got, sizeof got, "%.0Lf", x);
  return std::string("must be ") + (range[0] == '[' ? "in " : "") + range + ", got " + got;
}

std::string size_range(const ParamLimits& l) {
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  if (l.min_size == 0 && l.max_size == none) return "";
  if (l.min_size == l.max_size) return std::to_string(l.min_size) + (l.min_size == 1 ? " entry" : " entries");
  if (l.max_size == none) return "at least " + std::to_string(l.min_size) + (l.min_size == 1 ? " entry" : " entries");
  return std::to_string(l.min_size) + " to " + std::to_string(l.max_size) + " entries";
}

std::string size_problem(std::size_t n, const ParamLimits& l) {
  if (n >= l.min_size && n <= l.max_size) return "";
  return "must have " + size_range(l) + ", got " + std::to_string(n);
}

std::string join_nonempty(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + ", " + b;
}

}  // namespace lara::detail
