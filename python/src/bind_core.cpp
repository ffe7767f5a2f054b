// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <pybind11/eigen.h>
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "repr.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/criterion.hpp"
#include "lara/core/episode.hpp"
#include "lara/core/rng.hpp"
#include "lara/core/space.hpp"

namespace py = pybind11;

namespace lara::python {

void bind_core(py::module_& m) {
  py::class_<Rng>(m, "Rng", "Seeded xoshiro256** generator with independent named streams.")
      .def(py::init<std::uint64_t, std::uint64_t>(), py::arg("seed") = 0, py::arg("stream") = 0)
      .def_property_readonly("seed", &Rng::seed, "The seed it was made from (what split() derives from).")
      .def_property_readonly("stream", &Rng::stream, "The stream of the seed it was made from.")
      .def("split", py::overload_cast<std::uint64_t>(&Rng::split, py::const_), py::arg("stream"),
           "An independent generator for a numbered sub-stream (does not advance this one).")
      .def("split", py::overload_cast<std::string_view>(&Rng::split, py::const_), py::arg("name"),
           "An independent generator for a named sub-stream.")
      .def("next_u64", [](Rng& r) { return r(); }, "The next 64 random bits.")
      .def("uniform", py::overload_cast<>(&Rng::uniform), "Uniform in [0, 1).")
      .def("uniform", [](Rng& r, double low, double high) {
             check_finite(low, "Rng.uniform: low");
             check_finite(high, "Rng.uniform: high");
             LARA_CHECK(low <= high, "Rng.uniform: low must not exceed high, got low = ", low, ", high = ", high);
             return r.uniform(low, high);
           }, py::arg("low"), py::arg("high"), "Uniform in [low, high); low <= high, both finite.")
      .def("normal", py::overload_cast<>(&Rng::normal), "Standard normal deviate.")
      .def("below", &Rng::below, py::arg("n"), "Uniform integer in [0, n).")
      .def(py::self == py::self)
      .def("__repr__", attrs_repr({"seed", "stream"}));

  py::class_<BoxSpace>(m, "BoxSpace", "A box [low, high] in R^n with optional dimension names.")
      .def(py::init<Eigen::VectorXd, Eigen::VectorXd, std::vector<std::string>>(), py::arg("low"),
           py::arg("high"), py::arg("names") = std::vector<std::string>{})
      .def_property_readonly("dim", &BoxSpace::dim, "Number of dimensions n.")
      .def_property_readonly("low", &BoxSpace::low, "The lower bounds, one per dimension (a read-only array).")
      .def_property_readonly("high", &BoxSpace::high, "The upper bounds, one per dimension (a read-only array).")
      .def_property_readonly("names", [](const BoxSpace& b) {
        std::vector<std::string> names;
        for (Eigen::Index i = 0; i < b.dim(); ++i) names.push_back(b.name(i));
        return names;
      }, "The name of each dimension ('x[i]' where none was given).")
      .def("contains", &BoxSpace::contains, py::arg("x"),
           "True when x has dim finite entries, each within its bounds (bounds included).")
      .def("validate", [](const BoxSpace& b, const Eigen::VectorXd& x,
                          const std::string& field) { b.validate(x, field.c_str()); },
           py::arg("x"), py::arg("field") = "x",
           "Raise ValueError naming `field` unless x has dim finite entries.")
      .def("clamp", [](const BoxSpace& b, const Eigen::VectorXd& x) {
        b.validate(x, "x");
        return b.clamped(x);
      }, py::arg("x"), "The point clamped into the box.")
      .def("to_unit", [](const BoxSpace& b, const Eigen::VectorXd& x) {
        b.validate(x, "x");
        Eigen::VectorXd y(b.dim());
        b.to_unit(x, y);
        return y;
      }, py::arg("x"), "Affine map of the box onto the unit box (no clamping).")
      .def("from_unit", [](const BoxSpace& b, const Eigen::VectorXd& y) {
        b.validate(y, "y");
        Eigen::VectorXd x(b.dim());
        b.from_unit(y, x);
        return x;
      }, py::arg("y"), "The inverse of to_unit: x_i = low_i + y_i (high_i - low_i) (no clamping).")
      .def("sample", &BoxSpace::sample, py::arg("rng"), "A point drawn uniformly from the box (advances `rng`).")
      .def(py::self == py::self)
      .def("__repr__", [](const BoxSpace& b) { return "BoxSpace(dim=" + std::to_string(b.dim()) + ")"; })
      .def(py::pickle(
          [](const BoxSpace& b) {
            std::vector<std::string> names;
            for (Eigen::Index i = 0; i < b.dim(); ++i) names.push_back(b.name(i));
            return py::make_tuple(b.low(), b.high(), names);
          },
          [](const py::tuple& t) {
            return BoxSpace(t[0].cast<Eigen::VectorXd>(), t[1].cast<Eigen::VectorXd>(),
                            t[2].cast<std::vector<std::string>>());
          }));

  py::enum_<Outcome>(m, "Outcome")
      .value("TERMINATED", Outcome::Terminated)
      .value("TRUNCATED", Outcome::Truncated);

  py::enum_<CriterionKind>(m, "CriterionKind")
      .value("FINITE_HORIZON", CriterionKind::FiniteHorizonSum)
      .value("DISCOUNTED", CriterionKind::Discounted)
      .value("AVERAGE_REWARD", CriterionKind::AverageReward);

  py::class_<EpisodeResult>(m, "EpisodeResult", "The summary of one trial.")
      .def_readonly("steps", &EpisodeResult::steps, "Decisions taken.")
      .def_readonly("total_reward", &EpisodeResult::total_reward,
                    "The sum of the rewards (the finite-horizon criterion).")
      .def_readonly("criterion_value", &EpisodeResult::criterion_value,
                    "The task's performance criterion applied to the rewards.")
      .def_readonly("outcome", &EpisodeResult::outcome,
                    "TERMINATED (the trial reached a terminal state) or TRUNCATED (the time limit).")
      .def_property_readonly("cost", &EpisodeResult::cost, "The cost the thesis reports: minus total_reward.")
      .def("to_dict", [](const EpisodeResult& r) {
        py::dict d;
        d["steps"] = r.steps;
        d["outcome"] = std::string(to_string(r.outcome));
        d["total_reward"] = r.total_reward;
        d["criterion_value"] = r.criterion_value;
        d["cost"] = r.cost();
        return d;
      }, "The fields as a dict: steps, outcome ('terminated' or 'truncated'), total_reward, criterion_value, cost.")
      .def("__repr__", attrs_repr({"steps", "outcome", "total_reward", "criterion_value", "cost"}));
}

}  // namespace lara::python
