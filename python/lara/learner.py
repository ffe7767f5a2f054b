# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara's learners on a Gymnasium environment in a few lines::

    import gymnasium, lara
    model = lara.SarsaAgent.for_env(gymnasium.make("Pendulum-v1"), approximator="cmac-skewed", seed=1)
    model.learn(total_steps=20_000)
    action, _ = model.predict(obs)
    model.save("pendulum.lara")
    model = lara.Learner.load("pendulum.lara", gymnasium.make("Pendulum-v1"))

A Learner is a registry agent (``lara show sarsa``) built for the adapted environment
(lara.from_gymnasium) with defaults chosen from its spaces; every agent key can be given as a
keyword and overrides them. Training runs whole episodes through lara's episode loop, the last
one cut at ``total_steps``; episode k of a learner with seed s is the trial of stream k of s, so
a learner built and trained with the same arguments repeats its numbers.
"""

from __future__ import annotations

import os
import pathlib
import pickle
import sys
import tempfile
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from lara import _core
from lara.gymnasium_adapter import GymnasiumProblem, evaluate_vector
from lara.registry import make_agent

__all__ = ["Learner", "APPROXIMATORS"]

#: The approximator presets of Learner / SarsaAgent.for_env (a dict gives the table itself).
APPROXIMATORS = ("cmac", "cmac-skewed", "instance-based", "case-based", "lookup-table")

_SAVE_FORMAT = "lara-learner-1"


def _resolution(inputs: int) -> int:
    """Tiles per input of the CMAC presets: finer for few inputs, coarser for many."""
    return {1: 16, 2: 12, 3: 10, 4: 8, 5: 6, 6: 6}.get(inputs, 4)


def _approximator(preset: Union[str, Dict[str, Any]], inputs: int) -> Dict[str, Any]:
    if isinstance(preset, dict):
        return dict(preset)
    if preset not in APPROXIMATORS:
        raise ValueError(f"approximator must be one of {', '.join(APPROXIMATORS)} or a table, got {preset!r}")
    if preset in ("instance-based", "case-based", "lookup-table"):
        return {"kind": preset}
    r = _resolution(inputs)
    table: Dict[str, Any] = {"kind": "cmac", "tilings": 8, "resolution": [r]}
    if 8 * r ** inputs > 1 << 22:  # more tiles than a dense table should hold: hash them
        table.update(storage="hashed", hash_size=1 << 20)
    if preset == "cmac-skewed":  # finer tiles at the middle of every input's bounds
        table["skewing"] = {"kind": "power", "strength": [2.0]}
    return table


def _search(action_dim: int) -> Dict[str, Any]:
    if action_dim <= 3:
        return {"candidates": "grid", "count": {1: 11, 2: 7, 3: 5}[action_dim], "exploration": "epsilon-greedy",
                "epsilon": 0.1}
    return {"candidates": "random", "count": 64, "exploration": "epsilon-greedy", "epsilon": 0.1}


def _merge(base: Dict[str, Any], given: Dict[str, Any]) -> Dict[str, Any]:
    out = dict(base)
    for k, v in given.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


class Learner:
    """A lara agent bound to a Gymnasium environment, trained by steps (see the module docstring).

    ``agent`` is the registry agent's name (``"sarsa"``, or ``"lookahead"`` with a learned model);
    ``approximator`` a preset of APPROXIMATORS or a table; further keywords are the agent's keys
    (``alpha=0.2``, ``search={"count": 21}``) and override the defaults."""

    def __init__(self, env, agent: str = "sarsa", *, approximator: Union[str, Dict[str, Any]] = "cmac",
                 seed: int = 0, observation_low: Optional[Sequence[float]] = None,
                 observation_high: Optional[Sequence[float]] = None, time_limit: Optional[int] = None, **params: Any):
        self.problem = GymnasiumProblem(env, observation_low=observation_low, observation_high=observation_high,
                                        time_limit=time_limit)
        n_obs, n_act = self.problem.state_space.dim, self.problem.action_space.dim
        defaults: Dict[str, Any] = {}
        if agent == "sarsa":
            defaults = {"alpha": 0.3, "gamma": 0.99, "lambda": 0.9, "search": _search(n_act),
                        "approximator": _approximator(approximator, n_obs + n_act)}
        elif agent == "lookahead":
            defaults = {"model": {"kind": "learned"}, "approximator": _approximator(approximator, n_obs)}
        self.agent_name = agent
        self.seed = int(seed)
        self.params = _merge(defaults, params)
        self.agent = make_agent(agent, self.problem.scenario, seed=self.seed, **self.params)
        self._settings = dict(observation_low=observation_low, observation_high=observation_high,
                              time_limit=time_limit)
        self.num_timesteps = 0
        self.episodes = 0
        self.episode_returns: List[float] = []
        self.episode_lengths: List[int] = []

    def learn(self, total_steps: int, *, progress: bool = False) -> "Learner":
        """Trains until `total_steps` environment steps in all (counting earlier calls): whole
        episodes, the last cut at the total. `progress` prints one line every few seconds to
        stderr."""
        if int(total_steps) < 0:
            raise ValueError(f"total_steps must be >= 0, got {total_steps}")
        learning = getattr(self.agent, "learning", None)
        if learning is False:
            self.agent.learning = True
        started = last = time.monotonic()
        while self.num_timesteps < total_steps:
            left = int(total_steps) - self.num_timesteps
            r = _core.run_episode(self.problem.environment, self.problem.task, self.agent, seed=self.seed,
                                  stream=self.episodes + 1, max_steps=min(left, self.problem.time_limit))
            self.num_timesteps += r.steps
            self.episodes += 1
            self.episode_returns.append(-r.cost)
            self.episode_lengths.append(r.steps)
            now = time.monotonic()
            if progress and (now - last >= 5.0 or self.num_timesteps >= total_steps):
                last = now
                recent = self.episode_returns[-10:]
                print(f"lara: {self.num_timesteps}/{int(total_steps)} steps, {self.episodes} episodes, "
                      f"mean return of the last {len(recent)} {np.mean(recent):.2f}, {now - started:.0f} s",
                      file=sys.stderr, flush=True)
        return self

    def predict(self, observation, deterministic: bool = True) -> Tuple[np.ndarray, None]:
        """The greedy action at `observation` (float64, the action space's shape) and None, as
        Stable-Baselines3 returns it; for an (n, d) batch (a vector environment's observations),
        the (n, m) actions. lara's agents explore only while learning, so `deterministic` is
        accepted for compatibility. Breaking ties draws from the agent's generator, so predict
        between learn() calls changes later training."""
        if not hasattr(self.agent, "greedy_action"):
            raise TypeError(f"predict needs an agent with a greedy action (sarsa); {self.agent_name} has none")
        z = np.asarray(observation, dtype=np.float64)
        u, _ = self.agent.greedy_action(z if z.ndim == 2 else z.reshape(-1))  # candidates: inside the box
        return np.asarray(u), None

    def evaluate(self, episodes: int = 10, *, seed: Optional[int] = None, env=None) -> np.ndarray:
        """The returns of `episodes` greedy episodes without learning (learning is switched back
        on after). Their starts come from `seed` (default: the learner's seed + 1), apart from
        the training episodes' streams. `env`, a Gymnasium vector environment of this
        environment, steps its sub-environments together, the agent choosing their actions in
        one call (lara.evaluate_vector; agents with a greedy action only)."""
        if env is not None:
            self._check_vector(env)
        if not hasattr(self.agent, "learning"):
            raise TypeError(f"evaluate needs an agent that can stop learning (sarsa); {self.agent_name} cannot")
        base = self.seed + 1 if seed is None else int(seed)
        was = self.agent.learning
        self.agent.learning = False
        try:
            if env is not None:
                return evaluate_vector(lambda z: self.predict(z)[0], env, episodes, seed=base,
                                       time_limit=self.problem.time_limit)
            out = [-_core.run_episode(self.problem.environment, self.problem.task, self.agent, seed=base,
                                      stream=k + 1).cost for k in range(int(episodes))]
        finally:
            self.agent.learning = was
        return np.asarray(out)

    def _check_vector(self, envs) -> None:
        if not hasattr(self.agent, "greedy_action"):
            raise TypeError(f"evaluating on a vector environment needs an agent with a greedy action (sarsa); "
                            f"{self.agent_name} chooses one environment's action at a time")
        for attr in ("observation_space", "action_space"):
            mine, theirs = getattr(self.problem.env, attr), getattr(envs, "single_" + attr, None)
            if theirs is None or tuple(theirs.shape) != tuple(mine.shape):
                raise ValueError(f"env: its sub-environments' {attr} must have shape {tuple(mine.shape)} "
                                 f"(this learner's), got {theirs!r}")

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the agent, its settings and the counts of steps and episodes to `path`
        (atomically: a temporary file, then a rename)."""
        state = {"format": _SAVE_FORMAT, "agent_name": self.agent_name, "seed": self.seed, "params": self.params,
                 "settings": self._settings, "agent": self.agent, "num_timesteps": self.num_timesteps,
                 "episodes": self.episodes, "episode_returns": self.episode_returns,
                 "episode_lengths": self.episode_lengths}
        target = pathlib.Path(path)
        fd, tmp = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".", prefix=target.name + ".")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: Union[str, os.PathLike], env) -> "Learner":
        """A learner saved by save(), bound to `env` (the same environment id and spaces);
        training continues from its counts."""
        try:
            with open(path, "rb") as f:
                state = pickle.load(f)
        except (pickle.UnpicklingError, EOFError, AttributeError, ValueError) as e:
            raise ValueError(f"{path}: not a saved lara learner ({e})") from None
        if not isinstance(state, dict) or state.get("format") != _SAVE_FORMAT:
            raise ValueError(f"{path}: not a saved lara learner (format {_SAVE_FORMAT} expected)")
        learner = cls(env, state["agent_name"], seed=state["seed"], approximator=state["params"].get("approximator", "cmac"),
                      **state["settings"], **{k: v for k, v in state["params"].items() if k != "approximator"})
        saved = state["agent"]
        if saved.observation_space != learner.agent.observation_space or saved.action_space != learner.agent.action_space:
            raise ValueError(f"{path}: saved for observations {saved.observation_space} and actions "
                             f"{saved.action_space}, not this environment's")
        learner.agent = saved
        for key in ("num_timesteps", "episodes", "episode_returns", "episode_lengths"):
            setattr(learner, key, state[key])
        return learner

    def __repr__(self) -> str:
        return (f"Learner({self.problem.name}, agent={self.agent_name!r}, seed={self.seed}, "
                f"steps={self.num_timesteps}, episodes={self.episodes})")


def _for_env(cls, env, *, approximator: Union[str, Dict[str, Any]] = "cmac", seed: int = 0,
             **params: Any) -> "lara.learner.Learner":
    """A Learner of this agent kind on a Gymnasium environment (lara.Learner)."""
    return Learner(env, "sarsa", approximator=approximator, seed=seed, **params)


_core.SarsaAgent.for_env = classmethod(_for_env)
