# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Run experiment files (or dicts) from Python, with the same runner and numbers as ``lara run``."""

from __future__ import annotations

import math
import pathlib
from typing import Any, Dict, Mapping, Optional, Union

from lara import _core

__all__ = ["run_experiment", "to_toml", "load_results"]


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


def run_experiment(config: Union[str, pathlib.Path, Mapping[str, Any]], *, trials: Optional[int] = None,
                   replications: Optional[int] = None, seed: Optional[int] = None,
                   out: Optional[Union[str, pathlib.Path]] = None, jobs: int = 0,
                   resume: bool = False) -> Dict[str, Any]:
    """Validates and runs an experiment (a path to a TOML file, or a dict of its tables) and
    returns ``{"output_dir", "complete", "replications_done", "replications_resumed", "name",
    "trials", "summary"}``, the last two as pandas DataFrames when pandas is installed (else
    lists of dicts). Releases the GIL for the whole run. Bad input raises ValueError naming the
    key (and line, for files)."""
    if isinstance(config, Mapping):
        text, source, name = to_toml(config), "<dict>", "experiment"
    else:
        path = pathlib.Path(config)
        if not path.is_file():
            raise ValueError(f"{path}: cannot open the experiment file")
        text, source, name = path.read_text(), str(path), path.stem
    result = _core._run_experiment(text, source, name, trials or 0, replications or 0,
                                   -1 if seed is None else int(seed), str(out or ""), int(jobs), bool(resume))
    if result["complete"]:
        result.update(load_results(result["output_dir"]))
    return result


def load_results(results: Union[str, pathlib.Path]) -> Dict[str, Any]:
    """trials.csv and summary.csv of a results folder, as DataFrames (or lists of dicts)."""
    folder = pathlib.Path(results)
    try:
        import pandas as pd
        return {"trials": pd.read_csv(folder / "trials.csv"), "summary": pd.read_csv(folder / "summary.csv")}
    except ImportError:  # pragma: no cover - pandas is optional
        import csv
        out = {}
        for key in ("trials", "summary"):
            with open(folder / f"{key}.csv", newline="") as f:
                out[key] = list(csv.DictReader(f))
        return out
