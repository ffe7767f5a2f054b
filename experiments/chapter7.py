#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The chapter-7 tables and figures: the Mars rover's agents over every scenario and prior.

    python3 experiments/chapter7.py [--seeds 100-109] [--window 201-400] [--out DIR]
                                    [--figures docs/figures]

Runs experiments/mars-rover/{automaton,passive-automaton,passive-likely,active-rover,mars-dp}.toml
(mars-dp in the two-site scenarios only) for every scenario (collinear, triangle, cluttered) and prior
(equal, lower-left-90), once per base seed (`lara run FILE --seed S`, one replication of 400
trials). The response of a seed is the mean over the trials of the window (default 201-400,
after 200 trials of learning) of energy, delivered, collisions and time. A table row gives the
mean over the seeds with a 95% Student-t interval and the smallest and largest seed; the
paired rows give the difference of two agents seed by seed (the same seed draws the same rock
sites trial by trial for every agent). The triangle rows add the exact reference's expected
energy (lara.MarsExactReference, default grid) and each agent's ratio to it.

With --figures, also writes (from seed --figure-seed, default 100):
* chapter7-automata.png: the two finite-state agents as state diagrams (two sites, plan p1, p2);
* chapter7-detection.png: the detector's probability of reporting the rock over distance
  (the quadratic default and the RockSample option);
* chapter7-trajectories-<scenario>-<prior>.png: one trial with the rock at the far site, every
  agent's path on the map (true positions);
* chapter7-beliefs-<scenario>-<prior>.png: the belief in site 0 along those trials, recomputed
  from the recorded observations with the agents' own update (lara.replay_site_beliefs);
* chapter7-value.png: the exact reference's value over the terrain in the triangle with
  complete knowledge (rock known at either site) and with incomplete knowledge (b = 0.5).

