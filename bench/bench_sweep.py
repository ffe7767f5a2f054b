#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Benchmarks of lara.sweep, each against a baseline measured in the same run.

    .venv/bin/python bench/bench_sweep.py [speedup] [ray] [--repeats 5]

* speedup: a sweep of 48 pendulum runs (SARSA over the case-based memory, 100 trials of about
  0.4 s in all each; 2 factors x 2 levels x 12 replications) with the local backend on 2 worker processes against 1 worker, each
  repeat into a fresh store, the two alternating within each repeat; goal: at least 1.8x on
  2 cores (median ratio).
* ray: the overhead per run of the Ray backend: 200 one-trial double-integrator runs (about a
  millisecond of work each) on a local Ray instance of 2 CPUs against the local backend with 2
  workers, interleaved; (Ray - local) / runs. Ray's start-up (ray.init then ray.shutdown) is
  timed apart, and is not in the per-run figure.

Figures: min and median over the repeats, and the ratio of the medians.
"""

import argparse
import pathlib
import statistics
import sys
import tempfile
import time

from lara import sweep

ROOT = pathlib.Path(__file__).resolve().parents[1]

SPEEDUP = f"""
[sweep]
name = "bench-speedup"
base = "{ROOT / 'experiments' / 'pendulum-case.toml'}"
trials = 100
replications = 12
[[factor]]
name = "alpha"
key = "agent.alpha"
levels = [0.2, 0.3]
[[factor]]
name = "start"
key = "problem.random_start"
levels = [false, true]
[[response]]
name = "cost"
metric = "cost"
"""

TINY = f"""
[sweep]
name = "bench-ray"
base = "{ROOT / 'experiments' / 'double-integrator-cmac.toml'}"
trials = 1
replications = 50
[[factor]]
name = "alpha"
key = "agent.alpha"
levels = [0.1, 0.2, 0.3, 0.4]
[[response]]
name = "cost"
metric = "cost"
"""


def timed(path, folder, **kw):
    store = pathlib.Path(tempfile.mkdtemp(dir=folder)) / "s.sqlite"
    t0 = time.perf_counter()
    result = sweep.run(path, store=store, quiet=True, **kw)
    elapsed = time.perf_counter() - t0
    assert result.failed == 0 and result.done == result.total, result
    return elapsed, result.total


def report(name, a, b, unit="s"):
    print(f"  {name[0]:<28} min {min(a):8.3f} {unit}  median {statistics.median(a):8.3f} {unit}")
    print(f"  {name[1]:<28} min {min(b):8.3f} {unit}  median {statistics.median(b):8.3f} {unit}")


def bench_speedup(folder, repeats):
    path = pathlib.Path(folder) / "speedup.toml"
    path.write_text(SPEEDUP)
    one, two = [], []
    for r in range(repeats):
        order = [(1, one), (2, two)] if r % 2 == 0 else [(2, two), (1, one)]
        for jobs, out in order:
            out.append(timed(path, folder, jobs=jobs)[0])
    runs = sweep.load_sweep(path).replications * 4
    print(f"speedup: {runs} pendulum runs, local backend, {repeats} repeats")
    report(("1 worker", "2 workers"), one, two)
    print(f"  speed-up (median 1 worker / median 2 workers): {statistics.median(one) / statistics.median(two):.2f}x"
          f"  (goal >= 1.8x)")


def bench_ray(folder, repeats):
    import ray

    path = pathlib.Path(folder) / "tiny.toml"
    path.write_text(TINY)
    t0 = time.perf_counter()
    ray.init(num_cpus=2, log_to_driver=False, include_dashboard=False, object_store_memory=100 * 2**20)
    started = time.perf_counter() - t0
    local, remote = [], []
    runs = 0
    try:
        for r in range(repeats):
            order = [("local", local), ("ray", remote)] if r % 2 == 0 else [("ray", remote), ("local", local)]
            for backend, out in order:
                elapsed, runs = timed(path, folder, jobs=2, backend=backend)
                out.append(elapsed)
    finally:
        t1 = time.perf_counter()
        ray.shutdown()
        started += time.perf_counter() - t1
    print(f"ray: {runs} one-trial runs on 2 CPUs, {repeats} repeats")
    report(("local backend, 2 workers", "ray backend, 2 CPUs"), local, remote)
    per_run = [(b - a) / runs * 1e3 for a, b in zip(local, remote)]
    print(f"  Ray overhead per run (ray - local) / runs: min {min(per_run):.2f} ms  median "
          f"{statistics.median(per_run):.2f} ms;  ratio of medians ray / local "
          f"{statistics.median(remote) / statistics.median(local):.2f}x")
    print(f"  Ray start-up and shutdown (ray.init + ray.shutdown, once): {started:.2f} s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("which", nargs="*", help="speedup, ray (default: both)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    args.which = args.which or ["speedup", "ray"]
    if set(args.which) - {"speedup", "ray"}:
        parser.error(f"unknown benchmark: {sorted(set(args.which) - {'speedup', 'ray'})}")
    with tempfile.TemporaryDirectory(prefix="lara-bench-sweep-") as folder:
        if "speedup" in args.which:
            bench_speedup(folder, args.repeats)
        if "ray" in args.which:
            bench_ray(folder, args.repeats)


if __name__ == "__main__":
    sys.exit(main())
