// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "params.hpp"
#include "repr.hpp"
#include "lara/core/check.hpp"
#include "lara/core/scenario.hpp"
#include "lara/mars/exact_reference.hpp"
#include "lara/mars/lookahead.hpp"
#include "lara/mars/site_beliefs.hpp"

namespace py = pybind11;

namespace lara::python {
namespace {

const MarsRoverMission& mission_of(const Scenario& s) {
  const auto* m = s.find<MarsRoverMission>();
  LARA_CHECK(m, "the scenario is not a Mars-rover mission (problem mars-rover)");
  return *m;
}

}  // namespace

void bind_mars(py::module_& m) {
  py::class_<MarsReferenceParams> params(m, "MarsReferenceParams");
  def_params(params, "Discretisation of the Mars rover's exact reference (mars/exact_reference.hpp).");
  py::class_<MarsExactReference, std::shared_ptr<MarsExactReference>>(
      m, "MarsExactReference",
      "The least expected energy of a two-site Mars-rover mission by dynamic programming over (grid position, "
      "belief in site 0).")
      .def(py::init([](const Scenario& scenario, const MarsReferenceParams& p) {
             const MarsRoverMission& mission = mission_of(scenario);
             Eigen::VectorXd x0(scenario.environment->state_space().dim());
             Scenario scratch = scenario.remake();
             Rng rng(0);
             scratch.task->initial_state(rng, x0);
             py::gil_scoped_release release;
             return std::make_shared<MarsExactReference>(mission, Eigen::Vector2d(x0(RoverStateIndex::x), x0(RoverStateIndex::y)), p);
           }),
           py::arg("scenario"), py::arg("params") = MarsReferenceParams{},
           "Solves the scenario's mission from its start (two sites, a detector without false reports; the GIL is "
           "released).")
      .def("expected_energy", py::overload_cast<>(&MarsExactReference::expected_energy, py::const_),
           "The least expected energy from the start with the prior belief.")
      .def(
          "value",
          [](const MarsExactReference& r, double x, double y, double b0) {
            return r.value(Eigen::Vector2d(x, y), Eigen::Vector2d(b0, 1.0 - b0));
          },
          py::arg("x"), py::arg("y"), py::arg("b0"),
          "The least expected energy from (x, y) with belief b0 in site 0 (bilinear between nodes).")
      .def(
          "known_energy",
          [](const MarsExactReference& r, int site, double x, double y) { return r.known_energy(site, Eigen::Vector2d(x, y)); },
          py::arg("site"), py::arg("x"), py::arg("y"),
          "Energy from the node nearest (x, y) once the rock is known at `site` (-1: carried home).")
      .def_property_readonly("sweeps", &MarsExactReference::sweeps, "Value-iteration sweeps taken.")
      .def_property_readonly("nodes", &MarsExactReference::nodes, "Free grid nodes.")
      .def("__repr__", attrs_repr({"nodes", "sweeps"}));

  m.def(
      "replay_site_beliefs",
      [](const Scenario& scenario, const Eigen::MatrixXd& positions, const Eigen::VectorXd& carrying,
         const Eigen::MatrixXd& flags, double contact_radius, bool detections) {
        const MarsRoverMission& mission = mission_of(scenario);
        const auto* layout = scenario.find<RoverObservationLayout>();
        LARA_CHECK(positions.cols() == 2, "positions must have 2 columns (x, y), got ", positions.cols());
        LARA_CHECK(carrying.size() == positions.rows() && flags.rows() == positions.rows(),
                   "positions, carrying and flags need one row per decision: got ", positions.rows(), ", ",
                   carrying.size(), " and ", flags.rows());
        SiteBeliefs beliefs(mission, *layout, SiteBeliefParams{contact_radius, detections});
        Eigen::MatrixXd out(positions.rows(), static_cast<Eigen::Index>(mission.sites.size()));
        for (Eigen::Index t = 0; t < positions.rows(); ++t) {
          beliefs.update(positions.row(t).transpose(), carrying(t) > 0.5, flags.row(t).transpose());
          out.row(t) = beliefs.beliefs().transpose();
        }
        return out;
      },
      py::arg("scenario"), py::arg("positions"), py::arg("carrying"), py::arg("flags"), py::arg("contact_radius") = 0.4,
      py::arg("detections") = true,
      "The beliefs over the sites after each recorded observation (one row per decision: the position estimate, "
      "whether the rock is carried, one flag per site), as the Mars-rover agents update them.");

  m.def(
      "complete_knowledge_energy",
      [](const Scenario& scenario, double x, double y, const Eigen::VectorXd& b) {
        return complete_knowledge_energy(mission_of(scenario), Eigen::Vector2d(x, y), b);
      },
      py::arg("scenario"), py::arg("x"), py::arg("y"), py::arg("beliefs"),
      "sum_k b_k (energy straight to touch site k, then home): the value of complete knowledge.");
}

}  // namespace lara::python
