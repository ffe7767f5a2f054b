// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// One description per parameter. Every `...Params` struct of lara has a `ParamTraits<T>`
/// specialisation right below it that lists its fields once — name, member, limits, unit and a
/// line of documentation; the default is the member's own initialiser — and everything else is
/// generated from that table:
///  * `validate_params(p)`: the limit checks of every field, with messages that name
///    "<struct>.<field>" and the value (what the `validate()` members call);
///  * `read_params(table, p)`: the reader of experiment-file tables, with "file:line: key" in
///    every message (values absent from the table keep p's, so presets and defaults compose);
///  * `describe_params<T>()`: the rows `lara show`, `lara list`, the Python docstrings and the
///    docs' tables print;
///  * `format_params(p)`: a canonical "key=value ..." text (cache keys, reports);
///  * in Python (python/src/params.hpp): keyword construction, `__repr__`, `__eq__`, pickling.
///
/// A table is written as
///
///     template <> struct ParamTraits<SarsaParams> {
///       static constexpr const char* name = "sarsa";          // prefix of messages
///       static auto fields() {
///         return std::make_tuple(
///             field("alpha", &SarsaParams::alpha).above(0).max(1).doc("step size"), ...);
///       }
///       static void check(const SarsaParams&);                 // optional: cross-field rules
///     };
///
/// Field types: floating point and integer scalars, bool, enums with an `EnumNames`
/// specialisation, std::string, std::vector of numbers, Eigen vectors and matrices of double,
/// nested structs that have ParamTraits (a sub-table, or flattened into the same table), and any
/// type with a `FieldCodec` specialisation of its own (e.g. an approximator choice).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lara/core/check.hpp"
#include "lara/core/config.hpp"

namespace lara {

/// The parameter table of T; specialised next to each Params struct (see the file comment).
template <class T>
struct ParamTraits;

/// The configuration names of an enum's values, first = default spelling; specialise with
/// `static constexpr std::array<std::pair<E, const char*>, N> values{{...}};`.
template <class E>
struct EnumNames;

/// The name of an enum value ("?" for a value without one).
template <class E>
const char* enum_name(E value) noexcept {
  for (const auto& [v, n] : EnumNames<E>::values) {
    if (v == value) return n;
  }
  return "?";
}

/// Every name of an enum, in declaration order.
template <class E>
std::vector<std::string> enum_names() {
  std::vector<std::string> out;
  for (const auto& entry : EnumNames<E>::values) out.emplace_back(entry.second);
  return out;
}

/// The enum value called `name`; std::invalid_argument naming `field` and the known names otherwise.
template <class E>
E parse_enum(std::string_view name, std::string_view field) {
  for (const auto& [v, n] : EnumNames<E>::values) {
    if (name == n) return v;
  }
  std::string known;
  for (const auto& entry : EnumNames<E>::values) known += (known.empty() ? "" : ", ") + std::string(entry.second);
  throw std::invalid_argument(std::string(field) + " must be one of " + known + "; got '" + quote_for_message(name) + "'");
}

/// Limits of a field: bounds of numbers (or of each entry of an array), and array lengths.
struct ParamLimits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::int64_t int_lo = std::numeric_limits<std::int64_t>::min();
  std::int64_t int_hi = std::numeric_limits<std::int64_t>::max();
  std::size_t min_size = 0, max_size = std::numeric_limits<std::size_t>::max();
};

/// One row of a parameter description.
struct ParamDoc {
  std::string key;            ///< dotted within the table: "alpha", "search.count"
  std::string type;           ///< "number", "integer", "boolean", "string", "choice", "numbers", ...
  std::string default_value;  ///< as written in an experiment file: 0.5, "grid", [10], true
  std::string range;          ///< "(0, 1]", ">= 1", "1 to 64 entries, each >= 1", "rk4 | euler"; empty when any
  std::string unit;           ///< "s", "m/s"; empty when none
  std::string doc;            ///< one line
};

