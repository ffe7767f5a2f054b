// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// lara._core approximators: skewing, the Approximator interface (predict, active set, update,
// size, save/load, pickling) and the lookup table, CMAC, instance- and case-based memories. Every
// call that reads or changes an approximator's state holds its AccessLock (access.hpp); its
// input map (input_dim, bounds, skewing, kind) is fixed for its life and read without it.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include "access.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "params.hpp"
#include "repr.hpp"
#include "lara/approx/approximator.hpp"
#include "lara/approx/case_based.hpp"
#include "lara/approx/cmac.hpp"
#include "lara/approx/instance_based.hpp"
#include "lara/approx/lookup_table.hpp"
#include "lara/approx/skewing.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {

constexpr const char* kWhat = "the approximator";

/// Shared access to `a` for a query.
struct Reading : ReadAccess {
  explicit Reading(const Approximator& a) : ReadAccess(a.access_lock(), kWhat) {}
};
/// Exclusive access to `a` for a modification.
struct Writing : WriteAccess {
  explicit Writing(const Approximator& a) : WriteAccess(a.access_lock(), kWhat) {}
};

/// The const member function `f` of approximator class T, called under shared access.
template <class T, class R, class... Args>
auto reading(R (T::*f)(Args...) const) {
  return [f](const T& a, Args... args) -> R {
    Reading access(a);
    return (a.*f)(args...);
  };
}
template <class T, class R, class... Args>
auto reading(R (T::*f)(Args...) const noexcept) {
  return [f](const T& a, Args... args) -> R {
    Reading access(a);
    return (a.*f)(args...);
  };
}

py::tuple active_set_arrays(const ActiveSet& set) {
  py::array_t<std::uint32_t> index(static_cast<py::ssize_t>(set.size()));
  py::array_t<double> weight(static_cast<py::ssize_t>(set.size()));
  std::copy(set.index.begin(), set.index.end(), index.mutable_data());
  std::copy(set.weight.begin(), set.weight.end(), weight.mutable_data());
  return py::make_tuple(index, weight);
}

py::object skew_apply(py::handle x, double (SkewMap::*f)(double) const noexcept, const SkewMap& map) {
  if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) {
    const double v = x.cast<double>();
    check_all_finite(&v, 1, 1, "x", false);
    return py::float_((map.*f)(v));
  }
  F64Array a = as_f64(x, "x");
  check_all_finite(a.data(), 1, a.size(), "x", false);
  F64Array out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  for (py::ssize_t i = 0; i < a.size(); ++i) out.mutable_data()[i] = (map.*f)(a.data()[i]);
  return std::move(out);
}

py::list skewing_state(const Skewing& s) {
  py::list maps;
  for (const SkewMap& m : s.maps()) maps.append(py::make_tuple(static_cast<int>(m.kind()), m.centre(), m.strength()));
  return maps;
}

Skewing skewing_from_state(const py::list& maps) {
  std::vector<SkewMap> out;
  for (auto item : maps) {
    auto t = item.cast<py::tuple>();
    SkewParams p;
    p.kind = static_cast<SkewKind>(t[0].cast<int>());
    p.centre = t[1].cast<double>();
    p.strength = t[2].cast<double>();
    out.emplace_back(p);
  }
  return Skewing(std::move(out));
}

/// predict over one point (returns a float) or a batch (returns an (n,) array), the batch with
/// the GIL released.
py::object predict(const Approximator& a, py::handle q) {
  Points p = as_points(q, a.input_dim(), "q");
  const Eigen::Index d = a.input_dim();
  if (!p.batch) {
    const double f = [&] {
      Reading access(a);
      return a.predict(Eigen::Map<const Eigen::VectorXd>(p.data(), d));
    }();
    return py::float_(f);
  }
  py::array_t<double> out(p.rows);
  double* o = out.mutable_data();
  {
    Reading access(a);
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < p.rows; ++i) {
      o[i] = a.predict(Eigen::Map<const Eigen::VectorXd>(p.data() + i * d, d));
    }
  }
  return std::move(out);
}

