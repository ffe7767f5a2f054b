# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara's problems as Gymnasium environments.

``import lara.envs`` registers every problem of lara's registry as ``lara/<Name>-v0``
(``double-integrator`` -> ``lara/DoubleIntegrator-v0``) and every other preset of it as
``lara/<Name><Preset>-v0`` (``lara/PendulumGymnasiumV1-v0``: space-, dtype- and
transition-identical to Gymnasium's Pendulum-v1); each spec's ``max_episode_steps`` is its
instance's time limit. Keyword arguments of ``gymnasium.make`` are the problem's parameters
(``lara show <problem>``); one that changes the time limit wants a matching
``max_episode_steps`` (the spec's applies otherwise). ``gymnasium.make_vec(id, num_envs=N)``
steps N copies in one C++ call (``VectorEnv``). Dynamics, start states, rewards,
termination and time limits are the C++ problem's own; seeding goes through
``reset(seed=...)``. Problems whose instance depends on the seed (a generated world) get a new
instance at every seeded reset unless their parameters fix it. ``render_mode="rgb_array"``
draws a small picture with NumPy for the problems that have a drawing here.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Optional, Tuple

import numpy as np

from lara import _core
from lara._optional import require

gymnasium = require("gymnasium", "lara.envs")
from gymnasium import spaces  # noqa: E402  (after the check that names the extra)

from lara.registry import make_problem

__all__ = ["LaraEnv", "VectorEnv", "environment_id"]


def environment_id(problem: str, preset: str = "") -> str:
    """The Gymnasium id of a lara problem: ``double-integrator`` -> ``lara/DoubleIntegrator-v0``;
    with a preset, the CamelCase of its name follows (``lara/PendulumGymnasiumV1-v0``)."""
    camel = "".join(part.capitalize() for part in problem.split("-"))
    return f"lara/{camel}{preset}-v0"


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


def _draw_integrator(env: "LaraEnv") -> np.ndarray:
    img = _canvas(60, 240)
    img[40, 20:221] = 0  # the scale, |y| <= 5 (five noise deviations at the default noise)
    y = float(env.environment.state[0])
    x = int(round(120 + 20 * float(np.clip(y, -5.5, 5.5))))
    img[25:40, max(x - 6, 0):min(x + 6, 240)] = (200, 40, 40)
    img[20:45, 120] = (0, 120, 0)  # the target, y = 0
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


def _draw_rover_world(env: "LaraEnv", mission: bool = False) -> np.ndarray:
    """The terrain from above: obstacles grey, the rover red; the goal green, or for a mission
    (``mission``) the sites orange (while they may hold the rock) and the base green."""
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
    if mission:
        disc(layout.base.center, layout.base.radius, (120, 200, 120))
        for site in layout.sites:
            disc(site.center, site.radius, (230, 150, 30))
    else:
        disc(layout.goal, 0.5, (0, 160, 0))
    disc(world.state[:2], world.params.rover.radius, (200, 40, 40))
    return img


# Pictures for the problems that have one (presentation only: the problems themselves, their
# parameters and their registration all come from the registry).
_DRAWINGS: Dict[str, Callable[["LaraEnv"], np.ndarray]] = {
    "double-integrator": _draw_double_integrator,
    "double-integrator-unknown-mass": _draw_double_integrator,
    "integrator-unknown-gain": _draw_integrator,
    "mars-rover": lambda env: _draw_rover_world(env, mission=True),
    "pendulum": _draw_pendulum,
    "rover-navigation": _draw_rover_world,
}


def _box(low, high, dtype) -> "spaces.Box":
    return spaces.Box(np.asarray(low, dtype=dtype), np.asarray(high, dtype=dtype), dtype=dtype)


class LaraEnv(gymnasium.Env):
    """A registered lara problem as a Gymnasium environment (see the module docstring).

    Observation: the problem's sensation as float32, in a Box of the bounds no observation
    leaves; action: the action box (float32), clipped into it as lara's episode loop clips.
    Each step is one C++ call: the simulator, and the task's reward, termination and
    truncation. ``reset(options={"state": x})`` starts at x. The true state is
    ``env.unwrapped.environment.state``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, problem: str, render_mode: Optional[str] = None, **params: Any):
        if render_mode is not None and (render_mode not in self.metadata["render_modes"] or problem not in _DRAWINGS):
            modes = self.metadata["render_modes"] if problem in _DRAWINGS else []
            raise ValueError(f"render_mode must be one of {modes} or None for '{problem}', got {render_mode!r}")
        self.problem = problem
        self._params = params
        self._build(0)
        actions = self._scenario.environment.action_space
        self.action_space = _box(actions.low, actions.high, np.float32)
        self.observation_space = _box(self._scenario.observation_low, self._scenario.observation_high, np.float32)
        self.render_mode = render_mode

    def _build(self, seed: int) -> None:
        self._scenario = make_problem(self.problem, seed=seed, **self._params)
        self._core = _core._GymCore(self._scenario)

    @property
    def scenario(self) -> "_core.Scenario":
        """The lara problem instance being stepped."""
        return self._scenario

    @property
    def environment(self) -> "_core.Environment":
        """The lara environment (e.g. the RoverWorld, with its layout)."""
        return self._scenario.environment

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"state"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; the only option is 'state'")
        draw = self.np_random.integers
        if self._scenario.seeded:
            self._build(int(draw(0, 2**62)))
        start, noise = int(draw(0, 2**62)), int(draw(0, 2**62))
        if "state" in options:
            return self._core.reset_to(np.asarray(options["state"], dtype=np.float64), noise), {}
        return self._core.reset(start, noise), {}

    def step(self, action) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        obs, reward, terminated, truncated = self._core.step(action)
        return obs, reward, terminated, truncated, {}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return _DRAWINGS[self.problem](self)


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of a registered lara problem stepped in one C++ call (the GIL
    released), with Gymnasium's next-step autoreset: a sub-environment that terminated or was
    truncated is reset by the following ``step`` (its action ignored, reward 0, both flags
    false). It gives the same numbers as ``SyncVectorEnv`` over ``LaraEnv`` copies with the
    same seeds (sub-environment i draws from its own generator, seeded ``seed + i``).
    ``gymnasium.make_vec("lara/<Name>-v0", num_envs=N)`` makes one.
    """

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, problem: str, num_envs: int = 1, max_episode_steps: Optional[int] = None, **params: Any):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        self.problem = problem
        self.num_envs = int(num_envs)
        self._params = params
        self._scenarios = [make_problem(problem, seed=0, **params) for _ in range(self.num_envs)]
        self._core = _core._VectorCore(list(self._scenarios))
        if max_episode_steps is not None:
            self._core.set_max_steps(int(max_episode_steps))
        first = self._scenarios[0]
        actions = first.environment.action_space
        self.single_action_space = _box(actions.low, actions.high, np.float32)
        self.single_observation_space = _box(first.observation_low, first.observation_high, np.float32)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self._generators = [gymnasium.utils.seeding.np_random(None)[0] for _ in range(self.num_envs)]

    def _seeds(self, which) -> np.ndarray:
        """(start, noise) seeds of the sub-environments in `which` (zeros elsewhere), drawn as
        LaraEnv.reset draws them (rebuilding problems whose instance depends on the seed)."""
        seeds = np.zeros((self.num_envs, 2), dtype=np.uint64)
        if len(which):
            for i in which:
                draw = self._generators[i].integers
                if self._scenarios[i].seeded:
                    self._scenarios[i] = make_problem(self.problem, seed=int(draw(0, 2**62)), **self._params)
                    self._core.replace(int(i), self._scenarios[i], self._scenarios[i])
                seeds[i, 0], seeds[i, 1] = int(draw(0, 2**62)), int(draw(0, 2**62))
        return seeds

    def reset(self, *, seed=None, options: Optional[Dict[str, Any]] = None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or a list of {self.num_envs} seeds, got {len(seeds)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; the only option is 'reset_mask'")
        which = range(self.num_envs) if mask is None else np.flatnonzero(mask)
        for i in which:
            if seeds[i] is not None:  # as Env.reset(seed=s): a new generator; None keeps the current one
                self._generators[i] = gymnasium.utils.seeding.np_random(seeds[i])[0]
        return self._core.reset(self._seeds(which), mask), {}

    def step(self, actions):
        core = self._core
        if core.pending:
            obs, rewards, terminated, truncated = core.step(actions, self._seeds(np.flatnonzero(core.autoreset())))
        else:
            obs, rewards, terminated, truncated = core.step(actions)
        return obs, rewards, terminated, truncated, {}


def _register() -> None:
    """One id per problem (its default preset) and one per other preset, each with the time limit
    of its instance as max_episode_steps and, where an exact optimum is known analytically (the
    LQR), 1.5 times its cost as the reward threshold (the thesis's target for learners)."""
    for entry in _core.registry()["problems"]:
        if entry["family"]:  # gymnasium:<id> problems are Gymnasium's own environments already
            continue
        name = entry["name"]
        presets = entry["presets"] or [None]
        for i, preset in enumerate(presets):
            kwargs: Dict[str, Any] = {"problem": name}
            suffix = ""
            if i > 0:
                kwargs["preset"] = preset
                suffix = "".join(part.capitalize() for part in preset.split("-"))
            scenario = make_problem(name, **{k: v for k, v in kwargs.items() if k != "problem"})
            threshold = None
            if scenario.reference == "lqr":
                threshold = -1.5 * _core.reference_cost(scenario)
            gymnasium.register(id=environment_id(name, suffix), entry_point="lara.envs:LaraEnv",
                               vector_entry_point="lara.envs:VectorEnv", kwargs=kwargs,
                               max_episode_steps=scenario.task.time_limit, reward_threshold=threshold)


_register()
