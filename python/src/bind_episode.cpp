// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// lara._core contracts: the Environment, Task and Agent base classes, the adapters that run
// Python-defined environments, tasks and agents inside lara's C++ episode loop, and
// run_episode itself.
#include <memory>
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "access.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "contracts.hpp"
#include "repr.hpp"
#include "lara/core/check.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {

py::array_t<double> to_numpy(const ConstVectorRef& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

/// Copies a Python result into `out`, requiring out.size() finite entries; the ValueError names
/// `what` (e.g. "env.step() result").
void read_vector(py::handle value, VectorRef out, const char* what) {
  F64Array a = as_vector(value, out.size(), what);
  std::copy(a.data(), a.data() + out.size(), out.data());
}

void check_outcome_is_finite(double r, const char* what) {
  if (!std::isfinite(r)) throw py::value_error(std::string(what) + " must be finite, got " + std::to_string(r));
}

}  // namespace

namespace {

// The thread state a worker thread keeps (CallbackGil), released when the thread exits.
struct KeptThreadState {
  bool checked = false, kept = false;
  ~KeptThreadState() {
    if (!kept || !Py_IsInitialized()) return;
    py::gil_scoped_acquire gil;  // finds the kept state
    gil.dec_ref();               // so that this acquire's release deletes it
  }
};

// Before the callback's own acquire: in a thread without a Python thread state, make one that
// stays (an acquire whose count is raised once more than it is lowered).
py::gil_scoped_acquire& keep_thread_state(py::gil_scoped_acquire& gil) {
  thread_local KeptThreadState state;
  if (!state.checked) {
    state.checked = true;
    // pybind11 records the states it makes for threads without one (a Python thread's own is
    // not recorded); a count of 1 means this acquire, just made, is the only one holding it
    PyThreadState* made = py::detail::get_internals().tstate.get();
    if (made != nullptr && made->gilstate_counter == 1) {
      gil.inc_ref();
      state.kept = true;
    }
  }
  return gil;
}

}  // namespace

CallbackGil::CallbackGil() { keep_thread_state(gil_); }

BoxSpace box_from(py::handle space, const std::string& what) {
  if (py::isinstance<BoxSpace>(space)) return space.cast<BoxSpace>();
  if (py::hasattr(space, "low") && py::hasattr(space, "high")) {
    F64Array low = as_f64(space.attr("low"), (what + ".low").c_str());
    F64Array high = as_f64(space.attr("high"), (what + ".high").c_str());
    if (low.ndim() != 1 || high.ndim() != 1 || low.shape(0) != high.shape(0)) {
      throw py::value_error(what + ".low and .high must be 1-D arrays of one length");
    }
    return BoxSpace(Eigen::Map<const Eigen::VectorXd>(low.data(), low.shape(0)),
                    Eigen::Map<const Eigen::VectorXd>(high.data(), high.shape(0)));
  }
  throw py::type_error(what + " must be a lara.BoxSpace or have low and high arrays");
}

// ---- PythonEnvironment ------------------------------------------------------------------------

PythonEnvironment::PythonEnvironment(py::object env) : env_(std::move(env)) {
  for (const char* name : {"state_space", "action_space", "reset", "step"}) {
    if (!py::hasattr(env_, name)) {
      throw py::type_error(std::string("a Python environment needs '") + name + "' (see lara.PythonEnvironment)");
    }
  }
  states_ = box_from(env_.attr("state_space"), "env.state_space");
  actions_ = box_from(env_.attr("action_space"), "env.action_space");
  observations_ = py::hasattr(env_, "observation_space") ? box_from(env_.attr("observation_space"), "env.observation_space")
                                                         : states_;
  if (py::hasattr(env_, "decision_interval")) dt_ = env_.attr("decision_interval").cast<double>();
  lara::check_finite(dt_, "env.decision_interval");
  has_observe_ = py::hasattr(env_, "observe");
  x_ = Eigen::VectorXd::Zero(states_.dim());
}

