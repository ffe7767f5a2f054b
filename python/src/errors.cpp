// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Errors as a Python user reads them: one line, naming the argument and the value.
//
// * C++ exceptions become ValueError (invalid_argument, domain_error), OverflowError or
//   RuntimeError with the message made printable and capped (cap_message), so that a name from
//   a file can never raise UnicodeDecodeError instead, nor a megabyte-long line.
// * A call whose arguments pybind11 cannot convert raises pybind11's several-line "incompatible
//   function arguments ... The following argument types are supported" TypeError. Every bound
//   function that has one overload gets its dispatch entry (function_record::impl) wrapped: when
//   the arguments do not load, the wrapper names the first one that does not fit the signature
//   ("DoubleIntegrator.step(): u must be an array of real numbers, got 'abc' (str)").
// * pybind11's Eigen caster converts a complex array to its real part (with a warning only);
//   functions taking Eigen arrays refuse complex input before converting.
#include <array>
#include <cctype>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "lara/core/check.hpp"

namespace lara::python {
namespace py = pybind11;
namespace {

using Impl = py::handle (*)(py::detail::function_call&);

constexpr std::size_t kSlots = 2048;  // bound functions of lara._core (about 800 today; checked at import)
std::array<Impl, kSlots> g_original{};
std::array<std::string, kSlots> g_property{};  // a property's name, for its getter and setter
std::size_t g_used = 0;

std::string short_repr(py::handle h) {
  std::string text;
  try {
    text = py::repr(h).cast<std::string>();
  } catch (const std::exception&) {
    text = "<unprintable>";
  }
  return quote_for_message(text, 60) + " (" + quote_for_message(Py_TYPE(h.ptr())->tp_name, 40) + ")";
}

// The declared type of each argument, from the signature "(self: X, u: T = d, ...) -> R".
std::vector<std::pair<std::string, std::string>> declared_arguments(const char* signature) {
  std::vector<std::pair<std::string, std::string>> out;
  if (signature == nullptr) return out;
  const std::string s(signature);
  const std::size_t open = s.find('(');
  if (open == std::string::npos) return out;
  int depth = 0;
  std::string item;
  auto flush = [&] {
    const std::size_t colon = item.find(':');
    if (colon != std::string::npos) {
      std::string name = item.substr(0, colon);
      std::string type = item.substr(colon + 1);
      const std::size_t eq = type.find(" = ");
      if (eq != std::string::npos) type = type.substr(0, eq);
      while (!name.empty() && name.front() == ' ') name.erase(0, 1);
      out.emplace_back(name, type);
    }
    item.clear();
  };
  for (std::size_t i = open + 1; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '[' || c == '(') ++depth;
    if (c == ']' || c == ')') {
      if (depth == 0) break;
      --depth;
    }
    if (c == ',' && depth == 0) {
      flush();
    } else {
      item += c;
    }
  }
  flush();
  return out;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

bool is_real_number(py::handle h) {
  return !PyBool_Check(h.ptr()) && (PyFloat_Check(h.ptr()) || PyLong_Check(h.ptr()) || PyNumber_Check(h.ptr())) &&
         !PyComplex_Check(h.ptr()) && !PyUnicode_Check(h.ptr()) && !PyBytes_Check(h.ptr());
}

// Why `value` does not fit `type` (a signature's annotation), with how sure that is: 2 a value
// of another type, 1 an integer beyond 64 bits, 0 a negative integer (an unsigned argument),
// -1 when it might fit.
std::pair<int, std::string> misfit(py::handle value, const std::string& type) {
  if (value.is_none() && type.find("None") != std::string::npos) return {-1, ""};  // std::optional
  const bool array = type.find("ArrayLike") != std::string::npos || type.find("NDArray") != std::string::npos ||
                     type.find("numpy.float64") != std::string::npos;
  if (array) {
    if (PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr())) return {2, "must be an array of real numbers"};
    py::object a;  // not py::array: a default-constructed one allocates
    try {
      a = py::array::ensure(value);
    } catch (const std::exception&) {
    }
    if (!a) {
      PyErr_Clear();
      return {2, "must be an array of real numbers"};
    }
    const char kind = py::reinterpret_borrow<py::array>(a).dtype().kind();
    if (kind == 'c') return {2, "must be real, not complex"};
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') return {2, "must be an array of real numbers"};
    // Eigen annotations: "[m, 1]" a vector of any length, "[2, 1]" of 2, "[m, n]" a matrix.
    const py::array arr = py::reinterpret_borrow<py::array>(a);
    const std::size_t open = type.rfind("\"[");
    if (open != std::string::npos) {
      const std::string shape = type.substr(open + 2, type.find(']', open) - open - 2);
      const std::string rows = shape.substr(0, shape.find(','));
      const bool vector = shape.find(", 1") != std::string::npos;
      const bool any_length = !rows.empty() && !std::isdigit(static_cast<unsigned char>(rows[0]));
      if (vector && arr.ndim() == 1 && (any_length || std::to_string(arr.shape(0)) == rows)) return {-1, ""};
      if (!vector && arr.ndim() == 2) return {-1, ""};
      return {1, "must have shape (" + (any_length ? std::string("n") : rows) + (vector ? ",)" : ", m)") + ", got " +
                     shape_text(arr)};
    }
    return {1, "must be an array of the expected shape"};
  }
  if (type.find("bool") != std::string::npos) {
    if (PyBool_Check(value.ptr())) return {-1, ""};
    return {2, "must be True or False"};
  }
  if (type.find("SupportsInt") != std::string::npos || type == " int") {
    if (!PyLong_Check(value.ptr()) || PyBool_Check(value.ptr())) return {2, "must be an integer"};
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    if (overflow != 0) return {1, "is out of range (beyond 64 bits)"};
    if (v < 0) return {0, "must not be negative"};
    return {-1, ""};
  }
  if (type.find("SupportsFloat") != std::string::npos || type == " float") {
    if (is_real_number(value)) return {-1, ""};
    return {2, "must be a real number"};
  }
  if (type == " str") {
    if (PyUnicode_Check(value.ptr())) return {-1, ""};
    return {2, "must be a str"};
  }
  if (type == " object") return {-1, ""};
  return {1, "must be " + quote_for_message(type.substr(type.find_first_not_of(' ')), 60)};
}

std::string qualified_name(const py::detail::function_record& rec, std::size_t slot) {
  std::string owner;
  if (rec.scope && PyType_Check(rec.scope.ptr())) {
    owner = reinterpret_cast<PyTypeObject*>(rec.scope.ptr())->tp_name;
    const std::size_t dot = owner.rfind('.');
    if (dot != std::string::npos) owner = owner.substr(dot + 1);
  }
  const std::string name = !g_property[slot].empty() ? g_property[slot] : rec.name ? rec.name : "?";
  if (owner.empty()) return name;
  return name == "__init__" ? owner : owner + "." + name;
}

std::string argument_name(const py::detail::function_record& rec, std::size_t i) {
  return i < rec.args.size() && rec.args[i].name ? rec.args[i].name : "argument " + std::to_string(i);
}

[[noreturn]] void raise_one_line(const py::detail::function_call& call, std::size_t slot) {
  const py::detail::function_record& rec = call.func;
  const auto declared = declared_arguments(rec.signature);
  const std::size_t first = (rec.is_method || rec.is_new_style_constructor) ? 1 : 0;
  int best = -1;
  std::string message;
  std::string listed;
  for (std::size_t i = first; i < call.args.size(); ++i) {
    if (i < declared.size()) {
      const auto [sure, why] = misfit(call.args[i], declared[i].second);
      if (sure > best) {
        best = sure;
        // A setter has one argument, the value: "Params.mass must be ..., got ...".
        message = (g_property[slot].empty() ? argument_name(rec, i) + " " : "") + why + ", got " +
                  short_repr(call.args[i]);
      }
    }
    listed += (listed.empty() ? "" : ", ") + argument_name(rec, i) + "=" + short_repr(call.args[i]);
  }
  if (best < 0) message = "arguments of the wrong type: " + listed;
  const std::string who = qualified_name(rec, slot) + (g_property[slot].empty() ? "(): " : " ");
  throw py::type_error(who + message);
}

// Complex input where a float64 array is expected: refused (the Eigen caster would drop the
// imaginary part).
void refuse_complex(const py::detail::function_call& call, std::size_t slot) {
  const py::detail::function_record& rec = call.func;
  const std::size_t first = (rec.is_method || rec.is_new_style_constructor) ? 1 : 0;
  for (std::size_t i = first; i < call.args.size(); ++i) {
    PyObject* a = call.args[i].ptr();
    bool complex = PyComplex_Check(a);
    if (!complex && py::isinstance<py::array>(call.args[i])) {
      complex = py::reinterpret_borrow<py::array>(call.args[i]).dtype().kind() == 'c';
    } else if (!complex && (PyList_Check(a) || PyTuple_Check(a))) {
      const py::sequence seq = py::reinterpret_borrow<py::sequence>(call.args[i]);
      for (std::size_t k = 0; k < seq.size() && k < 64 && !complex; ++k) complex = PyComplex_Check(seq[k].ptr());
    }
    if (complex) {
      throw py::type_error(qualified_name(rec, slot) + "(): " + argument_name(rec, i) + " must be real, not complex, got " +
                           short_repr(call.args[i]));
    }
  }
}

template <std::size_t I>
py::handle checked(py::detail::function_call& call) {
  py::handle result = g_original[I](call);
  if (result.ptr() == PYBIND11_TRY_NEXT_OVERLOAD) raise_one_line(call, I);
  return result;
}

template <std::size_t I>
py::handle checked_real(py::detail::function_call& call) {
  refuse_complex(call, I);
  return checked<I>(call);
}

template <std::size_t... I>
constexpr std::array<Impl, kSlots> make_table(std::index_sequence<I...>, bool real) {
  return {{(real ? &checked_real<I> : &checked<I>)...}};
}
const std::array<Impl, kSlots> g_checked = make_table(std::make_index_sequence<kSlots>{}, false);
const std::array<Impl, kSlots> g_checked_real = make_table(std::make_index_sequence<kSlots>{}, true);

py::detail::function_record* record_of(py::handle h) {
  h = py::detail::get_function(h);
  if (!h || !PyCFunction_Check(h.ptr())) return nullptr;
  PyObject* self = PyCFunction_GET_SELF(h.ptr());
  return self ? py::detail::function_record_ptr_from_PyObject(self) : nullptr;
}

void wrap(py::detail::function_record* rec, const std::string& property = "") {
  if (rec == nullptr || rec->next != nullptr || rec->is_operator) return;  // overloads, NotImplemented
  for (std::size_t i = 0; i < g_used; ++i) {
    if (rec->impl == g_checked[i] || rec->impl == g_checked_real[i]) return;  // already wrapped
  }
  if (g_used == kSlots) throw std::logic_error("lara._core: raise kSlots in python/src/errors.cpp");
  const std::string signature = rec->signature ? rec->signature : "";
  const bool takes_arrays = signature.find("numpy.float64") != std::string::npos;
  g_original[g_used] = rec->impl;
  g_property[g_used] = property;
  rec->impl = takes_arrays ? g_checked_real[g_used] : g_checked[g_used];
  ++g_used;
}

void wrap_attribute(const std::string& name, py::handle value, std::vector<PyObject*>& seen);

void wrap_class(py::handle cls, std::vector<PyObject*>& seen) {
  for (PyObject* s : seen) {
    if (s == cls.ptr()) return;
  }
  seen.push_back(cls.ptr());
  const py::dict members = py::reinterpret_borrow<py::dict>(reinterpret_cast<PyTypeObject*>(cls.ptr())->tp_dict);
  for (const auto& item : members) wrap_attribute(py::str(item.first), item.second, seen);
}

void wrap_attribute(const std::string& name, py::handle value, std::vector<PyObject*>& seen) {
  if (PyType_Check(value.ptr())) {
    if (py::hasattr(value, "__module__") && py::str(value.attr("__module__")).cast<std::string>() == "lara._core") {
      wrap_class(value, seen);
    }
    return;
  }
  if (py::isinstance(value, py::module_::import("builtins").attr("property"))) {
    for (const char* part : {"fget", "fset"}) {
      const py::object f = value.attr(part);
      if (!f.is_none()) wrap(record_of(f), name);
    }
    return;
  }
  if (Py_TYPE(value.ptr()) == &PyStaticMethod_Type || Py_TYPE(value.ptr()) == &PyClassMethod_Type) {
    wrap(record_of(value.attr("__func__")));
    return;
  }
  wrap(record_of(value));
}

}  // namespace

void install_error_handling(py::module_& m) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (value_error, type_error, ...): already a Python exception
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, cap_message(e.what()).c_str());
    } catch (const std::domain_error& e) {
      PyErr_SetString(PyExc_ValueError, cap_message(e.what()).c_str());
    } catch (const std::overflow_error& e) {
      PyErr_SetString(PyExc_OverflowError, cap_message(e.what()).c_str());
    } catch (const std::runtime_error& e) {
      PyErr_SetString(PyExc_RuntimeError, cap_message(e.what()).c_str());
    }
  });
  std::vector<PyObject*> seen;
  for (const auto& item : m.attr("__dict__").cast<py::dict>()) wrap_attribute(py::str(item.first), item.second, seen);
  m.attr("_one_line_functions") = g_used;
}

}  // namespace lara::python
