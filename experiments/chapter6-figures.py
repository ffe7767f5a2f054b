#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The chapter-6 figures: trajectories in state space and beliefs over time, as PNG files.

    python3 experiments/chapter6-figures.py --out docs/figures [--seed 100] [--trial 50]

Runs the unknown-mass experiment files at one seed with two replications, recording trial
`--trial` of each ("two runs"), plus the known-mass optima (optimal-light with the light mass,
optimal-heavy with the heavy one), and writes

* chapter6-trajectories.png: (p, v) of the two runs of the Bayes-optimal, dual (plain and with
  the known-mass prior value) and certainty-equivalence agents against optimal-light and
  optimal-heavy;
* chapter6-belief-light.png: P(light) over the decisions of those runs;
* chapter6-belief-mass.png: the belief over the mass (mean and +- one standard deviation) of
  the two runs of the dual and certainty-equivalence agents under the Gaussian prior.

Beliefs are recomputed from the recorded trajectories with lara's own update (lara.posterior_light,
lara.posterior_inverse_mass and lara.mass_moments: the functions the agents use). Needs lara (the
Python module) and matplotlib; the lara command from --lara or $LARA_CLI.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import tomllib

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from seeds import apply_override, dump_toml  # noqa: E402

import lara  # noqa: E402
from lara.plot import read_trajectory  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def record(name: str, file: str, overrides: list[str], seed: int, trial: int, scratch: pathlib.Path,
           cli: str) -> list[dict]:
    """Runs `file` (with overrides) at `seed`, two replications, recording `trial`; the two runs."""
    table = tomllib.loads((HERE / file).read_text())
    for o in overrides:
        apply_override(table, o)
    table["experiment"].update({"replications": 2, "trials": trial, "seed": seed})
    table["output"] = {"record": [trial]}
    folder = scratch / name
    config = scratch / f"{name}.toml"
    config.write_text(dump_toml(table))
    if not (folder / "trials.csv").exists():
        subprocess.run([cli, "run", str(config), "-o", str(folder), "-q"], check=True)
    # The problem's resolved parameters (defaults included), as the run recorded them.
    problem = json.loads((folder / "manifest.json").read_text())["config"]["problem"]
    runs = []
    for rep in range(2):
        cols, _, _ = read_trajectory(folder / "trajectories" / f"rep-{rep:04d}-trial-{trial:04d}.csv")
        runs.append({"name": name, "rep": rep, "problem": problem, **cols})
    return runs


def light_beliefs(run: dict) -> list[float]:
    p = run["problem"]
    light, heavy, noise = p["light_mass"], p["heavy_mass"], p["velocity_noise"]
    dt, bound = p["decision_interval"], p["force_bound"]
    b = [p["prior_light"]]
    for k in range(len(run["u"]) - 1):
        u = max(-bound, min(bound, run["u"][k]))
        b.append(lara.posterior_light(b[-1], dt * u, run["v"][k + 1] - run["v"][k], light, heavy, noise))
    return b


