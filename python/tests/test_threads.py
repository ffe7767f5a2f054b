# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Threads sharing a case memory, an approximator or an agent (docs/concurrency.md): queries
run while other threads modify the object, and every call sees the state between whole calls;
the workers of a batch call are bounded, and a thread the system refuses is an error, not an
abort."""

import os
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest

import lara


def squared_distances(points, queries):
    # The C++ memory's sum, in dimension order: bit-identical squared distances.
    d2 = np.zeros((len(queries), len(points)))
    for j in range(points.shape[1]):
        d2 = d2 + (queries[:, j:j + 1] - points[None, :, j]) ** 2
    return d2


def k_nearest_of(points, ids, queries, k):
    d2 = squared_distances(points, queries)
    order = np.lexsort((np.broadcast_to(ids, d2.shape), d2), axis=1)[:, :k]
    return ids[order], np.take_along_axis(d2, order, axis=1)


def run_together(*targets):
    """Runs each target on its own thread; re-raises the first exception any of them raised."""
    errors = []

    def guarded(f):
        try:
            f()
        except BaseException as e:  # noqa: BLE001 - handed to the main thread
            errors.append(e)

    threads = [threading.Thread(target=guarded, args=(f,)) for f in targets]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]


def test_batch_queries_with_workers_see_one_state_while_another_thread_modifies():
    rng = np.random.default_rng(1)
    base = rng.uniform(size=(2000, 3))
    base_ids = np.arange(2000, dtype=np.int64)
    # A cluster the writer adds in one call and removes one point per call, near the queries:
    # its points are among every query's nearest, so a batch answered partly before and partly
    # after a removal would disagree with the brute force over any single state.
    cluster = 0.5 + 0.02 * rng.uniform(-1, 1, size=(100, 3))
    cluster_ids = np.arange(10_000, 10_100, dtype=np.int64)
    queries = 0.5 + 0.02 * rng.uniform(-1, 1, size=(2000, 3))
    mem = lara.CaseMemory(3, leaf_size=8)
    mem.insert_many(base_ids, base)
    rounds = 15
    done = threading.Event()
    checked = []

    def writer():
        try:
            for r in range(rounds):
                mem.insert_many(cluster_ids, cluster)
                for i in np.random.default_rng(r).permutation(len(cluster_ids)):
                    mem.remove(int(cluster_ids[i]))
                    if i % 10 == 0:
                        mem.rebuild()
        finally:
            done.set()

    def reader(workers):
        def run():
            while not done.is_set() or len(checked) < 4:
                ids, d2 = mem.k_nearest(queries, 6, squared=True, workers=workers)
                # The state this batch saw: the base and the cluster points any row found.
                present = np.isin(cluster_ids, ids)
                points = np.vstack([base, cluster[present]])
                every_id = np.concatenate([base_ids, cluster_ids[present]])
                want_ids, want_d2 = k_nearest_of(points, every_id, queries, 6)
                np.testing.assert_array_equal(ids, want_ids)
                np.testing.assert_array_equal(d2, want_d2)
                r_ids, r_d2, offsets = mem.radius_search(queries[:200], 0.01, squared=True, workers=workers)
                assert offsets[-1] == len(r_ids) and np.all(np.diff(offsets) >= 0)
                checked.append(workers)
        return run

    run_together(writer, reader(4), reader(2))
    assert len(checked) >= 4
    # The writer removed every cluster point it added: the base is left, intact.
    mem.verify_structure()
    np.testing.assert_array_equal(mem.ids(), base_ids)
    np.testing.assert_array_equal(mem.points(), base)


def test_an_approximator_predicted_while_another_thread_learns():
    box = lara.BoxSpace([0.0] * 3, [1.0] * 3)
    for q in (lara.Cmac(box, lara.TileCoderParams(tilings=8, resolution=[6])),
              lara.InstanceBased(box, lara.InstanceBasedParams(k=4, rho=0.02, max_cases=500)),
              lara.CaseBased(box, lara.CaseBasedParams(cases=300, k=4))):
        x = np.array([0.3, 0.6, 0.5])
        batch = np.tile(x, (4000, 1))  # one input, many times
        seen = []
        done = threading.Event()

        def learner():
            try:
                rng = np.random.default_rng(0)
                for _ in range(400):
                    q.visit(x)  # the instance-based memory adds and moves cases here
                    f, index, weight = q.evaluate(x)
                    q.update(index, weight, 0.1 * q.step_size_scale * (1.0 - f))
                    y = rng.uniform(size=3)
                    q.visit(y)
                    f, index, weight = q.evaluate(y)
                    q.update(index, weight, 0.1 * q.step_size_scale * (0.5 - f))
            finally:
                done.set()

        def predictor():
            while not done.is_set() or len(seen) < 3:
                values = q.predict(batch)
                # Each batch sees one state: f(x) is the same in every row, although the
                # learner changes it at every step.
                assert np.all(values == values[0]), q.name
                seen.append(values[0])

        run_together(learner, predictor, predictor)
        assert len(seen) >= 3
        assert q.predict(x) > 0.5, q.name  # it learned toward 1 at x


def test_an_agent_runs_trials_while_other_threads_read_its_q():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()

    def make():
        q = lara.Cmac(lara.product(env.observation_space, env.action_space),
                      lara.TileCoderParams(tilings=4, resolution=[6]))
        return lara.SarsaAgent(q, env.observation_space, env.action_space, lara.SarsaParams(), seed=3)

    agent, alone = make(), make()
    z = np.array([0.5, -0.2])
    batch = np.tile(np.array([0.5, -0.2, 0.3]), (20_000, 1))
    done = threading.Event()
    reads = []

    def trials():
        try:
            for t in range(20):
                lara.run_episode(env, task, agent, seed=1, stream=t)
        finally:
            done.set()

    def reader():
        while not done.is_set() or len(reads) < 3:
            values = agent.q.predict(batch)
            assert np.all(values == values[0])
            agent.value(z, np.array([0.3]))
            # A trial is one call that holds the agent alone, so other threads only ever see the
            # agent between trials, where to_bytes works (during a trial it raises ValueError).
            agent.to_bytes()
            reads.append(agent.memory_size)

    run_together(trials, reader)
    assert len(reads) >= 3
    # The readers changed nothing: the agent learned exactly what it learns alone.
    env2 = lara.DoubleIntegrator()
    for t in range(20):
        lara.run_episode(env2, task, alone, seed=1, stream=t)
    assert agent.to_bytes() == alone.to_bytes()


def test_agent_q_stays_the_same_object_across_from_bytes():
    env = lara.DoubleIntegrator()
    q = lara.Cmac(lara.product(env.observation_space, env.action_space), lara.TileCoderParams(tilings=4, resolution=[6]))
    agent = lara.SarsaAgent(q, env.observation_space, env.action_space, lara.SarsaParams(), seed=0)
    mine = agent.q
    lara.run_episode(env, lara.DoubleIntegratorTask(), agent, seed=2)
    saved = agent.to_bytes()
    before = mine.predict(np.array([0.1, 0.2, 0.3]))
    fresh = lara.SarsaAgent(q, env.observation_space, env.action_space, lara.SarsaParams(), seed=0)
    mine_fresh = fresh.q
    fresh.from_bytes(saved)
    assert fresh.q is mine_fresh  # still the agent's Q (it used to be replaced, leaving this dangling)
    assert mine_fresh.predict(np.array([0.1, 0.2, 0.3])) == before


class _TaskThatReadsTheAgent:
    """A Python task whose reward queries the approximator of the agent the running trial drives."""

    def __init__(self, approximator, inputs):
        self.approximator = approximator
        self.inputs = inputs
        self.inner = lara.DoubleIntegratorTask()
        self.time_limit = 5

    def initial_state(self, rng):
        return self.inner.initial_state(rng, 2)

    def reward(self, x, u, x_next):
        self.approximator.predict(self.inputs(x, u))
        return self.inner.reward(x, u, x_next)

    def is_terminal(self, x_next):
        return self.inner.is_terminal(x_next)


def _sarsa(env):
    q = lara.Cmac(lara.product(env.observation_space, env.action_space), lara.TileCoderParams(tilings=4, resolution=[6]))
    agent = lara.SarsaAgent(q, env.observation_space, env.action_space, lara.SarsaParams(), seed=0)
    return agent, agent.q, lambda x, u: np.concatenate([x, u])


def _lookahead(env):
    v = lara.Cmac(env.state_space, lara.TileCoderParams(tilings=4, resolution=[6]))
    model = lara.LearnedTransitionModel(env.state_space, env.action_space)
    agent = lara.LookaheadAgent(v, model, env.observation_space, env.action_space, lara.LookaheadParams(), seed=0)
    return agent, agent.value_function, lambda x, u: x


@pytest.mark.parametrize("make", [_sarsa, _lookahead], ids=["sarsa-q", "lookahead-value-function"])
def test_a_callback_cannot_use_the_agent_whose_trial_runs_it(make):
    # The agent and the approximator it hands out share one lock: the trial holds it.
    env = lara.DoubleIntegrator()
    agent, approximator, inputs = make(env)
    with pytest.raises(RuntimeError, match="in use by a call on this thread"):
        lara.run_episode(env, _TaskThatReadsTheAgent(approximator, inputs), agent)
    # The lock was released: the agent and its approximator are usable again.
    approximator.predict(inputs(np.zeros(2), np.zeros(1)))
    lara.run_episode(env, lara.DoubleIntegratorTask(), agent)


@pytest.mark.parametrize("workers", [0, -2, 257, 20_000])
def test_workers_out_of_range_raise_value_error(workers):
    mem = lara.CaseMemory(2)
    mem.insert_many(np.arange(10), np.random.default_rng(0).uniform(size=(10, 2)))
    q = np.zeros((5, 2))
    for call in (lambda: mem.k_nearest(q, 3, workers=workers), lambda: mem.radius_search(q, 0.5, workers=workers)):
        with pytest.raises(ValueError, match=r"workers must be in \[1, 256\] or -1 \(every core\), got " + str(workers)):
            call()


def test_the_most_workers_and_every_core_give_the_same_answers():
    rng = np.random.default_rng(4)
    points = rng.uniform(size=(500, 3))
    mem = lara.CaseMemory(3)
    mem.insert_many(np.arange(500), points)
    q = rng.uniform(size=(1000, 3))
    want = k_nearest_of(points, np.arange(500), q, 5)
    for workers in (256, -1):
        ids, d2 = mem.k_nearest(q, 5, squared=True, workers=workers)
        np.testing.assert_array_equal(ids, want[0])
        np.testing.assert_array_equal(d2, want[1])
        r_ids, _, offsets = mem.radius_search(q, 0.1, workers=workers)
        one_ids, _, one_offsets = mem.radius_search(q, 0.1)
        np.testing.assert_array_equal(r_ids, one_ids)
        np.testing.assert_array_equal(offsets, one_offsets)


REFUSED_THREADS = textwrap.dedent("""
    import resource
    import numpy as np
    import lara

    rng = np.random.default_rng(0)
    points = rng.uniform(size=(1000, 3))
    mem = lara.CaseMemory(3)
    mem.insert_many(np.arange(1000), points)
    q = rng.uniform(size=(20000, 3))
    want = mem.k_nearest(q, 4)
    # Room for a few thread stacks (8 MiB each) but not for 256 of them.
    with open("/proc/self/statm") as f:
        in_use = int(f.read().split()[0]) * resource.getpagesize()
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (in_use + 48 * 2**20, hard))
    for call in (lambda: mem.k_nearest(q, 4, workers=256), lambda: mem.radius_search(q, 0.05, workers=256)):
        try:
            call()
        except RuntimeError as e:
            assert "workers: the system refused worker thread" in str(e), e
            assert "of 256" in str(e), e
        else:
            raise AssertionError("256 workers started within the address-space limit")
    resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    got = mem.k_nearest(q, 4, workers=4)
    assert (got[0] == want[0]).all() and (got[1] == want[1]).all()
    print("ok")
""")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc/self/statm are Linux's")
def test_a_thread_the_system_refuses_raises_runtime_error_instead_of_aborting():
    # In a child process: before the fix, a refused thread terminated the interpreter (SIGABRT).
    result = subprocess.run([sys.executable, "-c", REFUSED_THREADS], capture_output=True, text=True, timeout=120,
                            env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"
