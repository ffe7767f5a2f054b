// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The compiled halves of lara.envs: one C++ call per Gymnasium step (the task's reward,
// termination and truncation included), and a vector of environments stepped in one call with
// the GIL released and Gymnasium's next-step autoreset.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "repr.hpp"
#include "lara/core/scenario.hpp"
#include "lara/core/stepper.hpp"

namespace py = pybind11;

namespace lara::python {
namespace {

// A new C-contiguous array of T with the given shape, through numpy's C API with a cached
// descriptor (pybind11's array_t constructor costs several times more per call), holding a copy
// of `data` when it is not null.
template <class T>
py::array new_array(std::initializer_list<Py_intptr_t> shape, const T* data = nullptr) {
  const auto& api = py::detail::npy_api::get();
  static PyObject* const descr = py::dtype::of<T>().release().ptr();  // kept for the process
  Py_INCREF(descr);  // PyArray_NewFromDescr steals a reference
  Py_intptr_t dims[2] = {0, 0};
  int nd = 0;
  std::size_t count = 1;
  for (Py_intptr_t d : shape) count *= static_cast<std::size_t>(dims[nd++] = d);
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, nd, dims, nullptr, nullptr, 0, nullptr);
  if (!a) throw py::error_already_set();
  py::array out = py::reinterpret_steal<py::array>(a);
  if (data) std::memcpy(out.mutable_data(), data, count * sizeof(T));
  return out;
}

py::array new_f32(py::ssize_t n) { return new_array<float>({n}); }

// `h` as an action of m entries, without a copy for a 1-D float32 or float64 array (the
// validated converting path otherwise); writes it into u.
void read_action(py::handle h, Eigen::VectorXd& u) {
  const auto m = static_cast<py::ssize_t>(u.size());
  double* d = nullptr;
  py::ssize_t n = 0;
  if (f64_vector_view(h, d, n, false)) {
    if (n != m) throw py::value_error("action must have shape (" + std::to_string(m) + ",), got (" + std::to_string(n) + ",)");
    for (py::ssize_t i = 0; i < m; ++i) u(i) = d[i];
    return;
  }
  const F64Array a = as_vector(h, m, "action");
  for (py::ssize_t i = 0; i < m; ++i) u(i) = a.data()[i];
}

// One environment of a scenario, its observations as float32 (Gymnasium's convention).
class GymCore {
 public:
  explicit GymCore(Scenario& scenario)
      : stepper_(*scenario.environment, *scenario.task),
        z_(scenario.environment->observation_space().dim()),
        u_(scenario.environment->action_space().dim()) {}

  py::array reset(std::uint64_t start_seed, std::uint64_t noise_seed) {
    stepper_.reset(start_seed, noise_seed, z_);
    return observation();
  }
  py::array reset_to(py::handle state, std::uint64_t noise_seed) {
    const auto n = stepper_.environment().state_space().dim();
    const F64Array x = as_vector(state, n, "state");
    stepper_.reset_to(Eigen::Map<const Eigen::VectorXd>(x.data(), n), noise_seed, z_);
    return observation();
  }
  py::tuple step(py::handle action) {
    read_action(action, u_);
    const StepResult r = stepper_.step(u_, z_);
    return py::make_tuple(observation(), r.reward, r.terminated, r.truncated);
  }
  int steps() const { return stepper_.steps(); }
  void set_max_steps(int n) { stepper_.set_max_steps(n); }

 private:
  py::array observation() {
    py::array out = new_f32(z_.size());
    auto* p = static_cast<float*>(out.mutable_data());
    for (Eigen::Index i = 0; i < z_.size(); ++i) p[i] = static_cast<float>(z_(i));
    return out;
  }
  Stepper stepper_;
  Eigen::VectorXd z_, u_;
};

// N environments stepped together. Sub-environment i keeps its scenario alive; Python draws the
// seeds of every reset (from each sub-environment's own generator, as SyncVectorEnv's
// sub-environments would) and passes them in.
class VectorCore {
 public:
  /// `scenarios`: a list of lara.Scenario, kept alive while their environments are stepped.
  explicit VectorCore(py::list scenarios) : owners_(std::move(scenarios)) {
    if (owners_.empty()) throw py::value_error("num_envs must be at least 1");
    for (py::handle h : owners_) add(h.cast<Scenario&>());
    const auto n = static_cast<py::ssize_t>(envs_.size());
    obs_ = py::array_t<float>({n, static_cast<py::ssize_t>(z_.size())});
    rewards_ = py::array_t<double>(n);
    terminated_ = py::array_t<bool>(n);
    truncated_ = py::array_t<bool>(n);
    autoreset_ = py::array_t<bool>(n);
    std::fill(autoreset_.mutable_data(), autoreset_.mutable_data() + n, false);
  }

  py::ssize_t num_envs() const { return static_cast<py::ssize_t>(envs_.size()); }

