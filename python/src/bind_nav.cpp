// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Navigation (nav/case_perception.hpp, nav/navigation_signals.hpp, nav/sins.hpp,
// nav/adaptive_schemas.hpp): case-based perception, the navigation signals, SINS's parameters
// and candidates, the hand-written cases and learning momentum; and the Agent properties that
// show the schema parameters and the SINS state of a navigation agent in force. Calls on a
// CasePerception or a NavigationSignalTracker hold the object's AccessLock (access.hpp).
#include <memory>
#include <optional>
#include <string>
#include <utility>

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
#include "lara/learn/perception.hpp"
#include "lara/nav/adaptive_schemas.hpp"
#include "lara/nav/case_perception.hpp"
#include "lara/nav/motor_schemas.hpp"
#include "lara/nav/navigation_signals.hpp"
#include "lara/nav/sins.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {

/// What a lara.CasePerception holds: the library and its lock. Calls that change the library
/// or the history (begin, observe, learn, record, add_case, set_values, set_params) hold the
/// lock alone; queries (distances, the brute-force match, stored cases) share it.
struct PyCasePerception {
  PyCasePerception(Eigen::Index input_dim, Eigen::Index output_dim, int values_per_position,
                   const CasePerceptionParams& params)
      : perception(input_dim, output_dim, values_per_position, params) {}
  explicit PyCasePerception(CasePerception loaded) : perception(std::move(loaded)) {}
  CasePerception perception;
  mutable AccessLock lock;
};

/// What a lara.NavigationSignalTracker holds: the tracker, the sensation size it checks
/// update's argument against, and its lock.
struct PySignalTracker {
  PySignalTracker(const RoverObservationLayout& layout, double decision_interval, const NavigationSignalParams& params)
      : tracker(layout, decision_interval, params), size(layout.size), decision_interval(decision_interval) {}
  NavigationSignalTracker tracker;
  Eigen::Index size;
  double decision_interval;
  mutable AccessLock lock;
};

void check_range(Eigen::Index value, Eigen::Index low, Eigen::Index high, const char* name) {
  if (value < low || value > high) {
    throw py::value_error(std::string(name) + " must be in [" + std::to_string(low) + ", " + std::to_string(high) +
                          "], got " + std::to_string(value));
  }
}

/// `obj` as a (rows, n) matrix of finite numbers, one column per case position; ValueError
/// naming `name`, the expected shape and the first non-finite entry otherwise.
Eigen::MatrixXd columns_of(py::handle obj, Eigen::Index rows, const char* name) {
  F64Array a = as_f64(obj, name);
  if (a.ndim() != 2 || a.shape(0) != rows) {
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(rows) +
                          ", n), one column per position, got " + shape_string(a));
  }
  const py::ssize_t cols = a.shape(1);
  check_all_finite(a.data(), rows, cols, name, true);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = a.data()[i * cols + j];
  }
  return m;
}

