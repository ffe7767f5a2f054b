// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Keyword construction, repr and pickling of the plain `...Params` structs, driven by the
// names of their def_readwrite fields (so each struct lists its fields once).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

namespace lara::python {

namespace py = pybind11;

namespace detail {
/// Sets the named fields of `t` from a mapping, through a non-owning Python view of it (so the
/// fields' own pybind11 conversions and checks apply). Unknown names raise TypeError.
template <class T>
void assign_fields(T& t, const py::dict& values, const std::vector<std::string>& fields, const char* type) {
  py::object self = py::cast(&t, py::return_value_policy::reference);
  for (auto item : values) {
    const std::string key = py::str(item.first);
    if (std::find(fields.begin(), fields.end(), key) == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f;
      throw py::type_error(std::string(type) + " has no field '" + key + "' (fields: " + known + ")");
    }
    py::setattr(self, key.c_str(), item.second);
  }
}
}  // namespace detail

/// Adds `T(**fields)`, `__repr__`, `__eq__` and pickling to a params class whose fields are
/// bound with def_readwrite under the names in `fields`.
template <class T, class... Extra>
void def_fields(py::class_<T, Extra...>& cls, std::vector<std::string> fields) {
  const std::string type = py::str(cls.attr("__name__"));
  cls.def(py::init([fields, type](const py::kwargs& kw) {
            T t;
            detail::assign_fields(t, kw, fields, type.c_str());
            return t;
          }),
          ("Default parameters, with any of the fields given by keyword: " + type + "(field=value, ...).").c_str());
  cls.def("_fields", [fields](py::object self) {
    py::dict d;
    for (const auto& f : fields) d[py::str(f)] = self.attr(f.c_str());
    return d;
  }, "The fields as a dict.");
  cls.def("__repr__", [fields, type](py::object self) {
    std::string s = type + "(";
    for (std::size_t i = 0; i < fields.size(); ++i) {
      s += (i ? ", " : "") + fields[i] + "=" + py::repr(self.attr(fields[i].c_str())).cast<std::string>();
    }
    return s + ")";
  });
  cls.def("__eq__", [fields](py::object self, py::object other) {
    if (!py::isinstance(other, py::type::handle_of(self))) return false;
    for (const auto& f : fields) {
      if (!self.attr(f.c_str()).equal(other.attr(f.c_str()))) return false;
    }
    return true;
  });
  cls.attr("__hash__") = py::none();
  cls.def(py::pickle(
      [fields](py::object self) {
        py::dict d;
        for (const auto& f : fields) d[py::str(f)] = self.attr(f.c_str());
        return d;
      },
      [fields, type](const py::dict& d) {
        T t;
        detail::assign_fields(t, d, fields, type.c_str());
        return t;
      }));
}

}  // namespace lara::python
