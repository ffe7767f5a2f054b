# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Long calls release the GIL: another Python thread keeps running while they work."""

import threading
import time

import numpy as np

import lara


def python_progress_during(call):
    """Iterations a Python loop on the main thread makes during the middle half of `call()`,
    which runs on another thread. While a call holds the GIL no other thread runs Python, so a
    GIL-holding call leaves this at 0 (checked below with one)."""
    stamps, window = [], []
    started = threading.Event()

    def worker():
        started.set()
        t0 = time.perf_counter()
        call()
        window.extend([t0, time.perf_counter()])

    t = threading.Thread(target=worker)
    t.start()
    started.wait()
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    t0, t1 = window
    lo, hi = t0 + 0.25 * (t1 - t0), t1 - 0.25 * (t1 - t0)
    return sum(lo < s < hi for s in stamps)


def test_the_probe_sees_a_call_that_holds_the_gil():
    big = lara.Cmac(lara.BoxSpace([0.0] * 3, [1.0] * 3), lara.TileCoderParams(tilings=8, resolution=[100]))
    assert python_progress_during(big.parameters) == 0  # parameters() builds its array holding the GIL


def test_batch_queries_and_predictions_release_the_gil():
    rng = np.random.default_rng(0)
    mem = lara.CaseMemory(3)
    mem.insert_many(np.arange(50_000), rng.uniform(size=(50_000, 3)))
    queries = rng.uniform(size=(300_000, 3))
    assert python_progress_during(lambda: mem.k_nearest(queries, 8)) > 1000
    q = lara.CaseBased(lara.BoxSpace([0.0] * 3, [1.0] * 3), lara.CaseBasedParams(cases=2000))
    assert python_progress_during(lambda: q.predict(queries)) > 1000


def test_trials_of_cpp_objects_release_the_gil():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    agent = lara.SarsaAgent(lara.CaseBased(lara.product(env.observation_space, env.action_space),
                                           lara.CaseBasedParams(cases=3000, k=16)),
                            env.observation_space, env.action_space, lara.SarsaParams(), seed=0)
    assert python_progress_during(lambda: [lara.run_episode(env, task, agent, stream=t) for t in range(3)]) > 1000
