// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "params.hpp"
#include "repr.hpp"
#include "lara/core/check.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/sim/pendulum.hpp"

namespace py = pybind11;

namespace lara::python {

void bind_sim(py::module_& m) {
  py::enum_<IntegratorKind>(m, "Integrator", "The integration scheme of a simulator's sub-steps.")
      .value("RK4", IntegratorKind::RK4)
      .value("EULER", IntegratorKind::Euler)
      .value("SEMI_IMPLICIT_EULER", IntegratorKind::SemiImplicitEuler);
  py::enum_<PendulumReward>(m, "PendulumReward", "The reward of a pendulum preset.")
      .value("QUADRATIC_COST", PendulumReward::QuadraticCost, "-(theta^2 + action_weight tau^2) Delta (swingup)")
      .value("GYMNASIUM", PendulumReward::Gymnasium, "-(theta^2 + 0.1 theta_dot^2 + 0.001 tau^2), pre-step (gymnasium-v1)")
      .value("COSINE", PendulumReward::Cosine, "cos(theta') per decision (doya)");

  py::class_<DoubleIntegratorParams> p_double_integrator_params(m, "DoubleIntegratorParams");
  def_params(p_double_integrator_params, "Physical parameters of the double integrator (SPEC section 6).");

  py::class_<DoubleIntegrator, Environment>(m, "DoubleIntegrator",
                               "A car on a frictionless line: p' = v, v' = u / m, perfect perception.")
      .def(py::init<const DoubleIntegratorParams&>(), py::arg("params") = DoubleIntegratorParams{})
      .def_property_readonly("params", &DoubleIntegrator::params, py::return_value_policy::copy,
                             "The physical parameters (a copy; build a new object to change it)")
      .def_property_readonly("state_space", &DoubleIntegrator::state_space,
                             "The box |p| <= position_bound (m), |v| <= velocity_bound (m/s).")
      .def_property_readonly("action_space", &DoubleIntegrator::action_space, "The force box |u| <= force_bound, N.")
      .def_property_readonly("decision_interval", &DoubleIntegrator::decision_interval,
                             "Seconds per decision (params.decision_interval).")
      .def_property_readonly("state", &DoubleIntegrator::state,
                             "The current state (p, v), m and m/s: a read-only view that follows the simulator.")
      .def("reset", [](DoubleIntegrator& e, const Eigen::VectorXd& x, std::uint64_t seed) {
        Rng rng(seed);
        e.reset(x, rng);
      }, py::arg("x"), py::arg("seed") = 0, "Set the state (validated).")
      .def("step", [](DoubleIntegrator& e, const Eigen::VectorXd& u) {
        e.step(u);
        return e.state();
      }, py::arg("u"), "One decision interval under force u (clamped); returns the new state.")
      .def("observe", [](DoubleIntegrator& e) {
        Eigen::VectorXd z(2);
        e.observe(z);
        return z;
      }, "The observation (perfect perception: the state).")
      .def("exact_flow", &DoubleIntegrator::exact_flow, py::arg("x"), py::arg("u"), py::arg("t"),
           "The exact state after holding force u (N) for t seconds from x (the analytic solution).")
      .def("discrete_model", [](const DoubleIntegrator& e) {
        const DiscreteLinearModel model = e.discrete_model();
        return py::make_tuple(model.A, model.B);
      }, "(A, B) of the exact zero-order-hold discretisation.")
      .def("__repr__", attrs_repr({"params.mass", "params.decision_interval", "params.integrator", "state"}));

  m.def("pendulum_wrap_angle", &wrap_angle, py::arg("theta"), "theta wrapped to (-pi, pi].");
  m.def("pendulum_upright", [](const Eigen::VectorXd& x) {
    check_vector(x, 2, "x");
    return pendulum_upright(x);
  }, py::arg("x"), "|theta| < 0.2 and |theta_dot| < 1.");

  py::class_<DoubleIntegratorTaskParams> p_double_integrator_task_params(m, "DoubleIntegratorTaskParams");
  def_params(p_double_integrator_task_params, "The regulation task (SPEC section 6).");

  py::class_<DoubleIntegratorTask, Task> di_task(m, "DoubleIntegratorTask",
                                                 "Reward -(p^2 + u^2) dt; leaving the box ends the trial.");
  di_task.def(py::init<const DoubleIntegratorParams&, const DoubleIntegratorTaskParams&>(),
              py::arg("env") = DoubleIntegratorParams{}, py::arg("task") = DoubleIntegratorTaskParams{})
      .def_property_readonly("time_limit", &DoubleIntegratorTask::time_limit, "Decisions per trial.")
      .def_property_readonly("params", &DoubleIntegratorTask::params, py::return_value_policy::copy,
                             "The task's parameters (a copy; build a new object to change it)")
      .def("__repr__", attrs_repr({"params.start", "params.random_start", "time_limit"}));
  def_task_calls<DoubleIntegratorTask>(di_task, 2, 1);

  py::class_<PendulumParams> p_pendulum_params(m, "PendulumParams");
  def_params(p_pendulum_params, "Pendulum parameters; PendulumParams.preset(name) gives a preset.");
  p_pendulum_params.def_static("preset", [](const std::string& name) { return PendulumParams::preset(name); }, py::arg("name"),
                  "'swingup' (default), 'gymnasium-v1' or 'doya'.")
      .def_static("preset_names", &PendulumParams::preset_names, "The names preset() takes.");

  py::class_<Pendulum, Environment>(m, "Pendulum", "Pendulum swing-up: theta = 0 upright, wrapped to (-pi, pi].")
      .def(py::init<const PendulumParams&>(), py::arg("params") = PendulumParams{})
      .def_property_readonly("params", &Pendulum::params, py::return_value_policy::copy,
                             "The parameters: physics, reward and task (a copy; build a new object to change it)")
      .def_property_readonly("state_space", &Pendulum::state_space,
                             "The box of (theta, theta_dot): [-pi, pi] rad, |theta_dot| <= max_speed rad/s.")
      .def_property_readonly("action_space", &Pendulum::action_space, "The torque box |tau| <= max_torque, N m.")
      .def_property_readonly("observation_space", &Pendulum::observation_space,
                             "The range of z: (theta, theta_dot), or (cos theta, sin theta, theta_dot) with "
                             "trig_observation.")
      .def_property_readonly("state", &Pendulum::state,
                             "The current state (theta, theta_dot), rad and rad/s: a read-only view that follows the "
                             "simulator.")
      .def("reset", [](Pendulum& e, const Eigen::VectorXd& x, std::uint64_t seed) {
        Rng rng(seed);
        e.reset(x, rng);
      }, py::arg("x"), py::arg("seed") = 0, "Set the state (validated).")
      .def("step", [](Pendulum& e, const Eigen::VectorXd& u) {
        e.step(u);
        return e.state();
      }, py::arg("u"), "One decision under torque u (clipped); returns the new state.")
      .def("observe", [](Pendulum& e) {
        Eigen::VectorXd z(e.observation_space().dim());
        e.observe(z);
        return z;
      }, "The observation of the current state.")
      .def("__repr__", attrs_repr({"params.reward", "params.max_torque", "params.decision_interval", "state"}));

  py::class_<PendulumTask, Task> pendulum_task(m, "PendulumTask",
                                               "The swing-up task of a preset: start, reward, time limit.");
  pendulum_task.def(py::init<const PendulumParams&>(), py::arg("params") = PendulumParams{})
      .def_property_readonly("time_limit", &PendulumTask::time_limit, "Decisions per trial.");
  def_task_calls<PendulumTask>(pendulum_task, 2, 1);
}

}  // namespace lara::python
