// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "contracts.hpp"
#include "params.hpp"
#include "lara/approx/registry.hpp"
#include "lara/core/episode.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/learn/registry.hpp"

namespace py = pybind11;

namespace lara::python {
namespace {

template <class Entry>
py::dict entry_dict(const Entry& e) {
  py::dict d;
  d["name"] = e.name;
  d["description"] = e.description;
  d["params"] = rows_to_python(e.params.rows());
  return d;
}

// Parameters given as TOML text (lara.make_problem turns keywords into it) without a source
// name, so messages name the key alone.
Config params_of(const std::string& toml) { return Config::parse_string(toml, ""); }

}  // namespace

void bind_experiment(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "One problem instance (lara.make_problem): the environment, the task posed in it, and "
                       "what the problem offers agents. Keeps its environment and task alive.")
      .def_readonly("problem", &Scenario::problem, "The registry name.")
      .def_readonly("seed", &Scenario::seed, "The seed it was built with.")
      .def_readonly("reference", &Scenario::reference, "The agent whose cost is the optimum ('' for none).")
      .def_readonly("seeded", &Scenario::seeded, "True when the instance depends on the seed (a generated world).")
      .def_property_readonly("environment", [](const Scenario& s) -> Environment& { return *s.environment; },
                             py::return_value_policy::reference_internal, "The environment agents act in.")
      .def_property_readonly("task", [](const Scenario& s) -> Task& { return *s.task; },
                             py::return_value_policy::reference_internal, "The task.")
      .def_property_readonly("observation_low", [](const Scenario& s) { return s.observation_low; },
                             "Bounds no observation leaves (may be infinite).")
      .def_property_readonly("observation_high", [](const Scenario& s) { return s.observation_high; },
                             "Upper bounds no observation exceeds (may be infinite).")
      .def_property_readonly("perfect_perception", &Scenario::perfect_perception,
                             "True when agents sense the state exactly.")
      .def("remake", &Scenario::remake, "A fresh instance of the same problem and seed.")
      .def("begin_trial", [](Scenario& s, int t) {
        if (t < 1) throw py::value_error("t must be >= 1, got " + std::to_string(t));
        if (s.begin_trial) s.begin_trial(t);
      }, py::arg("t"),
           "Prepare trial t (1-based) as the experiment runner does before it: a problem whose instance changes "
           "between trials (rover-navigation with a world_sequence) switches its world and task here, in place "
           "(environment and task stay the same objects); any other scenario is unchanged. Without a call a "
           "scenario stays the instance it was built as (trial 1's).")
      .def("__repr__", [](const Scenario& s) {
        return "<lara.Scenario " + s.problem + " seed=" + std::to_string(s.seed) + ">";
      });

  m.def("problem_names", &problem_names, "The registered problem names.");
  m.def("agent_names", [](const std::string& problem) { return agent_names(problem); }, py::arg("problem"),
        "The agents that can act in a problem's default instance.");
  m.def("agent_names", [](const Scenario& s) { return agent_names(s); }, py::arg("scenario"),
        "The agents that can act in a scenario.");
  m.def("reference_cost", [](const std::string& problem) { return reference_cost(make_problem(problem)); },
        py::arg("problem"), "The exact optimal cost of a trial of a problem's default instance, or None.");
  m.def("reference_cost", [](const Scenario& s) { return reference_cost(s); }, py::arg("scenario"),
        "The exact optimal cost of a trial of the scenario, or None.");
  m.def("registry", [] {
    py::dict out;
    py::list problem_list, agent_list, approximator_list, perception_list;
    for (const ProblemEntry* p : problems().entries()) {
      py::dict d = entry_dict(*p);
      d["presets"] = p->params.presets;
      d["metrics"] = p->metric_names;
      d["family"] = p->family;
      problem_list.append(d);
    }
    for (const AgentEntry* a : agents().entries()) agent_list.append(entry_dict(*a));
    for (const ApproximatorEntry* a : approximators().entries()) approximator_list.append(entry_dict(*a));
    for (const PerceptionEntry* p : perceptions().entries()) perception_list.append(entry_dict(*p));
    out["problems"] = problem_list;
    out["agents"] = agent_list;
    out["approximators"] = approximator_list;
    out["perceptions"] = perception_list;
    out["sensor"] = rows_to_python(describe_params(SensorParams{}, "sensor"));
    out["skewing"] = rows_to_python(describe_params(SkewingSpec{}));
    return out;
  }, "Every registered problem, agent, approximator and perception function, with their parameters "
     "(key, type, default, range, unit, doc), as plain dicts and lists.");

