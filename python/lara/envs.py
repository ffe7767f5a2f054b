# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara's simulators as Gymnasium environments.

``import lara.envs`` registers ``lara/DoubleIntegrator-v0`` and ``lara/Pendulum-v0`` (the
pendulum's preset is a keyword: ``gymnasium.make("lara/Pendulum-v0", preset="gymnasium-v1")``).
Dynamics, rewards and time limits are the C++ simulators' and tasks' own; seeding goes through
``reset(seed=...)``; ``render_mode="rgb_array"`` draws a small picture with NumPy.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from lara import _core

__all__ = ["DoubleIntegratorEnv", "PendulumEnv", "RoverNavigationEnv"]


def _canvas(height: int, width: int) -> np.ndarray:
    return np.full((height, width, 3), 255, dtype=np.uint8)


class _LaraEnv(gymnasium.Env):
    """Common step/reset logic over a C++ environment and task."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, env, task, observation_space: spaces.Box, render_mode: Optional[str]):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self._env, self._task = env, task
        low, high = env.action_space.low, env.action_space.high
        self.action_space = spaces.Box(low=low.astype(np.float32), high=high.astype(np.float32), dtype=np.float32)
        self.observation_space = observation_space
        self.render_mode = render_mode
        self._steps = 0

    def _observation(self) -> np.ndarray:
        return np.asarray(self._env.observe(), dtype=np.float64)

    def _start_state(self, options: Optional[Dict[str, Any]]) -> np.ndarray:
        raise NotImplementedError

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"state"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; the only option is 'state'")
        state = np.asarray(options["state"], dtype=np.float64) if "state" in options else self._start_state(options)
        self._env.reset(state)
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


class DoubleIntegratorEnv(_LaraEnv):
    """The double integrator (a car on a frictionless line), SPEC section 6.

    Observation (p, v); action: the force in [-1, 1]; reward -(p^2 + u^2) * 0.05, or -50 for
    leaving |p|, |v| <= 1 (which terminates); 200 decisions, then truncation. Reset starts at
    (1, 0), or uniformly in the box with ``random_start=True``, or at ``options={"state": ...}``.
    """

    def __init__(self, render_mode: Optional[str] = None, random_start: bool = False):
        params = _core.DoubleIntegratorParams()
        env, task = _core.DoubleIntegrator(params), _core.DoubleIntegratorTask(params)
        # The state leaves the box only on the terminal step, by at most one decision's motion.
        bound = np.array([2.0, 2.0])
        super().__init__(env, task, spaces.Box(-bound, bound, dtype=np.float64), render_mode)
        self._random_start = random_start

    def _start_state(self, options):
        if self._random_start:
            return self.np_random.uniform(-1.0, 1.0, size=2)
        return np.array(self._task.params.start, dtype=np.float64)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        img = _canvas(60, 240)
        img[40, 20:221] = 0  # the track, |p| <= 1
        p = float(np.clip(self._env.state[0], -1.2, 1.2))
        x = int(round(120 + 100 * p))
        img[25:40, max(x - 8, 0):min(x + 8, 240)] = (200, 40, 40)
        img[20:45, 120] = (0, 120, 0)  # the goal
        return img


class PendulumEnv(_LaraEnv):
    """The pendulum swing-up with a preset of SPEC section 6 ("swingup", "gymnasium-v1", "doya").

    theta = 0 is upright. Observation (theta, theta_dot), or [cos, sin, theta_dot] for
    gymnasium-v1; reward and time limit are the preset's. Reset starts hanging at rest, or
    uniformly at random for presets that do (gymnasium-v1), or at ``options={"state": ...}``.
    """

    def __init__(self, render_mode: Optional[str] = None, preset: str = "swingup"):
        params = _core.PendulumParams.preset(preset)
        env, task = _core.Pendulum(params), _core.PendulumTask(params)
        obs = env.observation_space
        super().__init__(env, task, spaces.Box(obs.low, obs.high, dtype=np.float64), render_mode)
        self.preset = preset
        self._params = params

    def _start_state(self, options):
        if self._params.random_start:
            return np.array([self.np_random.uniform(-math.pi, math.pi), self.np_random.uniform(-1.0, 1.0)])
        return np.array([math.pi, 0.0])

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        size = 128
        img = _canvas(size, size)
        theta = float(self._env.state[0])
        c = size // 2
        for r in np.linspace(0.0, 0.4 * size, 80):
            x = int(round(c + r * math.sin(theta)))
            y = int(round(c - r * math.cos(theta)))
            img[max(y - 1, 0):y + 2, max(x - 1, 0):x + 2] = (40, 40, 200)
        img[c - 2:c + 3, c - 2:c + 3] = 0
        return img


class RoverNavigationEnv(_LaraEnv):
    """Navigation from start to goal in a generated Box2D world (SPEC sections 6 and 7).

    Every ``reset(seed=...)`` draws a new world from the generator at the given ``clutter``
    (obstacle area density), unless ``world_seed`` fixes the world. Observation: odometry
    pose and velocity, goal vector, bump count, carrying flag, the range rays and one detection
    flag per target site (the world's observation layout; unbounded where odometry drifts).
    Action: the commanded velocity (vx, vy), at most 1 m/s. Reward: progress toward the goal,
    minus time and collision penalties, plus a goal bonus; the goal terminates the trial.
    """

    def __init__(self, render_mode: Optional[str] = None, clutter: float = 0.1, world_seed: Optional[int] = None):
        self._generator = _core.WorldGeneratorParams()
        self._generator.clutter = float(clutter)
        self._generator.validate()
        self._world_seed = world_seed
        self._build(0 if world_seed is None else int(world_seed))
        size = self._env.observation_layout.size
        obs = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        super().__init__(self._env, self._task, obs, render_mode)

    def _build(self, seed: int) -> None:
        self._layout = _core.generate_world(self._generator, seed)
        self._env = _core.RoverWorld(self._layout)
        self._task = _core.NavigationTask(self._env)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        gymnasium.Env.reset(self, seed=seed)
        if self._world_seed is None:
            self._build(int(self.np_random.integers(0, 2**62)))
        options = dict(options or {})
        if set(options) - {"state"}:
            raise ValueError(f"unknown reset options {sorted(set(options) - {'state'})}; the only option is 'state'")
        state = np.asarray(options["state"], dtype=np.float64) if "state" in options else self._env.start_state()
        self._env.reset(state, int(self.np_random.integers(0, 2**62)))
        self._steps = 0
        return self._observation(), {"state": np.array(self._env.state)}

    @property
    def layout(self):
        """The current world."""
        return self._layout

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        size = 200
        img = _canvas(size, size)
        lo, hi = np.asarray(self._layout.lower), np.asarray(self._layout.upper)
        scale = (size - 1) / float(np.max(hi - lo))
        yy, xx = np.mgrid[0:size, 0:size]
        wx, wy = lo[0] + xx / scale, hi[1] - yy / scale  # image rows grow downwards

        def disc(center, radius, colour):
            c = np.asarray(center)
            img[(wx - c[0]) ** 2 + (wy - c[1]) ** 2 <= radius * radius] = colour

        for o in self._layout.obstacles:
            disc(o.center, o.radius, (90, 90, 90))
        disc(self._layout.goal, 0.5, (0, 160, 0))
        state = self._env.state
        disc(state[:2], self._env.params.rover.radius, (200, 40, 40))
        return img


gymnasium.register(id="lara/DoubleIntegrator-v0", entry_point="lara.envs:DoubleIntegratorEnv")
gymnasium.register(id="lara/RoverNavigation-v0", entry_point="lara.envs:RoverNavigationEnv")
gymnasium.register(id="lara/Pendulum-v0", entry_point="lara.envs:PendulumEnv")
