// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "lara/sim/double_integrator.hpp"

namespace py = pybind11;

namespace lara::python {

void bind_sim(py::module_& m) {
  py::enum_<IntegratorKind>(m, "Integrator")
      .value("RK4", IntegratorKind::RK4)
      .value("EULER", IntegratorKind::Euler)
      .value("SEMI_IMPLICIT_EULER", IntegratorKind::SemiImplicitEuler);

  py::class_<DoubleIntegratorParams>(m, "DoubleIntegratorParams",
                                     "Physical parameters of the double integrator (SPEC section 6).")
      .def(py::init<>())
      .def_readwrite("mass", &DoubleIntegratorParams::mass)
      .def_readwrite("position_bound", &DoubleIntegratorParams::position_bound)
      .def_readwrite("velocity_bound", &DoubleIntegratorParams::velocity_bound)
      .def_readwrite("force_bound", &DoubleIntegratorParams::force_bound)
      .def_readwrite("decision_interval", &DoubleIntegratorParams::decision_interval)
      .def_readwrite("substeps", &DoubleIntegratorParams::substeps)
      .def_readwrite("integrator", &DoubleIntegratorParams::integrator)
      .def("validate", &DoubleIntegratorParams::validate);

  py::class_<DoubleIntegrator>(m, "DoubleIntegrator",
                               "A car on a frictionless line: p' = v, v' = u / m, perfect perception.")
      .def(py::init<const DoubleIntegratorParams&>(), py::arg("params") = DoubleIntegratorParams{})
      .def_property_readonly("params", &DoubleIntegrator::params)
      .def_property_readonly("state_space", &DoubleIntegrator::state_space)
      .def_property_readonly("action_space", &DoubleIntegrator::action_space)
      .def_property_readonly("decision_interval", &DoubleIntegrator::decision_interval)
      .def_property_readonly("state", &DoubleIntegrator::state)
      .def("reset", [](DoubleIntegrator& e, const Eigen::VectorXd& x, std::uint64_t seed) {
        Rng rng(seed);
        e.reset(x, rng);
      }, py::arg("x"), py::arg("seed") = 0, "Set the state (validated).")
      .def("step", [](DoubleIntegrator& e, const Eigen::VectorXd& u) {
        e.step(u);
        return e.state();
      }, py::arg("u"), "One decision interval under force u (clamped); returns the new state.")
      .def("exact_flow", &DoubleIntegrator::exact_flow, py::arg("x"), py::arg("u"), py::arg("t"))
      .def("discrete_model", [](const DoubleIntegrator& e) {
        const DiscreteLinearModel model = e.discrete_model();
        return py::make_tuple(model.A, model.B);
      }, "(A, B) of the exact zero-order-hold discretisation.");
}

}  // namespace lara::python
