// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Python classes of the `...Params` structs, generated from their one description
// (lara/core/params.hpp): a property per field with its doc, default, range and unit, keyword
// construction (checked against the limits), repr, ==, pickling and the description itself.
#pragma once

#include <set>
#include <type_traits>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "lara/core/params.hpp"

namespace lara::python {

namespace py = pybind11;

namespace detail {

/// The Python spelling of a field: a keyword gets a trailing underscore (lambda -> lambda_).
inline std::string python_name(const char* name) {
  static const std::set<std::string> keywords = {
      "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class", "continue", "def", "del",
      "elif", "else", "except", "finally", "for", "from", "global", "if", "import", "in", "is", "lambda",
      "nonlocal", "not", "or", "pass", "raise", "return", "try", "while", "with", "yield"};
  std::string n(name);
  return keywords.count(n) ? n + "_" : n;
}

template <class T, class = void>
struct has_validate : std::false_type {};
template <class T>
struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate())>> : std::true_type {};

/// "doc (default 0.5; (0, 1]; s)".
inline std::string field_doc(const ParamDoc& row) {
  std::string extra = "default " + row.default_value;
  if (!row.range.empty()) extra += "; " + row.range;
  if (!row.unit.empty()) extra += "; " + row.unit;
  return row.doc + (row.doc.empty() ? "" : " ") + "(" + extra + ")";
}

/// Sets the named fields of `t` from a mapping through a non-owning Python view of it (so each
/// field's own conversion applies). Unknown names raise TypeError listing the fields.
template <class T>
void assign_fields(T& t, const py::dict& values, const std::vector<std::string>& fields, const std::string& type) {
  py::object self = py::cast(&t, py::return_value_policy::reference);
  for (auto item : values) {
    const std::string key = py::str(item.first);
    if (std::find(fields.begin(), fields.end(), key) == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f;
      throw py::type_error(type + " has no field '" + key + "' (fields: " + known + ")");
    }
    py::setattr(self, key.c_str(), item.second);
  }
}

}  // namespace detail

/// Description rows as a list of dicts (key, type, default, range, unit, doc).
inline py::list rows_to_python(const std::vector<ParamDoc>& rows) {
  py::list out;
  for (const auto& r : rows) {
    py::dict d;
    d["key"] = r.key;
    d["type"] = r.type;
    d["default"] = r.default_value;
    d["range"] = r.range;
    d["unit"] = r.unit;
    d["doc"] = r.doc;
    out.append(d);
  }
  return out;
}

/// The rows of T's description (with the defaults of `values`) as a list of dicts.
template <class T>
py::list describe_rows(const T& values = T{}) {
  return rows_to_python(describe_params(values));
}

/// Binds every field of T's table (ParamTraits<T>) on `cls`, which must be a class of T alone,
/// and adds `T(**fields)` (validated), `__repr__`, `__eq__`, pickling, `validate()`, `_fields()`
/// and the static `describe()`. The class docstring is `summary` and the table of the fields.
template <class T, class... Extra>
void def_params(py::class_<T, Extra...>& cls, const std::string& summary) {
  const std::string type = py::str(cls.attr("__name__"));
  std::vector<std::string> fields;
  std::string table;
  const T defaults{};
  for_each_field<T>([&](const auto& f) {
    using M = std::remove_cv_t<std::remove_reference_t<decltype(defaults.*(f.member()))>>;
    const std::string name = detail::python_name(f.name());
    std::string doc;
    if constexpr (lara::detail::has_param_traits<M>::value) {
      doc = std::string(f.doc()) + (f.doc()[0] ? " " : "") + "(a nested parameter object)";
    } else {
      doc = detail::field_doc({f.name(), FieldCodec<M>::type(f.limits()), FieldCodec<M>::format(defaults.*(f.member())),
                               FieldCodec<M>::range(f.limits()), f.unit(), f.doc()});
    }
    // As def_readwrite, but the setter checks the field's limits (or a nested struct's), so a
    // parameter object never holds a value its constructor would refuse.
    const auto member = f.member();
    const ParamLimits limits = f.limits();
    const std::string qualified = type + "." + name;
    cls.def_property(
        name.c_str(), [member](const T& t) -> const M& { return t.*member; },
        [member, limits, qualified](T& t, const M& v) {
          if constexpr (lara::detail::has_param_traits<M>::value) {
            validate_params(v, qualified);
          } else {
            const std::string problem = FieldCodec<M>::problem(v, limits);
            if (!problem.empty()) throw py::value_error(qualified + " " + problem);
          }
          t.*member = v;
        },
        py::return_value_policy::reference_internal, doc.c_str());
    table += "\n    " + name + ": " + doc;
    fields.push_back(name);
  });
  cls.attr("__doc__") = summary + "\n\nFields (keyword arguments of the constructor):" + table;
  cls.def(py::init([fields, type](const py::kwargs& kw) {
            T t{};
            detail::assign_fields(t, kw, fields, type);
            if constexpr (detail::has_validate<T>::value) {
              t.validate();
            } else {
              validate_params(t);
            }
            return t;
          }),
          ("The defaults, with any of the fields given by keyword: " + type +
           "(field=value, ...); a value out of its range raises ValueError naming the field.")
              .c_str());
  cls.def("validate", [](const T& t) {
    if constexpr (detail::has_validate<T>::value) {
      t.validate();
    } else {
      validate_params(t);
    }
  }, "Raise ValueError naming the first field out of its range (or breaking a rule between fields).");
  cls.def("_fields", [fields](py::object self) {
    py::dict d;
    for (const auto& f : fields) d[py::str(f)] = self.attr(f.c_str());
    return d;
  }, "The fields as a dict.");
  cls.def_static("describe", [] { return describe_rows<T>(); },
                 "The description of every field (nested ones dotted): key, type, default, range, unit, doc.");
  cls.def("__repr__", [fields, type](py::object self) {
    std::string s = type + "(";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      s += (i ? ", " : "") + fields[i] + "=" + py::repr(self.attr(fields[i].c_str())).cast<std::string>();
    }
    return s + ")";
  });
  cls.def("__eq__", [](const T& a, py::object other) {
    return py::isinstance<T>(other) && params_equal(a, other.cast<const T&>());
  });
  cls.attr("__hash__") = py::none();
  cls.def(py::pickle(
      [fields](py::object self) {
        py::dict d;
        for (const auto& f : fields) d[py::str(f)] = self.attr(f.c_str());
        return d;
      },
      [fields, type](const py::dict& d) {
        T t{};
        detail::assign_fields(t, d, fields, type);
        return t;
      }));
}

}  // namespace lara::python
