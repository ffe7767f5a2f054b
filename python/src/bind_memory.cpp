// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// lara._core.CaseMemory: the k-d tree case memory with its dimension chosen at run time, with
// batch k-nearest and radius queries over (n, d) arrays that release the GIL. Every call holds
// the memory's AccessLock (access.hpp): queries share it, modifications wait for it alone.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "access.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "lara/memory/case_memory.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {

constexpr std::uint64_t kMaxId = std::uint64_t{1} << 63;

/// The memory behind lara.CaseMemory. Dimensions 2, 3 and 6 use the library's fixed-size
/// instantiations (compile-time loops over coordinates); any other dimension the Dynamic one.
/// Results are identical either way (same squared distances, same order).
class PyCaseMemory {
 public:
  using Variant = std::variant<CaseMemory<2>, CaseMemory<3>, CaseMemory<6>, DynamicCaseMemory>;

  PyCaseMemory(Eigen::Index dim, const CaseMemoryParams& params) : memory_(make(dim, params)) {}
  explicit PyCaseMemory(Variant memory) : memory_(std::move(memory)) {}

  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), memory_);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), memory_);
  }
  /// Fixed for the memory's life (load keeps it), so read without the lock.
  Eigen::Index dim() const {
    return visit([](const auto& m) { return m.dim(); });
  }
  /// The caller holds the lock.
  std::size_t size() const {
    return visit([](const auto& m) { return m.size(); });
  }
  /// The lock every call on this memory takes (the C++ memory's own, whatever its dimension).
  AccessLock& lock() const {
    return visit([](const auto& m) -> AccessLock& { return m.access_lock(); });
  }

  static PyCaseMemory from_bytes(const std::string& bytes) {
    DynamicCaseMemory probe = DynamicCaseMemory::from_bytes(bytes);
    switch (probe.dim()) {
      case 2: return PyCaseMemory(Variant(CaseMemory<2>::from_bytes(bytes)));
      case 3: return PyCaseMemory(Variant(CaseMemory<3>::from_bytes(bytes)));
      case 6: return PyCaseMemory(Variant(CaseMemory<6>::from_bytes(bytes)));
      default: return PyCaseMemory(Variant(std::move(probe)));
    }
  }

 private:
  static Variant make(Eigen::Index dim, const CaseMemoryParams& params) {
    switch (dim) {
      case 2: return Variant(std::in_place_index<0>, params);
      case 3: return Variant(std::in_place_index<1>, params);
      case 6: return Variant(std::in_place_index<2>, params);
      default: return Variant(std::in_place_index<3>, dim, params);
    }
  }
  Variant memory_;
};

CaseId as_id(std::int64_t id) {
  if (id < 0) throw py::value_error("id must be in [0, 2^63), got " + std::to_string(id));
  return static_cast<CaseId>(id);
}

std::vector<CaseId> as_ids(py::handle obj, py::ssize_t n) {
  py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != n) {
    throw py::value_error("ids must have shape (" + std::to_string(n) + ",), got " +
                          (a ? shape_string(a) : std::string("a non-array")));
  }
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error("ids must hold integers, got dtype " + py::str(a.dtype()).cast<std::string>());
  }
  std::vector<CaseId> out(static_cast<std::size_t>(n));
  if (kind == 'u') {
    auto v = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    for (py::ssize_t i = 0; i < n; ++i) {
      if (v.data()[i] >= kMaxId) throw py::value_error("ids[" + std::to_string(i) + "] must be below 2^63");
      out[static_cast<std::size_t>(i)] = v.data()[i];
    }
  } else {
    auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    for (py::ssize_t i = 0; i < n; ++i) {
      if (v.data()[i] < 0) {
        throw py::value_error("ids[" + std::to_string(i) + "] must be in [0, 2^63), got " + std::to_string(v.data()[i]));
      }
      out[static_cast<std::size_t>(i)] = static_cast<CaseId>(v.data()[i]);
    }
  }
  return out;
}

