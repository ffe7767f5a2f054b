#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Runs an experiment file at several base seeds and prints one row per seed (stdlib only).

    python3 experiments/seeds.py EXPERIMENT.toml --seeds 100-109 --optimum 1.4394 \
        [--trials N] [--replications R] [--set agent.alpha=0.3 ...] [--window 40-50]

Per seed, at the last trial: the mean cost (and cost / optimum, and cost / the first trial's
mean cost), the replications that left the box at the last trial (outcome "terminated") and
the replications that left at least once in the window of trials. The last line gives the
mean, the smallest and the largest figure over the seeds. `--set key=value` overrides a key of the file (dotted path, TOML value), so a
tuning grid needs no edited copies. `--mean-window A-B` adds the mean cost over trials A..B.
The results go to a scratch folder (`--out`, default a temporary one) per seed.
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


def parse_range(text: str) -> list[int]:
    values: list[int] = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            values += list(range(int(a), int(b) + 1))
        else:
            values.append(int(part))
    return values


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise ValueError(f"cannot write {v!r} as TOML")


def dump_toml(table: dict, prefix: str = "") -> str:
    scalars = [f"{k} = {toml_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    out = ""
    if scalars:
        out += (f"[{prefix}]\n" if prefix else "") + "\n".join(scalars) + "\n\n"
    for k, v in table.items():
        if isinstance(v, dict):
            out += dump_toml(v, f"{prefix}.{k}" if prefix else k)
    return out


def apply_override(table: dict, assignment: str) -> None:
    key, _, text = assignment.partition("=")
    if not key or not _:
        raise SystemExit(f"--set: expected key=value, got {assignment!r}")
    value = tomllib.loads(f"v = {text}")["v"]
    *parents, leaf = key.split(".")
    for p in parents:
        table = table.setdefault(p, {})
    table[leaf] = value


def seed_row(folder: pathlib.Path, window: tuple[int, int], mean_window) -> dict:
    trials = list(csv.DictReader(open(folder / "trials.csv")))
    last = max(int(r["trial"]) for r in trials)
    at_last = [r for r in trials if int(r["trial"]) == last]
    left_window = {r["replication"] for r in trials
                   if window[0] <= int(r["trial"]) <= window[1] and r["outcome"] == "terminated"}
    first = min(int(r["trial"]) for r in trials)
    row = {"cost": statistics.mean(float(r["cost"]) for r in at_last),
           "first": statistics.mean(float(r["cost"]) for r in trials if int(r["trial"]) == first),
           "out": sum(r["outcome"] == "terminated" for r in at_last),
           "left": len(left_window), "n": len(at_last)}
    if mean_window:
        row["window_cost"] = statistics.mean(float(r["cost"]) for r in trials
                                             if mean_window[0] <= int(r["trial"]) <= mean_window[1])
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiment", type=pathlib.Path)
    parser.add_argument("--seeds", default="100-109")
    parser.add_argument("--optimum", type=float, required=True)
    parser.add_argument("--trials", type=int)
    parser.add_argument("--replications", type=int)
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    parser.add_argument("--window", help="trials A-B for 'left at least once' (default: last 11)")
    parser.add_argument("--mean-window", help="trials A-B: also report their mean cost")
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    parser.add_argument("--brief", action="store_true", help="print the summary line only")
    args = parser.parse_args()

    table = tomllib.loads(args.experiment.read_text())
    for assignment in args.overrides:
        apply_override(table, assignment)
    trials = args.trials or table["experiment"]["trials"]
    table["experiment"]["trials"] = trials
    if args.replications:
        table["experiment"]["replications"] = args.replications
    table.pop("output", None)  # no value maps or trajectories: only trials.csv is read
    def bounds(text: str) -> tuple[int, int]:
        r = parse_range(text)
        return r[0], r[-1]

    window = bounds(args.window) if args.window else (max(1, trials - 10), trials)
    mean_window = bounds(args.mean_window) if args.mean_window else None

    scratch = args.out or pathlib.Path(tempfile.mkdtemp(prefix="lara-seeds-"))
    scratch.mkdir(parents=True, exist_ok=True)
    config = scratch / "experiment.toml"
    config.write_text(dump_toml(table))
    rows = {}
    for seed in parse_range(args.seeds):
        folder = scratch / f"seed-{seed}"
        done = subprocess.run([args.lara, "run", str(config), "--seed", str(seed), "-o", str(folder), "-q"])
        if done.returncode != 0:
            sys.exit(f"lara run failed at seed {seed} (exit {done.returncode})")
        rows[seed] = seed_row(folder, window, mean_window)

    if not args.brief:
        head = f"{'seed':>6} {'cost':>8} {'ratio':>6} {'last/first':>10} {'out':>5} {'left':>5}"
        if mean_window:
            head += f" {'mean ' + args.mean_window:>14}"
        print(head + f"   (last trial {trials}, left = left the box at least once in trials {window[0]}-{window[1]})")
        for seed, r in rows.items():
            line = (f"{seed:>6} {r['cost']:8.3f} {r['cost'] / args.optimum:6.2f} {r['cost'] / r['first']:10.3f} "
                    f"{r['out']:>2}/{r['n']:<2} {r['left']:>2}/{r['n']:<2}")
            if mean_window:
                line += f" {r['window_cost']:14.4f}"
            print(line)
    ratios = [r["cost"] / args.optimum for r in rows.values()]
    firsts = [r["cost"] / r["first"] for r in rows.values()]
    summary = (f"ratio mean {statistics.mean(ratios):.3f} min {min(ratios):.3f} max {max(ratios):.3f}; "
               f"last/first max {max(firsts):.3f}; "
               f"out max {max(r['out'] for r in rows.values())}; left max {max(r['left'] for r in rows.values())}")
    if mean_window:
        summary += f"; window cost mean {statistics.mean(r['window_cost'] for r in rows.values()):.4f}"
    print(("  ".join(args.overrides) + "  " if args.brief and args.overrides else "") + summary)


if __name__ == "__main__":
    main()