/// One field of a ParamTraits table: a member of T with its name, limits, unit and doc.
template <class T, class M>
class Field {
 public:
  Field(const char* name, M T::*member) : name_(name), member_(member) {}
  /// Lower bound, inclusive (integers: the smallest allowed value).
  Field min(double v) && { return std::move(*this).set_lo(v, false); }
  /// Upper bound, inclusive.
  Field max(double v) && { return std::move(*this).set_hi(v, false); }
  /// Lower bound, exclusive (numbers only).
  Field above(double v) && { return std::move(*this).set_lo(v, true); }
  /// Upper bound, exclusive (numbers only).
  Field below(double v) && { return std::move(*this).set_hi(v, true); }
  /// Allowed lengths of an array.
  Field size(std::size_t lo, std::size_t hi) && {
    limits_.min_size = lo;
    limits_.max_size = hi;
    return std::move(*this);
  }
  Field unit(const char* u) && {
    unit_ = u;
    return std::move(*this);
  }
  Field doc(const char* d) && {
    doc_ = d;
    return std::move(*this);
  }
  /// A nested struct whose fields are read from the same table (no sub-table).
  Field flatten() && {
    flatten_ = true;
    return std::move(*this);
  }

  const char* name() const noexcept { return name_; }
  M T::*member() const noexcept { return member_; }
  const ParamLimits& limits() const noexcept { return limits_; }
  const char* unit() const noexcept { return unit_; }
  const char* doc() const noexcept { return doc_; }
  bool flattened() const noexcept { return flatten_; }

 private:
  Field set_lo(double v, bool open) && {
    limits_.lo = v;
    limits_.lo_open = open;
    limits_.int_lo = static_cast<std::int64_t>(open ? std::floor(v) + 1 : std::ceil(v));
    return std::move(*this);
  }
  Field set_hi(double v, bool open) && {
    limits_.hi = v;
    limits_.hi_open = open;
    limits_.int_hi = v >= 9.2e18 ? std::numeric_limits<std::int64_t>::max()
                                 : static_cast<std::int64_t>(open ? std::ceil(v) - 1 : std::floor(v));
    return std::move(*this);
  }
  const char* name_;
  M T::*member_;
  ParamLimits limits_;
  const char* unit_ = "";
  const char* doc_ = "";
  bool flatten_ = false;
};

/// Starts the description of one field (see the file comment).
template <class T, class M>
Field<T, M> field(const char* name, M T::*member) {
  return Field<T, M>(name, member);
}

