#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The chapter-6 table: unknown-mass experiment files at several seeds, split by the true mass.

    python3 experiments/chapter6.py experiments/unknown-mass-*.toml --seeds 100-109 \
        [--window 41-50] [--baseline experiments/unknown-mass-most-likely.toml] [--out DIR] \
        [--replications R]

Each file runs once per base seed (`lara run FILE --seed S`). The response of a seed is the
mean cost over the trials of the window (default 41-50) and its replications, in all trials and
in those whose drawn mass (trials.csv column "mass") was light or heavy (for a Gaussian prior:
below or above the prior's median mass, 1 / inverse_mass_mean). A row gives the mean over the
seeds with a 95% Student-t interval (the seed is the unit: each seed is an independent run of
20 replications), the smallest and largest seed, and the share of window trials that left the
box. With --baseline, each row also gives the paired difference to the baseline file over the
same seeds (same seeds: the same masses and gusts trial by trial) with its interval.
--replications replaces the files' count (20) in every run, for narrower intervals per seed.
Stdlib only; the runs go to --out (default a temporary folder).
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

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from seeds import parse_range  # noqa: E402

# Two-sided 97.5% quantiles of Student's t for 1..30 degrees of freedom.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042]


def interval(values: list[float]) -> tuple[float, float]:
    """Mean and 95% half-width over independent values."""
    m = statistics.mean(values)
    if len(values) < 2:
        return m, float("nan")
    t = T975[min(len(values) - 1, len(T975)) - 1]
    return m, t * statistics.stdev(values) / len(values) ** 0.5


def seed_response(folder: pathlib.Path, window: tuple[int, int], split: float) -> dict:
    rows = [r for r in csv.DictReader(open(folder / "trials.csv"))
            if window[0] <= int(r["trial"]) <= window[1]]
    def mean_cost(keep) -> float:
        costs = [float(r["cost"]) for r in rows if keep(r)]
        return statistics.mean(costs) if costs else float("nan")
    return {"all": mean_cost(lambda r: True),
            "light": mean_cost(lambda r: float(r["mass"]) <= split),
            "heavy": mean_cost(lambda r: float(r["mass"]) > split),
            "left": sum(r["outcome"] == "terminated" for r in rows) / len(rows)}


def split_mass(folder: pathlib.Path) -> float:
    """Where light ends: between the hypotheses, or at the Gaussian prior's median mass, from
    the problem's resolved parameters in the run's manifest."""
    problem = json.loads((folder / "manifest.json").read_text())["config"]["problem"]
    if problem["prior"] == "gaussian":
        return 1.0 / problem["inverse_mass_mean"]
    return 0.5 * (problem["light_mass"] + problem["heavy_mass"])


def run_file(path: pathlib.Path, seeds: list[int], window, scratch: pathlib.Path, lara: str,
             replications: int | None = None) -> dict:
    out = {}
    for seed in seeds:
        folder = scratch / path.stem / (f"seed-{seed}" + (f"-r{replications}" if replications else ""))
        if not (folder / "trials.csv").exists():
            extra = ["--replications", str(replications)] if replications else []
            done = subprocess.run([lara, "run", str(path), "--seed", str(seed), "-o", str(folder), "-q", *extra])
            if done.returncode != 0:
                sys.exit(f"lara run {path} failed at seed {seed} (exit {done.returncode})")
        out[seed] = seed_response(folder, window, split_mass(folder))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="+", type=pathlib.Path)
    parser.add_argument("--seeds", default="100-109")
    parser.add_argument("--window", default="41-50")
    parser.add_argument("--baseline", type=pathlib.Path)
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    parser.add_argument("--replications", type=int)
    args = parser.parse_args()
    seeds = parse_range(args.seeds)
    w = parse_range(args.window)
    window = (w[0], w[-1])
    scratch = args.out or pathlib.Path(tempfile.mkdtemp(prefix="lara-chapter6-"))
    results = {p: run_file(p, seeds, window, scratch, args.lara, args.replications) for p in args.experiments}
    base = run_file(args.baseline, seeds, window, scratch, args.lara, args.replications) if args.baseline else None

    print(f"trials {window[0]}-{window[1]}, seeds {args.seeds} (mean over seeds, 95% CI; [min, max] over seeds)")
    head = "| file | all | light | heavy | left the box |"
    if base:
        head += f" all - {args.baseline.stem} |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for path, per_seed in results.items():
        cells = []
        for key in ("all", "light", "heavy"):
            values = [r[key] for r in per_seed.values()]
            m, h = interval(values)
            cells.append(f"{m:.3f} ± {h:.3f} [{min(values):.3f}, {max(values):.3f}]")
        cells.append(f"{statistics.mean(r['left'] for r in per_seed.values()):.1%}")
        if base:
            m, h = interval([per_seed[s]["all"] - base[s]["all"] for s in seeds])
            cells.append(f"{m:+.3f} ± {h:.3f}")
        print(f"| {path.stem} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