  m.def("_make_problem",
        [](const std::string& name, const std::string& toml, std::uint64_t seed) {
          return make_problem(name, params_of(toml), seed);
        },
        py::arg("name"), py::arg("params"), py::arg("seed") = 0,
        "Build a registered problem from its parameters as TOML text (see lara.make_problem).");
  m.def("_make_agent",
        [](const std::string& name, const Scenario& scenario, const std::string& toml, std::uint64_t seed) {
          auto agent = make_agent(name, scenario, params_of(toml), seed);
          // Behind a perception function too, the agent senses the scenario's sensation.
          return wrap_agent(std::move(agent), scenario.environment->observation_space(),
                            scenario.environment->action_space());
        },
        py::arg("name"), py::arg("scenario"), py::arg("params"), py::arg("seed") = 0,
        "Build a registered agent for a scenario from its parameters as TOML text (see lara.make_agent).");

  m.def(
      "_run_trial",
      [](const std::string& problem, const std::string& problem_params, const std::string& agent,
         const std::string& agent_params, std::uint64_t seed, bool record) {
        Scenario scenario = make_problem(problem, params_of(problem_params));
        auto a = make_agent(agent, scenario, params_of(agent_params));
        TrajectoryRecorder recorder;
        EpisodeOptions episode;
        if (record) episode.recorder = &recorder;
        EpisodeResult result;
        {
          py::gil_scoped_release release;
          Rng rng(seed);
          result = run_episode(*scenario.environment, *scenario.task, *a, rng, episode);
        }
        py::dict out;
        out["problem"] = scenario.problem;
        out["agent"] = a->name();
        out["seed"] = seed;
        out["steps"] = result.steps;
        out["outcome"] = std::string(to_string(result.outcome));
        out["total_reward"] = result.total_reward;
        out["cost"] = result.cost();
        out["criterion"] = result.criterion_value;
        out["states"] = record ? py::cast(recorder.states()) : py::none();
        out["actions"] = record ? py::cast(recorder.actions()) : py::none();
        return out;
      },
      py::arg("problem"), py::arg("problem_params"), py::arg("agent"), py::arg("agent_params"), py::arg("seed"),
      py::arg("record"), "One trial from the problem's and the agent's parameters as TOML text (see lara.run_trial).");

  m.def(
      "_resolve_experiment",
      [](const std::string& text, const std::string& source, const std::string& default_name,
         std::optional<int> trials, std::optional<int> replications, std::optional<std::int64_t> seed) {
        ExperimentOverrides overrides;
        overrides.trials = trials;
        overrides.replications = replications;
        overrides.seed = seed;
        return load_experiment(Config::parse_string(text, source), overrides, default_name).resolved_json;
      },
      py::arg("text"), py::arg("source"), py::arg("default_name"), py::arg("trials") = py::none(),
      py::arg("replications") = py::none(), py::arg("seed") = py::none(),
      "Validate an experiment given as TOML text without running it; returns its resolved configuration "
      "(every key with the value used, defaults included) as JSON text.");
  m.def(
      "_run_experiment",
      [](const std::string& text, const std::string& source, const std::string& default_name,
         std::optional<int> trials, std::optional<int> replications, std::optional<std::int64_t> seed,
         const std::string& out, int jobs, bool resume) {
        ExperimentOverrides overrides;
        overrides.trials = trials;
        overrides.replications = replications;
        overrides.seed = seed;
        overrides.output_dir = out;
        const ExperimentSpec spec = load_experiment(Config::parse_string(text, source), overrides, default_name);
        RunOptions options;
        options.jobs = jobs;
        options.resume = resume;
        RunSummary summary;
        {
          py::gil_scoped_release release;  // a whole run; the runner's threads never touch Python
          summary = run_experiment(spec, options);
        }
        py::dict result;
        result["output_dir"] = summary.output_dir;
        result["complete"] = summary.complete;
        result["replications_done"] = summary.replications_done;
        result["replications_resumed"] = summary.replications_resumed;
        result["name"] = spec.name;
        return result;
      },
      py::arg("text"), py::arg("source"), py::arg("default_name"), py::arg("trials") = py::none(),
      py::arg("replications") = py::none(), py::arg("seed") = py::none(), py::arg("out") = "", py::arg("jobs") = 0,
      py::arg("resume") = false,
      "Validate and run an experiment given as TOML text (see lara.run_experiment).");
}

}  // namespace lara::python