/// The order in which to answer a batch of queries: along a Morton (Z-order) curve over their
/// first min(d, 3) coordinates, so that consecutive queries descend to neighbouring leaves and
/// find the tree's nodes and points still in cache. Each query's answer does not depend on the
/// order; this only changes memory traffic (about 1.25x faster on 100k random queries on 100k
/// points in 3-D, measured against the same batch answered in row order). Small batches keep
/// their own order.
std::vector<std::uint32_t> locality_order(const double* data, py::ssize_t rows, Eigen::Index dim) {
  std::vector<std::uint32_t> order(static_cast<std::size_t>(rows));
  for (py::ssize_t i = 0; i < rows; ++i) order[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(i);
  if (rows < 4096 || rows > py::ssize_t{0xFFFFFFFF}) return order;
  const int axes = static_cast<int>(std::min<Eigen::Index>(dim, 3));
  double low[3], scale[3];
  for (int a = 0; a < axes; ++a) {
    double lo = data[a], hi = data[a];
    for (py::ssize_t i = 1; i < rows; ++i) {
      lo = std::min(lo, data[i * dim + a]);
      hi = std::max(hi, data[i * dim + a]);
    }
    low[a] = lo;
    scale[a] = hi > lo ? 2097151.0 / (hi - lo) : 0.0;  // 21 bits per axis
  }
  std::vector<std::uint64_t> key(static_cast<std::size_t>(rows));
  for (py::ssize_t i = 0; i < rows; ++i) {
    std::uint64_t k = 0;
    for (int a = 0; a < axes; ++a) {
      const auto c = static_cast<std::uint64_t>((data[i * dim + a] - low[a]) * scale[a]);
      for (int b = 0; b < 21; ++b) k |= ((c >> b) & 1u) << (b * axes + a);
    }
    key[static_cast<std::size_t>(i)] = k;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return key[x] < key[y]; });
  return order;
}

py::object k_nearest(const PyCaseMemory& mem, py::handle queries, py::ssize_t k, bool squared, int workers) {
  Points q = as_points(queries, mem.dim(), "queries");
  if (k < 1) throw py::value_error("k must be >= 1, got " + std::to_string(k));
  const unsigned threads = resolve_workers(workers);
  std::vector<py::ssize_t> shape = q.batch ? std::vector<py::ssize_t>{q.rows, k} : std::vector<py::ssize_t>{k};
  py::array_t<std::int64_t> ids(shape);
  py::array_t<double> dist(shape);
  std::int64_t* out_ids = ids.mutable_data();
  double* out_dist = dist.mutable_data();
  const double* data = q.data();
  const Eigen::Index d = mem.dim();
  {
    ReadAccess access(mem.lock(), "CaseMemory");
    // Under the lock: no other thread can remove points between this check and the queries.
    const std::size_t size = mem.size();
    if (static_cast<std::size_t>(k) > size) {
      throw py::value_error("k must be <= the number of stored points (" + std::to_string(size) + "), got " +
                            std::to_string(k));
    }
    py::gil_scoped_release release;
    const std::vector<std::uint32_t> order = locality_order(data, q.rows, d);
    mem.visit([&](const auto& m) {
      parallel_rows(q.rows, threads, [&](py::ssize_t begin, py::ssize_t end) {
        std::vector<Neighbor> found;
        found.reserve(static_cast<std::size_t>(k));
        for (py::ssize_t r = begin; r < end; ++r) {
          const py::ssize_t i = order[static_cast<std::size_t>(r)];
          m.k_nearest(Eigen::Map<const Eigen::VectorXd>(data + i * d, d), static_cast<std::size_t>(k), found);
          for (py::ssize_t j = 0; j < k; ++j) {
            const Neighbor& n = found[static_cast<std::size_t>(j)];
            out_ids[i * k + j] = static_cast<std::int64_t>(n.id);
            out_dist[i * k + j] = squared ? n.squared_distance : std::sqrt(n.squared_distance);
          }
        }
      });
    });
  }
  return py::make_tuple(ids, dist);
}