PythonEnvironment::~PythonEnvironment() {
  CallbackGil gil;
  env_ = py::object();
}

void PythonEnvironment::reset(const ConstVectorRef& x, Rng& /*rng: a Python environment seeds itself*/) {
  states_.validate(x, "state");
  CallbackGil gil;
  env_.attr("reset")(to_numpy(x));
  x_ = x;
}

void PythonEnvironment::step(const ConstVectorRef& u) {
  actions_.validate(u, "action");
  CallbackGil gil;
  py::object x = env_.attr("step")(to_numpy(u));
  read_vector(x, x_, "env.step() result (the new state)");
}

void PythonEnvironment::observe(VectorRef z) {
  if (!has_observe_) {
    z = x_;
    return;
  }
  CallbackGil gil;
  read_vector(env_.attr("observe")(), z, "env.observe() result");
}

// ---- PythonTask -------------------------------------------------------------------------------

PythonTask::PythonTask(py::object task) : task_(std::move(task)) {
  for (const char* name : {"initial_state", "reward", "is_terminal", "time_limit"}) {
    if (!py::hasattr(task_, name)) {
      throw py::type_error(std::string("a Python task needs '") + name + "' (see lara.PythonTask)");
    }
  }
  time_limit_ = task_.attr("time_limit").cast<int>();
  has_truncation_ = py::hasattr(task_, "is_truncated");
  if (time_limit_ < 1) throw py::value_error("task.time_limit must be >= 1, got " + std::to_string(time_limit_));
}

PythonTask::~PythonTask() {
  CallbackGil gil;
  task_ = py::object();
}

void PythonTask::initial_state(Rng& rng, VectorRef x0) const {
  CallbackGil gil;
  read_vector(task_.attr("initial_state")(rng), x0, "task.initial_state() result");
}

double PythonTask::reward(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& x_next) const {
  CallbackGil gil;
  const double r = task_.attr("reward")(to_numpy(x), to_numpy(u), to_numpy(x_next)).cast<double>();
  check_outcome_is_finite(r, "task.reward() result");
  return r;
}

bool PythonTask::is_terminal(const ConstVectorRef& x_next) const {
  CallbackGil gil;
  return py::bool_(task_.attr("is_terminal")(to_numpy(x_next)));
}

bool PythonTask::is_truncated(const ConstVectorRef& x_next) const {
  if (!has_truncation_) return false;
  CallbackGil gil;
  return py::bool_(task_.attr("is_truncated")(to_numpy(x_next)));
}

// ---- PythonAgent ------------------------------------------------------------------------------

PythonAgent::PythonAgent(py::object agent, Eigen::Index action_dim) : agent_(std::move(agent)), action_dim_(action_dim) {
  for (const char* name : {"start", "step", "end"}) {
    if (!py::hasattr(agent_, name)) {
      throw py::type_error(std::string("a Python agent needs '") + name + "' (start(z) -> u, step(reward, z) -> u, "
                           "end(reward, z, outcome))");
    }
  }
}

PythonAgent::~PythonAgent() {
  CallbackGil gil;
  agent_ = py::object();
}

void PythonAgent::start(const ConstVectorRef& z, VectorRef u) {
  CallbackGil gil;
  read_vector(agent_.attr("start")(to_numpy(z)), u, "agent.start() result (the action)");
}

void PythonAgent::step(double reward, const ConstVectorRef& z, VectorRef u) {
  CallbackGil gil;
  read_vector(agent_.attr("step")(reward, to_numpy(z)), u, "agent.step() result (the action)");
}

void PythonAgent::end(double reward, const ConstVectorRef& z, Outcome outcome) {
  CallbackGil gil;
  agent_.attr("end")(reward, to_numpy(z), outcome);
}

