#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The chapter-5 figures (PNG, in docs/figures by default), one command:

    .venv/bin/python experiments/chapter5-figures.py [--results /tmp/lara-chapter5] [--out docs/figures]

* chapter5-trajectories.png: the single best fixed set, the hand-written cases and SINS (after
  two passes over the training worlds, frozen) crossing the same three held-out worlds at
  clutter 0.3 (seeds 5000..5002), one replication each;
* chapter5-schema-parameters.png: the schema parameters SINS and the hand-written cases put in
  force along one of those crossings, decision by decision;
* chapter5-learning-profiles.png: worlds solved per block of 20 trials by the still-learning
  SINS of `chapter5.py table`, over the two training passes and the test worlds, per clutter level;
* chapter5-case-library.png: the case library's size (positions) against the worlds seen: left,
  the learners of the table with the defaults (20 cases at most); middle, the table's learners
  with settling cases (experiments/rover-sins-levelling.toml, room for 200); right, SINS allowed
  1000 cases over ten passes over the training worlds, with the defaults' constant adaptation
  rate and with the half-life of the levelling file (seed 100, three learners per level and
  rule, run here);
* chapter5-box-canyon.png: the single best fixed set, SINS with its defaults and SINS in its trap
  configuration (experiments/rover-box-canyon-sins.toml), each after two passes over the 50
  training canyons where it learns, crossing the same three held-out canyons (seeds 7000..7002).