def mass_beliefs(run: dict) -> tuple[list[float], list[float]]:
    p = run["problem"]
    mu0, s0, noise = p["inverse_mass_mean"], p["inverse_mass_std"], p["velocity_noise"]
    dt, bound = p["decision_interval"], p["force_bound"]
    mu, s = mu0, s0
    means, sds = [], []
    for k in range(len(run["u"])):
        m, sd = lara.mass_moments(mu, s, mu0 - 4 * s0, mu0 + 4 * s0)
        means.append(m)
        sds.append(sd)
        if k + 1 < len(run["u"]):
            u = max(-bound, min(bound, run["u"][k]))
            mu, s = lara.posterior_inverse_mass(mu, s, dt * u, run["v"][k + 1] - run["v"][k], noise)
    return means, sds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--trial", type=int, default=50)
    parser.add_argument("--scratch", type=pathlib.Path)
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    args = parser.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scratch = args.scratch or pathlib.Path(tempfile.mkdtemp(prefix="lara-chapter6-figures-"))
    scratch.mkdir(parents=True, exist_ok=True)
    args.out.mkdir(parents=True, exist_ok=True)
    go = lambda name, file, overrides=(): record(name, file, list(overrides), args.seed, args.trial, scratch, args.lara)

    agents = {"Bayes-optimal": go("bayes", "unknown-mass-bayes.toml"),
              "dual": go("dual", "unknown-mass-dual.toml"),
              "dual, known-mass prior value": go("dual-known", "unknown-mass-dual-known.toml"),
              "certainty equivalence (LQR)": go("lqr", "unknown-mass-lqr.toml")}
    light = go("optimal-light", "unknown-mass-bayes.toml", ['agent.assume="light"', "problem.true_mass=0.5"])
    heavy = go("optimal-heavy", "unknown-mass-bayes.toml", ['agent.assume="heavy"', "problem.true_mass=2.0"])

    fig, ax = plt.subplots(figsize=(7, 5.5))
    ax.plot(light[0]["p"], light[0]["v"], "k-", lw=2.5, alpha=0.35, label="optimal-light (m = 0.5)")
    ax.plot(heavy[0]["p"], heavy[0]["v"], "k--", lw=2.5, alpha=0.35, label="optimal-heavy (m = 2)")
    colours = {"Bayes-optimal": "tab:blue", "dual": "tab:red", "dual, known-mass prior value": "tab:orange",
               "certainty equivalence (LQR)": "tab:green"}
    for label, runs in agents.items():
        for run, style in zip(runs, ("-", ":")):
            ax.plot(run["p"], run["v"], style, color=colours[label],
                    label=f"{label}, run {run['rep'] + 1} (m = {run['m'][0]:g})")
    ax.set_xlabel("position p (m)")
    ax.set_ylabel("velocity v (m/s)")
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.axhline(0, color="0.8", lw=0.8)
    ax.axvline(0, color="0.8", lw=0.8)
    ax.set_title(f"Multiple hypotheses, prior P(light) = 0.8: trial {args.trial}, seed {args.seed}")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(args.out / "chapter6-trajectories.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for label, runs in agents.items():
        for run, style in zip(runs, ("-", ":")):
            ax.plot(light_beliefs(run), style, color=colours[label],
                    label=f"{label}, run {run['rep'] + 1} (m = {run['m'][0]:g})")
    ax.set_xlabel("decision")
    ax.set_ylabel("P(light)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("Belief of hypothesis 1 (light) over time")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out / "chapter6-belief-light.png", dpi=110)
    plt.close(fig)

    gaussian = {"dual": go("gaussian-dual", "unknown-mass-gaussian-dual.toml"),
                "certainty equivalence (LQR)": go("gaussian-lqr", "unknown-mass-gaussian-lqr.toml")}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (label, runs) in zip(axes, gaussian.items()):
        for run, colour in zip(runs, ("tab:red", "tab:purple")):
            mean, sd = mass_beliefs(run)
            t = range(len(mean))
            ax.plot(t, mean, color=colour, label=f"run {run['rep'] + 1}: belief mean")
            ax.fill_between(t, [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)],
                            color=colour, alpha=0.2, label=f"run {run['rep'] + 1}: +- 1 sd")
            ax.axhline(run["m"][0], color=colour, ls="--", lw=1, label=f"run {run['rep'] + 1}: true mass")
        ax.set_title(label)
        ax.set_xlabel("decision")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("mass (kg)")
    fig.suptitle("Unknown parameter: the belief over the mass over time")
    fig.tight_layout()
    fig.savefig(args.out / "chapter6-belief-mass.png", dpi=110)
    plt.close(fig)
    for f in ("chapter6-trajectories.png", "chapter6-belief-light.png", "chapter6-belief-mass.png"):
        print(args.out / f)


if __name__ == "__main__":
    main()