std::string PythonAgent::name() const {
  CallbackGil gil;
  if (py::hasattr(agent_, "name")) return py::str(agent_.attr("name"));
  return py::str(py::type::handle_of(agent_).attr("__name__"));
}

// ---- bindings ---------------------------------------------------------------------------------

void bind_episode(py::module_& m) {
  m.def("derive_seed", &derive_seed, py::arg("base"), py::arg("stream"),
        "The seed of a sub-stream: what the experiment runner uses for replication seeds "
        "(derive_seed(seed, r)) and agent seeds (derive_seed(s_r, stream_id('agent'))).");
  m.def("stream_id", [](const std::string& name) { return stream_id(name); }, py::arg("name"),
        "The stable stream id of a component name (FNV-1a).");
  m.def("product", &product, py::arg("a"), py::arg("b"), "The Cartesian product a x b of two boxes.");
  // Baselines of the per-call overhead benchmark (bench/bench_python.py): a call that does
  // nothing, and one that takes the same two array arguments as step_into.
  m.def("_noop", [] {}, "Does nothing (benchmark baseline).");
  m.def("_noop_arrays",
        [](const py::array_t<double, py::array::c_style>&, py::array_t<double, py::array::c_style>&) {},
        py::arg("u").noconvert(), py::arg("out").noconvert(),
        "Takes two float64 arrays and does nothing (benchmark baseline of step_into).");

  py::class_<Environment>(m, "Environment",
                          "An environment (SPEC section 1): state x, actions in a box, dynamics x' = F(x, u), "
                          "sensation z = H(x). Base of the simulators and of PythonEnvironment.")
      .def_property_readonly("state_space", &Environment::state_space, "The nominal region of x.")
      .def_property_readonly("action_space", &Environment::action_space, "The action box (step clamps into it).")
      .def_property_readonly("observation_space", &Environment::observation_space, "The range of z.")
      .def_property_readonly("decision_interval", &Environment::decision_interval, "Seconds per decision.")
      .def_property_readonly("state", &Environment::state,
                             "The current state x: a read-only view that follows the environment (copy it to keep it).")
      .def("reset", [](Environment& e, py::handle x, std::uint64_t seed) {
        F64Array v = as_vector(x, e.state_space().dim(), "state");
        Rng rng(seed);
        e.reset(Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)), rng);
      }, py::arg("x"), py::arg("seed") = 0, "Set the state to x (validated); `seed` seeds any noise.")
      .def("step", [](Environment& e, py::handle u) {
        F64Array v = as_vector(u, e.action_space().dim(), "action");
        e.step(Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)));
        return e.state();
      }, py::arg("u"), "One decision under action u (clamped); returns a copy of the new state.")
      .def("step_into", [](Environment& e, py::handle u, py::handle out) {
        const Eigen::Index n = e.state_space().dim(), m = e.action_space().dim();
        double* ud = nullptr;
        double* od = nullptr;
        py::ssize_t un = 0, on = 0;
        py::object converted;  // not an array_t: its default constructor allocates an array
        if (!f64_vector_view(u, ud, un, false)) {  // a list, another dtype: validated and converted
          F64Array a = as_vector(u, m, "u");
          ud = a.mutable_data();
          un = m;
          converted = std::move(a);
        }
        if (!f64_vector_view(out, od, on, true)) {
          py::array a = py::array::ensure(out);
          if (a && a.dtype().kind() == 'f' && a.itemsize() == 8 && !a.writeable()) {
            throw py::value_error("out must be a writeable array");
          }
          throw py::type_error("out must be a writeable, C-contiguous 1-D numpy array of float64");
        }
        if (un != m) throw py::value_error("u must have shape (" + std::to_string(m) + ",), got (" + std::to_string(un) + ",)");
        if (on != n) throw py::value_error("out must have shape (" + std::to_string(n) + ",), got (" + std::to_string(on) + ",)");
        e.step(Eigen::Map<const Eigen::VectorXd>(ud, m));  // validates u (NaN names "action")
        const Eigen::VectorXd& x = e.state();
        std::copy(x.data(), x.data() + n, od);
      }, py::arg("u"), py::arg("out"),
           "One decision under u, writing the new state into the caller's array `out` (no allocation: "
           "the fast path for Python agents). out must be a writeable C-contiguous float64 array of the "
           "state dimension (TypeError otherwise; ValueError for a wrong length or a read-only array); "
           "u is an action of the action dimension (a float64 array is read in place).")
      .def("observe", [](Environment& e) {
        Eigen::VectorXd z(e.observation_space().dim());
        e.observe(z);
        return z;
      }, "The sensation z of the current state.")
      .def("__repr__", attrs_repr({"state_space", "action_space", "decision_interval"}));

  py::class_<PythonEnvironment, Environment>(
      m, "PythonEnvironment",
      "An Environment written in Python, usable wherever lara takes one (run_episode, KnownModel, "
      "TransitionTable, KnownTransitionModel). The wrapped object provides\n\n"
      "* state_space, action_space (lara.BoxSpace, or objects with low/high arrays), read once;\n"
      "* optionally observation_space (default: state_space) and decision_interval (default 1.0);\n"
      "* reset(x): start at state x (a float64 array);\n"
      "* step(u): advance one decision under the clamped action u and return the new state;\n"
      "* optionally observe() -> z (default: z = the state).\n\n"
      "Results are validated (shape, finiteness) and errors raised in Python propagate unchanged.")
      .def(py::init<py::object>(), py::arg("env"))
      .def_property_readonly("object", &PythonEnvironment::object, "The wrapped Python object.")
      .def("__repr__", [](py::object self) {
        const auto& e = self.cast<const PythonEnvironment&>();
        return format_repr(self, {{"object", type_tag(e.object())},
                                  {"state_space", short_repr(py::cast(e.state_space()))},
                                  {"action_space", short_repr(py::cast(e.action_space()))},
                                  {"decision_interval", short_repr(py::float_(e.decision_interval()))}});
      });

  py::class_<Task>(m, "Task",
                   "A task (SPEC section 1): start states, reward R(x, u, x'), terminal set, time limit.")
      .def("initial_state", [](const Task& t, const Rng& rng, Eigen::Index dim) {
        Eigen::VectorXd x(dim);
        Rng r = rng;
        t.initial_state(r, x);
        return x;
      }, py::arg("rng"), py::arg("dim"), "The start state (of `dim` entries) drawn from a copy of `rng`.")
      .def("reward", [](const Task& t, py::handle x, py::handle u, py::handle xn) {
        // float64 arrays are read in place (no copy): the fast path of Python loops.
        py::object kx, ku, kn;
        const auto xv = read_view(x, py::len(x), "x", kx);
        const auto uv = read_view(u, py::len(u), "u", ku);
        const auto nv = read_view(xn, py::len(xn), "x_next", kn);
        if (nv.size() != xv.size()) throw py::value_error("x and x_next must have the same length");
        return t.reward(xv, uv, nv);
      }, py::arg("x"), py::arg("u"), py::arg("x_next"), "The reward of a transition (float64 arrays are read in place).")
      .def("is_terminal", [](const Task& t, py::handle x) {
        py::object keep;
        return t.is_terminal(read_view(x, py::len(x), "x_next", keep));
      }, py::arg("x_next"), "Whether the trial ends in x_next.")
      .def("is_truncated", [](const Task& t, py::handle x) {
        py::object keep;
        return t.is_truncated(read_view(x, py::len(x), "x_next", keep));
      }, py::arg("x_next"), "Whether the trial stops in x_next before the time limit (false for most tasks).")
      .def_property_readonly("time_limit", &Task::time_limit, "Decisions per trial.")
      .def("__repr__", attrs_repr({"time_limit"}));

  py::class_<PythonTask, Task>(
      m, "PythonTask",
      "A Task written in Python. The wrapped object provides initial_state(rng: lara.Rng) -> x0, "
      "reward(x, u, x_next) -> float, is_terminal(x_next) -> bool and an int time_limit (read once); "
      "optionally is_truncated(x_next) -> bool, for trials that stop before the time limit without "
      "terminating (such as a wrapped Gymnasium environment's).")
      .def(py::init<py::object>(), py::arg("task"))
      .def_property_readonly("object", &PythonTask::object, "The wrapped Python object.")
      .def("__repr__", [](py::object self) {
        const auto& t = self.cast<const PythonTask&>();
        return format_repr(self, {{"object", type_tag(t.object())}, {"time_limit", std::to_string(t.time_limit())}});
      });

  // bind_nav.cpp adds schema_params and sins_state (the navigation agents' views) to this class.
  py::class_<AgentBox>(m, "Agent",
                       "A C++ agent (thesis table 2) driven by start/step/end. SarsaAgent, LookaheadAgent (with "
                       "a learned model) and LqrAgent pickle and have to_bytes/from_bytes/save/load; the other "
                       "agents cannot be pickled. Threads may share one: start, step, end, from_bytes and a "
                       "run_episode with it each wait until no other call is using the agent (and its q or "
                       "value_function); a Python callback of a run_episode cannot call the agent it runs "
                       "(RuntimeError).")
      .def("start", [](AgentBox& b, py::handle z) {
        F64Array v = as_vector(z, b.observations.dim(), "z");
        Eigen::VectorXd u = Eigen::VectorXd::Zero(b.actions.dim());
        WriteAccess access(b.access_lock(), "the agent");
        b.agent->start(Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)), u);
        return u;
      }, py::arg("z"), "A trial begins with sensation z; returns the first action.")
      .def("step", [](AgentBox& b, double reward, py::handle z) {
        lara::check_finite(reward, "reward");
        F64Array v = as_vector(z, b.observations.dim(), "z");
        Eigen::VectorXd u = Eigen::VectorXd::Zero(b.actions.dim());
        WriteAccess access(b.access_lock(), "the agent");
        b.agent->step(reward, Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)), u);
        return u;
      }, py::arg("reward"), py::arg("z"), "Reward r arrived with sensation z; returns the next action.")
      .def("start_into", [](AgentBox& b, py::handle z, py::handle u) {
        py::object keep;
        const auto zv = read_view(z, b.observations.dim(), "z", keep);
        auto uv = write_view(u, b.actions.dim(), "u");
        uv.setZero();
        WriteAccess access(b.access_lock(), "the agent");
        b.agent->start(zv, uv);
      }, py::arg("z"), py::arg("u"),
           "start(z) writing the first action into the caller's float64 array u (no allocation: the fast "
           "path of Python loops).")
      .def("step_into", [](AgentBox& b, double reward, py::handle z, py::handle u) {
        lara::check_finite(reward, "reward");
        py::object keep;
        const auto zv = read_view(z, b.observations.dim(), "z", keep);
        auto uv = write_view(u, b.actions.dim(), "u");
        WriteAccess access(b.access_lock(), "the agent");
        b.agent->step(reward, zv, uv);
      }, py::arg("reward"), py::arg("z"), py::arg("u"),
           "step(reward, z) writing the next action into the caller's float64 array u (no allocation).")
      .def("end", [](AgentBox& b, double reward, py::handle z, Outcome outcome) {
        lara::check_finite(reward, "reward");
        F64Array v = as_vector(z, b.observations.dim(), "z");
        WriteAccess access(b.access_lock(), "the agent");
        b.agent->end(reward, Eigen::Map<const Eigen::VectorXd>(v.data(), v.shape(0)), outcome);
      }, py::arg("reward"), py::arg("z"), py::arg("outcome"), "The trial ended (TERMINATED or TRUNCATED).")
      .def_property_readonly("name", [](const AgentBox& b) {
        ReadAccess access(b.access_lock(), "the agent");
        return b.agent->name();
      }, "A short name.")
      .def_property_readonly("memory_size", [](const AgentBox& b) {
        ReadAccess access(b.access_lock(), "the agent");
        return b.agent->memory_size();
      },
                             "Parameters or cases in use by what the agent learned.")
      .def_property_readonly("observation_space", [](const AgentBox& b) { return b.observations; },
                             "The box of the sensations z that start and step take (a copy).")
      .def_property_readonly("action_space", [](const AgentBox& b) { return b.actions; },
                             "The box of the actions it returns (a copy).")
      .def("__repr__", attrs_repr({"name", "observation_space", "action_space", "memory_size"}))
      .def("__reduce_ex__", [](py::object self, int) -> py::object {
        throw py::type_error("cannot pickle '" + py::str(py::type::handle_of(self).attr("__name__")).cast<std::string>() +
                             "': this agent has no serialisation (SarsaAgent, LookaheadAgent and LqrAgent "
                             "have one); pickle or save what it uses instead");
      }, py::arg("protocol"));

  m.def(
      "run_episode",
      [](py::object env, py::object task, py::object agent, std::uint64_t seed, std::uint64_t stream, int max_steps) {
        std::unique_ptr<PythonEnvironment> own_env;
        std::unique_ptr<PythonTask> own_task;
        std::unique_ptr<PythonAgent> own_agent;
        std::optional<WriteAccess> agent_access;  // a C++ agent: held alone for the whole trial
        Environment* e = nullptr;
        const Task* t = nullptr;
        Agent* a = nullptr;
        if (py::isinstance<Environment>(env)) {
          e = env.cast<Environment*>();
        } else {
          own_env = std::make_unique<PythonEnvironment>(env);
          e = own_env.get();
        }
        if (py::isinstance<Task>(task)) {
          t = task.cast<const Task*>();
        } else {
          own_task = std::make_unique<PythonTask>(task);
          t = own_task.get();
        }
        if (py::isinstance<AgentBox>(agent)) {
          AgentBox& box = agent.cast<AgentBox&>();
          if (box.actions.dim() != e->action_space().dim() || box.observations.dim() != e->observation_space().dim()) {
            throw py::value_error("agent's observation/action dimensions (" + std::to_string(box.observations.dim()) +
                                  ", " + std::to_string(box.actions.dim()) + ") differ from the environment's (" +
                                  std::to_string(e->observation_space().dim()) + ", " +
                                  std::to_string(e->action_space().dim()) + ")");
          }
          a = box.agent.get();
          agent_access.emplace(box.access_lock(), "the agent");
        } else {
          own_agent = std::make_unique<PythonAgent>(agent, e->action_space().dim());
          a = own_agent.get();
        }
        if (max_steps < 0) throw py::value_error("max_steps must be >= 0, got " + std::to_string(max_steps));
        EpisodeOptions options;
        options.max_steps = max_steps;
        Rng rng(seed, stream);
        // The loop runs without the GIL; adapters of Python objects take it for each call.
        py::gil_scoped_release release;
        return run_episode(*e, *t, *a, rng, options);
      },
      py::arg("env"), py::arg("task"), py::arg("agent"), py::arg("seed") = 0, py::arg("stream") = 0,
      py::arg("max_steps") = 0,
      "Run one trial of lara's C++ episode loop (SPEC section 1) with generator Rng(seed, stream) and "
      "return its EpisodeResult. Each of env, task and agent may be a lara object (a simulator, a task, a "
      "C++ agent) or a Python object following the PythonEnvironment / PythonTask / Agent protocol "
      "(agent: start(z) -> u, step(reward, z) -> u, end(reward, z, outcome)). The experiment runner's "
      "trial t of replication r uses seed s_r and stream t. max_steps = 0 uses the task's time limit. "
      "The GIL is released while only C++ code runs.");
}

}  // namespace lara::python
