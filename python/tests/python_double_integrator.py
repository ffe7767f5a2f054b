# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The double integrator and its regulation task written in plain Python, following lara's
Python environment and task protocols (lara.PythonEnvironment, lara.PythonTask).

The dynamics repeat the C++ simulator's arithmetic operation for operation (classical RK4 with
4 sub-steps per 0.05 s decision, src/sim/double_integrator.cpp and include/lara/sim/integrator.hpp),
and Python floats are IEEE doubles, so a trial gives the same bits as the C++ simulator.
"""

import lara


class PyDoubleIntegrator:
    """p' = v, v' = u / m, perfect perception; the state is a pair of floats."""

    def __init__(self, mass=1.0, decision_interval=0.05, substeps=4, force_bound=1.0):
        self.state_space = lara.BoxSpace([-1.0, -1.0], [1.0, 1.0], ["p", "v"])
        self.action_space = lara.BoxSpace([-force_bound], [force_bound], ["u"])
        self.decision_interval = decision_interval
        self.mass, self.substeps, self.force_bound = mass, substeps, force_bound
        self.x = (0.0, 0.0)

    def reset(self, x):
        self.x = (float(x[0]), float(x[1]))

    def step(self, u):
        a = min(max(float(u[0]), -self.force_bound), self.force_bound) / self.mass
        h = self.decision_interval / self.substeps
        p, v = self.x
        for _ in range(self.substeps):
            # k = (dp, dv) = (v, a) at each stage, exactly as the C++ integrate() evaluates it.
            k1p, k1v = v, a
            k2p, k2v = v + (0.5 * h) * k1v, a
            k3p, k3v = v + (0.5 * h) * k2v, a
            k4p, k4v = v + h * k3v, a
            p = p + (h / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p)
            v = v + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        self.x = (p, v)
        return self.x


class PyDoubleIntegratorTask:
    """Start (1, 0); reward -(p^2 + u^2) * dt on the pre-step state, -50 for leaving the box."""

    time_limit = 200

    def __init__(self, decision_interval=0.05):
        self.dt = decision_interval

    def initial_state(self, rng):
        return [1.0, 0.0]

    def is_terminal(self, x):
        return not (abs(x[0]) <= 1.0 and abs(x[1]) <= 1.0)

    def reward(self, x, u, x_next):
        if self.is_terminal(x_next):
            return -50.0
        return -(1.0 * x[0] * x[0] + 1.0 * u[0] * u[0]) * self.dt