namespace detail {

template <class T, class = void>
struct has_param_traits : std::false_type {};
template <class T>
struct has_param_traits<T, std::void_t<decltype(ParamTraits<T>::fields())>> : std::true_type {};

template <class T, class = void>
struct has_param_check : std::false_type {};
template <class T>
struct has_param_check<T, std::void_t<decltype(ParamTraits<T>::check(std::declval<const T&>()))>> : std::true_type {};

template <class E, class = void>
struct has_enum_names : std::false_type {};
template <class E>
struct has_enum_names<E, std::void_t<decltype(EnumNames<E>::values)>> : std::true_type {};

template <class M>
struct is_std_vector : std::false_type {};
template <class S, class A>
struct is_std_vector<std::vector<S, A>> : std::true_type {};

template <class M>
struct scalar_of {
  using type = double;
};
template <class S, class A>
struct scalar_of<std::vector<S, A>> {
  using type = S;
};

template <class M>
struct is_eigen_double : std::false_type {};
template <int R, int C, int O, int MR, int MC>
struct is_eigen_double<Eigen::Matrix<double, R, C, O, MR, MC>> : std::true_type {};

template <class S>
inline constexpr bool is_integer_v = std::is_integral_v<S> && !std::is_same_v<S, bool>;

/// Shortest text that reads back as the same double ("0.05", "1e-06", "inf").
std::string format_number(double v);
/// The interval or one-sided bound of a number: "(0, 1]", ">= 0", "" (any finite number).
std::string number_range(const ParamLimits& l);
/// The bounds of an integer of type range [type_lo, type_hi]: "[1, 64]", ">= 1", "".
std::string integer_range(const ParamLimits& l, std::int64_t type_lo, std::int64_t type_hi);
/// "" when x is finite and within the limits, else "must be in (0, 1], got 3".
std::string number_problem(double x, const ParamLimits& l);
/// "" when x lies within the limits and the type's range, else "must be in [1, 64], got 0".
std::string integer_problem(long double x, const ParamLimits& l, std::int64_t type_lo, std::int64_t type_hi);
/// "" when an array of n entries is allowed, else "must have 1 to 64 entries, got 0".
std::string size_problem(std::size_t n, const ParamLimits& l);
/// "1 to 64 entries", "2 entries", "" (any length).
std::string size_range(const ParamLimits& l);
/// Joins non-empty parts with ", ".
std::string join_nonempty(const std::string& a, const std::string& b);

template <class S>
std::int64_t type_lo() {
  if constexpr (std::is_signed_v<S>) {
    return static_cast<std::int64_t>(std::numeric_limits<S>::min());
  } else {
    return 0;
  }
}
template <class S>
std::int64_t type_hi() {
  if constexpr (sizeof(S) >= sizeof(std::int64_t)) {
    return std::numeric_limits<std::int64_t>::max();
  } else {
    return static_cast<std::int64_t>(std::numeric_limits<S>::max());
  }
}

}  // namespace detail

/// How one field type is described, checked and read. Specialise it for a type of your own
/// (e.g. a choice among registered approximators); the primary template handles the built-in
/// kinds listed in the file comment.
template <class M, class = void>
struct FieldCodec {
  static_assert(detail::is_integer_v<M> || std::is_floating_point_v<M> || std::is_same_v<M, bool> ||
                    std::is_enum_v<M> || std::is_same_v<M, std::string> || detail::is_std_vector<M>::value ||
                    detail::is_eigen_double<M>::value,
                "lara: no FieldCodec for this parameter type");

  using Scalar = typename detail::scalar_of<M>::type;

  /// What the value is ("number", "integer", "choice", "numbers", ...).
  static std::string type(const ParamLimits&) {
    if constexpr (std::is_same_v<M, bool>) {
      return "boolean";
    } else if constexpr (std::is_enum_v<M>) {
      return "choice";
    } else if constexpr (std::is_same_v<M, std::string>) {
      return "string";
    } else if constexpr (std::is_floating_point_v<M>) {
      return "number";
    } else if constexpr (detail::is_integer_v<M>) {
      return "integer";
    } else if constexpr (detail::is_std_vector<M>::value) {
      return detail::is_integer_v<Scalar> ? "integers" : "numbers";
    } else if constexpr (M::ColsAtCompileTime == 1) {
      return "numbers";
    } else {
      return "matrix (rows of numbers)";
    }
  }

  /// The value as written in an experiment file.
  static std::string format(const M& v) {
    if constexpr (std::is_same_v<M, bool>) {
      return v ? "true" : "false";
    } else if constexpr (std::is_enum_v<M>) {
      return std::string("\"") + enum_name(v) + "\"";
    } else if constexpr (std::is_same_v<M, std::string>) {
      return "\"" + v + "\"";
    } else if constexpr (std::is_floating_point_v<M>) {
      return detail::format_number(static_cast<double>(v));
    } else if constexpr (detail::is_integer_v<M>) {
      return std::to_string(v);
    } else if constexpr (detail::is_std_vector<M>::value) {
      std::string out = "[";
      for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + FieldCodec<Scalar>::format(v[i]);
      return out + "]";
    } else if constexpr (M::ColsAtCompileTime == 1) {
      std::string out = "[";
      for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + detail::format_number(v(i));
      return out + "]";
    } else {
      std::string out = "[";
      for (Eigen::Index r = 0; r < v.rows(); ++r) {
        out += r ? ", [" : "[";
        for (Eigen::Index c = 0; c < v.cols(); ++c) out += (c ? ", " : "") + detail::format_number(v(r, c));
        out += "]";
      }
      return out + "]";
    }
  }

