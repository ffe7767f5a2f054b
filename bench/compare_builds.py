#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Time one benchmark binary of this checkout against the same binary built from another commit.

A change that is meant to be faster is measured against the code before it in the same minutes:
the baseline commit is checked out into a git worktree, configured with the release preset and
its benchmark target built there (kept between calls, so a second comparison reuses it); then
the two binaries run in turn, `--rounds` times each, `--repetitions` interleaved repetitions per
run. The figures are the per-decision minima and medians the benchmark's own summary prints; the
table gives, per benchmark, the min and median over all runs of each build and the ratio of the
medians (baseline / this checkout: above 1 means this checkout is faster).

    python3 bench/compare_builds.py --baseline 860e711 --filter '(full_step|search)/(instance|case)_10k$'
"""
import argparse
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# "  full_step/instance_10k    10.2 us    10.5 us        -        -" in the benchmark's summary.
SUMMARY_LINE = re.compile(r"^\s+(\S+/\S+)\s+([0-9.]+) (ns|us|ms)\s+([0-9.]+) (ns|us|ms)\s")
SCALE = {"ns": 1.0, "us": 1e3, "ms": 1e6}


def run(cmd, cwd=None):
    done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"compare_builds: {' '.join(map(str, cmd))} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return done.stdout


def build_baseline(commit, target, where):
    sha = run(["git", "rev-parse", "--verify", f"{commit}^{{commit}}"], cwd=ROOT).strip()
    tree = Path(where) / f"lara-{sha[:12]}"
    if not tree.exists():
        print(f"checking out {sha[:12]} into {tree}", flush=True)
        run(["git", "worktree", "add", "--detach", str(tree), sha], cwd=ROOT)
    print(f"building {target} at {sha[:12]} (release preset)", flush=True)
    run(["cmake", "--preset", "release"], cwd=tree)
    run(["cmake", "--build", "--preset", "release", "--target", target, "-j", "2"], cwd=tree)
    return tree / "build" / "release" / "bench" / target


def figures(binary, pattern, repetitions):
    out = run([str(binary), f"--benchmark_filter={pattern}", f"--benchmark_repetitions={repetitions}",
               "--benchmark_enable_random_interleaving=true"])
    found = {}
    for line in out.splitlines():
        m = SUMMARY_LINE.match(line)
        if m:
            found[m.group(1)] = (float(m.group(2)) * SCALE[m.group(3)], float(m.group(4)) * SCALE[m.group(5)])
    if not found:
        sys.exit(f"compare_builds: {binary} printed no summary line for --filter {pattern!r}")
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", required=True, help="the commit to compare against (any git revision)")
    ap.add_argument("--filter", required=True, help="benchmark filter (a regular expression)")
    ap.add_argument("--target", default="bench_learn", help="benchmark target (default bench_learn)")
    ap.add_argument("--rounds", type=int, default=3, help="runs of each build, alternating (default 3)")
    ap.add_argument("--repetitions", type=int, default=5, help="interleaved repetitions per run (default 5)")
    ap.add_argument("--worktrees", default=tempfile.gettempdir(), help="where the baseline is checked out")
    args = ap.parse_args()
    if args.rounds < 1 or args.repetitions < 5:
        sys.exit("compare_builds: --rounds must be >= 1 and --repetitions >= 5")
    current = ROOT / "build" / "release" / "bench" / args.target
    if not current.exists():
        sys.exit(f"compare_builds: {current} is missing; build it first (cmake --build --preset release --target "
                 f"{args.target})")
    baseline = build_baseline(args.baseline, args.target, args.worktrees)
    runs = {"baseline": [], "current": []}
    for r in range(args.rounds):
        for name, binary in (("baseline", baseline), ("current", current)):
            print(f"round {r + 1}/{args.rounds}: {name}", flush=True)
            runs[name].append(figures(binary, args.filter, args.repetitions))
    print(f"\nper decision, {args.rounds} runs of {args.repetitions} repetitions each, builds alternating; "
          f"baseline {args.baseline}")
    print(f"  {'benchmark':28s} {'baseline min':>13s} {'median':>9s} {'current min':>12s} {'median':>9s} "
          f"{'med/med':>8s}")
    for bench in sorted(set().union(*runs["baseline"]) & set().union(*runs["current"])):
        b_min = [f[bench][0] for f in runs["baseline"] if bench in f]
        b_med = [f[bench][1] for f in runs["baseline"] if bench in f]
        c_min = [f[bench][0] for f in runs["current"] if bench in f]
        c_med = [f[bench][1] for f in runs["current"] if bench in f]
        ratio = statistics.median(b_med) / statistics.median(c_med)
        print(f"  {bench:28s} {min(b_min):10.0f} ns {statistics.median(b_med):6.0f} ns {min(c_min):9.0f} ns "
              f"{statistics.median(c_med):6.0f} ns {ratio:7.2f}x")


if __name__ == "__main__":
    main()
