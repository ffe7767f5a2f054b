// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The one-line reprs of lara._core's classes: `Name(key=value, ...)` built from the object's own
// Python attributes through Python's repr of each, shortened so that a repr stays on one line.
// (The `...Params` classes get theirs from params.hpp.)
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace lara::python {

namespace py = pybind11;

/// `value` as it appears in a repr: an enum as Type.NAME; a 1-D array of at most 6 entries as a
/// list, a longer or n-D array by its shape ("array(shape=(9,))"); a list or tuple as a list
/// when its items' reprs fit in 60 characters, else by its length ("[12 items]"); anything else
/// (numbers, strings, None, lara objects) through repr().
inline std::string short_repr(py::handle value) {
  if (py::isinstance<py::array>(value)) {
    const auto a = py::reinterpret_borrow<py::array>(value);
    if (a.ndim() == 1 && a.size() <= 6) return py::repr(a.attr("tolist")());
    std::string shape;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    return "array(shape=(" + shape + (a.ndim() == 1 ? ",))" : "))");
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    const auto items = py::reinterpret_borrow<py::sequence>(value);
    std::string text;
    for (py::handle item : items) {
      text += (text.empty() ? "" : ", ") + short_repr(item);
      if (text.size() > 60) return "[" + std::to_string(py::len(items)) + " items]";
    }
    return "[" + text + "]";
  }
  if (py::hasattr(py::type::handle_of(value), "__members__")) return py::str(value);  // a pybind11 enum
  return py::repr(value);
}

/// `Name(key=value, ...)` with Name the Python class of `self` (so a subclass shows its own name)
/// and the values already formatted (see short_repr); an empty key gives a positional entry.
inline std::string format_repr(py::handle self, const std::vector<std::pair<std::string, std::string>>& items) {
  std::string s = py::str(py::type::handle_of(self).attr("__name__"));
  s += "(";
  for (std::size_t i = 0; i < items.size(); ++i) {
    s += (i ? ", " : "") + (items[i].first.empty() ? "" : items[i].first + "=") + items[i].second;
  }
  return s + ")";
}

/// A __repr__ (for `cls.def("__repr__", attrs_repr({...}))`) that shows attributes of the object,
/// each through short_repr. A spec is an attribute name ("steps"), a dotted path shown under its
/// last name ("params.alpha" gives alpha=...), or "label=path" ("states=state_grid.size").
inline auto attrs_repr(std::vector<std::string> specs) {
  return [specs = std::move(specs)](py::object self) {
    std::vector<std::pair<std::string, std::string>> items;
    for (const std::string& spec : specs) {
      const auto eq = spec.find('=');
      const std::string path = eq == std::string::npos ? spec : spec.substr(eq + 1);
      py::object value = self;
      std::size_t begin = 0;
      while (true) {
        const auto dot = path.find('.', begin);
        value = value.attr(path.substr(begin, dot - begin).c_str());
        if (dot == std::string::npos) break;
        begin = dot + 1;
      }
      const std::string label = eq != std::string::npos ? spec.substr(0, eq) : path.substr(begin);
      items.emplace_back(label, short_repr(value));
    }
    return format_repr(self, items);
  };
}

/// How a wrapped Python object or a referenced lara object is named in a repr: `<TypeName>`.
inline std::string type_tag(py::handle obj) {
  return "<" + py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>() + ">";
}

}  // namespace lara::python