  /// The allowed values, as text ("" when any value of the type is allowed).
  static std::string range(const ParamLimits& l) {
    if constexpr (std::is_enum_v<M>) {
      std::string out;
      for (const auto& entry : EnumNames<M>::values) out += (out.empty() ? "" : " | ") + std::string(entry.second);
      return out;
    } else if constexpr (std::is_floating_point_v<M>) {
      return detail::number_range(l);
    } else if constexpr (detail::is_integer_v<M>) {
      return detail::integer_range(l, detail::type_lo<M>(), detail::type_hi<M>());
    } else if constexpr (detail::is_std_vector<M>::value) {
      const std::string each = detail::is_integer_v<Scalar>
                                   ? detail::integer_range(l, detail::type_lo<Scalar>(), detail::type_hi<Scalar>())
                                   : detail::number_range(l);
      return detail::join_nonempty(detail::size_range(l), each.empty() ? "" : "each " + each);
    } else if constexpr (detail::is_eigen_double<M>::value) {
      ParamLimits sized = l;
      if constexpr (M::SizeAtCompileTime != Eigen::Dynamic) sized.min_size = sized.max_size = M::SizeAtCompileTime;
      const std::string each = detail::number_range(l);
      return detail::join_nonempty(detail::size_range(sized), each.empty() ? "" : "each " + each);
    } else {
      return "";
    }
  }

  /// "" when v is allowed, else what is wrong ("must be in (0, 1], got 3").
  static std::string problem(const M& v, const ParamLimits& l) {
    if constexpr (std::is_floating_point_v<M>) {
      return detail::number_problem(static_cast<double>(v), l);
    } else if constexpr (detail::is_integer_v<M>) {
      return detail::integer_problem(static_cast<long double>(v), l, detail::type_lo<M>(), detail::type_hi<M>());
    } else if constexpr (detail::is_std_vector<M>::value) {
      std::string p = detail::size_problem(v.size(), l);
      for (std::size_t i = 0; p.empty() && i < v.size(); ++i) {
        const std::string e = FieldCodec<Scalar>::problem(v[i], l);
        if (!e.empty()) p = "entry " + std::to_string(i) + " " + e;
      }
      return p;
    } else if constexpr (detail::is_eigen_double<M>::value) {
      std::string p = detail::size_problem(static_cast<std::size_t>(v.cols() == 1 ? v.size() : v.rows()), l);
      for (Eigen::Index i = 0; p.empty() && i < v.size(); ++i) {
        const std::string e = detail::number_problem(v.data()[i], l);
        if (!e.empty()) p = "entry " + std::to_string(i) + " " + e;
      }
      return p;
    } else {
      return "";
    }
  }

