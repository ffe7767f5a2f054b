#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Benchmarks of the Python bindings, each against a baseline measured in the same run.

    .venv/bin/python bench/bench_python.py [step] [knn] [run] [gym] [vector] [loop] [learner] [evaluate] [--cli build/release/apps/lara]

* step: per-call cost of DoubleIntegrator.step_into(u, out) (the raw _core simulator writing
  into the caller's buffer) and of .step(u), against a pybind11 call that does nothing and one
  that takes the same two arrays and does nothing; goal <= 300 ns per step_into call.
* knn: batch k-nearest neighbours, 100k queries on 100k uniform points in [0, 1]^3, k = 8, with
  lara.CaseMemory, scipy.spatial.cKDTree and pykdtree, all on one thread (OMP_NUM_THREADS=1 is
  set before pykdtree is imported; workers=1 for lara and scipy), then lara and scipy with 2
  workers; goal: lara faster than both.
* run: experiments/double-integrator-case-skewed.toml through lara.run_experiment and through
  the CLI (lara run), both with --jobs 1; goal: Python within 5% of the CLI.
* gym: gymnasium.make("lara/PendulumGymnasiumV1-v0").step against gymnasium.make("Pendulum-v1")
  .step (both with Gymnasium's wrappers), per step; goal: lara at least 5x faster.
* vector: gymnasium.make_vec("lara/PendulumGymnasiumV1-v0", num_envs=64) against SyncVectorEnv of
  the same 64 lara environments, per environment-step; goal: at least 20x faster.
* learner: lara.SarsaAgent.for_env(env).learn on Pendulum-v1 and MountainCarContinuous-v0
  against the environment alone stepped by a Python loop, seconds per 10,000 steps (no goal:
  the figure docs/benchmarks-gymnasium.md quotes).
* evaluate: Learner.evaluate(100) (greedy episodes, one environment, lara's C++ loop) against
  Learner.evaluate(100, env=gymnasium.make_vec(id, num_envs=10)) (lara.evaluate_vector: one
  batched greedy_action call per step), on Pendulum-v1 (SyncVectorEnv) and on
  lara/PendulumGymnasiumV1-v0 (lara.envs.VectorEnv), seconds per episode (no goal: the figures
  docs/benchmarks-gymnasium.md quotes).
* loop: a Python-driven trial loop (env.step_into + task.reward + task.is_terminal +
  agent.step_into, SARSA over a CMAC on the double integrator) against the same trials in
  lara's C++ loop (run_episode), per decision; goal: within 3x.

The gym, vector, loop, learner and evaluate figures are interleaved (contenders alternate within
each repeat) and reported as min and median over the repeats, with the ratio of the medians.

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


def interleaved(contenders, repeats=7):
    """{name: (min, median)} of each contender's per-unit seconds over `repeats` rounds, the
    contenders alternating within each round (a busy spell hits them all)."""
    times = {name: [] for name in contenders}
    for _ in range(repeats):
        for name, fn in contenders.items():
            times[name].append(fn())
    return {name: (min(ts), float(np.median(ts))) for name, ts in times.items()}


def report(title, results, baseline, goal_text, goal):
    print(title)
    print(f"  {'':44s} {'min':>10s} {'median':>10s} {'baseline/this (median)':>24s}")
    base = results[baseline][1]
    for name, (lo, med) in results.items():
        print(f"  {name:44s} {lo * 1e6:8.3f}us {med * 1e6:8.3f}us {base / med:22.2f}x")
    print(f"  goal, {goal_text}: {'met' if goal else 'MISSED'}")


def print_seconds(title, results, ratio_text, over, under, scale=1.0):
    """A table of interleaved() results (times `scale`) and the ratio of the medians of
    contenders `over` / `under` (their positions in `results`)."""
    print(title)
    print(f"  {'':44s} {'min':>9s} {'median':>9s}")
    for name, (lo, med) in results.items():
        print(f"  {name:44s} {lo * scale:9.3f} {med * scale:9.3f}")
    medians = [med for _, med in results.values()]
    print(f"  {ratio_text} (median): {medians[over] / medians[under]:.2f}x")


def bench_gym(steps=20_000):
    import gymnasium
    import lara.envs  # noqa: F401  (registers the environments)

    def per_step(env):
        def run():
            env.reset(seed=0)
            action = env.action_space.sample()
            t0 = time.perf_counter()
            for _ in range(steps):
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            return (time.perf_counter() - t0) / steps
        return run

    results = interleaved({"Pendulum-v1 (Gymnasium, pure Python)": per_step(gymnasium.make("Pendulum-v1")),
                           "lara/PendulumGymnasiumV1-v0": per_step(gymnasium.make("lara/PendulumGymnasiumV1-v0"))})
    ratio = results["Pendulum-v1 (Gymnasium, pure Python)"][1] / results["lara/PendulumGymnasiumV1-v0"][1]
    report(f"Gymnasium step, seconds per step ({steps} steps a repeat, wrappers of gymnasium.make included)",
           results, "Pendulum-v1 (Gymnasium, pure Python)", "lara at least 5x faster (median)", ratio >= 5)


def bench_vector(num_envs=64, steps=500):
    import gymnasium
    import lara.envs  # noqa: F401

    def per_env_step(env):
        def run():
            env.reset(seed=0)
            actions = env.action_space.sample()
            t0 = time.perf_counter()
            for _ in range(steps):
                env.step(actions)
            return (time.perf_counter() - t0) / (steps * num_envs)
        return run

    env_id = "lara/PendulumGymnasiumV1-v0"
    sync = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync")
    ours = gymnasium.make_vec(env_id, num_envs=num_envs)
    results = interleaved({f"SyncVectorEnv of {num_envs} lara environments": per_env_step(sync),
                           f"lara.envs.VectorEnv, {num_envs} copies": per_env_step(ours)})
    names = list(results)
    ratio = results[names[0]][1] / results[names[1]][1]
    report(f"vector environments, seconds per environment-step ({env_id}, {steps} steps a repeat)",
           results, names[0], "lara's vector env at least 20x faster (median)", ratio >= 20)


def bench_loop(trials=100):
    s = lara.make_problem("double-integrator")
    params = dict(approximator={"kind": "cmac", "resolution": [8, 8, 4]}, search={"count": 9, "exploration": "greedy"})
    env, task = s.environment, s.task
    python_agent = lara.make_agent("sarsa", s, seed=1, **params)
    cpp_agent = lara.make_agent("sarsa", s, seed=1, **params)
    limit = task.time_limit

    def python_loop():
        x, xn, u = np.empty(2), np.empty(2), np.empty(1)
        decisions, t0 = 0, time.perf_counter()
        for t in range(trials):
            x[:] = task.initial_state(lara.Rng(t), 2)
            env.reset(x)
            python_agent.start_into(x, u)
            for k in range(1, limit + 1):
                env.step_into(u, xn)
                r = task.reward(x, u, xn)
                decisions += 1
                if task.is_terminal(xn):
                    python_agent.end(r, xn, lara.Outcome.TERMINATED)
                    break
                if k == limit:
                    python_agent.end(r, xn, lara.Outcome.TRUNCATED)
                    break
                python_agent.step_into(r, xn, u)
                x, xn = xn, x
        return (time.perf_counter() - t0) / decisions

    def cpp_loop():
        decisions, t0 = 0, time.perf_counter()
        for t in range(trials):
            decisions += lara.run_episode(env, task, cpp_agent, seed=t).steps
        return (time.perf_counter() - t0) / decisions

    results = interleaved({"C++ loop (run_episode)": cpp_loop, "Python loop (step_into, reward, ...)": python_loop})
    ratio = results["Python loop (step_into, reward, ...)"][1] / results["C++ loop (run_episode)"][1]
    report(f"a trial loop driven from Python against lara's C++ loop, seconds per decision (SARSA over a CMAC on the "
           f"double integrator, {trials} trials a repeat)", results, "C++ loop (run_episode)",
           f"Python within 3x of C++ (median ratio {ratio:.2f}x)", ratio <= 3)


def bench_learner(steps=10_000, repeats=5):
    """lara.Learner training (SARSA over a CMAC, through lara's C++ loop calling the Gymnasium
    environment back) against the environment alone stepped by a Python loop with a fixed
    action, per 10,000 steps: what lara adds to the environment's own cost."""
    import gymnasium

    def bare(env_id):
        env = gymnasium.make(env_id)

        def run():
            env.reset(seed=0)
            action = env.action_space.sample() * 0
            t0 = time.perf_counter()
            for _ in range(steps):
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            return (time.perf_counter() - t0) / steps * 10_000
        return run

    def learner(env_id, **kw):
        def run():
            model = lara.SarsaAgent.for_env(gymnasium.make(env_id), seed=1, **kw)
            t0 = time.perf_counter()
            model.learn(total_steps=steps)
            return (time.perf_counter() - t0) / steps * 10_000
        return run

    for env_id in ("Pendulum-v1", "MountainCarContinuous-v0"):
        results = interleaved({f"{env_id} alone (Python loop)": bare(env_id),
                               f"lara SarsaAgent.for_env(...).learn": learner(env_id, approximator="cmac-skewed")},
                              repeats=repeats)
        print_seconds(f"{env_id}: seconds per 10,000 environment steps, {repeats} interleaved repeats",
                      results, "learning / environment alone", over=1, under=0)


def bench_evaluate(episodes=100, num_envs=10, repeats=5):
    """Greedy evaluation of a trained learner on one environment against a vector environment
    of `num_envs`, seconds per episode."""
    import gymnasium
    import lara.envs  # noqa: F401

    for env_id in ("Pendulum-v1", "lara/PendulumGymnasiumV1-v0"):
        model = lara.SarsaAgent.for_env(gymnasium.make(env_id), seed=1).learn(total_steps=2_000)
        envs = gymnasium.make_vec(env_id, num_envs=num_envs)

        def timed(env=None):
            def run():
                t0 = time.perf_counter()
                model.evaluate(episodes, seed=7, env=env)
                return (time.perf_counter() - t0) / episodes
            return run

        results = interleaved({"one environment (run_episode)": timed(),
                               f"{type(envs).__name__} of {num_envs}": timed(envs)}, repeats=repeats)
        print_seconds(f"{env_id}: Learner.evaluate, ms per greedy episode, {repeats} interleaved repeats",
                      results, "one environment / vector", over=0, under=1, scale=1e3)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("which", nargs="*",
                        help="benchmarks to run: step, knn, run, gym, vector, loop, learner, evaluate (default: all)")
    parser.add_argument("--cli", default=os.environ.get("LARA_CLI", str(ROOT / "build" / "release" / "apps" / "lara")))
    args = parser.parse_args()
    every = ["step", "knn", "run", "gym", "vector", "loop", "learner", "evaluate"]
    args.which = args.which or every
    unknown = set(args.which) - set(every)
    if unknown:
        parser.error(f"unknown benchmarks {sorted(unknown)}; choose from {', '.join(every)}")
    print(f"lara {lara.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores")
    if "step" in args.which:
        bench_step()
    if "knn" in args.which:
        bench_knn()
    if "run" in args.which:
        bench_run(args.cli)
    for name, fn in (("gym", bench_gym), ("vector", bench_vector), ("loop", bench_loop), ("learner", bench_learner),
                     ("evaluate", bench_evaluate)):
        if name in args.which:
            fn()


if __name__ == "__main__":
    main()
