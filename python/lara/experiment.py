# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Run trials and experiment files (or dicts) from Python, with the same runner and numbers as
``lara run``; the results are TrialResult and ExperimentResult objects."""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field, fields
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from lara import _core
from lara._optional import require

__all__ = ["ExperimentResult", "TrialResult", "load_results", "run_experiment", "run_trial", "to_toml"]


def _value(v: Any, key: str) -> str:
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):  # numpy arrays and scalars
        v = v.tolist()
    if hasattr(type(v), "__members__") and hasattr(v, "name"):  # a lara enum: its file spelling
        v = v.name.lower().replace("_", "-")
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"{key} must be finite, got {v}")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, key) for x in v) + "]"
    raise ValueError(f"{key}: cannot write a {type(v).__name__} to an experiment file")


def to_toml(config: Mapping[str, Any]) -> str:
    """An experiment dict ({"experiment": {...}, "problem": {...}, ...}) as TOML text."""
    lines: list = []

    def table(prefix: str, t: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in t.items() if not isinstance(v, Mapping)}
        tables = {k: v for k, v in t.items() if isinstance(v, Mapping)}
        if prefix and scalars:
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {_value(v, prefix + '.' + k if prefix else k)}")
        for k, v in tables.items():
            table(f"{prefix}.{k}" if prefix else k, v)

    table("", config)
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class TrialResult:
    """One trial of a registered problem and agent (``run_trial``)."""

    problem: str
    agent: str
    seed: int
    steps: int
    outcome: str                   #: "terminated" or "truncated"
    total_reward: float
    cost: float                    #: minus the total reward (the thesis's cost)
    criterion: float               #: the task's performance criterion of the rewards
    states: Optional[np.ndarray] = field(default=None, repr=False)   #: (steps + 1, state dim), with record=True
    actions: Optional[np.ndarray] = field(default=None, repr=False)  #: (steps, action dim), with record=True

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a dict."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class ExperimentResult:
    """A run of an experiment (``run_experiment``): its folder and, once complete, its tables."""

    name: str
    output_dir: pathlib.Path
    complete: bool
    replications_done: int
    replications_resumed: int
    trials: Any = field(default=None, repr=False)   #: pandas.DataFrame of trials.csv (complete runs)
    summary: Any = field(default=None, repr=False)  #: pandas.DataFrame of summary.csv (complete runs)
    evaluations: Any = field(default=None, repr=False)  #: pandas.DataFrame of evaluations.csv ([evaluation] runs)

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a dict."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def run_trial(problem: str, agent: str = "lqr", *, seed: int = 0, record: bool = False,
              problem_params: Optional[Mapping[str, Any]] = None, agent_params: Optional[Mapping[str, Any]] = None,
              integrator: Optional[str] = None, substeps: Optional[int] = None) -> TrialResult:
    """One trial of registered ``problem`` with registered ``agent`` (their parameters as dicts,
    as for make_problem / make_agent; ``integrator`` and ``substeps`` are shorthands for the
    problem's), as ``lara run PROBLEM --agent AGENT --seed SEED`` runs it; the GIL is released."""
    params = dict(problem_params or {})
    if integrator is not None:
        params["integrator"] = integrator
    if substeps is not None:
        params["substeps"] = substeps
    d = _core._run_trial(problem, to_toml(params), agent, to_toml(dict(agent_params or {})), int(seed), bool(record))
    return TrialResult(**d)


def run_experiment(config: Union[str, pathlib.Path, Mapping[str, Any]], *, trials: Optional[int] = None,
                   replications: Optional[int] = None, seed: Optional[int] = None,
                   out: Optional[Union[str, pathlib.Path]] = None, jobs: int = 0,
                   resume: bool = False) -> ExperimentResult:
    """Validates and runs an experiment (a path to a TOML file, or a dict of its tables) and
    returns its ExperimentResult, with trials.csv and summary.csv as pandas DataFrames when the
    run completed (pandas: ``pip install 'lara[analysis]'``; checked before the run starts).
    Releases the GIL for the whole run. Bad input raises ValueError naming the key (and line,
    for files)."""
    require("pandas", "lara.run_experiment")
    if isinstance(config, Mapping):
        text, source, name = to_toml(config), "<dict>", "experiment"
    else:
        path = pathlib.Path(config)
        if not path.is_file():
            raise ValueError(f"{path}: cannot open the experiment file")
        text, source, name = path.read_text(), str(path), path.stem
    result = _core._run_experiment(text, source, name, trials, replications, seed, str(out or ""), jobs,
                                   bool(resume))
    tables = load_results(result["output_dir"]) if result["complete"] else {}
    return ExperimentResult(name=result["name"], output_dir=pathlib.Path(result["output_dir"]),
                            complete=result["complete"], replications_done=result["replications_done"],
                            replications_resumed=result["replications_resumed"], **tables)


def load_results(results: Union[str, pathlib.Path]) -> Dict[str, Any]:
    """trials.csv and summary.csv of a results folder as pandas DataFrames (``{"trials",
    "summary"}``, and ``"evaluations"`` when the run had greedy evaluation episodes; pandas:
    ``pip install 'lara[analysis]'``)."""
    pd = require("pandas", "lara.load_results")
    folder = pathlib.Path(results)
    out = {"trials": pd.read_csv(folder / "trials.csv"), "summary": pd.read_csv(folder / "summary.csv")}
    if (folder / "evaluations.csv").exists():
        out["evaluations"] = pd.read_csv(folder / "evaluations.csv")
    return out
