# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara: learning adaptive reactive agents.

Agents that learn to act in worlds with continuous states and actions, imperfect perception and
incomplete knowledge. The compiled core lives in :mod:`lara._core`; this package re-exports it.
"""

from lara._core import (
    BoxSpace,
    CriterionKind,
    DoubleIntegrator,
    DoubleIntegratorParams,
    DoubleIntegratorTask,
    DoubleIntegratorTaskParams,
    EpisodeResult,
    Integrator,
    Outcome,
    Pendulum,
    PendulumParams,
    PendulumTask,
    Rng,
    __version__,
    agent_names,
    pendulum_upright,
    pendulum_wrap_angle,
    problem_names,
    reference_cost,
    run_trial,
)
from lara.experiment import load_results, run_experiment

__all__ = [
    "BoxSpace",
    "CriterionKind",
    "DoubleIntegrator",
    "DoubleIntegratorParams",
    "DoubleIntegratorTask",
    "DoubleIntegratorTaskParams",
    "EpisodeResult",
    "Integrator",
    "Outcome",
    "Pendulum",
    "PendulumParams",
    "PendulumTask",
    "Rng",
    "__version__",
    "agent_names",
    "pendulum_upright",
    "pendulum_wrap_angle",
    "problem_names",
    "reference_cost",
    "run_trial",
    "run_experiment",
    "load_results",
]
