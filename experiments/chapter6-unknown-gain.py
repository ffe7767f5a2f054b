#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The integrator with an unknown gain (Astrom and Helmersson 1986): costs of the three laws
against the optimal dual cost, and the figures of the laws and of the cautious turn-off.

    python3 experiments/chapter6-unknown-gain.py [--seeds 100-109] [--figures docs/figures]

For each prior (preset "default", b ~ N(1, 1), and "uncertain", b ~ N(0.5, 1)) it runs
experiments/unknown-gain-{ce,cautious,dual}.toml at every seed (10 replications of 100 trials,
each trial a fresh gain from the prior) and prints, per law, the mean cost per trial over the
seeds with its 95% Student-t interval (the seed is the unit) and the smallest and largest seed,
the same over the trials whose gain had |b| < 0.5, and the paired difference to the dual law.
Beside them: the optimal dual cost sigma^2 V_N(y0 / sigma, bhat0 / sqrt(P0)) of the dynamic
program (lara.GainDualSolution, the agent's own grid) and the known-gain floor N sigma^2.

With --figures it writes
* chapter6-gain-laws.png: the normalised control mu against eta = y / sigma of the three laws at
  beta = bhat / sqrt(P) = 0.5, 1 and 2, with N decisions to go;
* chapter6-gain-turn-off.png: one trial of the cautious and the dual law at the same seed, gain
  and noises (prior N(0.05, 1), true gain 1): the output, the belief's mean +- one standard
  deviation, and |mu|. Beliefs are recomputed from the recorded trajectories with
  lara.posterior_gain, the update the agents use.

Needs lara (the Python module) and matplotlib; the lara command from --lara or $LARA_CLI.
"""
import argparse
import csv
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import tomllib

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from chapter6 import interval  # noqa: E402
from seeds import apply_override, dump_toml, parse_range  # noqa: E402

import lara  # noqa: E402
from lara.plot import read_trajectory  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
LAWS = {"ce": "certainty equivalence", "cautious": "cautious", "dual": "dual"}


def run(file: pathlib.Path, overrides: list[str], seed: int, folder: pathlib.Path, cli: str,
        record: list[int] | None = None) -> pathlib.Path:
    """Runs `file` with the overrides at `seed` into `folder` (skipped when already there)."""
    if (folder / "trials.csv").exists():
        return folder
    table = tomllib.loads(file.read_text())
    for o in overrides:
        apply_override(table, o)
    table["experiment"]["seed"] = seed
    if record:
        table["output"] = {"record": record}
    folder.mkdir(parents=True, exist_ok=True)
    config = folder.with_suffix(".toml")
    config.write_text(dump_toml(table))
    done = subprocess.run([cli, "run", str(config), "-o", str(folder), "-q"])
    if done.returncode != 0:
        sys.exit(f"lara run {file} failed at seed {seed} (exit {done.returncode})")
    return folder


def seed_costs(folder: pathlib.Path) -> dict:
    rows = list(csv.DictReader(open(folder / "trials.csv")))
    cost = [float(r["cost"]) for r in rows]
    small = [c for c, r in zip(cost, rows) if abs(float(r["gain"])) < 0.5]
    return {"all": statistics.mean(cost), "small": statistics.mean(small) if small else float("nan")}


def cell(values: list[float]) -> str:
    m, h = interval(values)
    return f"{m:.2f} ± {h:.2f} [{min(values):.2f}, {max(values):.2f}]"


def table(preset: str, seeds: list[int], scratch: pathlib.Path, cli: str) -> None:
    results = {}
    for law in LAWS:
        file = HERE / f"unknown-gain-{law}.toml"
        results[law] = {s: seed_costs(run(file, [f"problem.preset=\"{preset}\""], s, scratch / preset / law / f"seed-{s}",
                                          cli)) for s in seeds}
    config = json.loads((scratch / preset / "dual" / f"seed-{seeds[0]}" / "manifest.json").read_text())["config"]
    problem = config["problem"]
    grid = lara.GainDualParams(**{key: config["agent"][key] for key in lara.GainDualParams()._fields()})
    n, sigma = problem["time_limit"], problem["noise"]
    solution = lara.GainDualSolution(n, grid)
    optimum = sigma ** 2 * solution.value(problem["start"] / sigma, problem["gain_mean"] / problem["gain_std"], n)
    print(f"\n**Prior N({problem['gain_mean']:g}, {problem['gain_std']:g}²)** (preset `{preset}`), σ = {sigma:g}, "
          f"N = {n}: optimal dual cost {optimum:.2f} (the program's value), known-gain floor {n * sigma ** 2:.0f}.\n")
    print("| law | cost per trial | trials with abs(b) < 0.5 | minus dual |")
    print("|---|---|---|---|")
    for law, per_seed in results.items():
        diff = [per_seed[s]["all"] - results["dual"][s]["all"] for s in seeds]
        m, h = interval(diff)
        print(f"| {LAWS[law]} | {cell([r['all'] for r in per_seed.values()])} | "
              f"{cell([r['small'] for r in per_seed.values()])} | {m:+.2f} ± {h:.2f} |")


def figures(out: pathlib.Path, scratch: pathlib.Path, cli: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = 30
    solution = lara.GainDualSolution(n)
    etas = [0.05 * i for i in range(121)]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
    for ax, beta in zip(axes, (0.5, 1.0, 2.0)):
        for law, style in (("certainty-equivalence", ":"), ("cautious", "--"), ("dual", "-")):
            mu = [lara.gain_law_control(law, e, beta, n, solution) for e in etas]
            ax.plot(etas, mu, style, label=law)
        ax.set_title(f"β = b̂/√P = {beta:g}")
        ax.set_xlabel("η = y / σ")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("μ = u √P / σ")
    axes[0].legend()
    fig.suptitle(f"Control laws of the integrator with an unknown gain, {n} decisions to go")
    fig.tight_layout()
    fig.savefig(out / "chapter6-gain-laws.png", dpi=110)
    plt.close(fig)

    overrides = ["problem.gain_mean=0.05", "problem.fix_gain=true", "problem.true_gain=1.0",
                 "experiment.replications=1", "experiment.trials=1"]
    runs = {}
    for law in ("cautious", "dual"):
        folder = run(HERE / f"unknown-gain-{law}.toml", overrides, 100, scratch / "turn-off" / law, cli, record=[1])
        problem = json.loads((folder / "manifest.json").read_text())["config"]["problem"]
        cols, _, _ = read_trajectory(folder / "trajectories" / "rep-0000-trial-0001.csv")
        mean, std = [problem["gain_mean"]], [problem["gain_std"]]
        for k in range(len(cols["u"]) - 1):
            m, s = lara.posterior_gain(mean[-1], std[-1], cols["u"][k], cols["y"][k + 1] - cols["y"][k],
                                       problem["noise"])
            mean.append(m)
            std.append(s)
        mu = [abs(u) * s / problem["noise"] for u, s in zip(cols["u"][:-1], std[:-1])]
        runs[law] = (cols["y"], mean, std, mu)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for law, (y, mean, std, mu) in runs.items():
        t = list(range(len(y)))
        axes[0].plot(t, y, label=law)
        line, = axes[1].plot(t, mean, label=law)
        axes[1].fill_between(t, [m - s for m, s in zip(mean, std)], [m + s for m, s in zip(mean, std)],
                             color=line.get_color(), alpha=0.2)
        axes[2].plot(range(len(mu)), mu, label=law)
    axes[1].axhline(1.0, color="k", lw=0.8, ls=":")
    axes[0].set_title("output y")
    axes[1].set_title("belief over b: mean ± std (true b = 1)")
    axes[2].set_title("|μ|, the normalised push")
    for ax in axes:
        ax.set_xlabel("decision")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle("Prior N(0.05, 1), true gain 1: cautious control turns off, the dual law probes (seed 100)")
    fig.tight_layout()
    fig.savefig(out / "chapter6-gain-turn-off.png", dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="100-109")
    parser.add_argument("--presets", default="default,uncertain")
    parser.add_argument("--figures", type=pathlib.Path)
    parser.add_argument("--out", type=pathlib.Path, help="scratch folder for the runs (kept; reused when rerun)")
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    args = parser.parse_args()
    scratch = args.out or pathlib.Path(tempfile.mkdtemp(prefix="lara-unknown-gain-"))
    seeds = parse_range(args.seeds)
    print(f"seeds {args.seeds}; cost per trial (mean over seeds, 95% CI; [min, max] over seeds)")
    for preset in args.presets.split(","):
        table(preset, seeds, scratch, args.lara)
    if args.figures:
        args.figures.mkdir(parents=True, exist_ok=True)
        figures(args.figures, scratch, args.lara)


if __name__ == "__main__":
    main()