py::object radius_search(const PyCaseMemory& mem, py::handle queries, double radius, bool squared, int workers) {
  Points q = as_points(queries, mem.dim(), "queries");
  if (!std::isfinite(radius) || radius < 0) {
    throw py::value_error("radius must be finite and >= 0, got " + py::repr(py::float_(radius)).cast<std::string>());
  }
  const unsigned threads = resolve_workers(workers);
  // Each worker collects its rows' results; they are concatenated in row order afterwards.
  const unsigned chunks = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::max<py::ssize_t>(1, q.rows))));
  std::vector<std::vector<Neighbor>> found(chunks);
  std::vector<std::int64_t> counts(static_cast<std::size_t>(q.rows));
  const double* data = q.data();
  const Eigen::Index d = mem.dim();
  {
    ReadAccess access(mem.lock(), "CaseMemory");
    py::gil_scoped_release release;
    mem.visit([&](const auto& m) {
      const py::ssize_t per = (q.rows + chunks - 1) / chunks;
      parallel_chunks(chunks, [&](unsigned c) {
        std::vector<Neighbor> one;
        auto& dst = found[c];
        for (py::ssize_t i = c * per; i < std::min(q.rows, (c + 1) * per); ++i) {
          m.radius_search(Eigen::Map<const Eigen::VectorXd>(data + i * d, d), radius, one);
          counts[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(one.size());
          dst.insert(dst.end(), one.begin(), one.end());
        }
      });
    });
  }
  std::size_t total = 0;
  for (const auto& f : found) total += f.size();
  py::array_t<std::int64_t> ids(static_cast<py::ssize_t>(total));
  py::array_t<double> dist(static_cast<py::ssize_t>(total));
  std::size_t pos = 0;
  for (const auto& f : found) {
    for (const Neighbor& n : f) {
      ids.mutable_data()[pos] = static_cast<std::int64_t>(n.id);
      dist.mutable_data()[pos] = squared ? n.squared_distance : std::sqrt(n.squared_distance);
      ++pos;
    }
  }
  if (!q.batch) return py::make_tuple(ids, dist);
  py::array_t<std::int64_t> offsets(q.rows + 1);
  offsets.mutable_data()[0] = 0;
  for (py::ssize_t i = 0; i < q.rows; ++i) offsets.mutable_data()[i + 1] = offsets.mutable_data()[i] + counts[static_cast<std::size_t>(i)];
  return py::make_tuple(ids, dist, offsets);
}

std::size_t locked_size(const PyCaseMemory& mem) {
  ReadAccess access(mem.lock(), "CaseMemory");
  return mem.size();
}

bool locked_contains(const PyCaseMemory& mem, std::int64_t id) {
  if (id < 0) return false;
  ReadAccess access(mem.lock(), "CaseMemory");
  return mem.visit([&](const auto& c) { return c.contains(static_cast<CaseId>(id)); });
}

std::string locked_bytes(const PyCaseMemory& mem) {
  ReadAccess access(mem.lock(), "CaseMemory");
  return mem.visit([](const auto& c) { return c.to_bytes(); });
}

}  // namespace

