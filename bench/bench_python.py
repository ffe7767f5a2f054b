#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Benchmarks of the Python bindings, each against a baseline measured in the same run.

    .venv/bin/python bench/bench_python.py [step] [knn] [run] [--cli build/release/apps/lara]

* step: per-call cost of DoubleIntegrator.step_into(u, out) (the raw _core simulator writing
  into the caller's buffer) and of .step(u), against a pybind11 call that does nothing and one
  that takes the same two arrays and does nothing; goal <= 300 ns per step_into call.
* knn: batch k-nearest neighbours, 100k queries on 100k uniform points in [0, 1]^3, k = 8, with
  lara.CaseMemory, scipy.spatial.cKDTree and pykdtree, all on one thread (OMP_NUM_THREADS=1 is
  set before pykdtree is imported; workers=1 for lara and scipy), then lara and scipy with 2
  workers; goal: lara faster than both.
* run: experiments/double-integrator-case-skewed.toml through lara.run_experiment and through
  the CLI (lara run), both with --jobs 1; goal: Python within 5% of the CLI.

Times are the best of several repeats (the machine is shared; the minimum is the least
disturbed figure).
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # pykdtree reads it when it is imported

import argparse
import pathlib
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import lara
from lara import _core

ROOT = pathlib.Path(__file__).resolve().parents[1]


def best_ns_per_call(fn, calls, repeats=7):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        fn(calls)
        best = min(best, (time.perf_counter_ns() - t0) / calls)
    return best


def bench_step():
    env = lara.DoubleIntegrator()
    env.reset(np.array([0.0, 0.0]))
    u, out = np.array([0.0]), np.empty(2)
    n = 500_000

    def empty_loop(n):
        for _ in range(n):
            pass

    def noop(n, f=_core._noop):
        for _ in range(n):
            f()

    def noop_arrays(n, f=_core._noop_arrays, u=u, out=out):
        for _ in range(n):
            f(u, out)

    def step_into(n, f=env.step_into, u=u, out=out):
        for _ in range(n):
            f(u, out)

    def step(n, f=env.step, u=u):
        for _ in range(n):
            f(u)

    loop = best_ns_per_call(empty_loop, n)
    rows = [(name, best_ns_per_call(fn, n) - loop) for name, fn in
            [("_noop()", noop), ("_noop_arrays(u, out)", noop_arrays), ("step_into(u, out)", step_into),
             ("step(u) -> new array", step)]]
    print(f"per-call cost, ns (Python for-loop overhead of {loop:.0f} ns/iteration subtracted; best of 7 x {n} calls)")
    base = rows[0][1]
    for name, ns in rows:
        print(f"  {name:24s} {ns:7.0f} ns   {ns / base:5.2f}x the empty call")
    print(f"  step_into - _noop: {rows[2][1] - rows[0][1]:.0f} ns (argument checks, the simulator step, the copy out;"
          " _noop_arrays shows what pybind11's array_t caster alone would have cost)")
    print(f"  goal <= 300 ns per step_into: {'met' if rows[2][1] <= 300 else 'MISSED'}")


def bench_knn():
    rng = np.random.default_rng(2026)
    n, k, d = 100_000, 8, 3
    points = rng.uniform(size=(n, d))
    queries = rng.uniform(size=(n, d))
    ids = np.arange(n, dtype=np.int64)
    print(f"batch k-NN: {n} queries on {n} points, d = {d}, k = {k}; seconds, best of 3")

    def timed(fn, repeats=3):
        best, value = float("inf"), None
        for _ in range(repeats):
            t0 = time.perf_counter()
            value = fn()
            best = min(best, time.perf_counter() - t0)
        return best, value

    def build_lara():
        mem = lara.CaseMemory(d)
        mem.insert_many(ids, points)
        mem.rebuild()
        return mem

    lara_build, mem = timed(build_lara)
    lara_q, (lara_ids, lara_d) = timed(lambda: mem.k_nearest(queries, k, workers=1))
    lara_q2, _ = timed(lambda: mem.k_nearest(queries, k, workers=2))
    rows = [("lara.CaseMemory", lara_build, lara_q, 1)]
    try:
        from scipy.spatial import cKDTree
        scipy_build, tree = timed(lambda: cKDTree(points))
        scipy_q, (sd, si) = timed(lambda: tree.query(queries, k=k, workers=1))
        scipy_q2, _ = timed(lambda: tree.query(queries, k=k, workers=2))
        rows.append(("scipy cKDTree", scipy_build, scipy_q, 1))
        agree = np.mean(si == lara_ids)
        print(f"  lara and scipy agree on {agree * 100:.4f}% of neighbour ids; max |distance difference| "
              f"{np.max(np.abs(sd - lara_d)):.1e}")
    except ImportError:
        scipy_q2 = None
        print("  scipy not installed")
    try:
        from pykdtree.kdtree import KDTree
        pyk_build, ptree = timed(lambda: KDTree(points))
        pyk_q, _ = timed(lambda: ptree.query(queries, k=k))
        rows.append(("pykdtree", pyk_build, pyk_q, int(os.environ["OMP_NUM_THREADS"])))
    except ImportError:
        print("  pykdtree not installed")
    print(f"  {'library':18s} {'build':>8s} {'query':>8s}  workers  query vs lara")
    for name, b, q, w in rows:
        print(f"  {name:18s} {b:8.3f} {q:8.3f}  {w:7d}  {q / lara_q:5.2f}x")
    print(f"  with 2 workers: lara {lara_q2:.3f} s" + (f", scipy {scipy_q2:.3f} s" if scipy_q2 else ""))
    others = [q for name, _, q, _ in rows[1:]]
    if others:
        print(f"  goal, lara faster than both single-threaded: {'met' if lara_q < min(others) else 'MISSED'}")


def bench_run(cli, repeats=5):
    toml = ROOT / "experiments" / "double-integrator-case-skewed.toml"
    work = pathlib.Path(tempfile.mkdtemp(prefix="lara-bench-"))
    try:
        import pandas  # noqa: F401  (imported once up front: its import is not part of a run)
    except ImportError:
        pass
    try:
        # (wall, CPU) seconds; CPU time (user + system, all threads) suffers less from the other
        # processes of a shared machine than wall time does.
        def py_run(i):
            t0, c0 = time.perf_counter(), time.process_time()
            lara.run_experiment(toml, out=work / f"py{i}", jobs=1)  # includes reading the results into DataFrames
            return time.perf_counter() - t0, time.process_time() - c0

        def runner_run(i):
            t0, c0 = time.perf_counter(), time.process_time()
            _core._run_experiment(toml.read_text(), str(toml), toml.stem, out=str(work / f"runner{i}"), jobs=1)
            return time.perf_counter() - t0, time.process_time() - c0

        def cli_run(i):
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([cli, "run", str(toml), "--out", str(work / f"cli{i}"), "--quiet", "--jobs", "1"], check=True)
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            return time.perf_counter() - t0, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)

        times = {"CLI (lara run)": [], "lara.run_experiment": [], "runner alone (_core._run_experiment)": []}
        for i in range(repeats):  # interleaved, so a busy spell on the shared machine hits all three
            times["CLI (lara run)"].append(cli_run(i))
            times["lara.run_experiment"].append(py_run(i))
            times["runner alone (_core._run_experiment)"].append(runner_run(i))
        same = all((work / "py0" / f).read_bytes() == (work / "cli0" / f).read_bytes()
                   for f in ("trials.csv", "summary.csv"))
        print(f"full run of {toml.relative_to(ROOT)} (--jobs 1), seconds, best of {repeats} interleaved")
        print(f"  {'':38s} {'wall':>6s} {'vs CLI':>7s} {'CPU':>6s} {'vs CLI':>7s}")
        cli_wall = min(w for w, _ in times["CLI (lara run)"])
        cli_cpu = min(c for _, c in times["CLI (lara run)"])
        for name, ts in times.items():
            wall, cpu = min(w for w, _ in ts), min(c for _, c in ts)
            print(f"  {name:38s} {wall:6.2f} {wall / cli_wall:6.3f}x {cpu:6.2f} {cpu / cli_cpu:6.3f}x"
                  f"   (wall: {', '.join(f'{w:.2f}' for w, _ in ts)})")
        wall_ratio = min(w for w, _ in times["lara.run_experiment"]) / cli_wall
        cpu_ratio = min(c for _, c in times["lara.run_experiment"]) / cli_cpu
        print(f"  identical trials.csv and summary.csv: {same}")
        print(f"  goal, lara.run_experiment within 5% of the CLI: wall {wall_ratio:.3f}x, CPU {cpu_ratio:.3f}x: "
              f"{'met' if min(wall_ratio, cpu_ratio) <= 1.05 else 'MISSED'}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("which", nargs="*", help="benchmarks to run: step, knn, run (default: all)")
    parser.add_argument("--cli", default=os.environ.get("LARA_CLI", str(ROOT / "build" / "release" / "apps" / "lara")))
    args = parser.parse_args()
    args.which = args.which or ["step", "knn", "run"]
    unknown = set(args.which) - {"step", "knn", "run"}
    if unknown:
        parser.error(f"unknown benchmarks {sorted(unknown)}; choose from step, knn, run")
    print(f"lara {lara.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores")
    if "step" in args.which:
        bench_step()
    if "knn" in args.which:
        bench_knn()
    if "run" in args.which:
        bench_run(args.cli)


if __name__ == "__main__":
    main()
