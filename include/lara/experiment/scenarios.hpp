// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Scenario builders: the one place that turns the names of the thesis's problems and agent
/// configurations into objects. The CLI, the tests, the benchmarks and the Python bindings all
/// build their problems here, so that "double-integrator" means the same thing everywhere.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lara/approx/approximator.hpp"
#include "lara/core/agent.hpp"
#include "lara/core/environment.hpp"
#include "lara/core/task.hpp"
#include "lara/experiment/config.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/sim/pendulum.hpp"

namespace lara {

/// Overrides of a problem's defaults that apply to every simulator.
struct ProblemOptions {
  std::optional<std::string> preset;         ///< a problem's named variant (pendulum: swingup, gymnasium-v1, doya)
  std::optional<IntegratorKind> integrator;  ///< default: the problem's own (RK4)
  std::optional<int> substeps;               ///< integrator sub-steps per decision
};

/// A problem instance: an environment and the task posed in it.
struct Scenario {
  std::string problem;                        ///< registry name, e.g. "double-integrator"
  ProblemOptions options;                     ///< the options it was built with
  std::unique_ptr<Environment> environment;
  std::unique_ptr<Task> task;
};

/// The registered problem names.
std::vector<std::string> problem_names();
/// The presets of a problem (empty when it has none).
std::vector<std::string> preset_names(std::string_view problem);
/// Builds a registered problem; an unknown name throws std::invalid_argument listing the known ones.
Scenario make_problem(std::string_view name, const ProblemOptions& options = {});

/// The agent names available for a problem.
std::vector<std::string> agent_names(std::string_view problem);
/// Builds an agent for a scenario with its default parameters; an unknown or inapplicable name
/// throws std::invalid_argument.
std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario);
/// Builds an agent whose parameters are read from `params` (the [agent] table of an experiment
/// file; every key is read through Config, so unknown keys are caught by Config::finish()).
/// `seed` seeds the agent's own random streams (exploration, tie-breaking).
std::unique_ptr<Agent> make_agent(std::string_view name, const Scenario& scenario, const Config& params,
                                  std::uint64_t seed);

/// An approximator over `bounds` from an [agent.approximator] table:
/// `kind` = "cmac" (tilings, resolution, offsets, storage, hash_size, initial_value),
/// "lookup-table" (resolution, initial_value), "instance-based" (k, sigma, rho, max_cases,
/// initial_value) or "case-based" (cases, k, sigma, eta, learn_gradient, placement, seed,
/// initial_value), each with an optional [skewing] sub-table
/// (kind = identity | power | sigmoid, centre and strength: one number per input dimension,
/// centres in the input's own units).
std::unique_ptr<Approximator> make_approximator(const Config& table, const BoxSpace& bounds);

/// The finite-horizon LQR of the double-integrator task (exact model, the task's quadratic
/// cost and time limit): the reference optimum of SPEC section 6.
FiniteHorizonLqr double_integrator_lqr(const DoubleIntegrator& env, const DoubleIntegratorTask& task);

/// The optimal cost from the task's start state, when the problem has an exact reference.
std::optional<double> reference_cost(const Scenario& scenario);

}  // namespace lara