  /// The value of `key` in `table` (fallback when absent), type- and limit-checked with the
  /// file and line in the message.
  static M read(const Config& table, const std::string& key, const M& fallback, const ParamLimits& l) {
    M v = fallback;
    if constexpr (std::is_same_v<M, bool>) {
      v = table.boolean(key, fallback);
    } else if constexpr (std::is_enum_v<M>) {
      v = parse_enum<M>(table.string(key, enum_name(fallback), enum_names<M>()), key);
    } else if constexpr (std::is_same_v<M, std::string>) {
      v = table.string(key, fallback);
    } else if constexpr (std::is_floating_point_v<M>) {
      v = static_cast<M>(table.number(key, static_cast<double>(fallback)));
    } else if constexpr (detail::is_integer_v<M>) {
      const std::int64_t x = table.integer(key, clamp_to_int64(fallback));
      if (const std::string p = detail::integer_problem(static_cast<long double>(x), l, detail::type_lo<M>(),
                                                        detail::type_hi<M>());
          !p.empty()) {
        table.fail(key, p);
      }
      v = static_cast<M>(x);
    } else if constexpr (detail::is_std_vector<M>::value) {
      if constexpr (detail::is_integer_v<Scalar>) {
        std::vector<std::int64_t> given;
        for (const auto& x : fallback) given.push_back(clamp_to_int64(x));
        given = table.integers(key, given);
        for (std::size_t i = 0; i < given.size(); ++i) {
          const std::string p = detail::integer_problem(static_cast<long double>(given[i]), l,
                                                        detail::type_lo<Scalar>(), detail::type_hi<Scalar>());
          if (!p.empty()) table.fail(key, "entry " + std::to_string(i) + " " + p);
        }
        v.assign(given.begin(), given.end());
      } else {
        const std::vector<double> given = table.numbers(key, std::vector<double>(fallback.begin(), fallback.end()));
        v.assign(given.begin(), given.end());
      }
    } else if constexpr (M::ColsAtCompileTime == 1) {
      const std::vector<double> given =
          table.numbers(key, std::vector<double>(fallback.data(), fallback.data() + fallback.size()));
      if constexpr (M::SizeAtCompileTime != Eigen::Dynamic) {
        if (given.size() != static_cast<std::size_t>(M::SizeAtCompileTime)) {
          table.fail(key, "must have " + std::to_string(M::SizeAtCompileTime) + " entries, got " +
                              std::to_string(given.size()));
        }
      }
      v = Eigen::Map<const Eigen::VectorXd>(given.data(), static_cast<Eigen::Index>(given.size()));
    } else {
      std::vector<std::vector<double>> rows(static_cast<std::size_t>(fallback.rows()));
      for (Eigen::Index r = 0; r < fallback.rows(); ++r) {
        for (Eigen::Index c = 0; c < fallback.cols(); ++c) rows[static_cast<std::size_t>(r)].push_back(fallback(r, c));
      }
      rows = table.matrix(key, rows);
      const std::size_t cols = rows.empty() ? 0 : rows.front().size();
      v.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols));
      for (std::size_t r = 0; r < rows.size(); ++r) {
        if (rows[r].size() != cols) table.fail(key, "rows must all have " + std::to_string(cols) + " entries");
        for (std::size_t c = 0; c < cols; ++c) v(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
      }
    }
    if (const std::string p = problem(v, l); !p.empty()) table.fail(key, p);
    return v;
  }

  static bool equal(const M& a, const M& b) {
    if constexpr (detail::is_eigen_double<M>::value) {
      return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
    } else {
      return a == b;
    }
  }

 private:
  template <class S>
  static std::int64_t clamp_to_int64(S x) {
    if constexpr (std::is_unsigned_v<S> && sizeof(S) >= sizeof(std::int64_t)) {
      return x > static_cast<S>(std::numeric_limits<std::int64_t>::max()) ? std::numeric_limits<std::int64_t>::max()
                                                                          : static_cast<std::int64_t>(x);
    } else {
      return static_cast<std::int64_t>(x);
    }
  }
};

/// The parameters of something that has none.
struct NoParams {};

template <>
struct ParamTraits<NoParams> {
  static constexpr const char* name = "none";
  static std::tuple<> fields() { return {}; }
};

/// Calls f(field) for every field of T's table, in order.
template <class T, class F>
void for_each_field(F&& f) {
  std::apply([&](const auto&... fields) { (f(fields), ...); }, ParamTraits<T>::fields());
}

/// The limits of T's field `name`; std::invalid_argument when T has no such (non-nested) field.
template <class T>
ParamLimits param_limits(std::string_view name) {
  const ParamLimits* found = nullptr;
  ParamLimits copy;
  for_each_field<T>([&](const auto& f) {
    if (!found && name == f.name()) {
      copy = f.limits();
      found = &copy;
    }
  });
  if (!found) throw std::invalid_argument(std::string(ParamTraits<T>::name) + " has no field '" + std::string(name) + "'");
  return copy;
}

