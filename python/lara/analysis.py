# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Evaluating design decisions from a factorial experiment (thesis ch. 8).

A *study* is the result of a replicated factorial experiment over design decisions (how the
learner is built) and environment characteristics (where it has to work), one row per run, with
one or more performance responses per run. This module answers the chapter's questions:

* which decisions matter — a regression of each response on effect-coded factors and their
  interactions, the model chosen by exact best-subsets selection (Mallows' Cp or adjusted R²),
  with its coefficients (statsmodels' OLS on the coded design) and ANOVA table
  (:func:`best_subsets`, :func:`fit`, :func:`anova`);
* is the model adequate — residuals against fitted values and a normal Q-Q plot
  (:func:`plot_residuals`);
* which configuration is robust — its mean, worst case and spread over environments, and
  whether a decision's effect depends on the environment (:func:`robustness_table`);
* how each configuration learns — mean per-trial metrics with 95% confidence bands
  (:func:`learning_profiles`, :func:`plot_profiles`);

and :func:`write_report` puts all of it into one deterministic Markdown report with figures.

Effects are coded sum-to-zero ("deviation" coding): a factor with L levels gives L-1 columns,
level i < L-1 the unit vector i and the last level all -1, so the intercept is the grand mean of
a balanced design and each coefficient a level's deviation from it. Columns are named as patsy
names ``C(a, Sum)`` terms, e.g. ``C(a, Sum)[S.x]:C(b, Sum)[S.u]``, with levels in the order the
:class:`Factor` gives them.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import pathlib
import re
from typing import TYPE_CHECKING, BinaryIO, Callable, Dict, List, Sequence, Tuple

import numpy as np

from lara._optional import require

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["Factor", "Response", "Study", "Fit", "Robustness", "terms", "design_matrix", "fit",
           "best_subsets", "select_model", "anova", "robustness_table", "learning_profiles",
           "plot_profiles", "plot_residuals", "write_report"]

#: A model term: the names of the factors it multiplies, in factor order; ("a",) is a main effect.
Term = Tuple[str, ...]

#: Most subsets best_subsets enumerates before giving up.
MAX_SUBSETS = 2 ** 20
#: Significance level at which a term "matters" in the report.
ALPHA = 0.05
ROLES = ("design", "environment")
RULES = ("cp", "adj_r2")
FIGSIZE = (9.0, 4.0)  # inches; with DPI, fixed so that figures are byte-identical
DPI = 100


def _pandas():
    return require("pandas", "lara.analysis")


def _scipy_stats():
    return require("scipy.stats", "lara.analysis")


@dataclasses.dataclass(frozen=True)
class Factor:
    """A factor of the experiment: its column name, its level labels in design order (the cells
    of the column are these strings) and whether it is a design decision or an environment
    characteristic."""
    name: str
    levels: Tuple[str, ...]
    role: str = "design"  #: "design" or "environment"

    def __post_init__(self) -> None:
        object.__setattr__(self, "levels", tuple(str(v) for v in self.levels))
        if not self.name:
            raise ValueError("factor name must not be empty")
        if len(self.levels) < 2 or len(set(self.levels)) != len(self.levels):
            raise ValueError(f"factor '{self.name}': levels must be at least 2 distinct labels, got {self.levels}")
        if self.role not in ROLES:
            raise ValueError(f"factor '{self.name}': role must be one of {ROLES}, got '{self.role}'")


@dataclasses.dataclass(frozen=True)
class Response:
    """A performance measure of a run: its column name, what it is (e.g. "mean cost over trials
    41-50"), the learning phase it describes (a free label for report headings) and whether
    smaller values are better (a cost) or larger (a success rate), for the robustness tables."""
    name: str
    description: str
    phase: str = ""
    lower_is_better: bool = True


@dataclasses.dataclass(frozen=True, eq=False)
class Study:
    """The results of a factorial experiment, one row of ``runs`` per run.

    ``runs`` has the columns point, replication, seed, one string column per factor and one float
    column per response. ``profiles``, when given, is long-format per-trial data: the factor
    columns, replication, trial (1-based) and metric columns, of which ``profile_metrics`` are
    drawn as learning profiles. ``max_order`` is the highest interaction order among candidate
    model terms; ``select`` the selection rule ("cp": smallest Mallows' Cp, "adj_r2": largest
    adjusted R²; ties go to fewer parameters)."""
    name: str
    title: str
    factors: Tuple[Factor, ...]
    responses: Tuple[Response, ...]
    runs: pd.DataFrame
    profiles: "pd.DataFrame | None" = None
    profile_metrics: Tuple[str, ...] = ()
    max_order: int = 2
    select: str = "cp"

    def __post_init__(self) -> None:
        names = [f.name for f in self.factors]
        if not names or len(set(names)) != len(names):
            raise ValueError(f"study '{self.name}': factors must be distinct and at least one, got {names}")
        if self.max_order < 1:
            raise ValueError(f"study '{self.name}': max_order must be >= 1, got {self.max_order}")
        if self.select not in RULES:
            raise ValueError(f"study '{self.name}': select must be one of {RULES}, got '{self.select}'")
        if self.profile_metrics and self.profiles is None:
            raise ValueError(f"study '{self.name}': profile_metrics {self.profile_metrics} but no profiles")


@dataclasses.dataclass(frozen=True, eq=False)
class Fit:
    """An ordinary least-squares fit of one response on effect-coded terms. ``coef``,
    ``std_err`` and ``p_values`` (two-sided t tests) are pandas Series by column name; the
    arrays follow the rows of the runs."""
    response: str
    terms: Tuple[Term, ...]
    coef: pd.Series
    std_err: pd.Series
    p_values: pd.Series
    fitted: np.ndarray
    residuals: np.ndarray
    leverage: np.ndarray  #: diagonal of the hat matrix
    n: int
    p: int  #: parameters, intercept included
    rss: float
    df_resid: int
    r2: float
    adj_r2: float
    sigma2: float  #: residual mean square, rss / df_resid


@dataclasses.dataclass(frozen=True, eq=False)
class Robustness:
    """:func:`robustness_table`'s answer: ``table`` has one row per design configuration and
    ``interactions`` the design x environment terms with their F tests."""
    table: pd.DataFrame
    interactions: pd.DataFrame


def terms(factors: Sequence[Factor], max_order: int = 2) -> List[Term]:
    """All main effects and interactions up to ``max_order`` factors, lower orders first, each
    as a tuple of factor names in factor order."""
    names = [f.name for f in factors]
    return [t for k in range(1, min(max_order, len(names)) + 1) for t in itertools.combinations(names, k)]


def _label(term: Term) -> str:
    return ":".join(term)


def _model_label(model: Sequence[Term]) -> str:
    return " + ".join(_label(t) for t in model) if model else "(intercept only)"


def _factor_columns(runs: pd.DataFrame, factor: Factor) -> Tuple[np.ndarray, List[str]]:
    """The L-1 deviation-coded columns of one factor and their names."""
    if factor.name not in runs.columns:
        raise ValueError(f"factor '{factor.name}': no such column in the runs")
    values = runs[factor.name].astype(str).to_numpy()
    index = {level: i for i, level in enumerate(factor.levels)}
    present = set(values)
    unknown = sorted(present - set(index))
    if unknown:
        raise ValueError(f"factor '{factor.name}': value(s) {unknown} are not among its levels {factor.levels}")
    absent = [level for level in factor.levels if level not in present]
    if absent:  # a level without runs has no estimable effect (and one present level, no factor)
        raise ValueError(f"factor '{factor.name}': level(s) {absent} have no runs; every level needs some")
    L = len(factor.levels)
    coding = np.vstack([np.eye(L - 1), -np.ones((1, L - 1))])
    codes = np.array([index[v] for v in values], dtype=int)
    return coding[codes], [f"C({factor.name}, Sum)[S.{level}]" for level in factor.levels[:-1]]


def _design(runs: pd.DataFrame, factors: Sequence[Factor],
            model: Sequence[Term]) -> Tuple[np.ndarray, List[str], List[slice]]:
    """The design matrix, its column names and the columns of each term."""
    by_name = {f.name: f for f in factors}
    coded: Dict[str, Tuple[np.ndarray, List[str]]] = {}
    blocks, names, slices = [np.ones((len(runs), 1))], ["Intercept"], []
    for term in model:
        for name in term:
            if name not in by_name:
                raise ValueError(f"term '{_label(term)}': '{name}' is not a factor of the study")
            if name not in coded:
                coded[name] = _factor_columns(runs, by_name[name])
        cols, labels = coded[term[0]]
        for name in term[1:]:  # the earlier factor varies fastest, as in patsy
            c2, l2 = coded[name]
            cols = np.hstack([cols * c2[:, [j]] for j in range(c2.shape[1])])
            labels = [f"{a}:{b}" for b in l2 for a in labels]
        slices.append(slice(len(names), len(names) + len(labels)))
        blocks.append(cols)
        names += labels
    return np.hstack(blocks), names, slices


def design_matrix(runs: pd.DataFrame, factors: Sequence[Factor], model: Sequence[Term]) -> Tuple[np.ndarray, List[str]]:
    """The intercept and the deviation-coded columns of each term in ``model`` for the rows of
    ``runs``, and the column names (patsy's, ``Intercept`` first)."""
    X, names, _ = _design(runs, factors, model)
    return X, names


def _response(runs: pd.DataFrame, response: str) -> np.ndarray:
    if response not in runs.columns:
        raise ValueError(f"response '{response}': no such column in the runs")
    try:
        y = runs[response].to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"response '{response}': values must be numbers") from None
    bad = np.flatnonzero(~np.isfinite(y))
    if bad.size:
        first = runs.iloc[bad[0]]
        where = (f"point {first['point']}, replication {first['replication']}"
                 if {"point", "replication"} <= set(runs.columns) else f"row {bad[0]}")
        raise ValueError(f"response '{response}': {bad.size} value(s) are NaN or infinite (first at {where})")
    if y.size and np.all(y == y[0]):
        raise ValueError(f"response '{response}': every run has the value {y[0]}; there is nothing to explain")
    return y


def _check_estimable(X: np.ndarray, response: str, model: Sequence[Term]) -> None:
    n, p = X.shape
    if n <= p:
        raise ValueError(f"response '{response}': the model {_model_label(model)} has {p} parameters for {n} runs, "
                         "so no residual degrees of freedom (replicate the runs or drop terms)")
    if np.linalg.matrix_rank(X) < p:
        raise ValueError(f"response '{response}': the model {_model_label(model)} cannot be estimated: "
                         "some combinations of levels in its interactions have no runs")


def fit(runs: pd.DataFrame, response: str, factors: Sequence[Factor], model: Sequence[Term]) -> Fit:
    """Ordinary least squares of ``response`` on the intercept and the terms in ``model``, by
    statsmodels' OLS on lara's effects-coded design matrix. Raises ValueError naming the
    response or factor for a missing column, a NaN/infinite or constant response, an unknown
    or absent level, or a model without residual degrees of freedom."""
    pd = _pandas()
    sm = require("statsmodels.api", "lara.analysis")
    X, names, _ = _design(runs, factors, model)
    y = _response(runs, response)
    _check_estimable(X, response, model)
    n, p = X.shape
    result = sm.OLS(y, X).fit()
    return Fit(response=response, terms=tuple(tuple(t) for t in model),
               coef=pd.Series(np.asarray(result.params), index=names),
               std_err=pd.Series(np.asarray(result.bse), index=names),
               p_values=pd.Series(np.asarray(result.pvalues), index=names),
               fitted=np.asarray(result.fittedvalues), residuals=np.asarray(result.resid),
               leverage=np.asarray(result.get_influence().hat_matrix_diag), n=n, p=p, rss=float(result.ssr),
               df_resid=int(round(result.df_resid)), r2=float(result.rsquared), adj_r2=float(result.rsquared_adj),
               sigma2=float(result.scale))


class _Gram:
    """X'X and X'y of the full candidate design with y centred (every model has the intercept,
    so centring changes no RSS and keeps the subtraction below well conditioned)."""

    def __init__(self, X: np.ndarray, y: np.ndarray):
        yc = y - y.mean()
        self.G, self.b, self.yy = X.T @ X, X.T @ yc, float(yc @ yc)

    def rss(self, cols: Sequence[int]) -> float:
        cols = list(cols)
        beta = np.linalg.solve(self.G[np.ix_(cols, cols)], self.b[cols])
        return max(self.yy - float(self.b[cols] @ beta), 0.0)


def _rss(X: np.ndarray, y: np.ndarray, cols: List[int]) -> float:
    """The residual sum of squares of y on the columns ``cols`` of X, by least squares on X."""
    resid = y - X[:, cols] @ np.linalg.lstsq(X[:, cols], y, rcond=None)[0]
    return float(resid @ resid)


def _columns(slices: Sequence[slice], chosen: Sequence[int]) -> List[int]:
    return [0] + [c for i in chosen for c in range(slices[i].start, slices[i].stop)]


def _subsets(candidates: Sequence[Term], hierarchical: bool) -> List[Tuple[int, ...]]:
    """Every subset of candidate indices; with ``hierarchical`` only those in which each
    interaction comes with all its lower-order sub-terms."""
    T = len(candidates)
    if not hierarchical:
        if 2 ** T > MAX_SUBSETS:
            raise ValueError(f"best subsets over {T} terms means 2^{T} models, more than {MAX_SUBSETS}: "
                             "lower max_order or use hierarchical=True")
        return [tuple(i for i in range(T) if mask >> i & 1) for mask in range(2 ** T)]
    position = {t: i for i, t in enumerate(candidates)}
    parents = [[position[s] for s in itertools.combinations(t, len(t) - 1)] if len(t) > 1 else []
               for t in candidates]
    out: List[Tuple[int, ...]] = []

    def grow(i: int, chosen: List[int], inside: set) -> None:
        if i == T:
            out.append(tuple(chosen))
            if len(out) > MAX_SUBSETS:
                raise ValueError(f"best subsets over {T} terms means more than {MAX_SUBSETS} hierarchical models: "
                                 "lower max_order")
            return
        grow(i + 1, chosen, inside)
        if all(j in inside for j in parents[i]):  # lower orders come first, so parents are decided
            chosen.append(i)
            inside.add(i)
            grow(i + 1, chosen, inside)
            inside.discard(i)
            chosen.pop()

    grow(0, [], set())
    return out


def best_subsets(runs: pd.DataFrame, response: str, factors: Sequence[Factor], max_order: int = 2,
                 hierarchical: bool = True) -> pd.DataFrame:
    """Exact best-subsets regression over the candidate ``terms(factors, max_order)``: every
    subset of terms (a term's columns enter together, the intercept always; with
    ``hierarchical`` an interaction only with all its lower-order sub-terms) is fitted, and for
    each number of parameters p the subset with the smallest RSS is kept. Returns one row per p,
    ascending, with the columns p, terms (tuple of terms), model (its label), rss, r2, adj_r2
    and cp = RSS_p / sigma²_full - n + 2p (Mallows), sigma²_full from the model with every
    candidate term. Raises ValueError beyond MAX_SUBSETS subsets."""
    pd = _pandas()
    candidates = terms(factors, max_order)
    X, _, slices = _design(runs, factors, candidates)
    y = _response(runs, response)
    _check_estimable(X, response, candidates)
    n, p_full = X.shape
    gram = _Gram(X, y)
    best: Dict[int, Tuple[float, Tuple[int, ...]]] = {}
    for chosen in _subsets(candidates, hierarchical):
        cols = _columns(slices, chosen)
        rss = gram.rss(cols)
        if len(cols) not in best or rss < best[len(cols)][0]:
            best[len(cols)] = (rss, chosen)

    sigma2_full = _rss(X, y, list(range(p_full))) / (n - p_full)
    tss = gram.yy
    rows = []
    for p in sorted(best):
        chosen = best[p][1]
        # The winners again by least squares on X, for full precision; R² exactly 0 without terms.
        rss = _rss(X, y, _columns(slices, chosen)) if chosen else tss
        model = tuple(candidates[i] for i in chosen)
        rows.append({"p": p, "terms": model, "model": _model_label(model), "rss": rss, "r2": 1 - rss / tss,
                     "adj_r2": 1 - (rss / (n - p)) / (tss / (n - 1)), "cp": rss / sigma2_full - n + 2 * p})
    return pd.DataFrame(rows)


def select_model(table: pd.DataFrame, rule: str = "cp") -> Tuple[Term, ...]:
    """The terms of the model :func:`best_subsets` ``table`` chooses by ``rule``: "cp" (smallest
    Mallows' Cp) or "adj_r2" (largest adjusted R²); ties go to fewer parameters."""
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got '{rule}'")
    key = table["cp"] if rule == "cp" else -table["adj_r2"]
    order = sorted(range(len(table)), key=lambda i: (float(key.iloc[i]), int(table["p"].iloc[i])))
    return tuple(table["terms"].iloc[order[0]])


def anova(runs: pd.DataFrame, response: str, factors: Sequence[Factor], model: Sequence[Term]) -> pd.DataFrame:
    """The ANOVA table of ``model`` (type II sums of squares: each term after every term that does
    not contain it; for a balanced factorial design types I-III agree). Rows by term label plus
    "Residual"; columns df, sum_sq, mean_sq, F, p_value and share (of the total sum of squares)."""
    pd, stats = _pandas(), _scipy_stats()
    model = [tuple(t) for t in model]
    X, _, slices = _design(runs, factors, model)
    y = _response(runs, response)
    _check_estimable(X, response, model)
    n, p = X.shape
    tss = float(((y - y.mean()) ** 2).sum())
    rss_full = _rss(X, y, list(range(p)))
    df_resid = n - p
    rows = {}
    for i, term in enumerate(model):
        others = [j for j, u in enumerate(model) if j != i and not set(term) <= set(u)]
        ss = _rss(X, y, _columns(slices, others)) - _rss(X, y, _columns(slices, others + [i]))
        df = slices[i].stop - slices[i].start
        F = (ss / df) / (rss_full / df_resid)
        rows[_label(term)] = {"df": df, "sum_sq": ss, "mean_sq": ss / df, "F": F,
                              "p_value": float(stats.f.sf(F, df, df_resid)), "share": ss / tss}
    rows["Residual"] = {"df": df_resid, "sum_sq": rss_full, "mean_sq": rss_full / df_resid, "F": math.nan,
                        "p_value": math.nan, "share": rss_full / tss}
    return pd.DataFrame.from_dict(rows, orient="index")


def _cells(frame: pd.DataFrame, names: Sequence[str], values: np.ndarray) -> Dict[Tuple[str, ...], List[float]]:
    """The values of each combination of levels of the columns ``names``, in row order."""
    cells: Dict[Tuple[str, ...], List[float]] = {}
    for key, v in zip(zip(*(frame[n].astype(str) for n in names)), values):
        cells.setdefault(tuple(key), []).append(float(v))
    return cells


def _combinations(factors: Sequence[Factor]) -> List[Tuple[str, ...]]:
    return list(itertools.product(*(f.levels for f in factors)))


def _config_label(factors: Sequence[Factor], combo: Sequence[str]) -> str:
    return ", ".join(f"{f.name}={v}" for f, v in zip(factors, combo)) or "all runs"


def robustness_table(runs: pd.DataFrame, response: str, factors: Sequence[Factor],
                     lower_is_better: bool = True) -> Robustness:
    """How each design configuration does across environments: per combination of the design
    factors, the mean response in each combination of the environment factors (one column per
    environment, labelled "name=level, ..."), their mean ("mean"), the worst ("worst": the
    largest when ``lower_is_better``), the spread ("spread": largest - smallest) and the rank in
    each environment ("rank <environment>", 1 = best); rows sorted from best to worst mean.
    ``interactions`` tests each design x environment term in an OLS with every main effect and
    two-factor interaction: a small p says the decision's effect depends on the environment."""
    pd = _pandas()
    design = [f for f in factors if f.role == "design"]
    env = [f for f in factors if f.role == "environment"]
    if not env or not design:
        raise ValueError("robustness_table needs at least one design and one environment factor; roles are "
                         f"{[(f.name, f.role) for f in factors]}")
    _design(runs, factors, terms(factors, 1))  # validates the columns and levels
    names = [f.name for f in factors]
    cells = _cells(runs, names, _response(runs, response))
    environments = _combinations(env)
    env_labels = [_config_label(env, e) for e in environments]
    rows = []
    for d in _combinations(design):
        row: Dict[str, object] = dict(zip((f.name for f in design), d))
        for e, label in zip(environments, env_labels):
            levels = dict(zip([f.name for f in design + env], d + e))
            values = cells.get(tuple(levels[n] for n in names))
            if values is None:
                raise ValueError(f"response '{response}': configuration {_config_label(design, d)} "
                                 f"has no runs in environment {label}")
            row[label] = float(np.mean(np.sort(values)))  # sorted: the row order does not matter
        means = [float(row[label]) for label in env_labels]
        row.update(mean=float(np.mean(means)), worst=max(means) if lower_is_better else min(means),
                   spread=max(means) - min(means))
        rows.append(row)
    table = pd.DataFrame(rows)
    for label in env_labels:
        table[f"rank {label}"] = table[label].rank(method="min", ascending=lower_is_better).astype(int)
    table = table.sort_values("mean", ascending=lower_is_better, kind="stable").reset_index(drop=True)
    model = terms(factors, 2)
    table_anova = anova(runs, response, factors, model)
    mixed = [_label(t) for t in model if len(t) == 2 and {f.role for f in factors if f.name in t} == set(ROLES)]
    return Robustness(table=table, interactions=table_anova.loc[mixed, ["df", "F", "p_value"]])


def learning_profiles(profiles: pd.DataFrame, factors: Sequence[Factor], metric: str) -> pd.DataFrame:
    """Per design configuration and trial, the mean of ``metric`` over replications (and
    environments), its standard deviation, the number of runs n and the 95% confidence half-width
    t(0.975, n-1) * sd / sqrt(n) (NaN for n = 1). Columns: the design factors, trial, n, mean, sd,
    ci95; rows in design order, then by trial."""
    pd, stats = _pandas(), _scipy_stats()
    design = [f for f in factors if f.role == "design"]
    for column in [f.name for f in factors] + ["replication", "trial", metric]:
        if column not in profiles.columns:
            raise ValueError(f"profiles: no column '{column}'")
    for f in factors:
        _factor_columns(profiles, f)  # validates the levels
    key = [f.name for f in factors] + ["replication", "trial"]
    if profiles.duplicated(key).any():
        raise ValueError(f"profiles: more than one row for some {key}")
    values = profiles[metric].to_numpy(dtype=float)
    if not np.isfinite(values).all():
        raise ValueError(f"profiles: metric '{metric}' has NaN or infinite values")
    cells = _cells(profiles.assign(trial=profiles["trial"].astype(int).astype(str)),
                   [f.name for f in design] + ["trial"], values)
    rows = []
    for d in _combinations(design):
        for trial in sorted(set(profiles["trial"].astype(int))):
            v = np.sort(cells.get(d + (str(trial),), []))  # sorted: the row order does not matter
            n = v.size
            if n == 0:
                continue
            sd = float(v.std(ddof=1)) if n > 1 else math.nan
            half = float(stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n)) if n > 1 else math.nan
            rows.append({**dict(zip((f.name for f in design), d)), "trial": trial, "n": n,
                         "mean": float(v.mean()), "sd": sd, "ci95": half})
    return pd.DataFrame(rows)


