# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Any Gymnasium environment with Box observations and Box actions as a lara environment and
task, for every lara agent and for lara's episode loop.

``lara.from_gymnasium(env)`` adapts an environment object; the problem family
``gymnasium:<id>`` (``problem.name = "gymnasium:Pendulum-v1"`` in an experiment file, or
``lara.make_problem("gymnasium:Pendulum-v1", kwargs={...})``) makes one with ``gymnasium.make``
and adapts it, so the experiment runner, the command line and the registry's agents take it.

How the two protocols meet:

* lara's state and sensation are the environment's observation (float64); the state space is
  the observation space's bounds, or ``observation_low`` / ``observation_high`` when given (a
  whole vector each; needed where the space is unbounded: approximators tile a bounded box);
* a trial starts with ``env.reset(seed=s)``, ``s`` drawn from the trial's start generator, so
  the same lara seed gives the same trials;
* the reward, termination and truncation of a step are the environment's; lara's time limit
  is ``time_limit`` or the environment's ``max_episode_steps``; terminated bootstraps 0,
  truncated bootstraps, as for lara's own problems;
* actions are clamped into the action box by lara's loop and handed over in the action space's
  dtype.

A Gymnasium environment has no model lara can query, so agents that need one (lookahead with a
known model, LQR, dynamic programming, the dual-control agents) do not act in these problems;
the learners do (``lara.agent_names(scenario)`` lists them).
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple

import numpy as np

from lara import _core
from lara._optional import require

__all__ = ["GymnasiumProblem", "from_gymnasium", "gymnasium_version", "evaluate_vector"]

# The registry's limit on time_limit; used when neither the file nor the environment sets one.
_NO_LIMIT = 100_000_000


def gymnasium_version() -> str:
    """The installed Gymnasium's version (recorded in every gymnasium problem's manifest)."""
    gymnasium = require("gymnasium", "gymnasium:<id> problems")
    return gymnasium.__version__


def _bounds(space, given: Optional[Sequence[float]], which: str, where: str) -> np.ndarray:
    own = np.asarray(getattr(space, which), dtype=np.float64).reshape(-1)
    if given is None or len(given) == 0:
        out = own.copy()
    else:
        out = np.asarray(given, dtype=np.float64).reshape(-1)
        if out.shape != own.shape:
            raise ValueError(f"observation_{which} must have {own.size} entries (the observation space's), "
                             f"got {out.size}")
        if not np.all(np.isfinite(out)):
            bad = int(np.flatnonzero(~np.isfinite(out))[0])
            raise ValueError(f"observation_{which}[{bad}] must be finite, got {out[bad]}")
    missing = np.flatnonzero(~np.isfinite(out))
    if missing.size:
        i = int(missing[0])
        raise ValueError(f"{where}: the observation space's {which}[{i}] is {out[i]}; lara's approximators need "
                         f"a bounded box: give observation_{which} (problem.observation_{which} in an experiment "
                         f"file), {own.size} finite entries")
    return out


def _own_limit(env, gymnasium) -> Optional[int]:
    """The environment's step limit: its spec's max_episode_steps, or a TimeLimit wrapper's."""
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None)
    layer = env
    while not limit and layer is not None:
        if isinstance(layer, gymnasium.wrappers.TimeLimit):
            limit = layer._max_episode_steps
        layer = getattr(layer, "env", None)
    return int(limit) if limit else None


class _Shared:
    """The wrapped environment and its last step, shared by the environment and task halves."""

    def __init__(self, env, action_dtype, dim: int):
        self.env = env
        self.action_dtype = action_dtype
        self.obs = np.zeros(dim)
        self.reward, self.terminated, self.truncated = 0.0, False, False

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self.env.reset(seed=seed)
        self.obs = np.asarray(obs, dtype=np.float64).reshape(-1)
        self.reward, self.terminated, self.truncated = 0.0, False, False
        return self.obs

    def step(self, u) -> np.ndarray:
        obs, reward, terminated, truncated, _ = self.env.step(np.asarray(u, dtype=self.action_dtype))
        self.obs = np.asarray(obs, dtype=np.float64).reshape(-1)
        self.reward, self.terminated, self.truncated = float(reward), bool(terminated), bool(truncated)
        return self.obs