/// The common part of every concrete approximator's pickling: (bounds, params, skewing, bytes).
template <class T, class Cls>
void def_approx_pickle(Cls& cls) {
  cls.def(py::pickle(
      [](const T& a) {
        std::string bytes;
        {
          Reading access(a);
          bytes = a.to_bytes();
        }
        return py::make_tuple(a.bounds(), a.params(), skewing_state(a.skewing()), py::bytes(bytes));
      },
      [](const py::tuple& t) {
        if (t.size() != 4) throw std::runtime_error("bad pickle state: expected 4 entries");
        auto a = std::make_unique<T>(t[0].cast<BoxSpace>(), t[1].cast<std::decay_t<decltype(std::declval<T>().params())>>(),
                                     skewing_from_state(t[2].cast<py::list>()));
        a->from_bytes(t[3].cast<std::string>());
        return a;
      }));
  cls.def("__copy__", [](const T& a) {
    Reading access(a);
    return std::make_unique<T>(a);
  });
  cls.def("__deepcopy__", [](const T& a, py::dict) {
    Reading access(a);
    return std::make_unique<T>(a);
  }, py::arg("memo"));
}

}  // namespace

void bind_approx(py::module_& m) {
  // ---- skewing --------------------------------------------------------------------------------
  py::enum_<SkewKind>(m, "SkewKind", "The family of a skewing map (thesis ch. 4.3).")
      .value("IDENTITY", SkewKind::identity, "y = x")
      .value("POWER", SkewKind::power, "power law around the centre, exponent 1/strength")
      .value("SIGMOID", SkewKind::sigmoid, "asinh-shaped map around the centre");

  py::class_<SkewParams> skew_params(m, "SkewParams");
  def_params(skew_params, "Parameters of one skewing map: kind, centre in [0, 1] (unit box), strength.");

  py::class_<SkewMap>(m, "SkewMap", "A monotone, invertible map of [0, 1] onto itself fixing 0, c and 1 (thesis ch. 4.3).")
      .def(py::init<>(), "The identity map.")
      .def(py::init<const SkewParams&>(), py::arg("params"),
           "A map from its parameters; ValueError names SkewParams.centre or .strength when out of range.")
      .def_static("identity", &SkewMap::identity, "The identity map.")
      .def_static("power", &SkewMap::power, py::arg("centre"), py::arg("exponent"),
                  "Power law around `centre` with exponent >= 1.")
      .def_static("sigmoid", &SkewMap::sigmoid, py::arg("centre"), py::arg("strength"),
                  "asinh map around `centre` with gain > 0.")
      .def_property_readonly("kind", &SkewMap::kind, "The family.")
      .def_property_readonly("centre", &SkewMap::centre, "The centre c in [0, 1].")
      .def_property_readonly("strength", &SkewMap::strength, "power: exponent; sigmoid: gain.")
      .def("apply", [](const SkewMap& s, py::handle x) { return skew_apply(x, &SkewMap::apply, s); }, py::arg("x"),
           "y = s(x) for a float or an array (entries clamped into [0, 1]; NaN raises ValueError).")
      .def("inverse", [](const SkewMap& s, py::handle y) { return skew_apply(y, &SkewMap::inverse, s); }, py::arg("y"),
           "x = s^-1(y) for a float or an array.")
      .def("derivative", [](const SkewMap& s, py::handle x) { return skew_apply(x, &SkewMap::derivative, s); },
           py::arg("x"), "ds/dx for a float or an array (+inf at the centre of a power law).")
      .def(py::self == py::self)
      .def("__hash__", [](const SkewMap& s) { return py::hash(py::make_tuple(static_cast<int>(s.kind()), s.centre(), s.strength())); })
      .def("__repr__", [](const SkewMap& s) {
        return std::string("SkewMap(") + to_string(s.kind()) + ", centre=" + py::repr(py::float_(s.centre())).cast<std::string>() +
               ", strength=" + py::repr(py::float_(s.strength())).cast<std::string>() + ")";
      })
      .def(py::pickle([](const SkewMap& s) { return py::make_tuple(static_cast<int>(s.kind()), s.centre(), s.strength()); },
                      [](const py::tuple& t) {
                        SkewParams p;
                        p.kind = static_cast<SkewKind>(t[0].cast<int>());
                        p.centre = t[1].cast<double>();
                        p.strength = t[2].cast<double>();
                        return SkewMap(p);
                      }));

  py::class_<Skewing>(m, "Skewing",
                      "One SkewMap per input dimension; Skewing() is the identity of any dimension (thesis ch. 4.3).")
      .def(py::init<>(), "The identity, of any dimension.")
      .def(py::init<std::vector<SkewMap>>(), py::arg("maps"), "One map per dimension.")
      .def_static("uniform", &Skewing::uniform, py::arg("n"), py::arg("map"), "The same map in each of n dimensions.")
      .def_static("identity", &Skewing::identity, py::arg("n"), "The identity in each of n dimensions.")
      .def_property_readonly("dim", &Skewing::dim, "Number of maps (0: the identity of any dimension).")
      .def_property_readonly("maps", &Skewing::maps, "The maps, one per dimension.")
      .def("is_identity", &Skewing::is_identity, "True when every map is the identity.")
      .def("apply", [](const Skewing& s, py::handle u) {
        Points p = as_points(u, s.dim(), "u");
        F64Array out(std::vector<py::ssize_t>(p.array.shape(), p.array.shape() + p.array.ndim()));
        for (py::ssize_t i = 0; i < p.rows; ++i) {
          for (py::ssize_t d = 0; d < p.dim; ++d) out.mutable_data()[i * p.dim + d] = s[d].apply(p.data()[i * p.dim + d]);
        }
        return out;
      }, py::arg("u"), "The maps applied to a point (dim,) or points (n, dim) of the unit box.")
      .def("inverse", [](const Skewing& s, py::handle y) {
        Points p = as_points(y, s.dim(), "y");
        F64Array out(std::vector<py::ssize_t>(p.array.shape(), p.array.shape() + p.array.ndim()));
        for (py::ssize_t i = 0; i < p.rows; ++i) {
          for (py::ssize_t d = 0; d < p.dim; ++d) out.mutable_data()[i * p.dim + d] = s[d].inverse(p.data()[i * p.dim + d]);
        }
        return out;
      }, py::arg("y"), "The inverse maps applied to a point or points.")
      .def(py::self == py::self)
      .def("__len__", &Skewing::dim)
      .def("__repr__", [](py::object self) {
        // Skewing() is the identity of any dimension; otherwise Skewing([maps]), as the constructor takes them
        // (every map, however many: they are what a skewing is).
        const auto& s = self.cast<const Skewing&>();
        if (s.dim() == 0) return format_repr(self, {});
        std::string maps;
        for (const SkewMap& map : s.maps()) {
          maps += (maps.empty() ? "" : ", ") + py::repr(py::cast(map)).cast<std::string>();
        }
        return format_repr(self, {{"", "[" + maps + "]"}});
      })
      .def(py::pickle([](const Skewing& s) { return skewing_state(s); },
                      [](const py::list& maps) { return skewing_from_state(maps); }));

  // ---- the interface --------------------------------------------------------------------------
  py::class_<Approximator>(m, "Approximator",
                           "A function approximator f(q) (SPEC section 4): inputs are clamped into the bounds, "
                           "mapped into the unit box and skewed. Base of LookupTable, Cmac, InstanceBased, CaseBased. "
                           "Threads may share one: predictions run together, and a modification (visit, update, "
                           "from_bytes, load) waits until no other call is using it.")
      .def_property_readonly("input_dim", &Approximator::input_dim, "Number of inputs n.")
      .def_property_readonly("bounds", &Approximator::bounds, "The input box (inputs outside are clamped).")
      .def_property_readonly("skewing", &Approximator::skewing, "The skewing of each input dimension.")
      .def("predict", &predict, py::arg("q"),
           "f(q) for q of shape (n,) (a float), or for each row of an (m, n) array (an (m,) array; the GIL is "
           "released). ValueError for a wrong shape, a non-real dtype or a NaN/inf entry.")
      .def("__call__", &predict, py::arg("q"), "Same as predict(q).")
      .def("active_set", [](const Approximator& a, py::handle q) {
        F64Array v = as_vector(q, a.input_dim(), "q");
        ActiveSet set;
        {
          Reading access(a);
          a.active_set(Eigen::Map<const Eigen::VectorXd>(v.data(), a.input_dim()), set);
        }
        return active_set_arrays(set);
      }, py::arg("q"), "(indices uint32 array, weights float64 array) of the parameters that produce f(q).")
      .def("evaluate", [](const Approximator& a, py::handle q) {
        F64Array v = as_vector(q, a.input_dim(), "q");
        ActiveSet set;
        const double f = [&] {
          Reading access(a);
          return a.evaluate(Eigen::Map<const Eigen::VectorXd>(v.data(), a.input_dim()), set);
        }();
        py::tuple s = active_set_arrays(set);
        return py::make_tuple(f, s[0], s[1]);
      }, py::arg("q"), "(f(q), indices, weights): predict and active_set together.")
      .def("visit", [](Approximator& a, py::handle q) {
        F64Array v = as_vector(q, a.input_dim(), "q");
        Writing access(a);
        a.visit(Eigen::Map<const Eigen::VectorXd>(v.data(), a.input_dim()));
      }, py::arg("q"), "Tell a memory-based approximator that q is visited (it may add or move cases there).")
      .def("update", [](Approximator& a, py::handle indices, py::handle weights, double alpha_delta) {
        const std::vector<std::uint32_t> index = as_indices(indices, reading(&Approximator::parameter_count)(a), "indices");
        F64Array w = as_vector(weights, static_cast<py::ssize_t>(index.size()), "weights");
        Writing access(a);
        a.update(index.data(), w.data(), index.size(), alpha_delta);
      }, py::arg("indices"), py::arg("weights"), py::arg("alpha_delta"),
           "theta_i += alpha_delta * weight_i for each entry (an active set or traced set). ValueError, "
           "leaving the parameters unchanged, for an index >= parameter_count, unequal lengths or a "
           "non-finite alpha_delta.")
      .def_property_readonly("step_size_scale", &Approximator::step_size_scale,
                             "Factor applied to alpha before update (1/T for a CMAC, 1 otherwise).")
      .def_property_readonly("size", reading(&Approximator::size), "Parameters (dense tables) or cases (memories) in use.")
      .def("__len__", reading(&Approximator::size))
      .def_property_readonly("capacity", reading(&Approximator::capacity), "The most that size can reach.")
      .def_property_readonly("parameter_count", reading(&Approximator::parameter_count), "Number of parameter slots.")
      .def_property_readonly("max_active_size", reading(&Approximator::max_active_size), "Most entries of an active set.")
      .def("parameter", reading(&Approximator::parameter), py::arg("index"), "The value of one parameter.")
      .def("parameters", [](const Approximator& a) {
        Reading access(a);
        py::array_t<double> out(static_cast<py::ssize_t>(a.parameter_count()));
        for (std::size_t i = 0; i < a.parameter_count(); ++i) out.mutable_data()[i] = a.parameter(static_cast<std::uint32_t>(i));
        return out;
      }, "Every parameter as an array (parameter_count entries).")
      .def_property_readonly("name", reading(&Approximator::name), "A description, e.g. 'cmac(8 tilings, ...)'.")
      .def_property_readonly("kind", [](const Approximator& a) { return std::string(a.kind()); },
                             "The kind stored in save files, e.g. 'tile-coder'.")
      .def("to_bytes", [](const Approximator& a) { return py::bytes(reading(&Approximator::to_bytes)(a)); },
           "The state as a lara binary container (what save writes).")
      .def("from_bytes", [](Approximator& a, const py::bytes& b) {
        const std::string bytes = b.cast<std::string>();
        Writing access(a);
        a.from_bytes(bytes);
      },
           py::arg("data"),
           "Restore a state from to_bytes() of an approximator of the same kind and shape; RuntimeError "
           "(object unchanged) for anything else.")
      .def("save", reading(&Approximator::save), py::arg("path"), "Write the state atomically to a file.")
      .def("load", [](Approximator& a, const std::string& path) {
        Writing access(a);
        a.load(path);
      }, py::arg("path"),
           "Restore the state from a file; RuntimeError (object unchanged) when it is missing, corrupt, "
           "of another kind or shape.")
      .def("clone", reading(&Approximator::clone), "An independent copy.")
      .def("__repr__", [](const Approximator& a) { return "<lara." + reading(&Approximator::name)(a) + ">"; });

  // ---- lookup table ---------------------------------------------------------------------------
  py::class_<LookupTableParams> lt_params(m, "LookupTableParams");
  def_params(lt_params, "Configuration of a LookupTable.");

  py::class_<LookupTable, Approximator> lt(m, "LookupTable",
                                           "A regular grid over the skewed unit box, one value per cell (thesis ch. 4.2).");
  lt.def(py::init<BoxSpace, LookupTableParams, const Skewing&>(), py::arg("bounds"),
         py::arg("params") = LookupTableParams{}, py::arg("skewing") = Skewing{},
         "A table over `bounds`; ValueError names the field of `params` out of range.")
      .def_property_readonly("params", &LookupTable::params, py::return_value_policy::copy,
                             "The configuration, resolution expanded (a copy; build a new object to change it)")
      .def("cell", [](const LookupTable& t, py::handle q) {
        F64Array v = as_vector(q, t.input_dim(), "q");
        return t.cell(Eigen::Map<const Eigen::VectorXd>(v.data(), t.input_dim()));  // the map only: no lock
      }, py::arg("q"), "The flat index of the cell holding q.")
      .def_property_readonly("values", [](const LookupTable& t) {
        Reading access(t);
        return py::array_t<double>(static_cast<py::ssize_t>(t.values().size()), t.values().data());
      }, "A copy of every cell value, by flat index (dimension 0 fastest).")
      .def("__repr__", attrs_repr({"bounds", "params.resolution", "size"}));
  def_approx_pickle<LookupTable>(lt);

  // ---- CMAC -----------------------------------------------------------------------------------
  py::enum_<TileOffsets>(m, "TileOffsets", "How the tilings are displaced.")
      .value("UNIFORM", TileOffsets::uniform, "o_{t,d} = t / T")
      .value("ASYMMETRIC", TileOffsets::asymmetric, "o_{t,d} = ((t (2d + 1)) mod T) / T");
  py::enum_<TileStorage>(m, "TileStorage", "How tile parameters are stored.")
      .value("DENSE", TileStorage::dense, "one parameter per tile")
      .value("HASHED", TileStorage::hashed, "a fixed table of hash_size slots");

  py::class_<TileCoderParams> tc_params(m, "TileCoderParams");
  def_params(tc_params, "Configuration of a Cmac (tile coder).");

  py::class_<Cmac, Approximator> cmac(m, "Cmac",
                                      "A CMAC (tile coding, the TileCoder of the C++ library): T displaced tilings "
                                      "over the skewed unit box; step_size_scale = 1/T (thesis ch. 4.2).");
  cmac.def(py::init<BoxSpace, TileCoderParams, const Skewing&>(), py::arg("bounds"),
           py::arg("params") = TileCoderParams{}, py::arg("skewing") = Skewing{},
           "A CMAC over `bounds`; ValueError names the field of `params` out of range.")
      .def_property_readonly("params", &Cmac::params, py::return_value_policy::copy,
                             "The configuration, resolution expanded (a copy; build a new object to change it)")
      .def_property_readonly("tilings", &Cmac::tilings, "Number of tilings T.")
      .def_property_readonly("collisions", reading(&Cmac::collisions), "Distinct tiles whose hashed slot was taken (0 dense).")
      .def("tiles", [](const Cmac& c, py::handle q) {
        F64Array v = as_vector(q, c.input_dim(), "q");
        py::array_t<std::uint32_t> out(c.tilings());
        Reading access(c);  // hashed storage: the slots claimed so far
        c.tiles(Eigen::Map<const Eigen::VectorXd>(v.data(), c.input_dim()), out.mutable_data());
        return out;
      }, py::arg("q"), "The T parameter indices of q's tiles.")
      .def("__repr__", attrs_repr({"bounds", "tilings", "params.resolution", "size"}));
  def_approx_pickle<Cmac>(cmac);

  // ---- instance-based -------------------------------------------------------------------------
  py::class_<InstanceBasedParams> ib_params(m, "InstanceBasedParams");
  def_params(ib_params, "Configuration of an InstanceBased approximator.");

  py::class_<InstanceBased, Approximator> ib(m, "InstanceBased",
                                             "A growing memory of instances (q_i, v_i) in a k-d tree; f is the "
                                             "normalised-kernel average of the k nearest (thesis ch. 4.3).");
  ib.def(py::init<BoxSpace, InstanceBasedParams, const Skewing&>(), py::arg("bounds"),
         py::arg("params") = InstanceBasedParams{}, py::arg("skewing") = Skewing{},
         "An empty memory over `bounds`; ValueError names the field of `params` out of range.")
      .def_property_readonly("params", &InstanceBased::params, py::return_value_policy::copy,
                             "The configuration (a copy; build a new object to change it)")
      .def("position", reading(&InstanceBased::position), py::arg("slot"), "The instance's position in input units.")
      .def("unit_position", reading(&InstanceBased::unit_position), py::arg("slot"), "The position in the skewed unit box.")
      .def("value", reading(&InstanceBased::value), py::arg("slot"), "The instance's value.")
      .def("usage_order", reading(&InstanceBased::usage_order), "Slots from most to least recently used.")
      .def("__repr__", attrs_repr({"bounds", "params.k", "size", "capacity"}));
  def_approx_pickle<InstanceBased>(ib);

  // ---- case-based -----------------------------------------------------------------------------
  py::enum_<CasePlacement>(m, "CasePlacement", "Initial placement of the cases in the skewed unit box.")
      .value("RANDOM", CasePlacement::random, "uniform positions drawn from the seed")
      .value("GRID", CasePlacement::grid, "the centres of a regular m^n grid");

  py::class_<CaseBasedParams> cb_params(m, "CaseBasedParams");
  def_params(cb_params, "Configuration of a CaseBased approximator.");

  py::class_<CaseBased, Approximator> cb(m, "CaseBased",
                                         "A fixed budget of self-organising cases, each a local linear model "
                                         "v_i + g_i^T (u - c_i), kernel-averaged over the k nearest (thesis ch. 4.3).");
  cb.def(py::init<BoxSpace, CaseBasedParams, const Skewing&>(), py::arg("bounds"),
         py::arg("params") = CaseBasedParams{}, py::arg("skewing") = Skewing{},
         "N cases over `bounds`; ValueError names the field of `params` out of range.")
      .def_property_readonly("params", &CaseBased::params, py::return_value_policy::copy,
                             "The configuration (a copy; build a new object to change it)")
      .def("position", reading(&CaseBased::position), py::arg("i"), "Case i's position in input units.")
      .def("unit_position", reading(&CaseBased::unit_position), py::arg("i"), "Case i's position in the skewed unit box.")
      .def("value", reading(&CaseBased::value), py::arg("i"), "Case i's value v_i.")
      .def("gradient", reading(&CaseBased::gradient), py::arg("i"), "Case i's local gradient (per unit of the skewed box).")
      .def_property_readonly("stride", &CaseBased::stride, "Parameter slots per case.")
      .def("positions", [](const CaseBased& c) {
        Reading access(c);
        py::array_t<double> out({static_cast<py::ssize_t>(c.size()), static_cast<py::ssize_t>(c.input_dim())});
        for (std::size_t i = 0; i < c.size(); ++i) {
          const Eigen::VectorXd p = c.position(static_cast<std::uint32_t>(i));
          for (Eigen::Index d = 0; d < p.size(); ++d) out.mutable_at(static_cast<py::ssize_t>(i), d) = p(d);
        }
        return out;
      }, "Every case's position in input units, an (N, n) array.")
      .def("__repr__", attrs_repr({"bounds", "params.cases", "params.k", "params.placement"}));
  def_approx_pickle<CaseBased>(cb);
}

}  // namespace lara::python