namespace detail {
inline std::string dotted(const std::string& prefix, const char* name) {
  return prefix.empty() ? std::string(name) : prefix + "." + name;
}
}  // namespace detail

/// Checks every field of p against its limits, then T's cross-field rules (ParamTraits::check).
/// Throws std::invalid_argument "<prefix>.<field> must be ..., got ..." naming the first bad
/// field; the prefix defaults to ParamTraits<T>::name.
template <class T>
void validate_params(const T& p, const std::string& prefix = ParamTraits<T>::name) {
  for_each_field<T>([&](const auto& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(p.*(f.member()))>>;
    if constexpr (detail::has_param_traits<M>::value) {
      validate_params(p.*(f.member()), f.flattened() ? prefix : detail::dotted(prefix, f.name()));
    } else {
      const std::string problem = FieldCodec<M>::problem(p.*(f.member()), f.limits());
      if (!problem.empty()) throw std::invalid_argument(detail::dotted(prefix, f.name()) + " " + problem);
    }
  });
  if constexpr (detail::has_param_check<T>::value) ParamTraits<T>::check(p);
}

/// Reads T's fields from `table` into p: each key present replaces p's value (type- and
/// limit-checked); absent keys keep it. Nested structs read their sub-table (or, flattened,
/// the same table). A cross-field rule that fails names the table. Every key read is recorded in
/// the Config (for Config::finish and the resolved configuration).
template <class T>
void read_params(const Config& table, T& p) {
  for_each_field<T>([&](const auto& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(p.*(f.member()))>>;
    M& value = p.*(f.member());
    if constexpr (detail::has_param_traits<M>::value) {
      read_params(f.flattened() ? table : table.table(f.name()), value);
    } else {
      value = FieldCodec<M>::read(table, f.name(), value, f.limits());
    }
  });
  if constexpr (detail::has_param_check<T>::value) {
    try {
      ParamTraits<T>::check(p);
    } catch (const std::invalid_argument& e) {
      table.fail_table(e.what());
    }
  }
}

/// The rows of T's description with the values of `values` as defaults, nested keys dotted
/// under `prefix`.
template <class T>
std::vector<ParamDoc> describe_params(const T& values = T{}, const std::string& prefix = "") {
  std::vector<ParamDoc> rows;
  for_each_field<T>([&](const auto& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(values.*(f.member()))>>;
    const M& v = values.*(f.member());
    if constexpr (detail::has_param_traits<M>::value) {
      auto sub = describe_params(v, f.flattened() ? prefix : detail::dotted(prefix, f.name()));
      rows.insert(rows.end(), sub.begin(), sub.end());
    } else {
      rows.push_back({detail::dotted(prefix, f.name()), FieldCodec<M>::type(f.limits()), FieldCodec<M>::format(v),
                      FieldCodec<M>::range(f.limits()), f.unit(), f.doc()});
    }
  });
  return rows;
}

/// "key=value key=value ..." of every field (nested keys dotted): a canonical text of p.
template <class T>
std::string format_params(const T& p) {
  std::string out;
  for (const auto& row : describe_params(p)) out += (out.empty() ? "" : " ") + row.key + "=" + row.default_value;
  return out;
}

/// True when every field of a equals b's.
template <class T>
bool params_equal(const T& a, const T& b) {
  bool same = true;
  for_each_field<T>([&](const auto& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(a.*(f.member()))>>;
    if constexpr (detail::has_param_traits<M>::value) {
      same = same && params_equal(a.*(f.member()), b.*(f.member()));
    } else {
      same = same && FieldCodec<M>::equal(a.*(f.member()), b.*(f.member()));
    }
  });
  return same;
}

}  // namespace lara
