// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Validation of numpy arguments at the binding boundary: dtype, shape and finiteness, with
// ValueErrors that name the argument and the expected shape. Shared by the binding units.
#pragma once

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <pybind11/numpy.h>

#include <Eigen/Core>
#include <pybind11/pybind11.h>

#include "lara/core/check.hpp"

namespace lara::python {

namespace py = pybind11;

/// A C-contiguous float64 array (a view of the caller's when it already is one).
using F64Array = py::array_t<double, py::array::c_style>;

/// "(3, 2)".
inline std::string shape_string(const py::array& a) {
  std::ostringstream out;
  out << '(';
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out << (i ? ", " : "") << a.shape(i);
  if (a.ndim() == 1) out << ',';
  out << ')';
  return out.str();
}

/// `obj` as a C-contiguous float64 array: real numbers (bool, integer or floating dtypes) are
/// accepted and converted (no copy for a C-contiguous float64 array); anything else raises
/// ValueError naming `name`.
inline F64Array as_f64(py::handle obj, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::value_error(std::string(name) + " must be an array of real numbers (float64)");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') {
    throw py::value_error(std::string(name) + " must hold real numbers (float64), got dtype " +
                          py::str(a.dtype()).cast<std::string>());
  }
  auto out = F64Array::ensure(a);
  if (!out) throw py::value_error(std::string(name) + " cannot be converted to float64");
  return out;
}

/// The fast path of per-step calls (step_into): when `h` is a 1-D, C-contiguous (and, with
/// `writeable`, writeable) ndarray of native float64, points `data` at its buffer and `size` at
/// its length and returns true, touching nothing but the array header; otherwise returns false
/// and the caller takes the validated path. pybind11's array_t caster builds a dtype and a new
/// array reference per argument, which costs ~150 ns a call (bench/bench_python.py); comparing
/// the header's descriptor with the cached native float64 descriptor costs a few.
inline bool f64_vector_view(py::handle h, double*& data, py::ssize_t& size, bool writeable) {
  const auto& api = py::detail::npy_api::get();
  if (!api.PyArray_Check_(h.ptr())) return false;
  static PyObject* const native_f64 = py::dtype::of<double>().release().ptr();  // kept for the process
  const auto* a = py::detail::array_proxy(h.ptr());
  constexpr int kContiguous = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_;
  constexpr int kWriteable = py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  if (a->descr != native_f64 || a->nd != 1 || !(a->flags & kContiguous)) return false;
  if (writeable && !(a->flags & kWriteable)) return false;
  data = reinterpret_cast<double*>(a->data);
  size = a->dimensions[0];
  return true;
}

/// Raises ValueError naming the first non-finite entry of a (rows, cols) row-major block.
inline void check_all_finite(const double* data, py::ssize_t rows, py::ssize_t cols, const char* name, bool matrix) {
  for (py::ssize_t i = 0; i < rows * cols; ++i) {
    if (!std::isfinite(data[i])) {
      std::ostringstream out;
      out.precision(17);
      out << name << '[';
      if (matrix) out << i / cols << ", ";
      out << i % cols << "] must be finite, got " << data[i];
      throw py::value_error(out.str());
    }
  }
}

/// A point (d,) or a batch (n, d) of points, validated: float64, the right width, finite.
struct Points {
  F64Array array;
  bool batch = false;
  py::ssize_t rows = 0;
  py::ssize_t dim = 0;
  const double* data() const { return array.data(); }
};

/// Validates `obj` as one point of `dim` entries or an (n, dim) batch; raises ValueError naming
/// `name` and the expected shapes otherwise.
inline Points as_points(py::handle obj, py::ssize_t dim, const char* name) {
  Points p{as_f64(obj, name)};  // not default-constructed: an empty array_t allocates
  p.dim = dim;
  if (p.array.ndim() == 1 && p.array.shape(0) == dim) {
    p.rows = 1;
  } else if (p.array.ndim() == 2 && p.array.shape(1) == dim) {
    p.batch = true;
    p.rows = p.array.shape(0);
  } else {
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(dim) + ",) or (n, " +
                          std::to_string(dim) + "), got " + shape_string(p.array));
  }
  check_all_finite(p.data(), p.rows, dim, name, p.batch);
  return p;
}

/// Validates `obj` as a vector of exactly `n` finite entries.
inline F64Array as_vector(py::handle obj, py::ssize_t n, const char* name) {
  F64Array a = as_f64(obj, name);
  if (a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got " +
                          shape_string(a));
  }
  check_all_finite(a.data(), 1, n, name, false);
  return a;
}

// A read-only view of a 1-D float64 array of n entries (no copy), or the validated, converting
// path (into `keep`) for anything else; ValueError naming `name` for a wrong length.
inline Eigen::Map<const Eigen::VectorXd> read_view(py::handle h, Eigen::Index n, const char* name, py::object& keep) {
  double* d = nullptr;
  py::ssize_t size = 0;
  if (f64_vector_view(h, d, size, false)) {
    if (size != n) throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got (" +
                                         std::to_string(size) + ",)");
    const Eigen::Map<const Eigen::VectorXd> v(d, n);
    check_vector(v, n, name);  // finiteness (a few ns for the vectors of a step)
    return v;
  }
  F64Array a = as_vector(h, n, name);
  const double* data = a.data();
  keep = std::move(a);
  return Eigen::Map<const Eigen::VectorXd>(data, n);
}

