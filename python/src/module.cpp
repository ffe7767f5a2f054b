// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "lara/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "lara's compiled core: spaces, seeded generators, simulators, approximators, the case memory, agents, "
          "dynamic programming and runners.";
  m.attr("__version__") = lara::kVersion;
  lara::python::bind_core(m);
  lara::python::bind_episode(m);  // the contracts: bases of the simulators, tasks and agents
  lara::python::bind_sim(m);
  lara::python::bind_approx(m);
  lara::python::bind_memory(m);
  lara::python::bind_learn(m);
  lara::python::bind_experiment(m);
  lara::python::bind_world(m);
  lara::python::bind_nav(m);  // after bind_world (MotorSchemaParams, RoverObservationLayout)
  lara::python::bind_gym(m);
  lara::python::bind_gymnasium(m);  // the problem family gymnasium:<id>
  lara::python::bind_belief(m);
  lara::python::bind_mars(m);
  lara::python::install_error_handling(m);
}
