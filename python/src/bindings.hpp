// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The binding functions of lara._core, one per area (one translation unit each).
#pragma once

#include <pybind11/pybind11.h>

namespace lara::python {

void bind_core(pybind11::module_& m);
void bind_episode(pybind11::module_& m);
void bind_sim(pybind11::module_& m);
void bind_experiment(pybind11::module_& m);
void bind_world(pybind11::module_& m);
void bind_approx(pybind11::module_& m);
void bind_memory(pybind11::module_& m);
void bind_learn(pybind11::module_& m);
void bind_gym(pybind11::module_& m);
void bind_gymnasium(pybind11::module_& m);
void bind_belief(pybind11::module_& m);
void bind_nav(pybind11::module_& m);
void bind_mars(pybind11::module_& m);
/// One-line errors (python/src/errors.cpp); called last, when every function is bound.
void install_error_handling(pybind11::module_& m);

}  // namespace lara::python
