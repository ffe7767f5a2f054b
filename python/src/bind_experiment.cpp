// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "lara/core/episode.hpp"
#include "lara/experiment/runner.hpp"
#include "lara/experiment/scenarios.hpp"

namespace py = pybind11;

namespace lara::python {

void bind_experiment(py::module_& m) {
  m.def("problem_names", &problem_names, "The registered problem names.");
  m.def("agent_names", [](const std::string& problem) { return agent_names(problem); },
        py::arg("problem"), "The agents available for a problem.");
  m.def("reference_cost", [](const std::string& problem) {
    return reference_cost(make_problem(problem));
  }, py::arg("problem"), "The exact optimal cost of a problem's trial, or None.");

  m.def(
      "run_trial",
      [](const std::string& problem, const std::string& agent, std::uint64_t seed,
         std::optional<std::string> integrator, std::optional<int> substeps, bool record) {
        ProblemOptions options;
        if (integrator) options.integrator = parse_integrator(*integrator);
        options.substeps = substeps;
        Scenario scenario = make_problem(problem, options);
        auto a = make_agent(agent, scenario);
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
        out["cost"] = result.cost();
        out["total_reward"] = result.total_reward;
        out["outcome"] = std::string(to_string(result.outcome));
        if (record) {
          out["states"] = recorder.states();
          out["actions"] = recorder.actions();
        }
        return out;
      },
      py::arg("problem"), py::arg("agent") = "lqr", py::arg("seed") = 0,
      py::arg("integrator") = py::none(), py::arg("substeps") = py::none(),
      py::arg("record") = false,
      "Run one trial, as `lara run PROBLEM --agent AGENT --seed SEED` does; returns a dict with "
      "steps, cost, total_reward, outcome and, with record=True, the states and actions arrays.");

  m.def(
      "_run_experiment",
      [](const std::string& text, const std::string& source, const std::string& default_name, int trials,
         int replications, std::int64_t seed, const std::string& out, int jobs, bool resume) {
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
      py::arg("text"), py::arg("source"), py::arg("default_name"), py::arg("trials") = 0,
      py::arg("replications") = 0, py::arg("seed") = -1, py::arg("out") = "", py::arg("jobs") = 0,
      py::arg("resume") = false,
      "Validate and run an experiment given as TOML text (see lara.run_experiment).");
}

}  // namespace lara::python
