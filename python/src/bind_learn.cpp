// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// lara._core learning: one-step search configuration, SARSA(lambda), the model-based lookahead
// agent, the LQR, the regular grid and the dynamic-programming reference solver.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "access.hpp"
#include "agent_io.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "contracts.hpp"
#include "params.hpp"
#include "repr.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/learn/registry.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/grid.hpp"
#include "lara/learn/lookahead.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/belief/dual_agent.hpp"
#include "lara/learn/one_step_search.hpp"
#include "lara/learn/sarsa.hpp"
#include "lara/learn/traces.hpp"
#include "lara/nav/sins.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {

// The agents whose approximator Python reaches by reference share its lock (AgentBox::access_lock).
struct SarsaBox : TypedAgentBox<SarsaAgent> {
  AccessLock& access_lock() const override { return get().q().access_lock(); }
};
struct LookaheadBox : TypedAgentBox<LookaheadAgent> {
  AccessLock& access_lock() const override { return get().value_function().access_lock(); }
};
struct LqrBox : TypedAgentBox<LqrAgent> {};
struct ValueGreedyBox : TypedAgentBox<ValueGreedyAgent> {};

std::unique_ptr<TransitionModel> copy_model(const TransitionModel& model) {
  if (auto* known = dynamic_cast<const KnownTransitionModel*>(&model)) return std::make_unique<KnownTransitionModel>(*known);
  if (auto* learned = dynamic_cast<const LearnedTransitionModel*>(&model)) {
    return std::make_unique<LearnedTransitionModel>(*learned);
  }
  throw py::type_error("model must be a KnownTransitionModel or a LearnedTransitionModel");
}

Eigen::VectorXd vec(py::handle obj, Eigen::Index n, const char* name) {
  F64Array a = as_vector(obj, n, name);
  return Eigen::Map<const Eigen::VectorXd>(a.data(), n);
}

std::unique_ptr<SarsaBox> make_sarsa(const Approximator& q, BoxSpace observations, BoxSpace actions,
                                     const SarsaParams& params, std::uint64_t seed) {
  auto box = std::make_unique<SarsaBox>();
  std::unique_ptr<Approximator> own = [&] {
    ReadAccess access(q.access_lock(), "the approximator");
    return q.clone();
  }();
  box->agent = std::make_unique<SarsaAgent>(std::move(own), observations, actions, params, seed);
  box->observations = std::move(observations);
  box->actions = std::move(actions);
  return box;
}

std::unique_ptr<LookaheadBox> make_lookahead(const Approximator& v, const TransitionModel& model, BoxSpace observations,
                                             BoxSpace actions, const LookaheadParams& params, std::uint64_t seed) {
  auto box = std::make_unique<LookaheadBox>();
  std::unique_ptr<Approximator> own = [&] {
    ReadAccess access(v.access_lock(), "the approximator");
    return v.clone();
  }();
  box->agent = std::make_unique<LookaheadAgent>(std::move(own), copy_model(model), observations, actions, params, seed);
  box->observations = std::move(observations);
  box->actions = std::move(actions);
  return box;
}

std::unique_ptr<LqrBox> make_lqr(const FiniteHorizonLqr& lqr) {
  auto box = std::make_unique<LqrBox>();
  const Eigen::Index n = lqr.state_dim(), k = lqr.action_dim();
  box->agent = std::make_unique<LqrAgent>(lqr);
  // An LQR acts on any state; its boxes carry the dimensions (the widest finite box).
  const double big = std::numeric_limits<double>::max();
  box->observations = BoxSpace(Eigen::VectorXd::Constant(n, -big), Eigen::VectorXd::Constant(n, big));
  box->actions = BoxSpace(Eigen::VectorXd::Constant(k, -big), Eigen::VectorXd::Constant(k, big));
  return box;
}

std::string state_bytes(const py::tuple& t, std::size_t size) {
  if (t.size() != size) {
    throw std::runtime_error("bad pickle state: expected " + std::to_string(size) + " entries, got " +
                             std::to_string(t.size()));
  }
  return t[size - 1].cast<std::string>();
}

}  // namespace

