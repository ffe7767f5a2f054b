# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Problems and agents by name, from lara's registries.

The parameters are keywords with the names, defaults, ranges and units that ``lara show NAME``
prints (the one description of each parameter, in the C++ library); nested tables are dicts::

    scenario = lara.make_problem("pendulum", preset="doya", max_torque=4.0)
    agent = lara.make_agent("sarsa", scenario, seed=1, alpha=0.3,
                            approximator={"kind": "cmac", "resolution": [8, 8, 4]})

A key no parameter reads, a wrong type or a value out of range raises ValueError naming it.
"""

from __future__ import annotations

from typing import Any, Dict, List

from lara import _core
from lara.experiment import to_toml

__all__ = ["make_problem", "make_agent", "entries", "describe"]


def make_problem(name: str, *, seed: int = 0, **params: Any) -> "_core.Scenario":
    """A problem instance (environment, task and what it offers agents) of registered problem
    ``name``; ``seed`` draws instances that depend on it (a generated world)."""
    return _core._make_problem(name, to_toml(params), int(seed))


def make_agent(name: str, scenario: "_core.Scenario", *, seed: int = 0, **params: Any) -> "_core.Agent":
    """Registered agent ``name`` built for ``scenario``; ``seed`` seeds its own random streams.
    ``perception={"kind": ..., ...}`` puts a perception function in front of it."""
    return _core._make_agent(name, scenario, to_toml(params), int(seed))


def entries() -> Dict[str, List[Dict[str, Any]]]:
    """Every registered problem, agent, approximator and perception function with its
    parameters: ``{"problems": [{"name", "description", "params": [...], "presets", "metrics"}],
    "agents": [...], "approximators": [...], "perceptions": [...], "sensor": [...], "skewing":
    [...]}``; each parameter is ``{"key", "type", "default", "range", "unit", "doc"}``."""
    return _core.registry()


def describe(name: str) -> Dict[str, Any]:
    """The registry entry called ``name`` (a problem, agent, approximator or perception
    function) with its parameters; KeyError listing the names otherwise."""
    found = entries()
    for kind in ("problems", "agents", "approximators", "perceptions"):
        for entry in found[kind]:
            if entry["name"] == name:
                return dict(entry, kind=kind[:-1])
    known = sorted(e["name"] for kind in ("problems", "agents", "approximators", "perceptions") for e in found[kind])
    raise KeyError(f"no registered problem, agent, approximator or perception function '{name}'; known: {', '.join(known)}")