void bind_memory(py::module_& m) {
  py::class_<PyCaseMemory>(
      m, "CaseMemory",
      "The k-d tree case memory (SPEC section 4): points in R^dim under integer ids in [0, 2^63), with "
      "insert, remove, move, k-nearest and radius queries whose results equal a brute-force scan "
      "(sorted by distance, then id). Batch queries take an (n, dim) float64 array, return arrays and "
      "release the GIL. Threads may share a memory: queries run together, and a modification waits until "
      "no other call is using it (and queries wait for it), so every call sees a state between whole calls.")
      .def(py::init([](Eigen::Index dim, std::size_t leaf_size, double balance, double rebuild_fraction) {
             if (dim < 1) throw py::value_error("dim must be >= 1, got " + std::to_string(dim));
             CaseMemoryParams p;
             p.leaf_size = leaf_size;
             p.balance = balance;
             p.rebuild_fraction = rebuild_fraction;
             return PyCaseMemory(dim, p);
           }),
           py::arg("dim"), py::arg("leaf_size") = 32, py::arg("balance") = 0.75, py::arg("rebuild_fraction") = 0.5,
           "An empty memory of dimension `dim`. leaf_size in [2, 1024], balance in (0.5, 1), "
           "rebuild_fraction > 0 (see CaseMemoryParams in case_memory.hpp); ValueError when out of range.")
      .def_property_readonly("dim", &PyCaseMemory::dim, "The dimension of the points.")
      .def("__len__", &locked_size, "Number of points stored.")
      .def_property_readonly("size", &locked_size, "Number of points stored.")
      .def("insert", [](PyCaseMemory& mem, std::int64_t id, py::handle point) {
        F64Array p = as_vector(point, mem.dim(), "point");
        const CaseId cid = as_id(id);
        WriteAccess access(mem.lock(), "CaseMemory");
        mem.visit([&](auto& c) { c.insert(cid, Eigen::Map<const Eigen::VectorXd>(p.data(), mem.dim())); });
      }, py::arg("id"), py::arg("point"),
           "Store `point` under `id`; ValueError for a stored id, a wrong shape or NaN/inf (memory unchanged).")
      .def("insert_many", [](PyCaseMemory& mem, py::handle ids, py::handle points) {
        Points p = as_points(points, mem.dim(), "points");
        if (!p.batch) throw py::value_error("points must have shape (n, " + std::to_string(mem.dim()) + ")");
        const std::vector<CaseId> id = as_ids(ids, p.rows);
        const Eigen::Index d = mem.dim();
        WriteAccess access(mem.lock(), "CaseMemory");
        py::gil_scoped_release release;
        mem.visit([&](auto& c) {
          for (py::ssize_t i = 0; i < p.rows; ++i) {
            c.insert(id[static_cast<std::size_t>(i)], Eigen::Map<const Eigen::VectorXd>(p.data() + i * d, d));
          }
        });
      }, py::arg("ids"), py::arg("points"),
           "Insert each row of an (n, dim) array under the matching id, in order. Validated up front; an "
           "id already stored raises ValueError with the rows before it inserted.")
      .def("remove", [](PyCaseMemory& mem, std::int64_t id) {
        const CaseId cid = as_id(id);
        WriteAccess access(mem.lock(), "CaseMemory");
        mem.visit([&](auto& c) { c.remove(cid); });
      }, py::arg("id"), "Remove the point stored under `id`; ValueError when it is not stored.")
      .def("move", [](PyCaseMemory& mem, std::int64_t id, py::handle point) {
        F64Array p = as_vector(point, mem.dim(), "point");
        const CaseId cid = as_id(id);
        WriteAccess access(mem.lock(), "CaseMemory");
        mem.visit([&](auto& c) { c.move(cid, Eigen::Map<const Eigen::VectorXd>(p.data(), mem.dim())); });
      }, py::arg("id"), py::arg("point"), "Replace the point stored under `id` (which must be stored).")
      .def("__contains__", &locked_contains, py::arg("id"))
      .def("contains", &locked_contains, py::arg("id"), "True when `id` is stored.")
      .def("point", [](const PyCaseMemory& mem, std::int64_t id) {
        const CaseId cid = as_id(id);
        ReadAccess access(mem.lock(), "CaseMemory");
        return mem.visit([&](const auto& c) { return Eigen::VectorXd(c.point(cid)); });
      }, py::arg("id"), "A copy of the point stored under `id`; ValueError when it is not stored.")
      .def("ids", [](const PyCaseMemory& mem) {
        const std::vector<CaseId> ids = [&] {
          ReadAccess access(mem.lock(), "CaseMemory");
          return mem.visit([](const auto& c) { return c.ids(); });
        }();
        py::array_t<std::int64_t> out(static_cast<py::ssize_t>(ids.size()));
        for (std::size_t i = 0; i < ids.size(); ++i) out.mutable_data()[i] = static_cast<std::int64_t>(ids[i]);
        return out;
      }, "Every stored id, ascending, as an int64 array.")
      .def("points", [](const PyCaseMemory& mem) {
        ReadAccess access(mem.lock(), "CaseMemory");
        const std::vector<CaseId> ids = mem.visit([](const auto& c) { return c.ids(); });
        py::array_t<double> out({static_cast<py::ssize_t>(ids.size()), static_cast<py::ssize_t>(mem.dim())});
        mem.visit([&](const auto& c) {
          for (std::size_t i = 0; i < ids.size(); ++i) {
            const auto p = c.point(ids[i]);
            for (Eigen::Index d = 0; d < mem.dim(); ++d) out.mutable_at(static_cast<py::ssize_t>(i), d) = p(d);
          }
        });
        return out;
      }, "The stored points in the order of ids(), an (n, dim) array.")
      .def("clear", [](PyCaseMemory& mem) {
        WriteAccess access(mem.lock(), "CaseMemory");
        mem.visit([](auto& c) { c.clear(); });
      }, "Remove every point.")
      .def("rebuild", [](PyCaseMemory& mem) {
        WriteAccess access(mem.lock(), "CaseMemory");
        py::gil_scoped_release release;
        mem.visit([](auto& c) { c.rebuild(); });
      }, "Rebuild the whole tree balanced (results never depend on it).")
      .def("stats", [](const PyCaseMemory& mem) {
        const CaseMemoryStats s = [&] {
          ReadAccess access(mem.lock(), "CaseMemory");
          return mem.visit([](const auto& c) { return c.stats(); });
        }();
        py::dict d;
        d["size"] = s.size;
        d["leaves"] = s.leaves;
        d["depth"] = s.depth;
        d["leaf_splits"] = s.leaf_splits;
        d["partial_rebuilds"] = s.partial_rebuilds;
        d["full_rebuilds"] = s.full_rebuilds;
        return d;
      }, "Structure counters: size, leaves, depth, leaf_splits, partial_rebuilds, full_rebuilds.")
      .def("verify_structure", [](const PyCaseMemory& mem) {
        ReadAccess access(mem.lock(), "CaseMemory");
        mem.visit([](const auto& c) { c.verify_structure(); });
      },
           "Check the internal invariants (raises RuntimeError naming the first violation).")
      .def("k_nearest", &k_nearest, py::arg("queries"), py::arg("k"), py::arg("squared") = false,
           py::arg("workers") = 1,
           "The k nearest stored points of a query (dim,) -> (ids (k,), distances (k,)), or of each row of "
           "an (n, dim) array -> (ids (n, k) int64, distances (n, k) float64), sorted by (distance, id). "
           "Euclidean distances, or squared ones (bit-identical to a brute-force sum in dimension order) "
           "with squared=True. k must be in [1, len(self)]. `workers` threads, 1 to 256 (-1: every core), "
           "share a batch; the GIL is released.")
      .def("radius_search", &radius_search, py::arg("queries"), py::arg("radius"), py::arg("squared") = false,
           py::arg("workers") = 1,
           "Every stored point within `radius` (boundary included) of a query (dim,) -> (ids, distances); "
           "for an (n, dim) batch -> (ids, distances, offsets), flat arrays where row i's results are "
           "ids[offsets[i]:offsets[i + 1]], sorted by (distance, id). `workers` as for k_nearest; GIL released.")
      .def("save", [](const PyCaseMemory& mem, const std::string& path) {
        ReadAccess access(mem.lock(), "CaseMemory");
        mem.visit([&](const auto& c) { c.save(path); });
      },
           py::arg("path"), "Write the memory atomically to `path` (lara binary container, kind 'case-memory').")
      .def("load", [](PyCaseMemory& mem, const std::string& path) {
        WriteAccess access(mem.lock(), "CaseMemory");
        mem.visit([&](auto& c) { c.load(path); });
      },
           py::arg("path"),
           "Replace the content by a saved one; RuntimeError (memory unchanged) for a missing, corrupt, "
           "foreign or other-dimension file.")
      .def("to_bytes", [](const PyCaseMemory& mem) { return py::bytes(locked_bytes(mem)); }, "The bytes save() would write.")
      .def_static("from_bytes", [](const py::bytes& b) { return PyCaseMemory::from_bytes(b.cast<std::string>()); },
                  py::arg("data"), "A memory from to_bytes() output; RuntimeError for corrupt bytes.")
      .def("__repr__", [](const PyCaseMemory& mem) {
        return "CaseMemory(dim=" + std::to_string(mem.dim()) + ", size=" + std::to_string(locked_size(mem)) + ")";
      })
      .def(py::pickle([](const PyCaseMemory& mem) { return py::bytes(locked_bytes(mem)); },
                      [](const py::bytes& b) { return PyCaseMemory::from_bytes(b.cast<std::string>()); }));
}

}  // namespace lara::python