  /// Replaces sub-environment i's scenario (a problem rebuilt from a new seed).
  void replace(py::ssize_t i, Scenario& s, py::object owner) {
    check_index(i);
    Env e = make_env(s);
    envs_[static_cast<std::size_t>(i)] = std::move(e);
    owners_[static_cast<std::size_t>(i)] = owner;
  }

  void set_max_steps(int n) {
    max_steps_ = n;
    for (auto& e : envs_) e.stepper->set_max_steps(n);
  }

  /// Resets the sub-environments with mask[i] set (all when mask is None) from seeds[i] =
  /// (start seed, noise seed).
  py::array reset(const py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>& seeds,
                  py::object mask) {
    const std::size_t n = envs_.size();
    check_seeds(seeds);
    const std::uint64_t* sd = seeds.data();
    py::object m;  // not an array_t: its default constructor allocates an array
    const bool* keep = nullptr;
    if (!mask.is_none()) {
      auto bools = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(mask);
      if (!bools || bools.ndim() != 1 || bools.shape(0) != static_cast<py::ssize_t>(n)) {
        throw py::value_error("reset_mask must be a bool array of shape (" + std::to_string(n) + ",)");
      }
      keep = bools.data();
      m = std::move(bools);
    }
    auto o = obs_.mutable_unchecked<2>();
    bool* pending = autoreset_.mutable_data();
    for (std::size_t i = 0; i < n; ++i) {
      if (keep && !keep[i]) continue;
      Env& e = envs_[i];
      e.stepper->reset(sd[2 * i], sd[2 * i + 1], e.z);
      write_row(o, i, e.z);
      pending[i] = false;
    }
    return copy(obs_);
  }

  /// Which sub-environments the next step resets instead of stepping (next-step autoreset).
  py::array autoreset() const { return copy(autoreset_); }
  /// How many sub-environments the next step resets.
  int pending() const { return static_cast<int>(std::count(autoreset_.data(), autoreset_.data() + envs_.size(), true)); }

  /// One step of every sub-environment (actions: (N, m), float32 or float64); a
  /// sub-environment that ended at the last step is reset from seeds[i] = (start, noise)
  /// instead, with reward 0 and both flags false. Returns copies of (observations, rewards,
  /// terminations, truncations). The GIL is released while the environments step.
  py::tuple step(py::handle actions, py::object seed_array) {
    const std::size_t n = envs_.size();
    const auto m = static_cast<py::ssize_t>(u_dim_);
    // Seeds are needed only when a sub-environment is due to reset.
    py::object keep;  // not an array_t: its default constructor allocates an array
    const std::uint64_t* sd = nullptr;
    if (pending() > 0) {
      if (seed_array.is_none()) throw py::value_error("seeds are needed: a sub-environment is due to reset");
      auto seeds = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(seed_array);
      if (!seeds) throw py::value_error("seeds must be an array of unsigned integers");
      check_seeds(seeds);
      sd = seeds.data();
      keep = std::move(seeds);
    }
    // float32 actions (Gymnasium's) are read in place; anything else is converted to float64.
    py::array a = py::array::ensure(actions);
    const bool f32 = a && a.dtype().is(py::dtype::of<float>()) && (a.flags() & py::array::c_style);
    if (!f32) a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(actions);
    if (!a || a.ndim() != 2 || a.shape(0) != static_cast<py::ssize_t>(n) || a.shape(1) != m) {
      throw py::value_error("actions must have shape (" + std::to_string(n) + ", " + std::to_string(m) + ")" +
                            (a ? ", got " + shape_string(a) : std::string(" (real numbers)")));
    }
    const float* af = f32 ? static_cast<const float*>(a.data()) : nullptr;
    const double* ad = f32 ? nullptr : static_cast<const double*>(a.data());
    float* o = obs_.mutable_data();
    double* r = rewards_.mutable_data();
    bool* te = terminated_.mutable_data();
    bool* tr = truncated_.mutable_data();
    bool* pending = autoreset_.mutable_data();
    const auto zd = static_cast<Eigen::Index>(z_dim_);
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < n; ++i) {
        Env& e = envs_[i];
        if (pending[i]) {
          e.stepper->reset(sd[2 * i], sd[2 * i + 1], e.z);
          r[i] = 0.0;
          te[i] = tr[i] = false;
        } else {
          const std::size_t at = i * static_cast<std::size_t>(m);
          for (py::ssize_t k = 0; k < m; ++k) e.u(k) = f32 ? af[at + static_cast<std::size_t>(k)] : ad[at + static_cast<std::size_t>(k)];
          const StepResult s = e.stepper->step(e.u, e.z);
          r[i] = s.reward;
          te[i] = s.terminated;
          tr[i] = s.truncated;
        }
        for (Eigen::Index k = 0; k < zd; ++k) o[i * z_dim_ + static_cast<std::size_t>(k)] = static_cast<float>(e.z(k));
        pending[i] = te[i] || tr[i];
      }
    }
    return py::make_tuple(copy(obs_), copy(rewards_), copy(terminated_), copy(truncated_));
  }

 private:
  struct Env {
    std::unique_ptr<Stepper> stepper;
    Eigen::VectorXd z, u;
  };
  Env make_env(Scenario& s) {
    const auto zd = static_cast<std::size_t>(s.environment->observation_space().dim());
    const auto ud = static_cast<std::size_t>(s.environment->action_space().dim());
    if (!envs_.empty() && (zd != z_dim_ || ud != u_dim_)) {
      throw py::value_error("every sub-environment must have the same observation and action dimensions");
    }
    z_dim_ = zd;
    u_dim_ = ud;
    Env e;
    e.stepper = std::make_unique<Stepper>(*s.environment, *s.task);
    e.z.resize(static_cast<Eigen::Index>(zd));
    e.u.resize(static_cast<Eigen::Index>(ud));
    if (max_steps_ > 0) e.stepper->set_max_steps(max_steps_);
    return e;
  }
  void add(Scenario& s) {
    envs_.push_back(make_env(s));
    z_.resize(static_cast<Eigen::Index>(z_dim_));
  }
  void check_index(py::ssize_t i) const {
    if (i < 0 || i >= num_envs()) throw py::index_error("sub-environment " + std::to_string(i) + " out of range");
  }
  void check_seeds(const py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>& seeds) const {
    if (seeds.ndim() != 2 || seeds.shape(0) != num_envs() || seeds.shape(1) != 2) {
      throw py::value_error("seeds must have shape (" + std::to_string(num_envs()) + ", 2)");
    }
  }
  // A fresh array with a's contents (Gymnasium's copy=True).
  template <class T>
  static py::array copy(const py::array_t<T>& a) {
    return a.ndim() == 1 ? new_array<T>({a.shape(0)}, a.data()) : new_array<T>({a.shape(0), a.shape(1)}, a.data());
  }
  template <class View>
  static void write_row(View& o, std::size_t i, const Eigen::VectorXd& z) {
    for (Eigen::Index k = 0; k < z.size(); ++k) o(static_cast<py::ssize_t>(i), k) = static_cast<float>(z(k));
  }

  std::vector<Env> envs_;
  py::list owners_;  // the Python scenarios, kept alive while their environments are stepped
  std::size_t z_dim_ = 0, u_dim_ = 0;
  int max_steps_ = 0;
  Eigen::VectorXd z_;
  py::array_t<float> obs_;
  py::array_t<double> rewards_;
  py::array_t<bool> terminated_, truncated_, autoreset_;
};

}  // namespace