def _write_atomically(path: pathlib.Path, write: Callable[[BinaryIO], None]) -> pathlib.Path:
    """Writes through a temporary file in the same folder, so a file is never half-written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _save(fig, path: "str | pathlib.Path") -> pathlib.Path:
    # No "Software" text chunk and fixed size/dpi: the same data gives the same bytes.
    return _write_atomically(pathlib.Path(path), lambda f: fig.savefig(f, format="png", dpi=DPI,
                                                                       metadata={"Software": None}))


def _figure(panels: int):
    require("matplotlib", "lara.analysis")
    from matplotlib.figure import Figure  # no pyplot: no global state, renders with Agg
    fig = Figure(figsize=FIGSIZE, dpi=DPI)
    return fig, [fig.add_subplot(1, panels, i + 1) for i in range(panels)]


def plot_profiles(profiles: pd.DataFrame, factors: Sequence[Factor], metric: str, path: "str | pathlib.Path",
                  title: str = "") -> pathlib.Path:
    """Writes a PNG of :func:`learning_profiles`: the mean ``metric`` per trial, one line per
    design configuration, with its 95% confidence band."""
    table = learning_profiles(profiles, factors, metric)
    design = [f for f in factors if f.role == "design"]
    fig, (ax,) = _figure(1)
    for d in _combinations(design):
        mask = np.ones(len(table), dtype=bool)
        for f, level in zip(design, d):
            mask &= (table[f.name] == level).to_numpy()
        part = table[mask]
        if part.empty:
            continue
        t, m, h = part["trial"].to_numpy(), part["mean"].to_numpy(), np.nan_to_num(part["ci95"].to_numpy())
        (line,) = ax.plot(t, m, linewidth=1.2, label=_config_label(design, d))
        ax.fill_between(t, m - h, m + h, color=line.get_color(), alpha=0.15, linewidth=0)
    ax.set(xlabel="trial", ylabel=f"mean {metric} (95% CI)", title=title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return _save(fig, path)


def plot_residuals(result: Fit, path: "str | pathlib.Path", title: str = "") -> pathlib.Path:
    """Writes a two-panel PNG for checking ``result``: residuals against fitted values, and a
    normal Q-Q plot of the internally studentized residuals r / (sigma sqrt(1 - h))."""
    stats = _scipy_stats()
    with np.errstate(divide="ignore", invalid="ignore"):
        standardized = result.residuals / np.sqrt(result.sigma2 * (1 - result.leverage))
    standardized = np.nan_to_num(standardized)  # a run with leverage 1 has residual 0
    fig, (left, right) = _figure(2)
    left.scatter(result.fitted, result.residuals, s=12, alpha=0.7)
    left.axhline(0.0, color="black", linewidth=0.8)
    left.set(xlabel="fitted value", ylabel="residual", title="residuals vs fitted")
    (theoretical, ordered), _ = stats.probplot(standardized, dist="norm")
    right.scatter(theoretical, ordered, s=12, alpha=0.7)
    lim = float(max(np.abs(theoretical).max(), np.abs(ordered).max())) * 1.05
    right.plot([-lim, lim], [-lim, lim], color="black", linewidth=0.8)
    right.set(xlabel="normal quantile", ylabel="studentized residual", title="normal Q-Q")
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def _g(x: float) -> str:
    """Fixed 4-significant-digit formatting, so reports are reproducible byte for byte."""
    if isinstance(x, float) and math.isnan(x):
        return ""
    return f"{float(x):.4g}"


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> List[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return out + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def _file_stem(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-") or "response"


def _sorted_runs(study: Study) -> pd.DataFrame:
    runs = study.runs
    for column in ("point", "replication"):
        if column not in runs.columns:
            raise ValueError(f"study '{study.name}': runs have no '{column}' column")
    if runs.duplicated(["point", "replication"]).any():
        raise ValueError(f"study '{study.name}': more than one run for some (point, replication)")
    return runs.sort_values(["point", "replication"], kind="stable").reset_index(drop=True)


def _sorted_profiles(study: Study) -> pd.DataFrame:
    key = [f.name for f in study.factors] + ["replication", "trial"]
    missing = [c for c in key if c not in study.profiles.columns]
    if missing:
        raise ValueError(f"study '{study.name}': profiles have no column(s) {missing}")
    return study.profiles.sort_values(key, kind="stable").reset_index(drop=True)


def _response_section(study: Study, runs: pd.DataFrame, response: Response, out_dir: pathlib.Path) -> List[str]:
    factors = study.factors
    heading = f"{response.name} — {response.description}" + (f" ({response.phase})" if response.phase else "")
    lines = [f"## {heading}", ""]
    y = _response(runs, response.name)
    if np.ptp(y) == 0:  # nothing to explain: every run gave the same value
        return lines + [f"The same value, {_g(float(y[0]))}, in every run: no decision changes it; no model.", ""]
    table = best_subsets(runs, response.name, factors, study.max_order)
    chosen = select_model(table, study.select)
    rule = "smallest Mallows' Cp" if study.select == "cp" else "largest adjusted R²"
    lines += ["### Best subsets (best model of each size)", ""]
    lines += _md_table(["p", "model", "RSS", "R²", "adj. R²", "Cp", "selected"],
                       [[int(r.p), r.model, _g(r.rss), _g(r.r2), _g(r.adj_r2), _g(r.cp),
                         "yes" if tuple(r.terms) == chosen else ""] for r in table.itertuples()])
    result = fit(runs, response.name, factors, chosen)
    lines += ["", f"### Selected model ({rule}): {_model_label(chosen)}", "",
              f"n = {result.n}, p = {result.p}, R² = {_g(result.r2)}, adj. R² = {_g(result.adj_r2)}, "
              f"residual variance = {_g(result.sigma2)} on {result.df_resid} df.", ""]
    lines += _md_table(["coefficient", "estimate", "std. error", "p"],
                       [[f"`{name}`", _g(result.coef[name]), _g(result.std_err[name]), _g(result.p_values[name])]
                        for name in result.coef.index])
    lines += ["", "Effects are coded sum-to-zero: the last level of a factor has minus the sum of the other "
              "levels' coefficients."]
    matters: List[str] = []
    if chosen:
        table_anova = anova(runs, response.name, factors, chosen)
        lines += ["", "ANOVA (type II sums of squares); the terms with p < 0.05 matter:", ""]
        rows = []
        for label, r in table_anova.iterrows():
            significant = label != "Residual" and r.p_value < ALPHA
            if significant:
                matters.append(label)
            rows.append([label, int(r.df), _g(r.sum_sq), _g(r.mean_sq), _g(r.F), _g(r.p_value), _g(r.share),
                         "yes" if significant else ""])
        lines += _md_table(["term", "df", "SS", "MS", "F", "p", "share of SS", "matters"], rows)
    in_significant = {name for label in matters for name in label.split(":")}
    lines += [""]
    for role in ROLES:
        names = [f.name for f in factors if f.role == role]
        if names:
            yes = [n for n in names if n in in_significant]
            no = [n for n in names if n not in in_significant]
            lines.append(f"* {role} factors that matter (p < 0.05, alone or in an interaction): "
                         f"{', '.join(yes) or 'none'}; no detectable effect: {', '.join(no) or 'none'}.")
    figure = f"residuals-{_file_stem(response.name)}.png"
    plot_residuals(result, out_dir / figure, title=f"{response.name}: {_model_label(chosen)}")
    lines += ["", f"![Residuals of the selected model for {response.name}]({figure})", ""]
    return lines


def _robustness_section(study: Study, runs: pd.DataFrame, response: Response) -> List[str]:
    better = "lower" if response.lower_is_better else "higher"
    lines = [f"### Robustness of {response.name} across environments ({better} is better)", ""]
    if np.ptp(_response(runs, response.name)) == 0:
        return lines + ["The same value in every run and environment.", ""]
    rob = robustness_table(runs, response.name, study.factors, response.lower_is_better)
    columns = list(rob.table.columns)
    lines += _md_table(columns, [[_g(v) if isinstance(v, float) else str(v) for v in row]
                                 for row in rob.table.itertuples(index=False)])
    lines += ["", "Design x environment interactions (a small p: the decision's effect depends on the environment):",
              ""]
    lines += _md_table(["term", "df", "F", "p"], [[label, int(r.df), _g(r.F), _g(r.p_value)]
                                                 for label, r in rob.interactions.iterrows()])
    return lines + [""]


def write_report(study: Study, out_dir: "str | pathlib.Path") -> pathlib.Path:
    """Writes ``out_dir/report.md`` with, per response, the best-subsets table, the selected
    model's coefficients and ANOVA table, which factors matter and a residual figure; then the
    robustness tables (when the study has environment factors) and the learning-profile figures
    (for ``profile_metrics``). Figures are PNGs next to the report. The same data in any row order
    gives byte-identical files. Returns the report's path."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = _sorted_runs(study)
    lines = [f"# {study.title}", "", f"Study `{study.name}`: {len(runs)} runs.", ""]
    lines += _md_table(["factor", "role", "levels"],
                       [[f.name, f.role, ", ".join(f.levels)] for f in study.factors])
    lines += [""]
    for response in study.responses:
        lines += _response_section(study, runs, response, out_dir)
    if any(f.role == "environment" for f in study.factors):
        lines += ["## Robustness across environments", ""]
        for response in study.responses:
            lines += _robustness_section(study, runs, response)
    if study.profiles is not None and study.profile_metrics:
        profiles = _sorted_profiles(study)
        lines += ["## Learning profiles", "", "Mean per trial over replications and environments, "
                  "with 95% confidence bands.", ""]
        for metric in study.profile_metrics:
            figure = f"profile-{_file_stem(metric)}.png"
            plot_profiles(profiles, study.factors, metric, out_dir / figure, title=f"{study.title}: {metric}")
            lines += [f"![Learning profile of {metric}]({figure})", ""]
    text = "\n".join(lines).rstrip("\n") + "\n"
    return _write_atomically(out_dir / "report.md", lambda f: f.write(text.encode("utf-8")))