Needs lara (the Python module) and matplotlib; the lara command from --lara or $LARA_CLI.
"""
import argparse
import csv
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import tomllib

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from chapter6 import interval  # noqa: E402
from seeds import dump_toml, parse_range  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
FILES = HERE / "mars-rover"
AGENTS = ["automaton", "passive-automaton", "passive-likely", "active-rover", "mars-dp"]
SCENARIOS = ["collinear", "triangle", "cluttered"]
PRIORS = ["equal", "lower-left-90"]
METRICS = ["energy", "delivered", "collisions", "time"]


def two_sites(scenario: str) -> bool:
    return scenario != "cluttered"


def run(agent: str, scenario: str, prior: str, seed: int, scratch: pathlib.Path, lara: str, record=()) -> pathlib.Path:
    table = tomllib.loads((FILES / f"{agent}.toml").read_text())
    table["problem"]["scenario"] = scenario
    table["problem"]["prior"] = prior
    if record:
        table.setdefault("output", {})["record"] = list(record)
    folder = scratch / f"{scenario}-{prior}" / agent / f"seed-{seed}"
    if not (folder / "trials.csv").exists():
        folder.parent.mkdir(parents=True, exist_ok=True)
        path = folder.parent / f"seed-{seed}.toml"
        path.write_text(dump_toml(table))
        done = subprocess.run([lara, "run", str(path), "--seed", str(seed), "-o", str(folder), "-q"])
        if done.returncode != 0:
            sys.exit(f"lara run {path} failed (exit {done.returncode})")
    return folder


def trials(folder: pathlib.Path, window) -> list[dict]:
    return [r for r in csv.DictReader(open(folder / "trials.csv")) if window[0] <= int(r["trial"]) <= window[1]]


def response(rows: list[dict]) -> dict:
    return {m: statistics.mean(float(r[m]) for r in rows) for m in METRICS}


def cell(values: list[float], digits: int = 2) -> str:
    m, h = interval(values)
    return f"{m:.{digits}f} ± {h:.{digits}f} [{min(values):.{digits}f}, {max(values):.{digits}f}]"


def tables(args, seeds, window, scratch) -> None:
    print(f"trials {window[0]}-{window[1]} of 400, seeds {args.seeds}: mean over seeds ± 95% CI [min, max over seeds]\n")
    for scenario in SCENARIOS:
        for prior in PRIORS:
            agents = [a for a in AGENTS if a != "mars-dp" or two_sites(scenario)]
            per = {a: {s: response(trials(run(a, scenario, prior, s, scratch, args.lara), window)) for s in seeds}
                   for a in agents}
            reference = None
            if scenario == "triangle":
                import lara

                problem = lara.make_problem("mars-rover", scenario=scenario, prior=prior)
                reference = lara.MarsExactReference(problem).expected_energy()
            print(f"### {scenario}, {prior}\n")
            head = "| agent | energy | delivered | collisions | time (s) |" + (" energy / reference |" if reference else "")
            print(head)
            print("|" + "---|" * (head.count("|") - 1))
            for a in agents:
                cells = [cell([per[a][s][m] for s in seeds], 3 if m == "delivered" else 2) for m in METRICS]
                if reference:
                    ratio = statistics.mean(per[a][s]["energy"] for s in seeds) / reference
                    cells.append(f"{ratio:.3f}")
                print(f"| {a} | " + " | ".join(cells) + " |")
            if reference:
                print(f"| exact reference (expected) | {reference:.2f} | | | | 1 |")
            print()
            for better, worse in [("passive-automaton", "automaton"), ("active-rover", "passive-automaton"),
                                  ("active-rover", "automaton"), ("active-rover", "passive-likely")] + ([("mars-dp", "passive-automaton")] if two_sites(scenario) else []):
                diff = [per[better][s]["energy"] - per[worse][s]["energy"] for s in seeds]
                success = [per[better][s]["delivered"] - per[worse][s]["delivered"] for s in seeds]
                print(f"* energy, {better} - {worse}: {cell(diff, 3)}; delivered: {cell(success, 3)}")
            print()


def automata_figure(plt, path: pathlib.Path) -> None:
    """The automata of mars/automata.hpp drawn as state diagrams for a two-site plan (p1, p2):
    the non-learning one moves on by contact only; the passive one also by its beliefs b."""
    states = {"seek p1": (0.2, 0.75), "seek p2": (0.8, 0.75), "return to base": (0.5, 0.35), "delivered": (0.5, 0.08)}
    contact = [("seek p1", "seek p2", "p1 reached,\nno rock", 0.0), ("seek p1", "return to base", "rock\npicked up", 0.0),
               ("seek p2", "return to base", "rock\npicked up", 0.0), ("return to base", "delivered", "base reached", 0.0)]
    beliefs = [("seek p1", "seek p2", "b(p1) <= 0.02\nor b(p2) > 0.95", 0.35),
               ("seek p2", "seek p1", "b(p1) > 0.02 again\nor b(p1) > 0.95", 0.35)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, (title, edges) in zip(axes, [("automaton (non-learning): moves on by contact", contact),
                                         ("passive-automaton: also by its beliefs b", contact + beliefs)]):
        ax.set_axis_off()
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_title(title, fontsize=9)
        for name, (x, y) in states.items():
            ax.text(x, y, name, ha="center", va="center", fontsize=9,
                    bbox=dict(boxstyle="round,pad=0.5", fc="lightyellow" if name != "delivered" else "honeydew", ec="0.3"))
        ax.annotate("start", xy=(0.2, 0.81), xytext=(0.2, 0.97), ha="center", fontsize=8,
                    arrowprops=dict(arrowstyle="->", color="0.3"))
        for a, b, label, bend in edges:
            (xa, ya), (xb, yb) = states[a], states[b]
            color = "tab:blue" if bend else "0.2"
            ax.annotate("", xy=(xb, yb), xytext=(xa, ya),
                        arrowprops=dict(arrowstyle="->", color=color, shrinkA=22, shrinkB=22,
                                        connectionstyle=f"arc3,rad={bend}"))
            mx, my = (xa + xb) / 2, (ya + yb) / 2
            if bend:
                my += -0.16 if xb > xa else 0.17  # arc3 with rad > 0 bends to the right of the way
            ax.text(mx, my, label, ha="center", va="center", fontsize=7, color=color,
                    bbox=dict(fc="white", ec="none", alpha=0.8))
    fig.suptitle("the finite-state agents; plan p1, p2: nearest first (or likely-nearest); "
                 "a site reached without the rock is ruled out", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figures(args, scratch) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    import lara
    from lara.plot import read_trajectory

    out = args.figures
    out.mkdir(parents=True, exist_ok=True)
    seed = args.figure_seed
    automata_figure(plt, out / "chapter7-automata.png")

    d = np.linspace(0, 4, 200)
    fig, ax = plt.subplots(figsize=(5, 3.2))
    quad = np.where(d < 3, 0.9 * (1 - (d / 3) ** 2), 0)
    rock = np.where(d < 3, 0.5 * (1 + 2 ** (-d / 1.0)), 0)
    ax.plot(d, quad, label="quadratic (default): p0 (1 - (d/h)^2), h = 3 m")
    ax.plot(d, rock, label="rocksample: (1 + 2^(-d/d_half)) / 2, d_half = 1 m")
    ax.plot(d, np.where(d < 3, 1 - rock, 0), "--", label="rocksample: false report at an empty site")
    ax.set_xlabel("distance from the site centre (m)")
    ax.set_ylabel("P(report) per decision")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "chapter7-detection.png", dpi=120)
    plt.close(fig)

    for scenario, prior in [("triangle", "equal"), ("triangle", "lower-left-90"), ("cluttered", "equal")]:
        problem = lara.make_problem("mars-rover", scenario=scenario, prior=prior)
        layout = problem.environment.layout
        agents = [a for a in AGENTS if a != "mars-dp" or two_sites(scenario)]
        # The trial to show: the first in the window whose rock lies at the site farthest from the base.
        far = max(range(len(layout.sites)), key=lambda k: np.hypot(*(layout.sites[k].center - layout.base.center)))
        folder = run("automaton", scenario, prior, seed, scratch, args.lara)
        rows = [r for r in csv.DictReader(open(folder / "trials.csv")) if int(r["trial"]) > 200]
        trial = next(int(r["trial"]) for r in rows if int(float(r["rock_site"])) == far)
        paths = {}
        for a in agents:
            f = run(a, scenario, prior, seed, scratch / "recorded" / str(trial), args.lara, record=(trial,))
            columns, _, _ = read_trajectory(f / "trajectories" / f"rep-0000-trial-{trial:04d}.csv")
            paths[a] = {k: np.asarray(v) for k, v in columns.items()}
        fig, ax = plt.subplots(figsize=(5.5, 5.5))
        for o in layout.obstacles:
            ax.add_patch(plt.Circle(o.center, o.radius, color="0.6"))
        total = sum(s.prior for s in layout.sites)
        for k, s in enumerate(layout.sites):
            ax.add_patch(plt.Circle(s.center, s.radius, color="orange"))
            ax.add_patch(plt.Circle(s.center, problem.environment.params.detector.horizon, fill=False, ls=":", color="orange"))
            ax.annotate(f"site {k} (prior {s.prior / total:.2f})", s.center + np.array([0.6, 0.3]), fontsize=7)
        ax.add_patch(plt.Circle(layout.base.center, layout.base.radius, color="green", alpha=0.3))
        for a, t in paths.items():
            ax.plot(t["x"], t["y"], lw=1.2, label=f"{a} ({t['x'].size - 1} decisions)")
        ax.set_xlim(layout.lower[0], layout.upper[0])
        ax.set_ylim(layout.lower[1], layout.upper[1])
        ax.set_aspect("equal")
        ax.set_title(f"{scenario}, {prior}: trial {trial} at seed {seed} (rock at the far site, {far})", fontsize=8)
        ax.legend(fontsize=7, loc="upper left")
        fig.tight_layout()
        fig.savefig(out / f"chapter7-trajectories-{scenario}-{prior}.png", dpi=120)
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(5.5, 3.2))
        for a, t in paths.items():
            positions = np.column_stack([t["z_x_est"], t["z_y_est"]])
            flags = np.column_stack([t[f"z_seen_{k}"] for k in range(len(layout.sites))])
            contact_only = a == "automaton"
            b = lara.replay_site_beliefs(problem, positions, t["z_carrying"], flags, detections=not contact_only)
            ax.plot(0.1 * np.arange(b.shape[0]), b[:, 0], label=a)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("belief: rock at site 0")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"chapter7-beliefs-{scenario}-{prior}.png", dpi=120)
        plt.close(fig)

    problem = lara.make_problem("mars-rover", scenario="triangle", prior="equal")
    ref = lara.MarsExactReference(problem)
    xs = np.linspace(0.5, 19.5, 77)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, (b0, title) in zip(axes, [(1.0, "complete: rock at site 0"), (0.0, "complete: rock at site 1"),
                                      (0.5, "incomplete: b = 0.5")]):
        v = np.array([[ref.value(x, y, b0) for x in xs] for y in xs])
        im = ax.contourf(xs, xs, v, levels=20)
        fig.colorbar(im, ax=ax, label="expected energy to go")
        ax.set_title(title, fontsize=9)
        ax.set_aspect("equal")
        for s in problem.environment.layout.sites:
            ax.add_patch(plt.Circle(s.center, s.radius, color="orange"))
    fig.suptitle("the exact reference's value over the triangle's terrain", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "chapter7-value.png", dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="100-109")
    parser.add_argument("--window", default="201-400")
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--figures", type=pathlib.Path)
    parser.add_argument("--figure-seed", type=int, default=100)
    parser.add_argument("--no-tables", action="store_true", help="only the figures")
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    args = parser.parse_args()
    seeds = parse_range(args.seeds)
    w = parse_range(args.window)
    scratch = args.out or pathlib.Path(tempfile.mkdtemp(prefix="lara-chapter7-"))
    if not args.no_tables:
        tables(args, seeds, (w[0], w[-1]), scratch)
    if args.figures:
        figures(args, scratch)


if __name__ == "__main__":
    main()
