// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The problem family "gymnasium:<id>": any registered Gymnasium environment with Box
// observations and actions as a lara problem, so experiment files, lara.make_problem and every
// registry agent take it. The environment and its task are Python objects made by
// lara.gymnasium_adapter (the adapter itself is Python); this file registers the entry and
// wraps what the adapter returns in PythonEnvironment / PythonTask.
#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <pybind11/stl.h>

#ifdef LARA_PYTHON_HAS_CLI
#include <iostream>

#include "cli.hpp"
#endif
#include "bindings.hpp"
#include "contracts.hpp"
#include "lara/core/params.hpp"
#include "lara/core/scenario.hpp"

namespace py = pybind11;

namespace lara::python {
namespace {

/// The keys of a gymnasium problem's table besides `kwargs` (free-form, passed to gymnasium.make).
struct GymnasiumFields {
  std::vector<double> observation_low;
  std::vector<double> observation_high;
  int time_limit = 0;
};

}  // namespace
}  // namespace lara::python

namespace lara {
template <>
struct ParamTraits<python::GymnasiumFields> {
  static constexpr const char* name = "gymnasium";
  static auto fields() {
    using P = python::GymnasiumFields;
    return std::make_tuple(
        field("observation_low", &P::observation_low)
            .doc("lower observation bounds, one per entry (empty: the observation space's; needed where it is -inf)"),
        field("observation_high", &P::observation_high)
            .doc("upper observation bounds, one per entry (empty: the observation space's; needed where it is +inf)"),
        field("time_limit", &P::time_limit).min(0).max(100000000)
            .doc("decisions per trial (0: the environment's max_episode_steps)"));
  }
};
}  // namespace lara

namespace lara::python {
namespace {

struct GymnasiumParams {
  GymnasiumFields fields;
  std::string kwargs_json = "{}";  ///< the [problem.kwargs] table
};

py::module_ adapter() { return py::module_::import("lara.gymnasium_adapter"); }

ParamSchema gymnasium_schema() {
  ParamSchema fields = ParamSchema::of<GymnasiumFields>();
  ParamSchema s;
  s.describe = [describe = fields.describe](std::size_t preset) {
    std::vector<ParamDoc> rows = describe(preset);
    rows.insert(rows.begin(), ParamDoc{"kwargs", "table", "{}", "", "",
                                       "keyword arguments of gymnasium.make (e.g. kwargs = { g = 9.81 })"});
    return rows;
  };
  s.read = [read = fields.read](const Config& table) {
    GymnasiumParams p;
    p.fields = std::any_cast<GymnasiumFields>(read(table));
    p.kwargs_json = table.json_table("kwargs");
    // The Gymnasium version goes into the resolved configuration (and so the manifest): a
    // different version is a different experiment to --resume.
    py::gil_scoped_acquire gil;
    const std::string version = adapter().attr("gymnasium_version")().cast<std::string>();
    table.resolve(table.path().empty() ? "gymnasium_version" : table.path() + ".gymnasium_version", version);
    return std::any(p);
  };
  s.format = [format = fields.format](const std::any& a) {
    const auto& p = std::any_cast<const GymnasiumParams&>(a);
    return format(std::any(p.fields)) + " kwargs=" + p.kwargs_json;
  };
  return s;
}

void build(const std::any& params, std::uint64_t seed, Scenario& out) {
  const auto& p = std::any_cast<const GymnasiumParams&>(params);
  CallbackGil gil;
  py::tuple made = adapter().attr("_build")(out.config->variant, p.kwargs_json, p.fields.observation_low,
                                            p.fields.observation_high, p.fields.time_limit, seed);
  out.environment = std::make_unique<PythonEnvironment>(made[0]);
  out.task = std::make_unique<PythonTask>(made[1]);
  out.provide(NoStateReset{"gymnasium:" + out.config->variant + " starts only where its reset(seed=...) puts it"});
}

}  // namespace

void bind_gymnasium(py::module_& m) {
  ProblemEntry e;
  e.name = "gymnasium";
  e.description = "any registered Gymnasium environment with Box observations and actions: gymnasium:<id>";
  e.params = gymnasium_schema();
  e.family = true;
  e.build = &build;
  if (!problems().find(e.name)) register_problem(std::move(e));  // once per process
  m.def("_python_scenario", [](py::object env, py::object task, const std::string& name, const std::string& why) {
    Scenario s;
    s.problem = name;
    s.environment = std::make_unique<PythonEnvironment>(std::move(env));
    s.task = std::make_unique<PythonTask>(std::move(task));
    s.observation_low = s.environment->observation_space().low();
    s.observation_high = s.environment->observation_space().high();
    s.provide(NoStateReset{why});
    return s;
  }, py::arg("env"), py::arg("task"), py::arg("name"), py::arg("why"),
     "A Scenario over a Python environment and task that cannot be set to a state (lara.GymnasiumProblem.scenario): "
     "what the registry's agents are built for.");
#ifdef LARA_PYTHON_HAS_CLI
  m.def("_cli", [](const std::vector<std::string>& argv) {
    py::gil_scoped_release release;  // the problems' callbacks take it back
    const int code = lara::cli::main(argv, std::cout, std::cerr);
    std::cout.flush();
    return code;
  }, py::arg("argv"), "Runs the lara command line in this process (argv[0] is the program name); returns its exit code.");
#else
  (void)m;
#endif
}

}  // namespace lara::python