The profiles and the library's left panel read the runs of `python3 experiments/chapter5.py table
--out RESULTS`; the others run what they draw (a few seconds each). Needs the lara module and
matplotlib.
"""
import argparse
import csv
import json
import pathlib
import statistics
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import lara  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
chapter5 = __import__("chapter5")

WORLDS = [5000, 5001, 5002]
CLUTTER = 0.3
CANYONS = [7000, 7001, 7002]
UNCAPPED_PASSES = 10
# The case keys of experiments/rover-sins-levelling.toml, and the adaptation half-lives of the
# library figure's right panel: the defaults' constant rate, and that file's.
LEVELLING_CASES = chapter5.file_sins_keys(chapter5.LEVELLING_SINS_FILE)["cases"]
UNCAPPED_HALF_LIVES = (0.0, LEVELLING_CASES["adaptation_half_life"])


class Tracer:
    """A Python agent that drives a C++ agent and records the schema parameters it uses."""

    def __init__(self, agent):
        self.agent = agent
        self.params = []

    def _record(self):
        p = self.agent.schema_params
        self.params.append((p.goal_gain, p.obstacle_gain, p.sphere_of_influence, p.noise_gain))

    def start(self, z):
        u = self.agent.start(z)
        self._record()
        return u

    def step(self, reward, z):
        u = self.agent.step(reward, z)
        self._record()
        return u

    def end(self, reward, z, outcome):
        self.agent.end(reward, z, outcome)


def crossings(agents: dict, problem: dict, worlds: list, training: int) -> dict:
    """label -> list of (layout, trajectory rows, solved) over `worlds`, and label -> the schema
    parameters along the first of them. `agents` maps a label to (agent, keys, learns); an agent
    that learns first crosses training worlds 0..training-1 twice."""
    sequence = [[0, training], [0, training], [worlds[0], len(worlds)]]
    out, traces = {}, {}
    for label, (name, keys, learns) in agents.items():
        train = 2 * training if learns else 0
        scenario = lara.make_problem("rover-navigation", seed=1, **problem,
                                     world_sequence=sequence if train else [[worlds[0], len(worlds)]])
        agent = lara.make_agent(name, scenario, seed=7, **keys)
        for t in range(1, train + 1):
            scenario.begin_trial(t)
            lara.run_episode(scenario.environment, scenario.task, agent, seed=t)
        rows = []
        for k in range(len(worlds)):
            scenario.begin_trial(train + k + 1)
            tracer = Tracer(agent)
            positions = []
            result = lara.run_episode(scenario.environment, scenario.task, _Positions(tracer, positions), seed=100 + k)
            rows.append((scenario.environment.layout, positions, result.outcome == lara.Outcome.TERMINATED))
            if k == 0 and name != "motor-schemas":
                traces[label] = tracer.params
        out[label] = rows
    return out, traces


class _Positions:
    """Wraps an agent to keep the odometry's positions (z[0], z[1]) it was given."""

    def __init__(self, inner, positions):
        self.inner, self.positions = inner, positions

    def start(self, z):
        self.positions.append((z[0], z[1]))
        return self.inner.start(z)

    def step(self, reward, z):
        self.positions.append((z[0], z[1]))
        return self.inner.step(reward, z)

    def end(self, reward, z, outcome):
        self.positions.append((z[0], z[1]))
        self.inner.end(reward, z, outcome)


def draw_world(ax, layout):
    for o in layout.obstacles:
        ax.add_patch(plt.Circle((o.center[0], o.center[1]), o.radius, color="0.6"))
    ax.plot(*layout.start, "o", color="tab:green", ms=6)
    ax.plot(*layout.goal, "*", color="tab:red", ms=12)
    ax.set_xlim(layout.lower[0], layout.upper[0])
    ax.set_ylim(layout.lower[1], layout.upper[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def figure_trajectories(runs: dict, worlds: list, path: pathlib.Path) -> pathlib.Path:
    labels = list(runs)
    fig, axes = plt.subplots(len(labels), len(worlds), figsize=(3.2 * len(worlds), 3.2 * len(labels)))
    for i, label in enumerate(labels):
        for k, (layout, positions, solved) in enumerate(runs[label]):
            ax = axes[i][k]
            draw_world(ax, layout)
            xs, ys = zip(*positions)
            ax.plot(xs, ys, "-", color="tab:blue", lw=1.0)
            ax.set_title(f"{label}\nworld {worlds[k]}: {'reached' if solved else 'not reached'}", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def figure_parameters(traces: dict, out: pathlib.Path) -> pathlib.Path:
    names = ["goal gain", "obstacle gain", "sphere of influence (m)", "noise gain"]
    fig, axes = plt.subplots(4, 1, figsize=(8, 7), sharex=True)
    for label, params in traces.items():
        t = [0.1 * i for i in range(len(params))]
        for j, ax in enumerate(axes):
            ax.step(t, [p[j] for p in params], where="post", label=label, lw=1.0)
            ax.set_ylabel(names[j], fontsize=8)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel(f"time (s), world {WORLDS[0]}, clutter {CLUTTER}")
    fig.tight_layout()
    path = out / "chapter5-schema-parameters.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def read_trials(folder: pathlib.Path) -> list:
    """The trials of every seed's run under folder (seed-S/results/trials.csv)."""
    rows = []
    for path in sorted(folder.glob("seed-*/results/trials.csv")):
        rows += list(csv.DictReader(open(path)))
    return rows


def uncapped_growth(folder: pathlib.Path, half_life: float, passes: int = UNCAPPED_PASSES) -> dict:
    """clutter level -> (trials, mean positions over the learners) of SINS with room for 1000
    cases and the adaptation half-life given, crossing the training worlds `passes` times."""
    out = {}
    for level in chapter5.LEVELS:
        cases = {"max_cases": 1000, "adaptation_half_life": half_life}
        text = chapter5.experiment_text("sins", {"cases": cases}, {"clutter": level},
                                        [chapter5.TRAIN] * passes, passes * chapter5.TRAIN[1], 3, 100)
        memory = {}
        for r in chapter5.run(folder / f"half-life-{half_life:g}" / str(level), text):
            memory.setdefault(int(r["trial"]), []).append(float(r["memory"]))
        ts = sorted(memory)
        out[level] = (ts, [statistics.mean(memory[t]) for t in ts])
    return out


def mean_memory(rows: list) -> "tuple[list, list]":
    """(trials, mean positions over the learners at each trial) of a run's trials.csv rows."""
    memory = {}
    for r in rows:
        memory.setdefault(int(r["trial"]), []).append(float(r["memory"]))
    ts = sorted(memory)
    return ts, [statistics.mean(memory[t]) for t in ts]


def figure_profiles(results: pathlib.Path, out: pathlib.Path, uncapped: dict) -> "tuple[pathlib.Path, pathlib.Path]":
    """`uncapped`: half-life -> uncapped_growth()."""
    fig, ax = plt.subplots(figsize=(8, 4))
    fig2, (ax2, ax2b, ax3) = plt.subplots(1, 3, figsize=(15, 4))
    block = 20
    colours = {level: f"C{i}" for i, level in enumerate(chapter5.LEVELS)}
    for level in chapter5.LEVELS:
        rows = read_trials(results / "table" / str(level) / "sins-learning")
        if not rows:
            continue
        trials = max(int(r["trial"]) for r in rows)
        xs, ys = [], []
        for a in range(1, trials + 1, block):
            solved = [float(r["reached_goal"]) for r in rows if a <= int(r["trial"]) < a + block]
            xs.append(a + block / 2 - 0.5)
            ys.append(statistics.mean(solved))
        ax.plot(xs, ys, "-o", ms=3, color=colours[level], label=f"clutter {level}")
        ax2.plot(*mean_memory(rows), color=colours[level], label=f"clutter {level}")
        settling = read_trials(results / "table" / str(level) / "sins-levelling-learning")
        if settling:
            ax2b.plot(*mean_memory(settling), color=colours[level], label=f"clutter {level}")
    for x in (100.5, 200.5):
        for a in (ax, ax2, ax2b):
            a.axvline(x, color="0.5", ls="--", lw=0.8)
    ax.set_xlabel("trial (1-100: first pass over the training worlds, 101-200: second, 201-300: test worlds)")
    ax.set_ylabel(f"worlds solved (blocks of {block})")
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=8)
    ax2.set_ylabel("case positions (mean over the learners)")
    ax2.set_title("the table's learners, defaults: at most 20 cases of 5 positions", fontsize=9)
    ax2b.set_title(f"the table's settling learners (half-life {LEVELLING_CASES['adaptation_half_life']:g}): "
                   f"room for {LEVELLING_CASES['max_cases']} cases", fontsize=9)
    for a in (ax2, ax2b):
        a.set_xlabel("worlds seen (trials; testing from 201, frozen or learning)")
        a.set_ylim(0, 160)
        a.legend(fontsize=8)
    for half_life, growth in uncapped.items():
        for level, (ts, positions) in growth.items():
            ax3.plot(ts, positions, "-" if half_life == 0 else "--", color=colours[level],
                     label=f"clutter {level}, " + ("constant rate" if half_life == 0 else f"half-life {half_life:g}"))
    ax3.set_xlabel(f"worlds seen (trials; {UNCAPPED_PASSES} passes over the {chapter5.TRAIN[1]} training worlds)")
    ax3.set_title(f"room for 1000 cases: constant rate (solid), half-life {UNCAPPED_HALF_LIVES[1]:g} (dashed)",
                  fontsize=9)
    ax3.legend(fontsize=7, ncol=2)
    for f in (fig, fig2):
        f.tight_layout()
    p1, p2 = out / "chapter5-learning-profiles.png", out / "chapter5-case-library.png"
    fig.savefig(p1, dpi=90)
    fig2.savefig(p2, dpi=90)
    plt.close(fig)
    plt.close(fig2)
    return p1, p2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default=str(pathlib.Path(tempfile.gettempdir()) / "lara-chapter5"))
    ap.add_argument("--out", default=str(chapter5.ROOT / "docs" / "figures"))
    ap.add_argument("--tuned", default=str(chapter5.ROOT / "experiments" / "chapter5-tuned-fixed.json"))
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tuned = json.loads(pathlib.Path(args.tuned).read_text())
    best = ("motor-schemas", tuned["overall"]["set"], False)
    runs, traces = crossings({"fixed, best overall": best, "hand-written cases": ("hand-cases", {}, False),
                              "SINS (trained, frozen)": ("sins", {"learning_trials": 200}, True)},
                             {"clutter": CLUTTER}, WORLDS, 100)
    print(figure_trajectories(runs, WORLDS, out / "chapter5-trajectories.png"))
    print(figure_parameters(traces, out))
    trap = {"scenery": "box-canyon", "clutter": 0.05, "time_limit": chapter5.TRAP_TIME_LIMIT}
    runs, _ = crossings({"fixed, best overall": best,
                         "SINS, defaults (trained, frozen)": ("sins", {"learning_trials": 100}, True),
                         "SINS, trap configuration (trained, frozen)":
                             ("sins", {**chapter5.file_sins_keys(chapter5.TRAP_SINS_FILE), "learning_trials": 100}, True)},
                        trap, CANYONS, chapter5.TRAP_TRAIN[1])
    print(figure_trajectories(runs, CANYONS, out / "chapter5-box-canyon.png"))
    uncapped = {h: uncapped_growth(pathlib.Path(args.results) / "figures" / "uncapped", h) for h in UNCAPPED_HALF_LIVES}
    for half_life, growth in uncapped.items():
        for level, (ts, positions) in growth.items():
            per_pass = [positions[k * chapter5.TRAIN[1] - 1] for k in range(1, UNCAPPED_PASSES + 1)]
            print(f"half-life {half_life:g}, clutter {level}: positions after each pass "
                  + " ".join(f"{p:.0f}" for p in per_pass))
    for p in figure_profiles(pathlib.Path(args.results), out, uncapped):
        print(p)


if __name__ == "__main__":
    main()