Eigen::Map<const Eigen::VectorXd> as_map(const F64Array& a) {
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

/// The agent behind any perception functions (PerceivingAgent) in front of it.
const Agent& innermost(const Agent& agent) {
  const Agent* a = &agent;
  while (const auto* p = dynamic_cast<const PerceivingAgent*>(a)) a = &p->inner();
  return *a;
}

/// The schema parameters in force of a motor-schema agent (fixed, SINS, hand cases or
/// learning momentum), or None for any other agent.
std::optional<MotorSchemaParams> schema_params_of(const Agent& agent) {
  const Agent& a = innermost(agent);
  if (const auto* s = dynamic_cast<const SchemaAgent*>(&a)) return s->controller().params();
  if (const auto* s = dynamic_cast<const SinsAgent*>(&a)) return s->schema_params();
  if (const auto* s = dynamic_cast<const HandCaseAgent*>(&a)) return s->schema_params();
  if (const auto* s = dynamic_cast<const LearningMomentumAgent*>(&a)) return s->schema_params();
  return std::nullopt;
}

std::optional<py::dict> sins_state_of(const Agent& agent) {
  const auto* s = dynamic_cast<const SinsAgent*>(&innermost(agent));
  if (s == nullptr) return std::nullopt;
  const CasePerception& p = s->perception();
  py::dict d;
  d["case"] = p.match().case_index;
  d["position"] = p.match().position;
  d["candidate"] = s->candidate();
  d["cases"] = p.case_count();
  d["positions"] = p.positions();
  d["learning"] = s->learning();
  d["trials"] = s->trials();
  d["created"] = s->created();
  d["extended"] = s->extended();
  d["adapted"] = s->adapted();
  return d;
}

void bind_case_perception(py::module_& m) {
  py::class_<CasePerceptionParams> params(m, "CasePerceptionParams");
  def_params(params, "Case-based perception (SPEC section 7; thesis ch. 5.1): the history window, the library's "
                     "size and the match, keep and adaptation rules.");

  py::class_<CaseMatch>(m, "CaseMatch", "The alignment of the history with the case library that observe found.")
      .def_readonly("case_index", &CaseMatch::case_index, "The case (-1: the library is empty).")
      .def_readonly("position", &CaseMatch::position,
                    "The aligned position; equal to the case's length for an extending match.")
      .def_readonly("distance", &CaseMatch::distance,
                    "The rms distance D of the history's window to the case's (input units; inf when the library "
                    "is empty).")
      .def_readonly("matched", &CaseMatch::matched, "distance <= match_threshold (or kept, or extending).")
      .def_readonly("kept", &CaseMatch::kept, "Continued the case of the previous step.")
      .def_readonly("extending", &CaseMatch::extending, "Continues past the case's end (learn appends to it).")
      .def("__repr__", attrs_repr({"case_index", "position", "distance", "matched", "kept", "extending"}));

  py::enum_<CaseEvent>(m, "CaseEvent", "What CasePerception.learn did to the library.")
      .value("NONE", CaseEvent::None, "nothing (no room for a new case and no match)")
      .value("CREATED", CaseEvent::Created, "a new case of the recent history")
      .value("EXTENDED", CaseEvent::Extended, "the matched case grew by the step's (input, output)")
      .value("ADAPTED", CaseEvent::Adapted, "the matched case's inputs moved towards the history");

  py::class_<PyCasePerception>(
      m, "CasePerception",
      "Case-based perception (SPEC section 7; thesis ch. 5.1): a library of cases, each a series of (input, "
      "output) pairs with value estimates at every position, matched against the recent history of inputs by "
      "a k-d tree search. Per step: observe(input), then learn(output) (or record(output), which changes "
      "nothing but the history). Threads may share one: every call holds its lock.")
      .def(py::init([](Eigen::Index input_dim, Eigen::Index output_dim, int values_per_position,
                       const CasePerceptionParams& params) {
             check_range(input_dim, 1, 4096, "input_dim");
             check_range(output_dim, 0, 4096, "output_dim");
             check_range(values_per_position, 0, 100000, "values_per_position");
             return std::make_unique<PyCasePerception>(input_dim, output_dim, values_per_position, params);
           }),
           py::arg("input_dim"), py::arg("output_dim"), py::arg("values_per_position") = 0,
           py::arg("params") = CasePerceptionParams{},
           "An empty library for inputs of input_dim (1 to 4096) and outputs of output_dim (0 to 4096) "
           "numbers, keeping values_per_position (0 to 100000) value estimates at every case position.")
      .def("to_bytes", [](const PyCasePerception& p) {
        std::string bytes;
        {
          ReadAccess access(p.lock, "CasePerception");
          bytes = p.perception.to_bytes();
        }
        return py::bytes(bytes);
      }, "The library as bytes (lara's binary container, kind case-perception): dimensions, parameters and "
         "every case's inputs, outputs and values. The history is not kept: a loaded library starts as after "
         "begin().")
      .def_static("from_bytes", [](const py::bytes& data) {
        return std::make_unique<PyCasePerception>(CasePerception::from_bytes(data.cast<std::string>()));
      }, py::arg("data"), "A library from to_bytes(); RuntimeError for truncated, corrupted, foreign or newer "
                          "bytes.")
      .def("save", [](const PyCasePerception& p, const std::string& path) {
        ReadAccess access(p.lock, "CasePerception");
        p.perception.save(path);
      }, py::arg("path"), "Write to_bytes() atomically to a file.")
      .def_static("load", [](const std::string& path) {
        return std::make_unique<PyCasePerception>(CasePerception::load(path));
      }, py::arg("path"), "from_bytes() of a file; errors name the path.")
      .def(py::pickle(
          [](const PyCasePerception& p) {
            ReadAccess access(p.lock, "CasePerception");
            return py::make_tuple(py::bytes(p.perception.to_bytes()));
          },
          [](const py::tuple& state) {
            if (state.size() != 1) throw std::runtime_error("bad pickle state of a CasePerception");
            return std::make_unique<PyCasePerception>(CasePerception::from_bytes(state[0].cast<std::string>()));
          }))
      .def("begin", [](PyCasePerception& p) {
        WriteAccess access(p.lock, "CasePerception");
        p.perception.begin();
      }, "Start a new sequence: forget the history and the current case (not the library).")
      .def("observe", [](PyCasePerception& p, py::handle input, bool learning) {
        F64Array v = as_vector(input, p.perception.input_dim(), "input");
        WriteAccess access(p.lock, "CasePerception");
        return CaseMatch(p.perception.observe(as_map(v), learning));
      }, py::arg("input"), py::arg("learning") = true,
           "Append `input` (input_dim finite numbers) to the history and return the match: the current case "
           "kept while its next position matches within keep_threshold, else the best alignment of the library. "
           "`learning` allows an extending match. ValueError when called twice without learn or record.")
      .def("learn", [](PyCasePerception& p, py::handle output) {
        F64Array v = as_vector(output, p.perception.output_dim(), "output");
        WriteAccess access(p.lock, "CasePerception");
        return p.perception.learn(as_map(v));
      }, py::arg("output"),
           "The step's output (output_dim finite numbers) is known: store it and extend, create or adapt a case; "
           "returns what was done. Needs an observe first (ValueError otherwise).")
      .def("record", [](PyCasePerception& p, py::handle output) {
        F64Array v = as_vector(output, p.perception.output_dim(), "output");
        WriteAccess access(p.lock, "CasePerception");
        p.perception.record(as_map(v));
      }, py::arg("output"), "As learn, without changing the library (the output enters the history only).")
      .def_property_readonly("match", [](const PyCasePerception& p) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.match();
      }, "The match of the last observe (after learn: the case and position now aligned); a copy.")
      .def("best_match_brute_force", [](const PyCasePerception& p) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.best_match_brute_force();
      }, "The best alignment over every case and position by direct computation (no index, no keep rule): the "
         "oracle of the k-d tree search. Needs a history.")
      .def("distance", [](const PyCasePerception& p, int c, int j) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.distance(c, j);
      }, py::arg("c"), py::arg("j"),
           "D(c, j): the rms distance of the current history's window to case c aligned at position j (input "
           "units). Needs a history.")
      .def("similarity", [](const PyCasePerception& p, double distance) {
        return p.perception.similarity(distance);
      }, py::arg("distance"), "exp(-(distance / match_threshold)^2).")
      .def_property_readonly("input_dim", [](const PyCasePerception& p) { return p.perception.input_dim(); },
                             "Numbers per input.")
      .def_property_readonly("output_dim", [](const PyCasePerception& p) { return p.perception.output_dim(); },
                             "Numbers per output.")
      .def_property_readonly("values_per_position",
                             [](const PyCasePerception& p) { return p.perception.values_per_position(); },
                             "Value estimates kept at every case position.")
      .def_property_readonly("params", [](const PyCasePerception& p) { return p.perception.params(); },
                             "The (validated) parameters (a copy).")
      .def("set_params", [](PyCasePerception& p, const CasePerceptionParams& params) {
        WriteAccess access(p.lock, "CasePerception");
        p.perception.set_params(params);
      }, py::arg("params"),
           "Change thresholds, rates and max_cases (validated; max_cases at least case_count); window, "
           "max_case_length and shared_values must stay as they are (ValueError otherwise).")
      .def_property_readonly("case_count", [](const PyCasePerception& p) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.case_count();
      }, "Cases in the library.")
      .def_property_readonly("positions", [](const PyCasePerception& p) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.positions();
      }, "Positions over all cases.")
      .def_property_readonly("history_size", [](const PyCasePerception& p) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.history_size();
      }, "Inputs in the history since begin (at most max(window, 2)).")
      .def("case_length", [](const PyCasePerception& p, int c) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.case_length(c);
      }, py::arg("c"), "Positions of case c.")
      .def("input", [](const PyCasePerception& p, int c, int j) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.input(c, j);
      }, py::arg("c"), py::arg("j"), "Input j of case c (a copy).")
      .def("output", [](const PyCasePerception& p, int c, int j) {
        ReadAccess access(p.lock, "CasePerception");
        return p.perception.output(c, j);
      }, py::arg("c"), py::arg("j"), "Output j of case c (a copy).")
      .def("values", [](const PyCasePerception& p, int c, int j) {
        ReadAccess access(p.lock, "CasePerception");
        return Eigen::VectorXd(p.perception.values(c, j));
      }, py::arg("c"), py::arg("j"),
           "The values at position j of case c (a copy; with shared_values, the case's one value vector).")
      .def("set_values", [](PyCasePerception& p, int c, int j, py::handle values) {
        F64Array v = as_vector(values, p.perception.values_per_position(), "values");
        WriteAccess access(p.lock, "CasePerception");
        p.perception.values(c, j) = as_map(v);
      }, py::arg("c"), py::arg("j"), py::arg("values"),
           "Set the values at position j of case c (values_per_position finite numbers; with shared_values, "
           "those of every position of the case).")
      .def("add_case", [](PyCasePerception& p, py::handle inputs, py::handle outputs, py::handle values) {
        const Eigen::MatrixXd in = columns_of(inputs, p.perception.input_dim(), "inputs");
        const Eigen::MatrixXd out = columns_of(outputs, p.perception.output_dim(), "outputs");
        if (out.cols() != in.cols()) {
          throw py::value_error("outputs must have one column per position of inputs (" + std::to_string(in.cols()) +
                                "), got " + std::to_string(out.cols()));
        }
        Eigen::MatrixXd v;
        if (!values.is_none()) {
          v = columns_of(values, p.perception.values_per_position(), "values");
          if (v.cols() != in.cols()) {
            throw py::value_error("values must have one column per position of inputs (" + std::to_string(in.cols()) +
                                  "), got " + std::to_string(v.cols()));
          }
        }
        WriteAccess access(p.lock, "CasePerception");
        return p.perception.add_case(in, out, v);
      }, py::arg("inputs"), py::arg("outputs"), py::arg("values") = py::none(),
           "Add a case from (input_dim, n) inputs and (output_dim, n) outputs, one column per position (n in "
           "[1, max_case_length]), with (values_per_position, n) values (None: initial_value; with shared_values "
           "the first column's); returns its index. ValueError when the library is full.")
      .def("__repr__", attrs_repr({"input_dim", "output_dim", "values_per_position", "case_count", "positions",
                                   "params.window"}));
}

