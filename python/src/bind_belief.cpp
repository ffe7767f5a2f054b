// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "agent_io.hpp"
#include "bindings.hpp"
#include "params.hpp"
#include "repr.hpp"
#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/belief/belief.hpp"
#include "lara/belief/belief_dp.hpp"
#include "lara/belief/dual_agent.hpp"
#include "lara/belief/gain_dual.hpp"

namespace py = pybind11;

namespace lara::python {

namespace {
struct DualBox : TypedAgentBox<DualAgent> {};
}  // namespace

void bind_belief(py::module_& m) {
  m.def("posterior_light", &posterior_light, py::arg("prior_light"), py::arg("h"), py::arg("dv"),
        py::arg("light_mass"), py::arg("heavy_mass"), py::arg("noise"),
        "One Bayes step of P(light) for the velocity change dv after the regressor h = Delta u "
        "(belief/belief.hpp); ValueError for a non-finite input, a noise <= 0 or a prior outside [0, 1].");
  m.def(
      "posterior_inverse_mass",
      [](double mean, double std, double h, double dv, double noise) {
        const InverseMassBelief b = posterior_inverse_mass({mean, std}, h, dv, noise);
        return std::make_pair(b.mean, b.std);
      },
      py::arg("mean"), py::arg("std"), py::arg("h"), py::arg("dv"), py::arg("noise"),
      "One conjugate (Kalman) step of the Gaussian belief N(mean, std^2) over theta = 1/m: (mean, std).");
  m.def(
      "mass_moments",
      [](double mean, double std, double theta_low, double theta_high) {
        return mass_moments({mean, std}, theta_low, theta_high);
      },
      py::arg("mean"), py::arg("std"), py::arg("theta_low"), py::arg("theta_high"),
      "(mean, std) of the mass m = 1/theta for theta ~ N(mean, std^2) restricted to [theta_low, theta_high].");
  m.def(
      "gauss_hermite",
      [](int n) {
        QuadratureRule rule = gauss_hermite(n);
        return std::make_pair(rule.nodes, rule.weights);
      },
      py::arg("n"), "(nodes, weights) of the n-point Gauss-Hermite rule for the standard normal (weights sum to 1).");

  py::class_<BeliefDpParams> grid(m, "BeliefDpParams");
  def_params(grid, "Grid and rule of the belief value iteration (belief/belief_dp.hpp).");
  py::class_<HypothesesValueIteration, std::shared_ptr<HypothesesValueIteration>>(
      m, "HypothesesValueIteration",
      "The Bayes-optimal values of a two-hypothesis unknown-mass problem over (p, v, P(light)).")
      .def(py::init([](const Scenario& scenario, const BeliefDpParams& params) {
             const auto* problem = scenario.find<UnknownMassProblem>();
             LARA_CHECK(problem, "HypothesesValueIteration: the scenario is not a double integrator with an unknown mass");
             py::gil_scoped_release release;
             return std::make_shared<HypothesesValueIteration>(*problem, params);
           }),
           py::arg("scenario"), py::arg("params") = BeliefDpParams{},
           "Solves the scenario's problem (its prior must be \"hypotheses\"; the GIL is released).")
      .def(
          "value",
          [](const HypothesesValueIteration& vi, double p, double v, double light, int t) {
            return vi.value(Eigen::Vector3d(p, v, light), t);
          },
          py::arg("p"), py::arg("v"), py::arg("light"), py::arg("t") = 0,
          "V_t(p, v, P(light)): minus the expected cost to go from decision t (trilinear interpolation).")
      .def_property_readonly("forces", &HypothesesValueIteration::forces, "The candidate forces.")
      .def_property_readonly("horizon", &HypothesesValueIteration::horizon, "N, the problem's time limit.")
      .def("__repr__", attrs_repr({"horizon", "forces"}));

  m.def(
      "posterior_gain",
      [](double mean, double std, double u, double dy, double noise) {
        const GainBelief b = posterior_gain({mean, std}, u, dy, noise);
        return std::make_pair(b.mean, b.std);
      },
      py::arg("mean"), py::arg("std"), py::arg("u"), py::arg("dy"), py::arg("noise"),
      "One Kalman step of the belief N(mean, std^2) over the gain b of y' = y + b u + noise e after the "
      "output moved by dy: (mean, std) (belief/gain_dual.hpp).");
  py::class_<GainDualParams> gain_grid(m, "GainDualParams");
  def_params(gain_grid, "Grid of the normalised dual-control program of the unknown-gain integrator.");
  py::class_<GainDualSolution, std::shared_ptr<GainDualSolution>>(
      m, "GainDualSolution",
      "The optimal dual law of the integrator with an unknown gain, in eta = y / sigma, beta = bhat / sqrt(P) "
      "and mu = u sqrt(P) / sigma (belief/gain_dual.hpp).")
      .def(py::init([](int horizon, const GainDualParams& params) {
             py::gil_scoped_release release;
             return std::make_shared<GainDualSolution>(horizon, params);
           }),
           py::arg("horizon"), py::arg("params") = GainDualParams{},
           "Solves `horizon` stages (the GIL is released).")
      .def("value", &GainDualSolution::value, py::arg("eta"), py::arg("beta"), py::arg("to_go"),
           "V_k(eta, beta): the expected cost over sigma^2 of k decisions under the optimal law.")
      .def("action_cost", &GainDualSolution::action_cost, py::arg("eta"), py::arg("beta"), py::arg("mu"),
           py::arg("to_go"), "The expected cost over sigma^2 of mu now and the optimal law after it (k >= 1).")
      .def("control", &GainDualSolution::control, py::arg("eta"), py::arg("beta"), py::arg("to_go"),
           "The optimal normalised control mu at (eta, beta) with k >= 1 decisions to go.")
      .def_property_readonly("horizon", &GainDualSolution::horizon, "N, the stages solved.")
      .def("__repr__", attrs_repr({"horizon"}));
  m.def(
      "gain_law_control",
      [](const std::string& law, double eta, double beta, int to_go, const GainDualSolution* solution,
         const GainDualParams& params) {
        return gain_law_control(parse_enum<GainLaw>(law, "law"), params, solution, eta, beta, to_go);
      },
      py::arg("law"), py::arg("eta"), py::arg("beta"), py::arg("to_go") = 1, py::arg("solution") = nullptr,
      py::arg("params") = GainDualParams{},
      "The normalised control mu of law \"certainty-equivalence\", \"cautious\" or \"dual\" (which needs "
      "`solution`) at (eta, beta).");

  py::class_<DualBox, AgentBox> dual(
      m, "DualAgent",
      "The dual learning agent (agent `dual`; thesis ch. 6), made by lara.make_agent(\"dual\", scenario). It saves "
      "and loads between trials; it does not pickle (its problem is not part of its state).");
  def_agent_io<DualBox>(dual,
                        "The agent's state between trials as bytes (kind dual-agent): the problem and parameter "
                        "fields it plans with (for checking), the learning flag and V.",
                        "Restore a to_bytes() state into this agent, which must plan with the same problem (its "
                        "true_mass aside) and parameters (learn aside: the saved flag replaces it); a loaded "
                        "agent continues exactly as the saved one would. ValueError during a trial; RuntimeError "
                        "(agent unchanged) for bad bytes.",
                        /*picklable=*/false);
  dual.def_property("learning", [](const DualBox& b) {
        ReadAccess access(b.access_lock(), kAgent);
        return b.get().learning();
      },
      [](DualBox& b, bool on) {
        WriteAccess access(b.access_lock(), kAgent);
        b.get().set_learning(on);
      },
      "Backups on (default) or off (the same lookahead on a frozen V).");
  dual.def_property_readonly("in_trial", [](const DualBox& b) {
    ReadAccess access(b.access_lock(), kAgent);
    return b.get().in_trial();
  }, "True between start() and end().");
}

py::object wrap_dual(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions) {
  return boxed<DualBox>(std::move(agent), std::move(observations), std::move(actions));
}

}  // namespace lara::python
