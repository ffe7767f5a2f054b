# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Learning curves from lara results folders, in the thesis's style.

    python -m lara.plot RESULTS [RESULTS ...] [--out FIGURE.png] [--optimum COST] [--title T]
                        [--left COLUMN]

Draws average steps per trial (or, with ``--left upright_steps``, another summary column with
``_mean`` and ``_ci95``, such as the pendulum's decisions upright) and average cost per trial
against the trial number, each with
its 95% confidence band across replications (from ``summary.csv``); several folders are drawn
on the same axes for comparison. The output format follows the extension (PNG or SVG).

    python -m lara.plot --trajectories TRAJ.csv [TRAJ.csv ...] [--label L ...] --out FIGURE.png

draws recorded trials (``trajectories/rep-NNNN-trial-NNNN.csv`` of a results folder, or
``lara run PROBLEM --trajectory``) instead: one panel per state and action column against the
decision, e.g. a learned trial next to the optimal one.

    python -m lara.plot --values VALUES.csv [VALUES.csv ...] [--label L ...] --out FIGURE.png

draws value-function maps (``values/rep-NNNN-trial-NNNN.csv``, written when an experiment file
sets ``[output] value_map``) as heat maps of the cost-to-go (minus the value), one panel per file
on one colour scale, e.g. the learned Q's max over actions next to the value-iteration V.
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import sys
from typing import Dict, List, Optional, Sequence

from lara._optional import MissingDependency, require

__all__ = ["read_summary", "plot_learning_curves", "read_trajectory", "plot_trajectories", "read_value_map",
           "plot_value_maps", "main"]

SUMMARY_COLUMNS = ["trial", "n", "steps_mean", "steps_sd", "steps_ci95", "cost_mean", "cost_sd",
                   "cost_ci95", "terminated_fraction"]


def read_summary(results: "str | pathlib.Path") -> Dict[str, List[float]]:
    """The columns of ``RESULTS/summary.csv`` (including any problem-metric columns after the
    fixed ones; an empty cell is NaN) as lists of floats; raises ValueError naming the file when
    it is missing or not a lara summary."""
    path = pathlib.Path(results) / "summary.csv"
    if not path.is_file():
        raise ValueError(f"{path}: no summary (is '{results}' a finished lara results folder?)")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        # Problems with trial metrics (the pendulum) append columns after these.
        if (reader.fieldnames or [])[:len(SUMMARY_COLUMNS)] != SUMMARY_COLUMNS:
            raise ValueError(f"{path}: unexpected columns {reader.fieldnames}")
        names = list(reader.fieldnames or [])
        columns: Dict[str, List[float]] = {c: [] for c in names}
        for row in reader:
            for c in names:
                columns[c].append(float(row[c]) if row[c] != "" else float("nan"))
    if not columns["trial"]:
        raise ValueError(f"{path}: the summary has no trials")
    return columns


def plot_learning_curves(results: Sequence["str | pathlib.Path"], out: "str | pathlib.Path",
                         labels: Optional[Sequence[str]] = None, optimum: Optional[float] = None,
                         title: Optional[str] = None, left: str = "steps") -> pathlib.Path:
    """Writes the two-panel learning-curve figure for one or more results folders to ``out``."""
    matplotlib = require("matplotlib", "lara.plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    if out.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"--out must end in .png or .svg, got '{out}'")
    labels = list(labels) if labels else [pathlib.Path(r).name for r in results]
    if len(labels) != len(results):
        raise ValueError(f"{len(labels)} labels for {len(results)} results folders")
    fig, (ax_steps, ax_cost) = plt.subplots(1, 2, figsize=(11, 4.2))
    for folder, label in zip(results, labels):
        s = read_summary(folder)
        if f"{left}_mean" not in s or f"{left}_ci95" not in s:
            raise ValueError(f"{folder}: summary.csv has no {left}_mean and {left}_ci95 columns")
        t = s["trial"]
        for ax, key in ((ax_steps, left), (ax_cost, "cost")):
            mean, ci = s[f"{key}_mean"], s[f"{key}_ci95"]
            (line,) = ax.plot(t, mean, label=f"{label} (n={int(s['n'][-1])})")
            ax.fill_between(t, [m - c for m, c in zip(mean, ci)], [m + c for m, c in zip(mean, ci)],
                            color=line.get_color(), alpha=0.2, linewidth=0)
    if optimum is not None:
        ax_cost.axhline(optimum, color="black", linestyle="--", linewidth=1, label="optimum")
    ax_steps.set(xlabel="trial", ylabel=f"average {left.replace('_', ' ')} per trial")
    ax_cost.set(xlabel="trial", ylabel="average cost per trial")
    for ax in (ax_steps, ax_cost):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp" + out.suffix)
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    tmp.replace(out)  # never a half-written figure
    return out


def _start_figure(out: "str | pathlib.Path", files: Sequence[object], labels: Optional[Sequence[str]],
                  what: str) -> "tuple[object, pathlib.Path, List[str]]":
    """pyplot on the Agg backend, the checked output path and one label per input file."""
    matplotlib = require("matplotlib", "lara.plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    if out.suffix.lower() not in (".png", ".svg"):
        raise ValueError(f"--out must end in .png or .svg, got '{out}'")
    labels = list(labels) if labels else [pathlib.Path(str(f)).stem for f in files]
    if len(labels) != len(files):
        raise ValueError(f"{len(labels)} labels for {len(files)} {what}")
    return plt, out, labels


def _save_figure(plt: object, fig: object, out: pathlib.Path, dpi: int = 100) -> pathlib.Path:
    """Writes the figure through a temporary name, so a figure is never half-written."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp" + out.suffix)
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    tmp.replace(out)
    return out


def read_evaluations(results: "str | pathlib.Path") -> Dict[int, List["tuple[float, float]"]]:
    """Per replication, the (training steps, mean greedy return) of each evaluation point of a
    results folder's evaluations.csv."""
    path = pathlib.Path(results) / "evaluations.csv"
    if not path.exists():
        raise ValueError(f"{results}: no evaluations.csv (the experiment needs an [evaluation] table)")
    sums: Dict["tuple[int, int]", List[float]] = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        for row in reader:
            key = (int(row["replication"]), int(row["trial"]))
            entry = sums.setdefault(key, [float(row["training_steps"]), 0.0, 0.0])
            entry[1] += float(row["total_reward"])
            entry[2] += 1
    if not sums:
        raise ValueError(f"{path}: no evaluation episodes")
    out: Dict[int, List["tuple[float, float]"]] = {}
    for (rep, _), (steps, total, n) in sorted(sums.items()):
        out.setdefault(rep, []).append((steps, total / n))
    return out


def plot_evaluations(results: Sequence["str | pathlib.Path"], out: "str | pathlib.Path",
                     labels: Optional[Sequence[str]] = None, references: Sequence["tuple[str, float]"] = (),
                     title: Optional[str] = None) -> pathlib.Path:
    """The greedy return against training steps: each replication thin, the mean over them at
    each evaluation point thick (plotted at the mean training steps), reference returns dashed."""
    plt, out, labels = _start_figure(out, results, labels, "results folders")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for folder, label in zip(results, labels):
        reps = read_evaluations(folder)
        (line,) = ax.plot([], [])
        colour = line.get_color()
        for points in reps.values():
            ax.plot([p[0] for p in points], [p[1] for p in points], color=colour, alpha=0.25, linewidth=0.8)
        count = min(len(p) for p in reps.values())
        mean_steps = [sum(p[i][0] for p in reps.values()) / len(reps) for i in range(count)]
        mean_return = [sum(p[i][1] for p in reps.values()) / len(reps) for i in range(count)]
        ax.plot(mean_steps, mean_return, color=colour, linewidth=2, label=f"{label} (mean of {len(reps)})")
    for (name, value), style in zip(references, ["--", ":", "-.", (0, (5, 1))] * len(references)):
        ax.axhline(value, color="black", linestyle=style, linewidth=1, label=f"{name}: {value:g}")
    ax.set(xlabel="environment steps of training", ylabel="mean greedy return per episode")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return _save_figure(plt, fig, out, dpi=120)


def read_trajectory(path: "str | pathlib.Path") -> "tuple[Dict[str, List[float]], List[str], List[str]]":
    """A TrajectoryRecorder CSV: its columns as floats (empty cells NaN), the state names and the
    action names (the header is ``t,<states>,<z_observations>,<actions>,reward``)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such trajectory file")
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        names = list(reader.fieldnames or [])
        z = [i for i, n in enumerate(names) if n.startswith("z_")]
        if len(names) < 4 or names[0] != "t" or names[-1] != "reward" or not z:
            raise ValueError(f"{path}: not a lara trajectory (columns {names})")
        columns: Dict[str, List[float]] = {n: [] for n in names}
        for row in reader:
            for n in names:
                columns[n].append(float(row[n]) if row[n] != "" else float("nan"))
    return columns, names[1:z[0]], names[z[-1] + 1:-1]


def plot_trajectories(files: Sequence["str | pathlib.Path"], out: "str | pathlib.Path",
                      labels: Optional[Sequence[str]] = None, title: Optional[str] = None) -> pathlib.Path:
    """Writes one panel per state and action of the recorded trials ``files`` to ``out``."""
    plt, out, labels = _start_figure(out, files, labels, "trajectory files")
    data = [read_trajectory(f) for f in files]
    panels = data[0][1] + data[0][2]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6), squeeze=False)
    for (columns, _, _), label in zip(data, labels):
        for ax, name in zip(axes[0], panels):
            if name not in columns:
                raise ValueError(f"trajectory '{label}' has no column '{name}'")
            ax.plot(columns["t"], columns[name], label=label, linewidth=1)
    for ax, name in zip(axes[0], panels):
        ax.set(xlabel="decision", ylabel=name)
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save_figure(plt, fig, out)


def read_value_map(path: "str | pathlib.Path") -> "tuple[List[str], List[float], List[float], List[List[float]]]":
    """A value-map CSV (``z0,z1,value`` with z0 varying slowest): the two observation names, the
    grid coordinates along each and the values as rows indexed [i0][i1]."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such value-map file")
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        if len(header) != 3 or header[2] != "value":
            raise ValueError(f"{path}: not a lara value map (columns {header})")
        rows = [(float(a), float(b), float(v)) for a, b, v in reader]
    z0 = sorted({r[0] for r in rows})
    z1 = sorted({r[1] for r in rows})
    if len(rows) != len(z0) * len(z1):
        raise ValueError(f"{path}: {len(rows)} rows do not form a {len(z0)} x {len(z1)} grid")
    values = [[rows[i * len(z1) + j][2] for j in range(len(z1))] for i in range(len(z0))]
    return header[:2], z0, z1, values


def plot_value_maps(files: Sequence["str | pathlib.Path"], out: "str | pathlib.Path",
                    labels: Optional[Sequence[str]] = None, title: Optional[str] = None) -> pathlib.Path:
    """Writes cost-to-go heat maps (minus the value) of the value-map CSVs ``files`` to ``out``."""
    plt, out, labels = _start_figure(out, files, labels, "value-map files")
    maps = [read_value_map(f) for f in files]
    costs = [[[-v for v in row] for row in m[3]] for m in maps]
    lo = min(min(min(r) for r in c) for c in costs)
    hi = max(max(max(r) for r in c) for c in costs)
    fig, axes = plt.subplots(1, len(files), figsize=(4.2 * len(files) + 1.0, 3.8), squeeze=False,
                             constrained_layout=True)
    image = None
    for ax, (names, z0, z1, _), cost, label in zip(axes[0], maps, costs, labels):
        # Rows of the image are z1 (vertical axis), columns z0.
        grid = [[cost[i][j] for i in range(len(z0))] for j in range(len(z1))]
        image = ax.imshow(grid, origin="lower", aspect="auto", extent=(z0[0], z0[-1], z1[0], z1[-1]),
                          vmin=lo, vmax=hi, cmap="viridis")
        ax.set(xlabel=names[0], ylabel=names[1], title=label)
    fig.colorbar(image, ax=axes[0].tolist(), label="cost to go (minus the value)")
    if title:
        fig.suptitle(title)
    return _save_figure(plt, fig, out)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lara.plot", description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+", help="results folders written by `lara run` "
                        "(with --trajectories: trajectory CSV files)")
    parser.add_argument("--trajectories", action="store_true",
                        help="draw recorded trials (trajectory CSVs) instead of learning curves")
    parser.add_argument("--values", action="store_true",
                        help="draw value-map CSVs as cost-to-go heat maps instead of learning curves")
    parser.add_argument("--evaluations", action="store_true",
                        help="draw the greedy evaluation returns (evaluations.csv) against training steps")
    parser.add_argument("--reference", action="append", default=[], metavar="NAME=RETURN",
                        help="with --evaluations: a reference return drawn dashed (repeatable)")
    parser.add_argument("--out", "-o", help="figure file (.png or .svg); default RESULTS/learning-curves.png")
    parser.add_argument("--label", action="append", help="legend label, once per folder")
    parser.add_argument("--optimum", type=float, help="draw the optimal cost as a reference line")
    parser.add_argument("--title")
    parser.add_argument("--left", default="steps",
                        help="summary column drawn on the left panel (default steps; e.g. upright_steps)")
    args = parser.parse_args(argv)
    try:
        require("matplotlib", "lara.plot")
    except MissingDependency as e:
        print(f"lara.plot: error: {e}", file=sys.stderr)
        return 2
    out = args.out or str(pathlib.Path(args.results[0]) / "learning-curves.png")
    if (args.trajectories or args.values) and not args.out:
        out = str(pathlib.Path(args.results[0]).with_suffix(".png"))
    try:
        if args.evaluations:
            refs = []
            for text in args.reference:
                name, sep, value = text.rpartition("=")
                try:
                    refs.append((name, float(value)))
                except ValueError:
                    raise ValueError(f"--reference must be NAME=RETURN, got '{text}'") from None
                if not sep or not name:
                    raise ValueError(f"--reference must be NAME=RETURN, got '{text}'")
            path = plot_evaluations(args.results, args.out or str(pathlib.Path(args.results[0]) / "evaluations.png"),
                                    args.label, refs, args.title)
        elif args.values:
            path = plot_value_maps(args.results, out, args.label, args.title)
        elif args.trajectories:
            path = plot_trajectories(args.results, out, args.label, args.title)
        else:
            path = plot_learning_curves(args.results, out, args.label, args.optimum, args.title, args.left)
    except ValueError as e:
        print(f"lara.plot: error: {e}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
