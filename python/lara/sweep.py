# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Sweeps (thesis ch. 8): a factorial design over experiment-file keys, replicated at seeds,
run by local worker processes or on a Ray cluster into a SQLite store that survives
interruption, then analysed by :mod:`lara.analysis`.

A sweep file (TOML) names a base experiment file, the factors and their levels, the design,
the replications and the responses::

    [sweep]
    name = "chapter4-double-integrator"
    base = "double-integrator-cmac.toml"   # relative to the sweep file
    design = "full"                        # "full", "fractional" (generators) or "gsd" (reduction)
    replications = 10                      # run r uses seed first_seed + r
    first_seed = 100
    retries = 1                            # a failed run is tried again this many times

    [[factor]]                             # levels as values of one key ...
    name = "alpha"
    key = "agent.alpha"
    levels = [0.1, 0.3]

    [[factor]]                             # ... or as named tables of settings (dotted keys)
    name = "start"
    role = "environment"                   # "design" (default) or "environment"
    [factor.levels.fixed]
    "problem.random_start" = false
    [factor.levels.random]
    "problem.random_start" = true

    [[rule]]                               # settings for combinations of levels, after the factors'
    when = { alpha = "0.3", start = "random" }
    set = { "agent.lambda" = 0.9 }

    [[response]]                           # a per-trial column of trials.csv over a window
    name = "maturity_cost"
    metric = "cost"                        # also "terminated" / "truncated": 1 for that outcome
    trials = [41, 50]
    statistic = "mean"                     # mean, median, sum, min, max, first, last
    phase = "maturity"
    better = "lower"                       # or "higher" (the robustness table's worst case)
    transform = "none"                     # or "log" (model the log: effects that multiply)

    [analysis]
    max_order = 2                          # interactions among candidate terms
    select = "cp"                          # or "adj_r2"
    profiles = ["cost"]                    # per-trial metrics drawn as learning profiles

The store keeps one row per run, keyed by the SHA-256 of the run's resolved configuration (every
key with the value used, as the runner resolves it) and seed, written in one transaction after
the run; per-trial metrics are stored, so responses are computed when the store is read.
"""

from __future__ import annotations

import concurrent.futures as futures
import csv
import hashlib
import json
import math
import multiprocessing
import os
import pathlib
import sqlite3
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from lara._optional import require
from lara.experiment import _value, to_toml

__all__ = ["Level", "Response", "Rule", "Run", "Store", "Sweep", "SweepError", "SweepFactor", "analyze", "export",
           "load_sweep", "main", "run", "runs_frame", "status", "study", "trials_frame"]

DESIGNS = ("full", "fractional", "gsd")
STATISTICS = ("mean", "median", "sum", "min", "max", "first", "last")
OUTCOME_METRICS = ("terminated", "truncated")
SCHEMA_VERSION = 1


class SweepError(ValueError):
    """A malformed sweep file or store, or a sweep that cannot run; the message names the field."""


@dataclass(frozen=True)
class Level:
    """One level of a factor: its label and the experiment keys it sets (dotted paths)."""

    label: str
    settings: Tuple[Tuple[str, Any], ...]


@dataclass(frozen=True)
class SweepFactor:
    name: str
    role: str  #: "design" or "environment"
    levels: Tuple[Level, ...]

    @property
    def labels(self) -> Tuple[str, ...]:
        return tuple(level.label for level in self.levels)


@dataclass(frozen=True)
class Rule:
    """Settings applied to the points whose levels match every entry of `when`."""

    when: Tuple[Tuple[str, str], ...]
    settings: Tuple[Tuple[str, Any], ...]


@dataclass(frozen=True)
class Response:
    """A response: `statistic` of the per-trial `metric` over trials first..last (1-based)."""

    name: str
    metric: str
    first: int
    last: int
    statistic: str = "mean"
    phase: str = ""
    better: str = "lower"  #: "lower" (a cost) or "higher" (a reward, a success count)
    transform: str = "none"  #: "log": the natural log of the statistic (for effects that multiply)

    @property
    def description(self) -> str:
        text = f"{self.statistic} {self.metric} over trials {self.first}-{self.last}"
        return f"log of the {text}" if self.transform == "log" else text


@dataclass(frozen=True)
class Run:
    """One run of a sweep: design point, replication, seed and the experiment it runs."""

    key: str
    point: int
    replication: int
    seed: int
    levels: Tuple[Tuple[str, str], ...]  #: (factor, level label)
    config: Dict[str, Any] = field(repr=False, hash=False, compare=False)  #: the experiment's tables

    def task(self) -> Tuple[str, str, int]:
        return self.key, to_toml(self.config), self.seed


@dataclass(frozen=True)
class Sweep:
    """A loaded sweep file."""

    name: str
    path: pathlib.Path
    base: Dict[str, Any] = field(repr=False)
    design: str
    generators: str
    reduction: int
    replications: int
    first_seed: int
    retries: int
    trials: int
    factors: Tuple[SweepFactor, ...]
    rules: Tuple[Rule, ...]
    responses: Tuple[Response, ...]
    max_order: int = 2
    select: str = "cp"
    profiles: Tuple[str, ...] = ()

    def points(self) -> List[Tuple[Tuple[str, str], ...]]:
        """The design's points, as (factor, level label) pairs, in the design's order."""
        doe = require("pyDOE3", "a sweep's design")
        counts = [len(f.levels) for f in self.factors]
        if self.design == "full":
            rows = [[int(x) for x in row] for row in doe.fullfact(counts)]
        elif self.design == "fractional":
            rows = [[0 if x < 0 else 1 for x in row] for row in doe.fracfact(self.generators)]
        else:
            rows = [[int(x) for x in row] for row in doe.gsd(counts, self.reduction)]
        return [tuple((f.name, f.levels[i].label) for f, i in zip(self.factors, row)) for row in rows]

    def runs(self) -> List[Run]:
        """Every run of the sweep (points x replications), with its key; validates each
        experiment with the runner's own checks before anything runs."""
        out: List[Run] = []
        for p, levels in enumerate(self.points()):
            config = self.experiment(levels)
            resolved = _resolved(config, f"{self.path}: point {p} ({_describe(levels)})")
            for r in range(self.replications):
                seed = self.first_seed + r
                out.append(Run(_key(resolved, seed), p, r, seed, levels, config))
        return out

    def experiment(self, levels: Sequence[Tuple[str, str]]) -> Dict[str, Any]:
        """The experiment tables of one point: the base, then the factors' levels, then the
        rules that match, in file order; one replication, no [output] table."""
        config = json.loads(json.dumps(self.base))  # a deep copy
        config.pop("output", None)
        chosen = dict(levels)
        for f in self.factors:
            level = next(level for level in f.levels if level.label == chosen[f.name])
            for key, value in level.settings:
                _set(config, key, value)
        for rule in self.rules:
            if all(chosen.get(k) == v for k, v in rule.when):
                for key, value in rule.settings:
                    _set(config, key, value)
        exp = config.setdefault("experiment", {})
        exp["replications"] = 1
        exp["trials"] = self.trials
        exp.pop("seed", None)
        return config