void bind_gym(py::module_& m) {
  py::class_<GymCore>(m, "_GymCore", "One Gymnasium step per call over a scenario (lara.envs.LaraEnv).")
      .def(py::init<Scenario&>(), py::arg("scenario"), py::keep_alive<1, 2>())
      .def("reset", &GymCore::reset, py::arg("start_seed"), py::arg("noise_seed"),
           "Start at the task's start state from Rng(start_seed); returns the float32 observation.")
      .def("reset_to", &GymCore::reset_to, py::arg("state"), py::arg("noise_seed"), "Start at `state`.")
      .def("step", &GymCore::step, py::arg("action"),
           "(observation, reward, terminated, truncated) of one decision under `action` (clipped).")
      .def("set_max_steps", &GymCore::set_max_steps, py::arg("steps"),
           "Truncate after this many decisions (0: the task's time limit).")
      .def_property_readonly("steps", &GymCore::steps, "Decisions since the last reset.")
      .def("__repr__", attrs_repr({"steps"}));
  py::class_<VectorCore>(m, "_VectorCore", "N scenarios stepped in one call (lara.envs.VectorEnv).")
      .def(py::init<py::list>(), py::arg("scenarios"))
      .def_property_readonly("num_envs", &VectorCore::num_envs, "Number N of sub-environments.")
      .def("replace", &VectorCore::replace, py::arg("index"), py::arg("scenario"), py::arg("owner"),
           "Replace sub-environment `index` by `scenario`'s environment and task (`owner` is kept alive).")
      .def("set_max_steps", &VectorCore::set_max_steps, py::arg("steps"),
           "Truncate every sub-environment after this many decisions (0: the task's time limit).")
      .def("reset", &VectorCore::reset, py::arg("seeds"), py::arg("mask") = py::none(),
           "Reset the sub-environments with mask[i] set (all when mask is None) from seeds[i] = (start seed, "
           "noise seed), an (N, 2) array; returns a copy of the (N, obs dim) float32 observations.")
      .def("autoreset", &VectorCore::autoreset, "Sub-environments the next step resets.")
      .def_property_readonly("pending", &VectorCore::pending, "How many sub-environments the next step resets.")
      .def("step", &VectorCore::step, py::arg("actions"), py::arg("seeds") = py::none(),
           "One step of every sub-environment under actions (N, action dim); one that ended at the last step is "
           "reset from seeds[i] instead (reward 0, both flags false). Returns copies of (observations, rewards, "
           "terminations, truncations); the GIL is released while the environments step.")
      .def("__repr__", attrs_repr({"num_envs", "pending"}));
}

}  // namespace lara::python