void bind_signals(py::module_& m) {
  py::class_<NavigationSignalParams> params(m, "NavigationSignalParams");
  def_params(params, "The navigation signals of SINS (SPEC section 7; thesis ch. 5.3): the window and the density "
                     "radius.");

  py::class_<NavigationSignals>(m, "NavigationSignals",
                                "The four input signals of SINS: obstacle density D, absolute motion A, relative "
                                "motion R and motion towards the goal G.")
      .def(py::init([](double d, double a, double r, double g) { return NavigationSignals{d, a, r, g}; }),
           py::arg("obstacle_density") = 0.0, py::arg("absolute_motion") = 0.0, py::arg("relative_motion") = 0.0,
           py::arg("goal_motion") = 0.0, "Signals with the values given (0 by default).")
      .def_readwrite("obstacle_density", &NavigationSignals::obstacle_density,
                     "D: the fraction of rays with less clearance than density_radius, in [0, 1].")
      .def_readwrite("absolute_motion", &NavigationSignals::absolute_motion,
                     "A: net displacement over the window over the distance at full speed, in [0, 1].")
      .def_readwrite("relative_motion", &NavigationSignals::relative_motion,
                     "R: net displacement over the path driven in the window, in [0, 1].")
      .def_readwrite("goal_motion", &NavigationSignals::goal_motion,
                     "G: the decrease of the goal distance over the distance at full speed, in [-1, 1].")
      .def("vector", &NavigationSignals::vector, "(D, A, R, G) as an array.")
      .def("__repr__", attrs_repr({"obstacle_density", "absolute_motion", "relative_motion", "goal_motion"}));

  py::class_<PySignalTracker>(m, "NavigationSignalTracker",
                              "Computes the navigation signals from a stream of rover sensations (the odometry's "
                              "estimates, never the true state).")
      .def(py::init([](const RoverObservationLayout& layout, double decision_interval,
                       const NavigationSignalParams& params) {
             return std::make_unique<PySignalTracker>(layout, decision_interval, params);
           }),
           py::arg("layout"), py::arg("decision_interval"), py::arg("params") = NavigationSignalParams{},
           "A tracker for sensations of `layout` (a RoverWorld's observation_layout, copied) taken every "
           "`decision_interval` seconds (> 0).")
      .def("begin", [](PySignalTracker& t) {
        WriteAccess access(t.lock, "NavigationSignalTracker");
        t.tracker.begin();
      }, "Start a trial (forget the motion history).")
      .def("update", [](PySignalTracker& t, py::handle z) {
        F64Array v = as_vector(z, t.size, "z");
        WriteAccess access(t.lock, "NavigationSignalTracker");
        return t.tracker.update(as_map(v));
      }, py::arg("z"), "Add sensation z (the layout's size, finite) and return the signals over the window ending "
                       "at it.")
      .def_property_readonly("signals", [](const PySignalTracker& t) {
        ReadAccess access(t.lock, "NavigationSignalTracker");
        return t.tracker.signals();
      }, "The signals of the last update (a copy).")
      .def_property_readonly("params", [](const PySignalTracker& t) { return t.tracker.params(); },
                             "The (validated) parameters (a copy).")
      .def_property_readonly("decision_interval", [](const PySignalTracker& t) { return t.decision_interval; },
                             "Seconds between sensations.")
      .def("__repr__", attrs_repr({"params.window", "params.density_radius", "decision_interval"}));
}

