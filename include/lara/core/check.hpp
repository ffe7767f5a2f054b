// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The error policy, in two tiers.
///
/// * `LARA_CHECK(cond, msg)` guards everything a user can get wrong (a parameter, an input
///   vector, a file). It is always on and throws `std::invalid_argument` whose message names the
///   field and the offending value; `LARA_CHECK_IO` throws `std::runtime_error` for I/O and
///   malformed files. Python sees these as `ValueError` and `RuntimeError`.
/// * `LARA_ASSERT(cond)` guards internal invariants. It is on unless `NDEBUG` is defined without
///   `LARA_ENABLE_ASSERTS` (Release builds), and aborts with the location.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace lara {
namespace detail {

[[noreturn]] inline void assert_fail(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "lara: internal assertion failed: %s (%s:%d)\n", expr, file, line);
  std::abort();
}

/// Streams every argument into one string; lets a check message mix text and values.
template <class... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << parts);
  return out.str();
}

}  // namespace detail

/// Formats a vector for an error message: "[1, 2, nan]".
template <class Derived>
std::string format_vector(const Eigen::DenseBase<Derived>& v) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v(i);
  out << ']';
  return out.str();
}

}  // namespace lara

/// Throws std::invalid_argument with the streamed message parts when `cond` is false.
#define LARA_CHECK(cond, ...)                                                \
  do {                                                                        \
    if (!(cond)) throw std::invalid_argument(::lara::detail::concat(__VA_ARGS__)); \
  } while (false)

/// Throws std::runtime_error (I/O and file-format errors) when `cond` is false.
#define LARA_CHECK_IO(cond, ...)                                             \
  do {                                                                        \
    if (!(cond)) throw std::runtime_error(::lara::detail::concat(__VA_ARGS__)); \
  } while (false)

#if !defined(NDEBUG) || defined(LARA_ENABLE_ASSERTS)
#define LARA_ASSERT(cond) \
  ((cond) ? static_cast<void>(0) : ::lara::detail::assert_fail(#cond, __FILE__, __LINE__))
#else
#define LARA_ASSERT(cond) static_cast<void>(0)
#endif

namespace lara {

/// Checks that `value` is finite; the message names `field`.
inline void check_finite(double value, const char* field) {
  LARA_CHECK(std::isfinite(value), field, " must be finite, got ", value);
}

/// A user-supplied text as it may appear in an error message: bytes that are not printable
/// ASCII become \xNN (so a message is always valid UTF-8 and one line), and a text longer than
/// `max_chars` keeps its start and end around "...(N bytes)...".
std::string quote_for_message(std::string_view text, std::size_t max_chars = 80);

/// Caps a whole error message at `max_chars` (the middle elided, as quote_for_message) and
/// makes it one printable line: what the CLI prints and Python raises.
std::string cap_message(std::string_view message, std::size_t max_chars = 600);

/// Throws std::domain_error "<who>: <what> became non-finite: <after>, from <before>" unless
/// every entry of `after` is finite: a step or an update that overflows is stopped where it
/// happens, naming the values, instead of carrying inf/NaN into later results or save files.
template <class A, class B>
void check_finite_result(const Eigen::DenseBase<A>& after, const Eigen::DenseBase<B>& before, const char* who,
                         const char* what) {
  if (after.allFinite()) return;
  throw std::domain_error(detail::concat(who, ": ", what, " became non-finite: ", format_vector(after), ", from ",
                                         format_vector(before)));
}

/// Checks that `v` has `expected` entries, all finite; the message names `field`.
template <class Derived>
void check_vector(const Eigen::DenseBase<Derived>& v, Eigen::Index expected, const char* field) {
  LARA_CHECK(v.size() == expected, field, " must have ", expected, " entries, got ", v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    LARA_CHECK(std::isfinite(static_cast<double>(v(i))), field, "[", i,
               "] must be finite, got ", v(i), " in ", format_vector(v));
  }
}

}  // namespace lara