py::object wrap_agent(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions) {
  // The Python class follows the C++ type, so the agent's own methods (save, q, ...) are there.
  if (dynamic_cast<SarsaAgent*>(agent.get())) return boxed<SarsaBox>(std::move(agent), observations, actions);
  if (dynamic_cast<LookaheadAgent*>(agent.get())) return boxed<LookaheadBox>(std::move(agent), observations, actions);
  if (dynamic_cast<LqrAgent*>(agent.get())) return boxed<LqrBox>(std::move(agent), observations, actions);
  if (dynamic_cast<SinsAgent*>(agent.get())) return wrap_sins(std::move(agent), observations, actions);
  if (dynamic_cast<DualAgent*>(agent.get())) return wrap_dual(std::move(agent), observations, actions);
  return boxed<AgentBox>(std::move(agent), observations, actions);
}

void bind_learn(py::module_& m) {
  // ---- one-step search and SARSA ----------------------------------------------------------------
  py::enum_<CandidateKind>(m, "CandidateKind", "How one-step search generates candidate actions.")
      .value("GRID", CandidateKind::Grid, "K evenly spaced values per action dimension, bounds included")
      .value("RANDOM", CandidateKind::Random, "K actions drawn uniformly at every decision");
  py::enum_<ExplorationKind>(m, "ExplorationKind", "How a candidate is chosen from its score.")
      .value("GREEDY", ExplorationKind::Greedy, "the best score (random tie-breaking)")
      .value("EPSILON_GREEDY", ExplorationKind::EpsilonGreedy, "random with probability epsilon, else greedy")
      .value("BOLTZMANN", ExplorationKind::Boltzmann, "probability proportional to exp(score / temperature)");
  py::enum_<TraceKind>(m, "TraceKind", "Eligibility traces: replacing (e = w) or accumulating (e += w).")
      .value("REPLACING", TraceKind::Replacing)
      .value("ACCUMULATING", TraceKind::Accumulating);

  py::class_<ActionSearchParams> search(m, "ActionSearchParams");
  def_params(search, "One-step search over continuous actions (SPEC section 5).");

  py::class_<SarsaParams> sarsa_params(m, "SarsaParams");
  def_params(sarsa_params, "SARSA(lambda) parameters (SPEC section 5).");

  py::class_<SarsaBox, AgentBox> sarsa_cls(m, "SarsaAgent",
                                 "Gradient-descent SARSA(lambda) with one-step search over Q(s, u) (SPEC sections "
                                 "3 and 5; thesis ch. 4). The agent owns a *copy* of the approximator `q` (read it "
                                 "back through agent.q). Pickles, with to_bytes/from_bytes/save/load, between trials.");
  sarsa_cls.def(py::init(&make_sarsa),
           py::arg("q"), py::arg("observations"), py::arg("actions"), py::arg("params") = SarsaParams{},
           py::arg("seed") = 0,
           "q must be built over product(observations, actions); ValueError for a bad parameter or dimension.")
      .def_property_readonly("q", [](SarsaBox& b) -> Approximator& { return b.get().q(); },
                             py::return_value_policy::reference_internal, "The agent's own Q approximator.")
      .def_property("learning", [](const SarsaBox& b) {
                      ReadAccess access(b.access_lock(), kAgent);
                      return b.get().learning();
                    },
                    [](SarsaBox& b, bool on) {
                      WriteAccess access(b.access_lock(), kAgent);
                      b.get().set_learning(on);
                    },
                    "Learning and exploration on (default) or off (greedy on a frozen Q).")
      .def_property_readonly("params", [](const SarsaBox& b) { return b.get().params(); },
                             "The SARSA(lambda) parameters (a copy).")
      .def("value", [](const SarsaBox& b, py::handle z, py::handle u) {
        const Eigen::VectorXd zv = vec(z, b.observations.dim(), "z"), uv = vec(u, b.actions.dim(), "u");
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().value(zv, uv);
      }, py::arg("z"), py::arg("u"), "Q(z, u) of the current estimate.")
      .def("greedy_action", [](SarsaBox& b, py::handle z) -> py::tuple {
        const Points p = as_points(z, b.observations.dim(), "z");
        const py::ssize_t m = b.actions.dim();
        if (!p.batch) {
          Eigen::VectorXd u(m);
          const Eigen::Map<const Eigen::VectorXd> zv(p.data(), p.dim);
          WriteAccess access(b.access_lock(), kAgent);  // scratch and the tie-breaking generator
          const double v = b.get().greedy_action(zv, u);
          return py::make_tuple(u, v);
        }
        // A batch (a vector environment's observations): row by row in order, so the ties
        // draw from the generator exactly as the same calls one row at a time would.
        F64Array us({p.rows, m});
        F64Array vs(p.rows);
        {
          WriteAccess access(b.access_lock(), kAgent);  // taken with the GIL held
          py::gil_scoped_release release;
          for (py::ssize_t i = 0; i < p.rows; ++i) {
            const Eigen::Map<const Eigen::VectorXd> zi(p.data() + i * p.dim, p.dim);
            Eigen::Map<Eigen::VectorXd> ui(us.mutable_data(i, 0), m);
            vs.mutable_data()[i] = b.get().greedy_action(zi, ui);
          }
        }
        return py::make_tuple(us, vs);
      }, py::arg("z"),
           "(u, Q(z, u)) of the greedy action at z (no exploration); for an (n, d) batch of "
           "observations, an (n, m) array of actions and the n values.")
      .def_property_readonly("trace_count", [](const SarsaBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().traces().size();
      },
                             "Live eligibility traces.")
      .def_property_readonly("in_trial", [](const SarsaBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().in_trial();
      },
                             "True between start() and end() (to_bytes and pickling refuse then).")
      .def("__repr__", attrs_repr({"params.alpha", "params.lambda_", "q", "learning", "memory_size"}))
      .def(py::pickle(
          [](const SarsaBox& b) {
            std::unique_ptr<Approximator> q;
            std::string bytes;
            {
              ReadAccess access(b.access_lock(), kAgent);
              q = b.get().q().clone();
              bytes = b.get().to_bytes();
            }
            return py::make_tuple(py::cast(std::move(q)), b.observations, b.actions, b.get().params(), py::bytes(bytes));
          },
          [](const py::tuple& t) {
            const std::string bytes = state_bytes(t, 5);
            auto box = make_sarsa(t[0].cast<const Approximator&>(), t[1].cast<BoxSpace>(), t[2].cast<BoxSpace>(),
                                  t[3].cast<SarsaParams>(), 0);
            box->get().from_bytes(bytes);
            return box;
          }));
  def_agent_io<SarsaBox>(sarsa_cls,
                         "The agent between trials as a lara binary container (kind 'sarsa-agent'): its boxes and "
                         "parameters, the learning flag, the exploration generator's exact state and q.to_bytes(). "
                         "ValueError during a trial (its traces are not saved).",
                         "Restore to_bytes() of an agent of the same shape (boxes, parameters bit for bit, q of the "
                         "same kind and shape): it then continues exactly as the saved agent would. RuntimeError "
                         "naming the problem (agent unchanged) for truncated, corrupt, foreign or other-shape bytes.");

  // ---- lookahead ------------------------------------------------------------------------------
  py::class_<ModelOutcome>(m, "ModelOutcome", "Reward and terminal flag of one model transition.")
      .def_readonly("reward", &ModelOutcome::reward, "r = task.reward(x, u, x'), any terminal reward included.")
      .def_readonly("terminal", &ModelOutcome::terminal, "task.is_terminal(x'): the value beyond x' is 0.")
      .def("__repr__", attrs_repr({"reward", "terminal"}));

  py::class_<TransitionModel>(m, "TransitionModel", "What the lookahead agent plans with.")
      .def("predict", [](TransitionModel& t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) -> py::object {
        check_vector(x, x.size(), "x");
        check_vector(u, u.size(), "u");
        Eigen::VectorXd x_next(x.size());
        ModelOutcome out;
        if (!t.predict(x, u, x_next, out)) return py::none();
        return py::make_tuple(x_next, out.reward, out.terminal);
      }, py::arg("x"), py::arg("u"), "(x_next, reward, terminal), or None when the model cannot predict yet.")
      .def("observe", [](TransitionModel& t, const Eigen::VectorXd& x, const Eigen::VectorXd& u, double r,
                         const Eigen::VectorXd& x_next, bool terminal) { t.observe(x, u, r, x_next, terminal); },
           py::arg("x"), py::arg("u"), py::arg("reward"), py::arg("x_next"), py::arg("terminal"),
           "Learn from one transition (a known model ignores it).")
      .def_property_readonly("size", &TransitionModel::size, "Transitions remembered.")
      .def("__repr__", attrs_repr({"size"}));

  py::class_<KnownTransitionModel, TransitionModel>(m, "KnownTransitionModel",
                                                    "The exact model of a deterministic simulator and task.")
      .def(py::init<Environment&, const Task&>(), py::arg("simulator"), py::arg("task"), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>(),
           "Steps `simulator` (a scratch instance, not the environment of the running trial) to predict.");

  py::class_<LearnedModelParams> lm_params(m, "LearnedModelParams");
  def_params(lm_params, "Parameters of the learned transition model.");

  py::class_<LearnedTransitionModel, TransitionModel>(m, "LearnedTransitionModel",
                                                      "A model learned from experience in the case memory.")
      .def(py::init<BoxSpace, BoxSpace, const LearnedModelParams&>(), py::arg("states"), py::arg("actions"),
           py::arg("params") = LearnedModelParams{})
      .def_property_readonly("states", &LearnedTransitionModel::states,
                             "The box of the states x (with `actions`, it spans the unit box of (x, u)).")
      .def_property_readonly("actions", &LearnedTransitionModel::actions, "The action box.")
      .def_property_readonly("params", &LearnedTransitionModel::params, py::return_value_policy::copy,
                             "The model's parameters (a copy; build a new object to change it)")
      .def("__repr__", attrs_repr({"states", "actions", "params.k", "size"}))
      .def("to_bytes", [](const LearnedTransitionModel& t) { return py::bytes(t.to_bytes()); },
           "The remembered transitions as a lara binary container (kind 'learned-transition-model').")
      .def("from_bytes", [](LearnedTransitionModel& t, const py::bytes& data) { t.from_bytes(data.cast<std::string>()); },
           py::arg("data"),
           "Restore to_bytes() of a model with the same boxes and parameters; RuntimeError (model unchanged) "
           "otherwise.")
      .def("save", &LearnedTransitionModel::save, py::arg("path"), "Write to_bytes() atomically to a file.")
      .def("load", &LearnedTransitionModel::load, py::arg("path"), "from_bytes() of a file.")
      .def(py::pickle(
          [](const LearnedTransitionModel& t) {
            return py::make_tuple(t.states(), t.actions(), t.params(), py::bytes(t.to_bytes()));
          },
          [](const py::tuple& t) {
            const std::string bytes = state_bytes(t, 4);
            auto model = std::make_unique<LearnedTransitionModel>(t[0].cast<BoxSpace>(), t[1].cast<BoxSpace>(),
                                                                  t[2].cast<LearnedModelParams>());
            model->from_bytes(bytes);
            return model;
          }));

  py::class_<LookaheadParams> la_params(m, "LookaheadParams");
  def_params(la_params, "Parameters of the lookahead agent.");

  py::class_<LookaheadBox, AgentBox> lookahead_cls(
      m, "LookaheadAgent",
      "Model-based lookahead with real-time DP backups of V (SPEC section 3; thesis ch. 6). Owns copies of `v` and of "
      "`model`. to_bytes/from_bytes/save/load between trials; pickles with a LearnedTransitionModel (a known model "
      "refers to a simulator and is not data).");
  lookahead_cls.def(py::init(&make_lookahead),
           py::arg("v"), py::arg("model"), py::arg("observations"), py::arg("actions"),
           py::arg("params") = LookaheadParams{}, py::arg("seed") = 0, py::keep_alive<1, 3>(),
           "v must be built over `observations`.")
      .def_property_readonly("value_function", [](LookaheadBox& b) -> const Approximator& { return b.get().value_function(); },
                             py::return_value_policy::reference_internal, "The agent's own V approximator.")
      .def_property_readonly("model_size", [](const LookaheadBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().model().size();
      },
                             "Transitions its model remembers.")
      .def_property_readonly("params", [](const LookaheadBox& b) { return b.get().params(); },
                             "The lookahead parameters (a copy).")
      .def_property_readonly("in_trial", [](const LookaheadBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().in_trial();
      },
                             "True between start() and end() (to_bytes and pickling refuse then).")
      .def("__repr__", attrs_repr({"params.alpha", "params.horizon", "value_function", "model_size"}))
      .def(py::pickle(
          [](const LookaheadBox& b) {
            std::unique_ptr<Approximator> v;
            std::unique_ptr<LearnedTransitionModel> model;
            std::string bytes;
            {
              ReadAccess access(b.access_lock(), kAgent);
              const auto* learned = dynamic_cast<const LearnedTransitionModel*>(&b.get().model());
              if (learned == nullptr) {
                throw py::type_error("cannot pickle a LookaheadAgent with a KnownTransitionModel (it refers to a "
                                     "simulator); use to_bytes() and from_bytes() into an agent built with the same "
                                     "known model");
              }
              v = b.get().value_function().clone();
              model = std::make_unique<LearnedTransitionModel>(*learned);
              bytes = b.get().to_bytes();
            }
            return py::make_tuple(py::cast(std::move(v)), py::cast(std::move(model)), b.observations, b.actions,
                                  b.get().params(), py::bytes(bytes));
          },
          [](const py::tuple& t) {
            const std::string bytes = state_bytes(t, 6);
            auto box = make_lookahead(t[0].cast<const Approximator&>(), t[1].cast<const TransitionModel&>(),
                                      t[2].cast<BoxSpace>(), t[3].cast<BoxSpace>(), t[4].cast<LookaheadParams>(), 0);
            box->get().from_bytes(bytes);
            return box;
          }));
  def_agent_io<LookaheadBox>(
      lookahead_cls,
      "The agent between trials as a lara binary container (kind 'lookahead-agent'): its boxes and parameters, the "
      "generator's exact state, V's bytes and the learned model's bytes (a known model: only a marker). ValueError "
      "during a trial.",
      "Restore to_bytes() of an agent of the same shape (boxes, parameters, V, and a model of the same class: a known "
      "model's marker needs this agent to have a KnownTransitionModel). RuntimeError naming the problem (agent "
      "unchanged) otherwise.");

  // ---- LQR ------------------------------------------------------------------------------------
  py::class_<LqrProblem> lqr_problem(m, "LqrProblem");
  def_params(lqr_problem, "x' = A x + B u, cost sum (x'Qx + u'Ru) + x_N' Qf x_N over N decisions.");

  py::class_<FiniteHorizonLqr>(m, "FiniteHorizonLqr", "The finite-horizon LQR by the backward Riccati recursion (SPEC section 2).")
      .def(py::init<LqrProblem>(), py::arg("problem"), "Solves the problem; ValueError for inconsistent dimensions.")
      .def_property_readonly("horizon", &FiniteHorizonLqr::horizon, "N, the number of decisions.")
      .def_property_readonly("state_dim", &FiniteHorizonLqr::state_dim, "Dimension n of x.")
      .def_property_readonly("action_dim", &FiniteHorizonLqr::action_dim, "Dimension m of u.")
      .def("gain", &FiniteHorizonLqr::gain, py::arg("t"), "K_t, t in [0, N).")
      .def("cost_to_go", &FiniteHorizonLqr::cost_to_go, py::arg("t"), "P_t, t in [0, N].")
      .def("cost", [](const FiniteHorizonLqr& l, py::handle x, int t) { return l.cost(vec(x, l.state_dim(), "x"), t); },
           py::arg("x"), py::arg("t") = 0, "The optimal cost x' P_t x.")
      .def("action", [](const FiniteHorizonLqr& l, py::handle x, int t) { return l.action(vec(x, l.state_dim(), "x"), t); },
           py::arg("x"), py::arg("t"), "The optimal action -K_t x.")
      .def_property_readonly("problem", &FiniteHorizonLqr::problem, "The problem it solves (A, B, Q, R, Qf, horizon).")
      .def("__repr__", attrs_repr({"horizon", "state_dim", "action_dim"}));

  m.def("double_integrator_lqr",
        [](const DoubleIntegrator& env, const DoubleIntegratorTask& task) {
          return FiniteHorizonLqr(lara::lqr_problem(linear_quadratic(env, task)));
        },
        py::arg("env"), py::arg("task"),
        "The finite-horizon LQR of the double-integrator task: the reference optimum.");

  py::class_<LqrBox, AgentBox> lqr_cls(m, "LqrAgent",
                                       "Applies the time-varying LQR gains, counting decisions from start(). Pickles "
                                       "(the problem and the counter), during a trial too.");
  lqr_cls.def(py::init(&make_lqr), py::arg("lqr"))
      .def_property_readonly("lqr", [](const LqrBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().lqr();
      }, "The LQR it applies (a copy).")
      .def_property_readonly("decisions", [](const LqrBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().decisions();
      },
                             "Decisions taken since the last start().")
      .def("__repr__", attrs_repr({"lqr", "decisions"}))
      .def(py::pickle(
          [](const LqrBox& b) {
            std::string bytes;
            LqrProblem problem;
            {
              ReadAccess access(b.access_lock(), kAgent);
              problem = b.get().lqr().problem();
              bytes = b.get().to_bytes();
            }
            return py::make_tuple(problem, py::bytes(bytes));
          },
          [](const py::tuple& t) {
            const std::string bytes = state_bytes(t, 2);
            auto box = make_lqr(FiniteHorizonLqr(t[0].cast<LqrProblem>()));
            box->get().from_bytes(bytes);
            return box;
          }));
  def_agent_io<LqrBox>(lqr_cls,
                       "The agent as a lara binary container (kind 'lqr-agent'): the problem and the decision counter.",
                       "Replace the problem and the decision counter by those of to_bytes() of an LqrAgent with the "
                       "same dimensions; RuntimeError (agent unchanged) otherwise.");

  // ---- grid and dynamic programming ----------------------------------------------------------
  py::class_<RegularGrid>(m, "RegularGrid",
                          "Evenly spaced nodes over a box (bounds included), multilinear interpolation; flat index "
                          "runs fastest along dimension 0 (SPEC section 2).")
      .def(py::init<BoxSpace, std::vector<int>>(), py::arg("box"), py::arg("nodes"))
      .def(py::init<BoxSpace, int>(), py::arg("box"), py::arg("nodes_per_dim"))
      .def_property_readonly("dim", &RegularGrid::dim, "Number of dimensions d.")
      .def_property_readonly("size", &RegularGrid::size, "Number of nodes.")
      .def("__len__", &RegularGrid::size)
      .def_property_readonly("node_counts", &RegularGrid::node_counts, "Nodes along each dimension.")
      .def_property_readonly("box", &RegularGrid::box, "The box the grid spans (its corners are nodes).")
      .def("spacing", &RegularGrid::spacing, py::arg("i"),
           "The distance between neighbouring nodes along dimension i, in the box's units.")
      .def("node", py::overload_cast<Eigen::Index>(&RegularGrid::node, py::const_), py::arg("flat"),
           "The coordinates of node `flat`.")
      .def("nodes", [](const RegularGrid& g) {
        py::array_t<double> out({static_cast<py::ssize_t>(g.size()), static_cast<py::ssize_t>(g.dim())});
        Eigen::VectorXd x(g.dim());
        for (Eigen::Index s = 0; s < g.size(); ++s) {
          g.node(s, x);
          for (Eigen::Index d = 0; d < g.dim(); ++d) out.mutable_at(s, d) = x(d);
        }
        return out;
      }, "Every node's coordinates, an (size, dim) array in flat order.")
      .def("multi_index", py::overload_cast<Eigen::Index>(&RegularGrid::multi_index, py::const_), py::arg("flat"),
           "The multi-index (k_0, ..., k_{d-1}) of node `flat`; ValueError unless 0 <= flat < size.")
      .def("flat_index", &RegularGrid::flat_index, py::arg("multi"),
           "The flat index of a multi-index of d entries with 0 <= k_i < node_counts[i] (ValueError otherwise).")
      .def("interpolate", [](const RegularGrid& g, py::handle values, py::handle x) -> py::object {
        F64Array v = as_vector(values, g.size(), "values");
        const Eigen::Map<const Eigen::VectorXd> vals(v.data(), g.size());
        Points p = as_points(x, g.dim(), "x");
        if (!p.batch) return py::float_(g.interpolate(vals, Eigen::Map<const Eigen::VectorXd>(p.data(), g.dim())));
        py::array_t<double> out(p.rows);
        GridCorners corners;
        for (py::ssize_t i = 0; i < p.rows; ++i) {
          g.corners(Eigen::Map<const Eigen::VectorXd>(p.data() + i * g.dim(), g.dim()), corners);
          out.mutable_data()[i] = RegularGrid::interpolate(vals, corners);
        }
        return std::move(out);
      }, py::arg("values"), py::arg("x"), "Multilinear interpolation of node values at x (dim,) or at each row of (n, dim).")
      .def("__repr__", attrs_repr({"node_counts", "low=box.low", "high=box.high"}));

  py::class_<KnownModel>(m, "KnownModel",
                         "A known deterministic model x' = F(x, u), r, terminal, from a simulator and a task. The "
                         "simulator is its scratch space: use an instance that is not running a trial.")
      .def(py::init<Environment&, const Task&>(), py::arg("simulator"), py::arg("task"), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>())
      .def("transition", [](KnownModel& k, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
        Eigen::VectorXd x_next(k.state_space().dim());
        const ModelOutcome out = k.transition(x, u, x_next);
        return py::make_tuple(x_next, out.reward, out.terminal);
      }, py::arg("x"), py::arg("u"), "(x_next, reward, terminal) of one transition.")
      .def("__repr__", [](py::object self) {
        const auto& k = self.cast<const KnownModel&>();
        return format_repr(self, {{"simulator", type_tag(py::cast(&k.simulator(), py::return_value_policy::reference))},
                                  {"task", type_tag(py::cast(&k.task(), py::return_value_policy::reference))}});
      });

  py::class_<TransitionTable>(m, "TransitionTable",
                              "Every (state node, candidate action) transition of a known model, precomputed "
                              "(S A model steps; the GIL is released while it is built).")
      .def(py::init([](KnownModel& model, RegularGrid states, RegularGrid actions) {
             py::gil_scoped_release release;
             return std::make_unique<TransitionTable>(model, std::move(states), std::move(actions));
           }),
           py::arg("model"), py::arg("states"), py::arg("actions"))
      .def_property_readonly("states", &TransitionTable::states, "The state grid S.")
      .def_property_readonly("actions", &TransitionTable::actions,
                             "The candidate actions: the nodes of this grid, in flat order.")
      .def_property_readonly("state_count", &TransitionTable::state_count, "Number of state nodes.")
      .def_property_readonly("action_count", &TransitionTable::action_count, "Number of candidate actions.")
      .def_property_readonly("clamped_count", &TransitionTable::clamped_count,
                             "Successors clamped into the grid's box (a sign the grid is too small).")
      .def_property_readonly("memory_bytes", &TransitionTable::memory_bytes,
                             "Bytes held by the table (the grids not counted).")
      .def("reward", [](const TransitionTable& t, Eigen::Index s, Eigen::Index a) {
        if (s < 0 || s >= t.state_count() || a < 0 || a >= t.action_count()) throw py::index_error("node or action out of range");
        return t.reward(s, a);
      }, py::arg("s"), py::arg("a"), "r(s, a) of state node s under action a; IndexError when out of range.")
      .def("terminal", [](const TransitionTable& t, Eigen::Index s, Eigen::Index a) {
        if (s < 0 || s >= t.state_count() || a < 0 || a >= t.action_count()) throw py::index_error("node or action out of range");
        return t.terminal(s, a);
      }, py::arg("s"), py::arg("a"), "Whether the transition from node s under action a ends the trial.")
      .def("__repr__", attrs_repr({"state_count", "action_count", "clamped_count", "memory_bytes"}));

  py::class_<FiniteHorizonParams> fh(m, "FiniteHorizonParams");
  def_params(fh, "Finite-horizon value iteration.");
  py::class_<ValueIterationParams> vi(m, "ValueIterationParams");
  def_params(vi, "Discounted value iteration.");
  py::class_<PolicyIterationParams> pi(m, "PolicyIterationParams");
  def_params(pi, "Discounted policy iteration.");

  py::class_<DpConvergence>(m, "DpConvergence", "How a solve ended.")
      .def_readonly("iterations", &DpConvergence::iterations,
                    "Value iteration: sweeps (N for a finite horizon); policy iteration: improvement steps.")
      .def_readonly("evaluation_sweeps", &DpConvergence::evaluation_sweeps,
                    "Policy iteration: policy-evaluation sweeps over all evaluations (0 otherwise).")
      .def_readonly("residual", &DpConvergence::residual,
                    "The Bellman residual max_s |(T V)(s) - V(s)| (0 for a finite horizon), in units of reward.")
      .def_readonly("converged", &DpConvergence::converged,
                    "Whether the stopping rule was met within the iteration limits.")
      .def("__repr__", attrs_repr({"iterations", "evaluation_sweeps", "residual", "converged"}));

  py::class_<DpSolution>(m, "DpSolution", "Values and greedy policy on the state grid (per stage for a finite horizon).")
      .def_property_readonly("state_grid", &DpSolution::state_grid, "The state grid the values live on.")
      .def_property_readonly("action_grid", &DpSolution::action_grid, "The candidate actions the policy indexes.")
      .def_property_readonly("gamma", &DpSolution::gamma, "The discount per decision used in the backups.")
      .def_property_readonly("horizon", &DpSolution::horizon, "N, or 0 for a stationary solution.")
      .def_property_readonly("finite_horizon", &DpSolution::finite_horizon, "True for a finite-horizon solution.")
      .def("values", &DpSolution::values, py::arg("t") = 0, "Node values of V_t (an array, flat grid order).")
      .def("policy", [](const DpSolution& s, int t) {
        const std::vector<int>& p = s.policy(t);
        return py::array_t<int>(static_cast<py::ssize_t>(p.size()), p.data());
      }, py::arg("t") = 0, "Greedy action index per node at decision t (an int array into action_grid).")
      .def("policy_action", &DpSolution::policy_action, py::arg("node"), py::arg("t") = 0,
           "The greedy grid action of state node `node` at decision t.")
      .def("value", [](const DpSolution& s, py::handle x, int t) {
        return s.value(vec(x, s.state_grid().dim(), "x"), t);
      }, py::arg("x"), py::arg("t") = 0, "V_t(x) by interpolation.")
      .def_property_readonly("convergence", &DpSolution::convergence, "How the solve ended.")
      .def("__repr__", attrs_repr({"states=state_grid.size", "actions=action_grid.size", "gamma", "horizon",
                                   "iterations=convergence.iterations", "converged=convergence.converged"}));

  m.def("finite_horizon_value_iteration", [](const TransitionTable& t, const FiniteHorizonParams& p) {
    py::gil_scoped_release release;
    return finite_horizon_value_iteration(t, p);
  }, py::arg("table"), py::arg("params") = FiniteHorizonParams{}, "N sweeps of value iteration (GIL released).");
  m.def("value_iteration", [](const TransitionTable& t, const ValueIterationParams& p) {
    py::gil_scoped_release release;
    return value_iteration(t, p);
  }, py::arg("table"), py::arg("params") = ValueIterationParams{}, "Discounted value iteration (GIL released).");
  m.def("policy_iteration", [](const TransitionTable& t, const PolicyIterationParams& p) {
    py::gil_scoped_release release;
    return policy_iteration(t, p);
  }, py::arg("table"), py::arg("params") = PolicyIterationParams{}, "Discounted policy iteration (GIL released).");

  py::class_<ValueGreedyParams> vg(m, "ValueGreedyParams");
  def_params(vg, "Local search of the DP-greedy agent's action.");

  py::class_<ValueGreedyBox, AgentBox>(m, "ValueGreedyAgent",
                                       "Acts greedily on a DP solution by one-step lookahead through a KnownModel.")
      .def(py::init([](KnownModel& model, const DpSolution& solution, const ValueGreedyParams& params) {
             auto box = std::make_unique<ValueGreedyBox>();
             box->agent = std::make_unique<ValueGreedyAgent>(model, solution, params);
             box->observations = solution.state_grid().box();
             box->actions = solution.action_grid().box();
             return box;
           }),
           py::arg("model"), py::arg("solution"), py::arg("params") = ValueGreedyParams{}, py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>());

  m.def("evaluate_greedy_policy", [](Environment& env, const Task& task, KnownModel& model, const DpSolution& solution,
                                     const ValueGreedyParams& params, std::uint64_t seed) {
    py::gil_scoped_release release;
    return evaluate_greedy_policy(env, task, model, solution, params, seed);
  }, py::arg("env"), py::arg("task"), py::arg("model"), py::arg("solution"), py::arg("params") = ValueGreedyParams{},
        py::arg("seed") = 0,
        "The cost of running the DP-greedy policy: one trial from the task's start (EpisodeResult; .cost).");
}

}  // namespace lara::python