def _describe(levels: Sequence[Tuple[str, str]]) -> str:
    return ", ".join(f"{k}={v}" for k, v in levels)


def _set(config: Dict[str, Any], dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    table = config
    for part in parts[:-1]:
        nxt = table.setdefault(part, {})
        if not isinstance(nxt, dict):
            raise SweepError(f"setting '{dotted}': '{part}' is a value, not a table")
        table = nxt
    table[parts[-1]] = json.loads(json.dumps(value))


def _resolved(config: Mapping[str, Any], where: str) -> Dict[str, Any]:
    """The runner's resolved configuration of an experiment (every key with the value used),
    without what does not change the numbers: its name, its output table and its seed."""
    from lara import _core

    try:
        resolved = json.loads(_core._resolve_experiment(to_toml(config), where, "run", None, 1, None))
    except ValueError as e:
        raise SweepError(f"{where}: {e}") from None
    for key in ("name", "seed"):
        resolved.get("experiment", {}).pop(key, None)
    resolved.pop("output", None)
    return resolved


def _key(resolved: Mapping[str, Any], seed: int) -> str:
    text = json.dumps({"config": resolved, "seed": int(seed)}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def run_key(config: Mapping[str, Any], seed: int, where: str = "<sweep>") -> str:
    """The store key of a run: the SHA-256 of its resolved configuration (as the runner
    resolves it, defaults included; not the experiment's name, output folder or seed) and seed."""
    return _key(_resolved(config, where), seed)


# --- the sweep file ----------------------------------------------------------------------------

def _toml():
    try:
        import tomllib
        return tomllib
    except ImportError:  # Python < 3.11
        return require("tomli", "reading sweep files")


def _label(value: Any, where: str) -> str:
    if isinstance(value, str):
        return value
    try:
        return _value(value, where)
    except ValueError as e:
        raise SweepError(f"{where}: {e}") from None


def _int(table: Mapping[str, Any], key: str, where: str, default: int, low: int, high: int) -> int:
    v = table.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
        raise SweepError(f"{where}.{key}: expected an integer in [{low}, {high}], got {v!r}")
    return v


def _settings(table: Any, where: str) -> Tuple[Tuple[str, Any], ...]:
    if not isinstance(table, Mapping):
        raise SweepError(f"{where}: expected a table of dotted experiment keys, got {table!r}")
    for k, v in table.items():
        if not k or any(not part for part in k.split(".")):
            raise SweepError(f"{where}: '{k}' is not a dotted experiment key")
        if isinstance(v, float) and not math.isfinite(v):
            raise SweepError(f"{where}.{k}: must be finite, got {v}")
    return tuple(table.items())


def _check_keys(table: Mapping[str, Any], allowed: Iterable[str], where: str) -> None:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise SweepError(f"{where}: unknown key '{unknown[0]}' (known: {', '.join(sorted(allowed))})")


def load_sweep(path: "str | os.PathLike[str]") -> Sweep:
    """Reads and checks a sweep file; a SweepError names the file and field of any fault."""
    path = pathlib.Path(path)
    try:
        doc = _toml().loads(path.read_text())
    except OSError as e:
        raise SweepError(f"{path}: cannot read the sweep file ({e.strerror})") from None
    except _toml().TOMLDecodeError as e:
        raise SweepError(f"{path}: not valid TOML: {e}") from None
    f = str(path)
    _check_keys(doc, ("sweep", "factor", "rule", "response", "analysis"), f)
    head = doc.get("sweep")
    if not isinstance(head, Mapping):
        raise SweepError(f"{f}: the [sweep] table is missing")
    _check_keys(head, ("name", "base", "design", "generators", "reduction", "replications", "first_seed",
                       "retries", "trials"), f"{f}: sweep")
    name = head.get("name", path.stem)
    if not isinstance(name, str) or not name or any(c in name for c in "/\\") or name.startswith("."):
        raise SweepError(f"{f}: sweep.name: expected a file-name-safe text, got {name!r}")
    if not isinstance(head.get("base"), str):
        raise SweepError(f"{f}: sweep.base: expected the path of an experiment file, got {head.get('base')!r}")
    base_path = (path.parent / head["base"]).resolve()
    try:
        base = _toml().loads(base_path.read_text())
    except OSError as e:
        raise SweepError(f"{f}: sweep.base: cannot read '{base_path}' ({e.strerror})") from None
    except _toml().TOMLDecodeError as e:
        raise SweepError(f"{f}: sweep.base: '{base_path}' is not valid TOML: {e}") from None
    design = head.get("design", "full")
    if design not in DESIGNS:
        raise SweepError(f"{f}: sweep.design: expected one of {', '.join(DESIGNS)}, got {design!r}")
    base_trials = base.get("experiment", {}).get("trials", 50)
    trials = _int(head, "trials", f"{f}: sweep", base_trials, 1, 100_000_000)

    factors: List[SweepFactor] = []
    raw_factors = doc.get("factor", [])
    if not isinstance(raw_factors, list) or not raw_factors:
        raise SweepError(f"{f}: at least one [[factor]] is needed")
    for i, raw in enumerate(raw_factors):
        where = f"{f}: factor[{i}]"
        if not isinstance(raw, Mapping):
            raise SweepError(f"{where}: expected a table")
        _check_keys(raw, ("name", "key", "levels", "role"), where)
        fname = raw.get("name")
        if not isinstance(fname, str) or not fname.isidentifier():
            raise SweepError(f"{where}.name: expected an identifier, got {fname!r}")
        where = f"{f}: factor '{fname}'"
        if any(x.name == fname for x in factors):
            raise SweepError(f"{where}: a second factor of that name")
        role = raw.get("role", "design")
        if role not in ("design", "environment"):
            raise SweepError(f"{where}.role: expected design or environment, got {role!r}")
        raw_levels = raw.get("levels")
        if isinstance(raw_levels, list):
            key = raw.get("key")
            if not isinstance(key, str):
                raise SweepError(f"{where}.key: a list of levels sets one key; name it (key = \"agent.alpha\")")
            levels = tuple(Level(_label(v, f"{where}.levels"), _settings({key: v}, f"{where}.levels"))
                           for v in raw_levels)
        elif isinstance(raw_levels, Mapping):
            if "key" in raw:
                raise SweepError(f"{where}.key: levels given as tables set their own keys; drop key")
            levels = tuple(Level(label, _settings(t, f"{where}.levels.{label}")) for label, t in raw_levels.items())
        else:
            raise SweepError(f"{where}.levels: expected a list of values (with key) or a table of level tables")
        if len(levels) < 2:
            raise SweepError(f"{where}.levels: a factor needs at least 2 levels, got {len(levels)}")
        labels = [level.label for level in levels]
        if len(set(labels)) != len(labels):
            raise SweepError(f"{where}.levels: two levels have the same label")
        factors.append(SweepFactor(fname, role, levels))

    generators = head.get("generators", "")
    reduction = 0
    if design == "fractional":
        if any(len(x.levels) != 2 for x in factors):
            raise SweepError(f"{f}: sweep.design: a fractional design needs 2-level factors (use gsd otherwise)")
        if not isinstance(generators, str) or len(generators.split()) != len(factors):
            raise SweepError(f"{f}: sweep.generators: expected one generator per factor ({len(factors)}), "
                             f"such as \"a b ab\", got {generators!r}")
    elif "generators" in head:
        raise SweepError(f"{f}: sweep.generators: only a fractional design takes generators")
    if design == "gsd":
        reduction = _int(head, "reduction", f"{f}: sweep", 2, 2, 1000)
    elif "reduction" in head:
        raise SweepError(f"{f}: sweep.reduction: only a gsd design takes a reduction")

    rules: List[Rule] = []
    for i, raw in enumerate(doc.get("rule", [])):
        where = f"{f}: rule[{i}]"
        if not isinstance(raw, Mapping):
            raise SweepError(f"{where}: expected a table")
        _check_keys(raw, ("when", "set"), where)
        when = raw.get("when")
        if not isinstance(when, Mapping) or not when:
            raise SweepError(f"{where}.when: expected a table of factor = level label")
        for k, v in when.items():
            match = [x for x in factors if x.name == k]
            if not match:
                raise SweepError(f"{where}.when: no factor is named '{k}'")
            if str(v) not in match[0].labels:
                raise SweepError(f"{where}.when.{k}: '{v}' is not a level of {k} ({', '.join(match[0].labels)})")
        rules.append(Rule(tuple((k, str(v)) for k, v in when.items()), _settings(raw.get("set"), f"{where}.set")))

    responses: List[Response] = []
    raw_responses = doc.get("response", [])
    if not isinstance(raw_responses, list) or not raw_responses:
        raise SweepError(f"{f}: at least one [[response]] is needed")
    for i, raw in enumerate(raw_responses):
        where = f"{f}: response[{i}]"
        if not isinstance(raw, Mapping):
            raise SweepError(f"{where}: expected a table")
        _check_keys(raw, ("name", "metric", "trials", "statistic", "phase", "better", "transform"), where)
        rname = raw.get("name")
        if not isinstance(rname, str) or not rname.isidentifier():
            raise SweepError(f"{where}.name: expected an identifier, got {rname!r}")
        if rname in [x.name for x in factors] or rname in [x.name for x in responses]:
            raise SweepError(f"{where}.name: '{rname}' is already a factor or response")
        metric = raw.get("metric")
        if not isinstance(metric, str) or not metric:
            raise SweepError(f"{where}.metric: expected a trials.csv column name, got {metric!r}")
        window = raw.get("trials", [1, trials])
        if (not isinstance(window, list) or len(window) != 2 or not all(isinstance(t, int) for t in window)
                or not 1 <= window[0] <= window[1] <= trials):
            raise SweepError(f"{where}.trials: expected [first, last] with 1 <= first <= last <= {trials}, "
                             f"got {window!r}")
        statistic = raw.get("statistic", "mean")
        if statistic not in STATISTICS:
            raise SweepError(f"{where}.statistic: expected one of {', '.join(STATISTICS)}, got {statistic!r}")
        phase = raw.get("phase", "")
        if not isinstance(phase, str):
            raise SweepError(f"{where}.phase: expected a text, got {phase!r}")
        better = raw.get("better", "lower")
        if better not in ("lower", "higher"):
            raise SweepError(f"{where}.better: expected lower or higher, got {better!r}")
        transform = raw.get("transform", "none")
        if transform not in ("none", "log"):
            raise SweepError(f"{where}.transform: expected none or log, got {transform!r}")
        responses.append(Response(rname, metric, window[0], window[1], statistic, phase, better, transform))

    analysis = doc.get("analysis", {})
    where = f"{f}: analysis"
    if not isinstance(analysis, Mapping):
        raise SweepError(f"{where}: expected a table")
    _check_keys(analysis, ("max_order", "select", "profiles"), where)
    max_order = _int(analysis, "max_order", where, min(2, len(factors)), 1, len(factors))
    select = analysis.get("select", "cp")
    if select not in ("cp", "adj_r2"):
        raise SweepError(f"{where}.select: expected cp or adj_r2, got {select!r}")
    profiles = analysis.get("profiles", [])
    if not isinstance(profiles, list) or not all(isinstance(p, str) for p in profiles):
        raise SweepError(f"{where}.profiles: expected a list of per-trial metric names, got {profiles!r}")

    return Sweep(name=name, path=path, base=base, design=design, generators=generators or "", reduction=reduction,
                 replications=_int(head, "replications", f"{f}: sweep", 1, 1, 100_000),
                 first_seed=_int(head, "first_seed", f"{f}: sweep", 100, 0, 2**62),
                 retries=_int(head, "retries", f"{f}: sweep", 1, 0, 100), trials=trials,
                 factors=tuple(factors), rules=tuple(rules), responses=tuple(responses), max_order=max_order,
                 select=select, profiles=tuple(profiles))


# --- the store ---------------------------------------------------------------------------------

class Store:
    """The result store: a SQLite file with one row per run (done or failed), keyed by the
    run's key. Each row is written in its own transaction after the run, so an interrupted
    sweep leaves only whole rows."""

    def __init__(self, path: "str | os.PathLike[str]"):
        self.path = pathlib.Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise SweepError(f"{self.path}: cannot make the store's folder ({e.strerror})") from None
        try:
            self._db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=FULL")
            self._db.execute("BEGIN IMMEDIATE")
            self._db.execute("CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)")
            self._db.execute(
                "CREATE TABLE IF NOT EXISTS runs ("
                " key TEXT PRIMARY KEY, point INTEGER NOT NULL, replication INTEGER NOT NULL, seed INTEGER NOT NULL,"
                " levels TEXT NOT NULL, config TEXT NOT NULL,"
                " status TEXT NOT NULL CHECK (status IN ('done', 'failed')), attempts INTEGER NOT NULL,"
                " error TEXT, trials TEXT, elapsed REAL, backend TEXT)")
            row = self._db.execute("SELECT value FROM meta WHERE name = 'schema'").fetchone()
            if row is None:
                self._db.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
            elif row[0] != str(SCHEMA_VERSION):
                self._db.execute("ROLLBACK")
                self._db.close()
                raise SweepError(f"{self.path}: store schema {row[0]}, this lara reads {SCHEMA_VERSION}")
            self._db.execute("COMMIT")
        except sqlite3.Error as e:
            raise SweepError(f"{self.path}: not a lara sweep store, or not writable ({e})") from None

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def record(self, run: Run, status: str, attempts: int, *, trials: Optional[Mapping[str, list]] = None,
               error: str = "", elapsed: float = 0.0, backend: str = "") -> None:
        """Writes one run's row in one transaction (a retried failed run replaces its row)."""
        self._db.execute("BEGIN IMMEDIATE")
        try:
            self._db.execute(
                "INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (run.key, run.point, run.replication, run.seed, json.dumps(dict(run.levels)),
                 json.dumps(run.config, sort_keys=True), status, attempts, error or None,
                 json.dumps(trials) if trials is not None else None, elapsed, backend))
            self._db.execute("COMMIT")
        except BaseException:
            self._db.execute("ROLLBACK")
            raise

    def statuses(self) -> Dict[str, str]:
        """key -> "done" or "failed" for every row."""
        return dict(self._db.execute("SELECT key, status FROM runs"))

    def rows(self, keys: Iterable[str]) -> Dict[str, Dict[str, Any]]:
        """The rows of `keys` that are in the store, as dicts."""
        wanted = set(keys)
        cur = self._db.execute("SELECT key, status, attempts, error, trials, elapsed, backend FROM runs")
        out = {}
        for key, st, attempts, error, trials, elapsed, backend in cur:
            if key in wanted:
                try:
                    columns = json.loads(trials) if trials else None
                except json.JSONDecodeError as e:
                    raise SweepError(f"{self.path}: run {key[:12]}: its trials are not JSON ({e})") from None
                out[key] = {"status": st, "attempts": attempts, "error": error or "", "trials": columns,
                            "elapsed": elapsed, "backend": backend}
        return out


def default_store(sweep: Sweep) -> pathlib.Path:
    """results/sweeps/<name>.sqlite under the working folder."""
    return pathlib.Path("results") / "sweeps" / f"{sweep.name}.sqlite"


# --- running one run (in a worker) -------------------------------------------------------------

def _read_trials(path: pathlib.Path) -> Dict[str, list]:
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    columns: Dict[str, list] = {}
    for name in rows[0].keys() if rows else []:
        if name in ("replication", "trial"):  # the row order is the trial
            continue
        if name == "outcome":
            for outcome in OUTCOME_METRICS:
                columns[outcome] = [1.0 if r["outcome"] == outcome else 0.0 for r in rows]
            continue
        columns[name] = [float(r[name]) for r in rows]
    return columns


def execute(task: Tuple[str, str, int]) -> Dict[str, Any]:
    """Runs one sweep run (key, experiment TOML, seed) in this process and returns its
    per-trial metrics, or the error; never raises for a failing run."""
    key, text, seed = task
    start = time.perf_counter()
    try:
        from lara import _core

        with tempfile.TemporaryDirectory(prefix="lara-sweep-") as tmp:
            summary = _core._run_experiment(text, f"<sweep run {key[:12]}>", "run", None, 1, int(seed), tmp, 1, False)
            if not summary["complete"]:
                raise RuntimeError("the run stopped before its last trial")
            trials = _read_trials(pathlib.Path(tmp) / "trials.csv")
        return {"key": key, "trials": trials, "elapsed": time.perf_counter() - start}
    except Exception as e:  # recorded in the store, with the traceback's last line
        return {"key": key, "error": f"{type(e).__name__}: {e}".strip(), "elapsed": time.perf_counter() - start,
                "traceback": traceback.format_exc(limit=3)}


# --- progress ----------------------------------------------------------------------------------

def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"


class Progress:
    """A progress bar with an ETA on a terminal; on anything else, a line every few seconds."""

    def __init__(self, name: str, total: int, already: int, stream: Any = None, quiet: bool = False):
        self.name, self.total, self.done, self.failed = name, total, already, 0
        self.start_done = already
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.monotonic()
        self.last = 0.0

    def line(self) -> str:
        width = 30
        fill = int(width * self.done / self.total) if self.total else width
        elapsed = time.monotonic() - self.start
        fresh = self.done - self.start_done
        eta = _clock(elapsed / fresh * (self.total - self.done)) if fresh else "?"
        failed = f", {self.failed} failed" if self.failed else ""
        pct = 100 * self.done // self.total if self.total else 100
        return (f"sweep {self.name} [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} runs "
                f"({pct}%{failed}) elapsed {_clock(elapsed)} ETA {eta}")

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += failed
        now = time.monotonic()
        if self.quiet:
            return
        if self.tty:
            self.stream.write("\r" + self.line())
            self.stream.flush()
        elif now - self.last >= 5 or self.done == self.total:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self.last = now

    def close(self) -> None:
        if self.tty and not self.quiet:
            self.stream.write("\n")
            self.stream.flush()


# --- backends ----------------------------------------------------------------------------------

class _Attempts:
    """Counts the attempts of each run and decides retry or record."""

    def __init__(self, store: Store, runs: Dict[str, Run], retries: int, backend: str, progress: Progress):
        self.store, self.runs, self.retries, self.backend, self.progress = store, runs, retries, backend, progress
        self.count: Dict[str, int] = {}

    def finish(self, result: Dict[str, Any]) -> bool:
        """Records a result; True if the run must be tried again."""
        run = self.runs[result["key"]]
        n = self.count[run.key] = self.count.get(run.key, 0) + 1
        if "error" not in result:
            self.store.record(run, "done", n, trials=result["trials"], elapsed=result["elapsed"],
                              backend=self.backend)
            self.progress.update()
            return False
        if n <= self.retries:
            return True
        self.store.record(run, "failed", n, error=result["error"], elapsed=result["elapsed"], backend=self.backend)
        self.progress.update(failed=True)
        return False


def _run_local(todo: List[Run], jobs: int, attempts: _Attempts, runner: Callable) -> None:
    """Runs on `jobs` worker processes. A worker that dies (a crash in C++, say) takes every
    run in flight with it; those runs are then tried one at a time, so that only the run that
    kills a worker on its own counts the attempt."""
    context = multiprocessing.get_context("spawn")  # no inherited threads or handles
    queue = list(reversed(todo))
    suspects: List[Run] = []
    pool = futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context)
    inflight: Dict[futures.Future, Run] = {}
    def submit(source: List[Run]) -> bool:
        run = source.pop()
        try:
            inflight[pool.submit(runner, run.task())] = run
            return True
        except futures.process.BrokenProcessPool:  # a worker died since the last wait
            source.append(run)
            return False

    try:
        while queue or suspects or inflight:
            if suspects:
                if not inflight:
                    submit(suspects)
            else:
                while queue and len(inflight) < 2 * jobs and submit(queue):
                    pass
            if not inflight:  # broken with nothing in flight to report it
                pool.shutdown(wait=True, cancel_futures=True)
                pool = futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context)
                continue
            done, _ = futures.wait(inflight, return_when=futures.FIRST_COMPLETED)
            lost: List[Run] = []
            for fut in done:
                run = inflight.pop(fut)
                try:
                    result = fut.result()
                except futures.process.BrokenProcessPool:
                    lost.append(run)
                    continue
                if attempts.finish(result):
                    queue.append(run)
            if lost:
                lost += inflight.values()  # the pool is broken: nothing in it will finish
                inflight.clear()
                pool.shutdown(wait=True, cancel_futures=True)
                pool = futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context)
                if len(lost) == 1:
                    if attempts.finish({"key": lost[0].key, "error": "the worker process died running it",
                                        "elapsed": 0.0}):
                        suspects.append(lost[0])
                else:
                    suspects += lost
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_ray(todo: List[Run], jobs: int, address: Optional[str], attempts: _Attempts, runner: Callable) -> None:
    ray = require("ray", "the Ray backend (--backend ray)")
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, log_to_driver=False, include_dashboard=False)
        else:
            ray.init(num_cpus=jobs, log_to_driver=False, include_dashboard=False, object_store_memory=100 * 2**20)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(runner)
        queue = list(reversed(todo))
        limit = max(2 * jobs, 2 * int(ray.cluster_resources().get("CPU", jobs)))
        inflight: Dict[Any, Run] = {}
        while queue or inflight:
            while queue and len(inflight) < limit:
                run = queue.pop()
                inflight[remote.remote(run.task())] = run
            ready, _ = ray.wait(list(inflight), num_returns=1)
            for ref in ready:
                run = inflight.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as e:  # the worker or node died: Ray's error, not the run's
                    result = {"key": run.key, "error": f"Ray: {type(e).__name__}: {e}", "elapsed": 0.0}
                if attempts.finish(result):
                    queue.append(run)
    finally:
        if started:
            ray.shutdown()