class GymnasiumProblem:
    """A Gymnasium environment as lara's environment and task (see the module's docstring).

    ``scenario`` is what the registry's agents are built for (``lara.make_agent("sarsa",
    p.scenario)``); ``environment`` and ``task`` are its PythonEnvironment and PythonTask over
    the one wrapped environment: use them together (``lara.run_episode(p.environment, p.task,
    agent, seed=...)``), one problem per thread."""

    def __init__(self, env, *, observation_low: Optional[Sequence[float]] = None,
                 observation_high: Optional[Sequence[float]] = None, time_limit: Optional[int] = None):
        gymnasium = require("gymnasium", "lara.from_gymnasium")
        spaces = gymnasium.spaces
        self.name = getattr(getattr(env, "spec", None), "id", None) or type(env).__name__
        if isinstance(env, gymnasium.vector.VectorEnv):
            raise TypeError(f"{self.name}: a vector environment; lara adapts one environment (a trial is one "
                            "episode, and a learner's eligibility traces follow it): adapt gymnasium.make(id), and "
                            "evaluate on the vector environment with lara.evaluate_vector or Learner.evaluate(env=...)")
        for attr in ("observation_space", "action_space"):
            space = getattr(env, attr, None)
            if not isinstance(space, spaces.Box) or len(space.shape) != 1:
                raise TypeError(f"{self.name}: lara adapts environments whose {attr} is a 1-D gymnasium.spaces.Box, "
                                f"got {space!r}")
        low = _bounds(env.observation_space, observation_low, "low", self.name)
        high = _bounds(env.observation_space, observation_high, "high", self.name)
        if not np.all(low < high):
            i = int(np.flatnonzero(~(low < high))[0])
            raise ValueError(f"{self.name}: observation_low[{i}] = {low[i]} must be below observation_high[{i}] = "
                             f"{high[i]}")
        a = env.action_space
        a_low, a_high = np.asarray(a.low, dtype=np.float64), np.asarray(a.high, dtype=np.float64)
        if not (np.all(np.isfinite(a_low)) and np.all(np.isfinite(a_high))):
            raise ValueError(f"{self.name}: the action space must be bounded (lara's searches cover the action box), "
                             f"got low {a_low} and high {a_high}")
        if time_limit is None or time_limit == 0:
            time_limit = _own_limit(env, gymnasium) or _NO_LIMIT
        if not 1 <= int(time_limit) <= _NO_LIMIT:
            raise ValueError(f"time_limit must be in [1, {_NO_LIMIT}], got {time_limit}")
        self.env = env
        self.state_space = _core.BoxSpace(low, high)
        self.action_space = _core.BoxSpace(a_low, a_high)
        self.time_limit = int(time_limit)
        self.decision_interval = float(getattr(env.unwrapped, "dt", 1.0) or 1.0)
        shared = _Shared(env, a.dtype, low.size)
        self._halves = (_Environment(self, shared), _Task(self, shared))
        self._scenario = None

    @property
    def scenario(self) -> "_core.Scenario":
        """The Scenario over the two halves (made when first asked)."""
        if self._scenario is None:
            self._scenario = _core._python_scenario(
                *self._halves, f"gymnasium:{self.name}",
                f"gymnasium:{self.name} starts only where its reset(seed=...) puts it")
        return self._scenario

    @property
    def environment(self) -> "_core.Environment":
        return self.scenario.environment

    @property
    def task(self) -> "_core.Task":
        return self.scenario.task

    def close(self) -> None:
        self.env.close()

    def __repr__(self) -> str:
        return f"GymnasiumProblem({self.name}, time_limit={self.time_limit})"


class _Environment:
    """lara's environment protocol (lara.PythonEnvironment) over a wrapped environment."""

    def __init__(self, problem: GymnasiumProblem, shared: _Shared):
        self._shared = shared
        self.state_space = problem.state_space
        self.action_space = problem.action_space
        self.decision_interval = problem.decision_interval

    @property
    def env(self):
        """The wrapped Gymnasium environment."""
        return self._shared.env

    def reset(self, x) -> None:
        # The trial's start was drawn by the task (env.reset with a seed); x is that observation.
        if not np.array_equal(np.asarray(x, dtype=np.float64), self._shared.obs):
            raise ValueError("a Gymnasium environment starts where its reset(seed=...) puts it; it cannot be set "
                             "to a given state")

    def step(self, u) -> np.ndarray:
        return self._shared.step(u)


class _Task:
    """lara's task protocol (lara.PythonTask): the environment's reward, termination and truncation."""

    def __init__(self, problem: GymnasiumProblem, shared: _Shared):
        self._shared = shared
        self.time_limit = problem.time_limit

    def initial_state(self, rng) -> np.ndarray:
        return self._shared.reset(int(rng.next_u64() >> 1))

    def reward(self, x, u, x_next) -> float:
        return self._shared.reward

    def is_terminal(self, x_next) -> bool:
        return self._shared.terminated

    def is_truncated(self, x_next) -> bool:
        return self._shared.truncated