// A writeable view of the caller's 1-D float64 array of n entries; TypeError/ValueError
// naming `name` otherwise (an output must be written in place).
inline Eigen::Map<Eigen::VectorXd> write_view(py::handle h, Eigen::Index n, const char* name) {
  double* d = nullptr;
  py::ssize_t size = 0;
  if (!f64_vector_view(h, d, size, true)) {
    throw py::type_error(std::string(name) + " must be a writeable, C-contiguous 1-D numpy array of float64");
  }
  if (size != n) throw py::value_error(std::string(name) + " must have shape (" + std::to_string(n) + ",), got (" +
                                       std::to_string(size) + ",)");
  return Eigen::Map<Eigen::VectorXd>(d, n);
}


/// reward(x, u, x_next) and is_terminal(x_next) of a task class whose states have `state_dim`
/// entries and actions `action_dim`, reading float64 arrays in place (checked: shape, finite).
template <class T, class Cls>
void def_task_calls(Cls& cls, Eigen::Index state_dim, Eigen::Index action_dim) {
  cls.def("reward", [state_dim, action_dim](const T& t, py::handle x, py::handle u, py::handle x_next) {
    py::object kx, ku, kn;
    return t.reward(read_view(x, state_dim, "x", kx), read_view(u, action_dim, "u", ku),
                    read_view(x_next, state_dim, "x_next", kn));
  }, py::arg("x"), py::arg("u"), py::arg("x_next"),
     "The reward of the transition x -> x_next under u (float64 arrays are read in place).");
  cls.def("is_terminal", [state_dim](const T& t, py::handle x) {
    py::object keep;
    return t.is_terminal(read_view(x, state_dim, "x_next", keep));
  }, py::arg("x_next"), "Whether the trial ends in x_next.");
}

/// Validates `obj` as a 1-D array of integers in [0, limit) and returns them as uint32.
inline std::vector<std::uint32_t> as_indices(py::handle obj, std::uint64_t limit, const char* name) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array of integers");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error(std::string(name) + " must hold integers, got dtype " + py::str(a.dtype()).cast<std::string>());
  }
  auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<std::uint32_t> out(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    const std::int64_t x = v.data()[i];
    if (x < 0 || static_cast<std::uint64_t>(x) >= limit) {
      throw py::value_error(std::string(name) + "[" + std::to_string(i) + "] must be in [0, " + std::to_string(limit) +
                            "), got " + std::to_string(x));
    }
    out[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(x);
  }
  return out;
}

/// The most worker threads a batch call starts: far more than any core count it helps with,
/// and few enough that their stacks (8 MiB of address space each) fit easily.
constexpr int kMaxWorkers = 256;

/// Number of worker threads for a batch call: `workers` in [1, kMaxWorkers], or -1 for every
/// core (at most kMaxWorkers). ValueError naming `workers` otherwise.
inline unsigned resolve_workers(int workers) {
  if (workers == -1) return std::clamp(std::thread::hardware_concurrency(), 1u, static_cast<unsigned>(kMaxWorkers));
  if (workers < 1 || workers > kMaxWorkers) {
    throw py::value_error("workers must be in [1, " + std::to_string(kMaxWorkers) + "] or -1 (every core), got " +
                          std::to_string(workers));
  }
  return static_cast<unsigned>(workers);
}

/// Runs body(c) for c in [0, chunks) on `chunks` threads (the calling thread takes chunk 0).
/// The caller releases the GIL; `body` must not touch Python. The first exception thrown by a
/// chunk is rethrown after every thread has joined. When the system refuses a thread, the
/// threads already started finish and are joined, and std::runtime_error (RuntimeError in
/// Python) says how many could be started.
template <class Body>
void parallel_chunks(unsigned chunks, const Body& body) {
  if (chunks <= 1) {
    body(0u);
    return;
  }
  std::vector<std::exception_ptr> errors(chunks);
  std::vector<std::thread> threads;
  threads.reserve(chunks - 1);
  std::string refused;
  for (unsigned c = 1; c < chunks; ++c) {
    try {
      threads.emplace_back([&, c] {
        try {
          body(c);
        } catch (...) {
          errors[c] = std::current_exception();
        }
      });
    } catch (const std::system_error& e) {
      // A joinable std::thread must never be destroyed: stop starting, let the others finish.
      refused = "workers: the system refused worker thread " + std::to_string(c + 1) + " of " +
                std::to_string(chunks) + " (" + e.what() + "); ask for fewer workers";
      break;
    }
  }
  if (refused.empty()) {
    try {
      body(0u);
    } catch (...) {
      errors[0] = std::current_exception();
    }
  }
  for (auto& t : threads) t.join();
  if (!refused.empty()) throw std::runtime_error(refused);
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

/// Runs body(begin, end) over [0, n) split into `workers` contiguous chunks (one thread each;
/// small batches run on the calling thread alone).
template <class Body>
void parallel_rows(py::ssize_t n, unsigned workers, const Body& body) {
  if (n < 2 * static_cast<py::ssize_t>(workers)) workers = 1;
  const py::ssize_t chunk = (n + workers - 1) / std::max(1u, workers);
  parallel_chunks(workers, [&](unsigned c) {
    body(std::min(n, chunk * c), std::min(n, chunk * (c + 1)));
  });
}

}  // namespace lara::python