# --- the public operations ---------------------------------------------------------------------

def _open(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None") -> Tuple[Sweep, Store]:
    sweep = sweep if isinstance(sweep, Sweep) else load_sweep(sweep)
    return sweep, Store(store if store is not None else default_store(sweep))


@dataclass(frozen=True)
class SweepStatus:
    name: str
    store: pathlib.Path
    total: int
    done: int
    failed: int
    errors: Tuple[Tuple[str, str], ...]  #: (run description, error) of failed runs
    other: int = 0  #: rows of the store that are not runs of this sweep (other or older configurations)

    @property
    def pending(self) -> int:
        return self.total - self.done - self.failed

    def __str__(self) -> str:
        lines = [f"sweep {self.name}: {self.total} runs, {self.done} done, {self.failed} failed, {self.pending} "
                 f"to run (store {self.store})"]
        if self.other:
            lines.append(f"  the store also keeps {self.other} rows of configurations this sweep no longer makes")
        lines += [f"  failed: {where}: {error}" for where, error in self.errors]
        return "\n".join(lines)


def _where(run: Run) -> str:
    return f"point {run.point} ({_describe(run.levels)}), seed {run.seed}"


def _status(sweep: Sweep, db: Store, runs: List[Run]) -> SweepStatus:
    rows = db.rows(r.key for r in runs)
    failed = [(r, rows[r.key]["error"]) for r in runs if r.key in rows and rows[r.key]["status"] == "failed"]
    done = sum(1 for r in runs if r.key in rows and rows[r.key]["status"] == "done")
    other = len(set(db.statuses()) - {r.key for r in runs})
    return SweepStatus(sweep.name, db.path, len(runs), done, len(failed),
                       tuple((_where(r), e) for r, e in failed), other)


def status(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None" = None) -> SweepStatus:
    """How many of the sweep's runs are done, failed or still to run."""
    sweep, db = _open(sweep, store)
    with db:
        return _status(sweep, db, sweep.runs())


def run(sweep: "Sweep | str | os.PathLike[str]", *, store: "str | os.PathLike[str] | None" = None, jobs: int = 0,
        backend: str = "local", address: Optional[str] = None, retries: Optional[int] = None,
        retry_failed: bool = False, quiet: bool = False, stream: Any = None,
        runner: Callable[[Tuple[str, str, int]], Dict[str, Any]] = execute) -> SweepStatus:
    """Runs the sweep's runs that the store does not hold yet (and, with `retry_failed`, the
    ones recorded as failed), on `jobs` local worker processes (0: one per core) or on Ray
    (`backend="ray"`: a local Ray instance of `jobs` CPUs, or the cluster at `address`).
    `runner` runs one task in a worker (default: execute); it must be importable by name."""
    if backend not in ("local", "ray"):
        raise SweepError(f"backend: expected local or ray, got {backend!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 0 <= jobs <= 1024:
        raise SweepError(f"jobs: expected an integer in [0, 1024], got {jobs!r}")
    if address is not None and backend != "ray":
        raise SweepError("address: only the Ray backend connects to a cluster (backend='ray')")
    jobs = jobs or os.cpu_count() or 1
    sweep, db = _open(sweep, store)
    with db:
        runs = sweep.runs()
        have = db.statuses()
        todo = [r for r in runs if r.key not in have or (retry_failed and have[r.key] == "failed")]
        progress = Progress(sweep.name, len(runs), len(runs) - len(todo), stream=stream, quiet=quiet)
        attempts = _Attempts(db, {r.key: r for r in runs}, sweep.retries if retries is None else retries, backend,
                             progress)
        try:
            if todo and backend == "local":
                _run_local(todo, jobs, attempts, runner)
            elif todo:
                _run_ray(todo, jobs, address, attempts, runner)
        finally:
            progress.close()
        return _status(sweep, db, runs)


def _response_value(response: Response, trials: Mapping[str, list], where: str) -> float:
    if response.metric not in trials:
        raise SweepError(f"response '{response.name}': metric '{response.metric}' is not a per-trial column of "
                         f"{where} (columns: {', '.join(sorted(trials))})")
    values = trials[response.metric][response.first - 1:response.last]
    if len(values) != response.last - response.first + 1:
        raise SweepError(f"response '{response.name}': {where} has {len(trials[response.metric])} trials, "
                         f"the window is {response.first}-{response.last}")
    if response.statistic == "mean":
        value = sum(values) / len(values)
    elif response.statistic == "median":
        s = sorted(values)
        mid = len(s) // 2
        value = s[mid] if len(s) % 2 else (s[mid - 1] + s[mid]) / 2
    else:
        value = {"sum": sum, "min": min, "max": max, "first": lambda v: v[0], "last": lambda v: v[-1]}[
            response.statistic](values)
    if response.transform == "log":
        if not value > 0:
            raise SweepError(f"response '{response.name}': transform = \"log\" needs a positive value, "
                             f"{where} gives {value}")
        value = math.log(value)
    return value


def _collect(sweep: Sweep, db: Store, partial: bool):
    runs = sweep.runs()
    rows = db.rows(r.key for r in runs)
    missing = [r for r in runs if r.key not in rows]
    if missing and not partial:
        raise SweepError(f"sweep {sweep.name}: {len(missing)} of {len(runs)} runs are not in the store "
                         f"{db.path}; run `lara sweep run {sweep.path}` first (or analyse with --partial)")
    return runs, rows


def runs_frame(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None" = None, *,
               partial: bool = True, failed: bool = True):
    """The store's rows for the sweep's runs as a pandas DataFrame: key, point, replication,
    seed, one column per factor, status, attempts, error, one column per response (NaN for
    failed runs); ordered by point, then replication."""
    sweep, db = _open(sweep, store)
    with db:
        runs, rows = _collect(sweep, db, partial)
    return _runs_frame(sweep, runs, rows, failed)


def _runs_frame(sweep: Sweep, runs: List[Run], rows: Mapping[str, Dict[str, Any]], failed: bool):
    pd = require("pandas", "lara.sweep.runs_frame")
    records = []
    for r in runs:
        row = rows.get(r.key)
        if row is None or (row["status"] == "failed" and not failed):
            continue
        rec: Dict[str, Any] = {"key": r.key, "point": r.point, "replication": r.replication, "seed": r.seed}
        rec.update(dict(r.levels))
        rec.update(status=row["status"], attempts=row["attempts"], error=row["error"])
        for resp in sweep.responses:
            rec[resp.name] = (_response_value(resp, row["trials"], _where(r)) if row["status"] == "done"
                              else float("nan"))
        records.append(rec)
    columns = (["key", "point", "replication", "seed"] + [f.name for f in sweep.factors]
               + ["status", "attempts", "error"] + [x.name for x in sweep.responses])
    return pd.DataFrame.from_records(records, columns=columns)


def trials_frame(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None" = None):
    """Every done run's per-trial metrics in long format: point, replication, seed, one column
    per factor, trial (1-based) and one column per metric."""
    sweep, db = _open(sweep, store)
    with db:
        runs, rows = _collect(sweep, db, True)
    return _trials_frame(sweep, runs, rows)


def _trials_frame(sweep: Sweep, runs: List[Run], rows: Mapping[str, Dict[str, Any]]):
    pd = require("pandas", "lara.sweep.trials_frame")
    frames = []
    for r in runs:
        row = rows.get(r.key)
        if row is None or row["status"] != "done":
            continue
        t = pd.DataFrame(row["trials"])
        t.insert(0, "trial", range(1, len(t) + 1))
        for i, (k, v) in enumerate([("point", r.point), ("replication", r.replication), ("seed", r.seed)]
                                   + list(r.levels)):
            t.insert(i, k, v)
        frames.append(t)
    if not frames:
        return pd.DataFrame(columns=["point", "replication", "seed"] + [f.name for f in sweep.factors] + ["trial"])
    return pd.concat(frames, ignore_index=True)


def study(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None" = None, *,
          partial: bool = False):
    """The sweep's done runs as a lara.analysis.Study (failed runs are left out)."""
    from lara import analysis

    sweep, db = _open(sweep, store)
    with db:
        plan, rows = _collect(sweep, db, partial)
    runs = _runs_frame(sweep, plan, rows, failed=False)
    runs = runs.drop(columns=["key", "status", "attempts", "error"]).reset_index(drop=True)
    profiles = _trials_frame(sweep, plan, rows).drop(columns=["point", "seed"]) if sweep.profiles else None
    return analysis.Study(
        name=sweep.name, title=f"Sweep {sweep.name}",
        factors=tuple(analysis.Factor(f.name, f.labels, f.role) for f in sweep.factors),
        responses=tuple(analysis.Response(r.name, r.description, r.phase, lower_is_better=r.better == "lower")
                        for r in sweep.responses),
        runs=runs, profiles=profiles, profile_metrics=sweep.profiles, max_order=sweep.max_order,
        select=sweep.select)


def analyze(sweep: "Sweep | str | os.PathLike[str]", store: "str | os.PathLike[str] | None" = None, *,
            out: "str | os.PathLike[str] | None" = None, partial: bool = False) -> pathlib.Path:
    """Writes the sweep's report (report.md and PNG figures) to `out` (default
    results/sweeps/<name>/) and returns the path of report.md."""
    from lara import analysis

    sweep = sweep if isinstance(sweep, Sweep) else load_sweep(sweep)
    s = study(sweep, store, partial=partial)
    folder = pathlib.Path(out) if out is not None else pathlib.Path("results") / "sweeps" / sweep.name
    return analysis.write_report(s, folder)


def export(sweep: "Sweep | str | os.PathLike[str]", path: "str | os.PathLike[str]",
           store: "str | os.PathLike[str] | None" = None, *, trials: bool = False) -> pathlib.Path:
    """Writes the runs table (or, with `trials`, the per-trial table) to `path`: CSV, or Parquet
    when the name ends in .parquet (needs pyarrow). Written to a temporary file, then renamed."""
    path = pathlib.Path(path)
    if path.suffix not in (".csv", ".parquet"):
        raise SweepError(f"{path}: export writes .csv or .parquet files")
    if path.suffix == ".parquet":
        require("pyarrow", "Parquet export")
    frame = trials_frame(sweep, store) if trials else runs_frame(sweep, store)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        if path.suffix == ".csv":
            frame.to_csv(tmp, index=False)
        else:
            frame.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


# --- the command line --------------------------------------------------------------------------

def main(argv: Optional[List[str]] = None) -> int:
    """``lara sweep run|status|analyze|export FILE``."""
    import argparse

    parser = argparse.ArgumentParser(prog="lara sweep", description="Run and analyse sweeps (sweep files: TOML).")
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="run the sweep's runs that the store does not hold yet")
    p_status = sub.add_parser("status", help="runs done, failed and still to run")
    p_analyze = sub.add_parser("analyze", help="write the report (Markdown and PNG figures)")
    p_export = sub.add_parser("export", help="write the runs (or per-trial) table as CSV or Parquet")
    for p in (p_run, p_status, p_analyze, p_export):
        p.add_argument("file", help="the sweep file")
        p.add_argument("--store", help="the SQLite store (default results/sweeps/<name>.sqlite)")
    p_run.add_argument("--jobs", type=int, default=0, help="worker processes or Ray CPUs (default: one per core)")
    p_run.add_argument("--backend", choices=("local", "ray"), default="local")
    p_run.add_argument("--address", help="the Ray cluster to join (default: start a local one)")
    p_run.add_argument("--retries", type=int, help="tries after a failure (default: the file's sweep.retries)")
    p_run.add_argument("--retry-failed", action="store_true", help="also run the runs recorded as failed")
    p_run.add_argument("--quiet", action="store_true", help="no progress bar")
    p_analyze.add_argument("--out", help="the report's folder (default results/sweeps/<name>)")
    p_analyze.add_argument("--partial", action="store_true", help="analyse even if runs are missing")
    p_export.add_argument("out", help="the file to write (.csv or .parquet)")
    p_export.add_argument("--trials", action="store_true", help="the per-trial table instead of the runs")
    args = parser.parse_args(argv)
    try:
        if args.command == "run":
            result = run(args.file, store=args.store, jobs=args.jobs, backend=args.backend, address=args.address,
                         retries=args.retries, retry_failed=args.retry_failed, quiet=args.quiet)
            print(result)
            return 0 if result.failed == 0 else 1
        if args.command == "status":
            print(status(args.file, args.store))
            return 0
        if args.command == "analyze":
            print(f"report: {analyze(args.file, args.store, out=args.out, partial=args.partial)}")
            return 0
        print(f"written: {export(args.file, args.out, args.store, trials=args.trials)}")
        return 0
    except (SweepError, ValueError) as e:
        print(f"lara sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("lara sweep: interrupted; finished runs are in the store, `run` again resumes", file=sys.stderr)
        return 130