void bind_sins(py::module_& m) {
  py::enum_<SinsInputs>(m, "SinsInputs", "What a SINS case sees.")
      .value("CURRENT", SinsInputs::Current, "the signals now (window 1)")
      .value("HISTORY", SinsInputs::History, "the signals over the case window")
      .value("HISTORY_PARAMETERS", SinsInputs::HistoryParameters,
             "the signals and the schema parameters in force, over the window");
  py::enum_<SinsSelection>(m, "SinsSelection", "How SINS picks a candidate from the matched position's values.")
      .value("GREEDY", SinsSelection::Greedy, "the largest value")
      .value("EPSILON_GREEDY", SinsSelection::EpsilonGreedy, "a uniform candidate with probability epsilon, else greedy")
      .value("BOLTZMANN", SinsSelection::Boltzmann, "probability proportional to exp(Q / temperature)");
  py::enum_<SinsReward>(m, "SinsReward", "The reward SINS learns from.")
      .value("TASK", SinsReward::Task, "the task's reward")
      .value("RECORD_PROGRESS", SinsReward::RecordProgress,
             "progress past the closest approach to the goal so far, minus time and collision penalties");

  py::class_<SinsParams> params(m, "SinsParams");
  def_params(params, "SINS, the self-improving navigation system (SPEC section 7; thesis ch. 5.3): inputs, "
                     "selection, reward, the candidate levels, SARSA(lambda) and the sub-tables cases and signals.");
  m.def("sins_candidates", &sins_candidates, py::arg("params") = SinsParams{},
        "The candidate schema parameters of SINS: the product of the level lists (goal varying slowest), a list "
        "of MotorSchemaParams.");

  py::class_<HandCaseParams> hand(m, "HandCaseParams");
  def_params(hand, "The hand-case agent (ACBARR-style case selection; thesis ch. 5.4).");
  py::class_<HandCase>(m, "HandCase",
                       "One hand-written case of the hand-case agent: a condition on the signals (bounds inclusive "
                       "below, exclusive above) and the schema parameters it sets.")
      .def_readonly("name", &HandCase::name, "The case's name.")
      .def_readonly("density_low", &HandCase::density_low, "Lower bound of D.")
      .def_readonly("density_high", &HandCase::density_high, "Upper bound of D.")
      .def_readonly("motion_low", &HandCase::motion_low, "Lower bound of A.")
      .def_readonly("motion_high", &HandCase::motion_high, "Upper bound of A.")
      .def_readonly("relative_low", &HandCase::relative_low, "Lower bound of R.")
      .def_readonly("relative_high", &HandCase::relative_high, "Upper bound of R.")
      .def_readonly("goal_low", &HandCase::goal_low, "Lower bound of G.")
      .def_readonly("goal_high", &HandCase::goal_high, "Upper bound of G.")
      .def_readonly("goal_distance_high", &HandCase::goal_distance_high,
                    "The distance to the goal is below this, metres.")
      .def_readonly("schemas", &HandCase::schemas, "The schema parameters the case sets (MotorSchemaParams).")
      .def("applies", [](const HandCase& c, const NavigationSignals& s, double goal_distance) {
        return c.applies(s, goal_distance);
      }, py::arg("signals"), py::arg("goal_distance"),
           "True when every condition holds for `signals` and `goal_distance` (metres).")
      .def("__repr__", attrs_repr({"name", "schemas"}));
  m.def("hand_cases", &hand_cases,
        "The library of the hand-case agent, in the order the conditions are tried (the last always holds): a "
        "list of HandCase (copies).");

  py::class_<LearningMomentumParams> momentum(m, "LearningMomentumParams");
  def_params(momentum, "Learning momentum (after Clark, Arkin and Ram 1992; thesis ch. 5.4).");
  py::enum_<MomentumSituation>(m, "MomentumSituation", "The situations of learning momentum, in the order tested.")
      .value("NO_MOVEMENT", MomentumSituation::NoMovement, "absolute motion below motion_threshold")
      .value("PROGRESS", MomentumSituation::Progress, "goal motion above progress_threshold")
      .value("BLOCKED_BY_OBSTACLES", MomentumSituation::BlockedByObstacles, "obstacle density at density_threshold or above")
      .value("NO_PROGRESS", MomentumSituation::NoProgress, "none of the above");
  m.def("momentum_step", &momentum_step, py::arg("situation"),
        "The step of (goal gain, obstacle gain, sphere of influence, noise gain) per period in `situation`.");
}

