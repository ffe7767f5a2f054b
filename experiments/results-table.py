#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Prints the docs/results-chapter4.md table rows of finished results folders (stdlib only).

    python3 experiments/results-table.py --optimum COST RESULTS [RESULTS ...]

Per folder, at the last trial: steps and cost (mean +- 95% CI from summary.csv), cost / optimum,
the first trial's mean cost, the fraction of replications not terminated, the mean memory
(trials.csv), the learning time per replication (timing.csv, summed over trials, averaged over
replications) and, for the pendulum, the replications that got upright, the mean decisions until
first upright, the mean decisions upright and the replications upright for at least half the trial.
"""
import argparse
import csv
import pathlib
import statistics


def row(folder: pathlib.Path, optimum: float) -> str:
    summary = list(csv.DictReader(open(folder / "summary.csv")))
    trials = list(csv.DictReader(open(folder / "trials.csv")))
    timing = list(csv.DictReader(open(folder / "timing.csv")))
    last, first = summary[-1], summary[0]
    t_last = int(last["trial"])
    at_last = [r for r in trials if int(r["trial"]) == t_last]
    memory = statistics.mean(int(r["memory"]) for r in at_last)
    per_rep = {}
    for r in timing:
        per_rep[r["replication"]] = per_rep.get(r["replication"], 0.0) + float(r["wall_time_s"])
    learn_time = statistics.mean(per_rep.values())
    cost = float(last["cost_mean"])
    cells = [folder.name, f"{float(last['steps_mean']):.1f} ± {float(last['steps_ci95']):.1f}",
             f"{cost:.3f} ± {float(last['cost_ci95']):.3f}", f"{cost / optimum:.2f}",
             f"{float(first['cost_mean']):.2f}", f"{1 - float(last['terminated_fraction']):.2f}",
             f"{memory:.0f}", f"{learn_time:.3f}"]
    if "upright_steps_mean" in last:
        n = len(at_last)
        up = sum(float(r["first_upright"]) >= 0 for r in at_last)
        half = sum(float(r["upright_steps"]) >= int(r["steps"]) / 2 for r in at_last)
        fu = last["first_upright_mean"]
        cells += [f"{up}/{n}", f"{float(fu):.0f}" if fu else "—",
                  f"{float(last['upright_steps_mean']):.0f} ± {float(last['upright_steps_ci95']):.0f}", f"{half}/{n}"]
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--optimum", type=float, required=True)
    parser.add_argument("results", nargs="+", type=pathlib.Path)
    args = parser.parse_args()
    for folder in args.results:
        print(row(folder, args.optimum))


if __name__ == "__main__":
    main()