def from_gymnasium(env, *, observation_low: Optional[Sequence[float]] = None,
                   observation_high: Optional[Sequence[float]] = None,
                   time_limit: Optional[int] = None) -> GymnasiumProblem:
    """Adapts a ``gymnasium.Env`` with 1-D Box observation and action spaces (see
    GymnasiumProblem). Unbounded observation entries need ``observation_low`` /
    ``observation_high`` (ValueError naming the entry otherwise)."""
    return GymnasiumProblem(env, observation_low=observation_low, observation_high=observation_high,
                            time_limit=time_limit)


def evaluate_vector(policy: Callable[[np.ndarray], np.ndarray], envs, episodes: int, *, seed: int,
                    time_limit: Optional[int] = None) -> np.ndarray:
    """The returns of `episodes` episodes of a Gymnasium vector environment, its sub-environments
    stepped together: `policy` maps the (num_envs, d) observations (float64) to (num_envs, m)
    actions at every step.

    Sub-environment i runs (episodes + i) // num_envs of them, so short episodes are not
    over-represented; the returns come in that order (sub-environment 0's first). ``reset(seed=seed)``
    starts sub-environment i at seed + i, and each later episode starts where that sub-environment's
    own generator puts it, whichever autoreset mode the vector environment has: lara resets an
    ended sub-environment itself (``reset_mask``) unless the environment did so in the same step.
    An episode also ends after `time_limit` steps when given (the sub-environments' own limits
    apply in any case)."""
    gymnasium = require("gymnasium", "lara.evaluate_vector")
    if not isinstance(envs, gymnasium.vector.VectorEnv):
        raise TypeError(f"evaluate_vector needs a gymnasium.vector.VectorEnv, got {type(envs).__name__}")
    if int(episodes) < 0:
        raise ValueError(f"episodes must be >= 0, got {episodes}")
    if time_limit is not None and int(time_limit) < 1:
        raise ValueError(f"time_limit must be >= 1, got {time_limit}")
    n = int(envs.num_envs)
    mode = envs.metadata.get("autoreset_mode", gymnasium.vector.AutoresetMode.NEXT_STEP)
    same_step = mode == gymnasium.vector.AutoresetMode.SAME_STEP
    targets = np.array([(int(episodes) + i) // n for i in range(n)])
    returns = [[] for _ in range(n)]
    total, length = np.zeros(n), np.zeros(n, dtype=np.int64)
    action_dtype = envs.single_action_space.dtype
    obs, _ = envs.reset(seed=int(seed))
    while any(len(r) < k for r, k in zip(returns, targets)):
        u = np.asarray(policy(np.asarray(obs, dtype=np.float64).reshape(n, -1)), dtype=np.float64)
        u = np.clip(u, envs.single_action_space.low, envs.single_action_space.high).astype(action_dtype)
        obs, reward, terminated, truncated, _ = envs.step(u)
        total += np.asarray(reward, dtype=np.float64)
        length += 1
        ended = np.logical_or(terminated, truncated)
        cut = ~ended & (length >= time_limit) if time_limit is not None else np.zeros(n, dtype=bool)
        for i in np.flatnonzero(ended | cut):
            if len(returns[i]) < targets[i]:
                returns[i].append(float(total[i]))
            total[i], length[i] = 0.0, 0
        again = cut | (ended & (not same_step))
        if again.any():
            fresh, _ = envs.reset(options={"reset_mask": again})
            obs = np.where(again[:, None], np.asarray(fresh).reshape(n, -1), np.asarray(obs).reshape(n, -1))
    return np.asarray([x for r in returns for x in r])


def _build(env_id: str, kwargs_json: str, low, high, time_limit: int, seed: int) -> Tuple[Any, Any]:
    """The problem family gymnasium:<id> (python/src/bind_gymnasium.cpp): gymnasium.make(id,
    **kwargs), adapted; returns the environment and task protocol objects. `seed` (the
    instance's) is unused: every trial seeds the environment's reset."""
    gymnasium = require("gymnasium", "gymnasium:<id> problems")
    kwargs: Mapping[str, Any] = json.loads(kwargs_json)
    try:
        env = gymnasium.make(env_id, **kwargs)
    except gymnasium.error.Error as e:
        raise ValueError(f"problem 'gymnasium:{env_id}': {e}") from None
    problem = GymnasiumProblem(env, observation_low=low, observation_high=high, time_limit=time_limit)
    return problem._halves  # the C++ side wraps them in its own scenario