struct SinsBox : TypedAgentBox<SinsAgent> {};

void bind_sins_agent(py::module_& m) {
  py::class_<SinsBox, AgentBox> cls(
      m, "SinsAgent",
      "A SINS agent (agent `sins`; thesis ch. 5), made by lara.make_agent(\"sins\", scenario). It saves and "
      "loads between trials; it does not pickle (its scenario is not part of its state).");
  def_agent_io<SinsBox>(cls,
                        "The agent's state between trials as bytes (kind sins-agent): the case library, the trial "
                        "and event counters and the selection and noise streams.",
                        "Restore a to_bytes() state into this agent, which must have the same parameters; a loaded "
                        "agent continues exactly as the saved one would. ValueError during a trial; RuntimeError "
                        "(agent unchanged) for bad bytes.",
                        /*picklable=*/false);
}

/// Properties of lara.Agent (bound in bind_episode.cpp) for the navigation agents.
void bind_agent_views(py::module_& m) {
  auto agent = py::reinterpret_borrow<py::class_<AgentBox>>(m.attr("Agent"));
  agent.def_property_readonly("schema_params", [](const AgentBox& b) {
    ReadAccess access(b.access_lock(), "the agent");
    return schema_params_of(*b.agent);
  }, "The motor-schema parameters in force (a copy) of a motor-schemas, sins, hand-cases or learning-momentum "
     "agent (also behind a perception function); None for any other agent.");
  agent.def_property_readonly("sins_state", [](const AgentBox& b) {
    ReadAccess access(b.access_lock(), "the agent");
    return sins_state_of(*b.agent);
  }, "A SINS agent's state as a dict: case and position of the current match (-1 before any), candidate in "
     "force (-1 before the first choice), cases and positions in the library, learning (this trial), trials "
     "started, and the cases created, extended and adapted so far; None for any other agent.");
}

}  // namespace

void bind_nav(py::module_& m) {
  bind_case_perception(m);
  bind_signals(m);
  bind_sins(m);
  bind_agent_views(m);
  bind_sins_agent(m);
}

py::object wrap_sins(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions) {
  return boxed<SinsBox>(std::move(agent), std::move(observations), std::move(actions));
}

}  // namespace lara::python
