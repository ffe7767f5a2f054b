# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara's problems as Gymnasium environments.

``import lara.envs`` registers every problem of lara's registry as ``lara/<Name>-v0``
(``double-integrator`` -> ``lara/DoubleIntegrator-v0``); keyword arguments of
``gymnasium.make`` are the problem's parameters (``lara show <problem>``), e.g.
``gymnasium.make("lara/Pendulum-v0", preset="gymnasium-v1")``. Dynamics, start states, rewards,
termination and time limits are the C++ problem's own; seeding goes through
``reset(seed=...)``. Problems whose instance depends on the seed (a generated world) get a new
instance at every seeded reset unless their parameters fix it. ``render_mode="rgb_array"``
draws a small picture with NumPy for the problems that have a drawing here.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from lara import _core
from lara.registry import make_problem

__all__ = ["LaraEnv", "environment_id"]


def environment_id(problem: str) -> str:
    """The Gymnasium id of a lara problem: ``double-integrator`` -> ``lara/DoubleIntegrator-v0``."""
    return "lara/" + "".join(part.capitalize() for part in problem.split("-")) + "-v0"


def _canvas(height: int, width: int) -> np.ndarray:
    return np.full((height, width, 3), 255, dtype=np.uint8)


def _draw_double_integrator(env: "LaraEnv") -> np.ndarray:
    img = _canvas(60, 240)
    img[40, 20:221] = 0  # the track, |p| <= 1
    p = float(np.clip(env.environment.state[0], -1.2, 1.2))
    x = int(round(120 + 100 * p))
    img[25:40, max(x - 8, 0):min(x + 8, 240)] = (200, 40, 40)
    img[20:45, 120] = (0, 120, 0)  # the goal
    return img


def _draw_pendulum(env: "LaraEnv") -> np.ndarray:
    size = 128
    img = _canvas(size, size)
    theta = float(env.environment.state[0])
    c = size // 2
    for r in np.linspace(0.0, 0.4 * size, 80):
        x = int(round(c + r * math.sin(theta)))
        y = int(round(c - r * math.cos(theta)))
        img[max(y - 1, 0):y + 2, max(x - 1, 0):x + 2] = (40, 40, 200)
    img[c - 2:c + 3, c - 2:c + 3] = 0
    return img


def _draw_rover_world(env: "LaraEnv") -> np.ndarray:
    world = env.environment
    layout = world.layout
    size = 200
    img = _canvas(size, size)
    lo, hi = np.asarray(layout.lower), np.asarray(layout.upper)
    scale = (size - 1) / float(np.max(hi - lo))
    yy, xx = np.mgrid[0:size, 0:size]
    wx, wy = lo[0] + xx / scale, hi[1] - yy / scale  # image rows grow downwards

    def disc(center, radius, colour):
        c = np.asarray(center)
        img[(wx - c[0]) ** 2 + (wy - c[1]) ** 2 <= radius * radius] = colour

    for o in layout.obstacles:
        disc(o.center, o.radius, (90, 90, 90))
    disc(layout.goal, 0.5, (0, 160, 0))
    disc(world.state[:2], world.params.rover.radius, (200, 40, 40))
    return img


# Pictures for the problems that have one (presentation only: the problems themselves, their
# parameters and their registration all come from the registry).
_DRAWINGS: Dict[str, Callable[["LaraEnv"], np.ndarray]] = {
    "double-integrator": _draw_double_integrator,
    "pendulum": _draw_pendulum,
    "rover-navigation": _draw_rover_world,
}


class LaraEnv(gymnasium.Env):
    """A registered lara problem as a Gymnasium environment (see the module docstring).

    Observation: the problem's sensation, in a Box of the bounds no observation leaves; action:
    the action box (float32, clipped as lara's episode loop clips it). ``info["state"]`` holds
    the true state. ``reset(options={"state": x})`` starts at x.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, problem: str, render_mode: Optional[str] = None, **params: Any):
        if render_mode is not None and (render_mode not in self.metadata["render_modes"] or problem not in _DRAWINGS):
            modes = self.metadata["render_modes"] if problem in _DRAWINGS else []
            raise ValueError(f"render_mode must be one of {modes} or None for '{problem}', got {render_mode!r}")
        self.problem = problem
        self._params = params
        self._build(0)
        low, high = self._env.action_space.low, self._env.action_space.high
        self.action_space = spaces.Box(low=low.astype(np.float32), high=high.astype(np.float32), dtype=np.float32)
        self.observation_space = spaces.Box(np.asarray(self._scenario.observation_low, dtype=np.float64),
                                            np.asarray(self._scenario.observation_high, dtype=np.float64),
                                            dtype=np.float64)
        self.render_mode = render_mode
        self._steps = 0

    def _build(self, seed: int) -> None:
        self._scenario = make_problem(self.problem, seed=seed, **self._params)
        self._env, self._task = self._scenario.environment, self._scenario.task

    @property
    def scenario(self) -> "_core.Scenario":
        """The lara problem instance being stepped."""
        return self._scenario

    @property
    def environment(self) -> "_core.Environment":
        """The lara environment (e.g. the RoverWorld, with its layout)."""
        return self._env

    def _observation(self) -> np.ndarray:
        return np.asarray(self._env.observe(), dtype=np.float64)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"state"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; the only option is 'state'")
        if self._scenario.seeded:
            self._build(int(self.np_random.integers(0, 2**62)))
        if "state" in options:
            state = np.asarray(options["state"], dtype=np.float64)
        else:
            rng = _core.Rng(int(self.np_random.integers(0, 2**62)))
            state = self._task.initial_state(rng, self._env.state_space.dim)
        self._env.reset(state, int(self.np_random.integers(0, 2**62)))
        self._steps = 0
        return self._observation(), {"state": np.array(self._env.state)}

    def step(self, action) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        u = np.asarray(action, dtype=np.float64).reshape(-1)
        low, high = self._env.action_space.low, self._env.action_space.high
        applied = np.clip(u, low, high) if u.shape == low.shape else u  # the C++ side names a bad shape
        x = np.array(self._env.state)
        x_next = self._env.step(applied)
        reward = float(self._task.reward(x, applied, x_next))
        self._steps += 1
        terminated = bool(self._task.is_terminal(x_next))
        truncated = not terminated and self._steps >= self._task.time_limit
        return self._observation(), reward, terminated, truncated, {"state": np.array(x_next)}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return _DRAWINGS[self.problem](self)


for _problem in _core.problem_names():
    gymnasium.register(id=environment_id(_problem), entry_point="lara.envs:LaraEnv", kwargs={"problem": _problem})
del _problem
