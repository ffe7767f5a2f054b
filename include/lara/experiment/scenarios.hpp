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
#include "lara/core/trajectory.hpp"
#include "lara/experiment/config.hpp"
#include "lara/learn/dynamic_programming.hpp"
#include "lara/learn/lqr.hpp"
#include "lara/sim/double_integrator.hpp"
#include "lara/sim/pendulum.hpp"

namespace lara {

/// Overrides of a problem's defaults that apply to every simulator.
struct ProblemOptions {
  std::optional<std::string> preset;         ///< a problem's named variant (pendulum: swingup, gymnasium-v1, doya)
  std::optional<IntegratorKind> integrator;  ///< default: the problem's own (RK4)
  std::optional<int> substeps;               ///< integrator sub-steps per decision
  /// A partial and/or noisy sensor (PartialSensor): the observation entries kept (empty:
  /// perfect perception, z = x) and the standard deviation of the noise added to each.
  std::vector<int> sensor_keep;
  std::vector<double> sensor_noise;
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

/// The grid of the pendulum's value-iteration reference (SPEC section 2).
struct PendulumReferenceParams {
  int theta_nodes = 101;      ///< nodes over theta in [-pi, pi]; >= 2
  int speed_nodes = 101;      ///< nodes over theta_dot in [-max_speed, max_speed]; >= 2
  int actions = 21;           ///< candidate torques over [-max_torque, max_torque]; >= 2
  int refine_iterations = 30; ///< the greedy agent's golden-section refinement (ValueGreedyParams)
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// The optimal approach on the pendulum (SPEC section 2): finite-horizon value iteration over
/// the task's time limit (gamma 1, the task's own criterion) on a theta x theta_dot grid with
/// multilinear interpolation, and the cost of one trial of its greedy policy (ValueGreedyAgent,
/// one-step lookahead through the known model, golden-section refined) from the start state.
/// The angle is not treated as periodic: the nodes at -pi and +pi are separate and the wrapped
/// successor is interpolated inside [-pi, pi]. Measured convergence: docs/results-chapter4.md.
struct PendulumReference {
  PendulumReferenceParams params;
  std::shared_ptr<const DpSolution> solution;
  double cost = 0.0;           ///< the greedy policy's cost per trial from the start state
  double solve_seconds = 0.0;  ///< building the transition table and the value iteration
};
/// Solves (or returns from an in-process cache keyed by the options and the grid) the reference
/// of a pendulum problem. Only the `swingup` preset has a fixed start state and this cost
/// criterion; another preset throws std::invalid_argument naming "preset". Thread-safe.
/// The default grid (101 x 101 nodes, 21 torques) takes about 0.6 s and 50 MB (V_t and pi_t
/// for 401 stages); its greedy cost is within 1.5% of those of 201^2 x 21, 301^2 x 31 and
/// 401^2 x 41 grids (which take 5, 15 and 36 s), see docs/results-chapter4.md.
std::shared_ptr<const PendulumReference> pendulum_reference(const ProblemOptions& options,
                                                            const PendulumReferenceParams& params = {});

/// The optimal cost from the task's start state, when the problem has a reference: the exact
/// LQR cost for the double integrator; for the pendulum's `swingup` preset the cost of the
/// greedy policy on the value-iteration reference (pendulum_reference() on its default grid;
/// solved once per process, about 0.6 s, then cached); none for the other pendulum presets.
std::optional<double> reference_cost(const Scenario& scenario);

/// The value an agent holds for observation z, for value-function pictures: for `sarsa`, the
/// largest Q(z, u) over `action_candidates` (>= 2) actions per action dimension spaced evenly
/// across the action box, ends included (read only: the agent's state and random streams are untouched); for
/// `value-iteration`, the reference V_0(z); for `lqr`, minus its cost from z over the whole horizon
/// (V_0 of the quadratic task, ignoring the box). Empty for other agents.
std::optional<double> state_value(const Agent& agent, const BoxSpace& actions, const ConstVectorRef& z,
                                  int action_candidates = 21);

/// Problem-specific per-trial metrics (SPEC section 6), appended as columns to trials.csv for
/// the problems that have them (the runner's format is documented in runner.hpp).
/// `pendulum`: `first_upright`, the decisions until the state is first upright
/// (pendulum_upright: |theta| < 0.2 and |theta_dot| < 1), counting the decision that reaches it
/// (0 when the start state is upright, -1 when the trial never gets there); `upright_steps`, the
/// decisions after which the state is upright (time upright = upright_steps * Delta). Other
/// problems: none (an empty list).
std::vector<std::string> trial_metric_names(std::string_view problem);
/// The metrics of trial_metric_names(problem), in that order, from a trial's recorded states.
std::vector<double> trial_metrics(std::string_view problem, const TrajectoryRecorder& trajectory);

}  // namespace lara
