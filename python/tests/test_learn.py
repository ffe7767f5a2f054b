# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Agents and algorithms from Python: SARSA gives the runner's (and so the CLI's) numbers for
the same seeds, the start/step/end protocol drives a C++ simulator, lookahead, LQR, and value /
policy iteration on a regular grid."""

import pickle

import numpy as np
import pytest

import lara

from test_experiment import SMALL as EXPERIMENT

# The experiment of test_experiment.py with fewer trials: 2 replications of 4.
SMALL = {**EXPERIMENT, "experiment": {**EXPERIMENT["experiment"], "trials": 4, "replications": 2}}


def small_sarsa(env, seed):
    """The agent that make_agent builds from SMALL's [agent] table."""
    q = lara.Cmac(lara.product(env.observation_space, env.action_space),
                  lara.TileCoderParams(tilings=8, resolution=[8, 8, 4]))
    params = lara.SarsaParams(alpha=0.5, lambda_=0.9,
                              search=lara.ActionSearchParams(count=9, exploration=lara.ExplorationKind.GREEDY))
    return lara.SarsaAgent(q, env.observation_space, env.action_space, params, seed)


def runner_seeds(seed, replication):
    s_r = lara.derive_seed(seed, replication)
    return s_r, lara.derive_seed(s_r, lara.stream_id("agent"))


def test_sarsa_built_in_python_gives_the_runners_numbers(tmp_path):
    result = lara.run_experiment(SMALL, out=tmp_path / "small", jobs=1)
    trials = result["trials"]
    for r in range(2):
        env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
        s_r, agent_seed = runner_seeds(4, r)
        agent = small_sarsa(env, agent_seed)
        costs = [lara.run_episode(env, task, agent, seed=s_r, stream=t).cost for t in range(1, 5)]
        expected = trials[trials["replication"] == r]["cost"].tolist()
        assert costs == expected  # the CSV's 17 significant digits round-trip exactly
        assert agent.memory_size == trials[trials["replication"] == r]["memory"].iloc[-1]


def test_a_python_loop_over_start_step_end_equals_run_episode():
    def python_trial(env, task, agent):
        env.reset(np.array([1.0, 0.0]))
        x = np.array(env.state)
        u = agent.start(x)
        out = np.empty(2)
        total = 0.0
        for t in range(task.time_limit):
            u = np.clip(u, -1.0, 1.0)
            env.step_into(u, out)
            r = task.reward(x, u, out)
            total += r
            if task.is_terminal(out):
                agent.end(r, out, lara.Outcome.TERMINATED)
                break
            if t + 1 == task.time_limit:
                agent.end(r, out, lara.Outcome.TRUNCATED)
                break
            u = agent.step(r, out)
            x = out.copy()
        return -total

    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    a, b = small_sarsa(env, 11), small_sarsa(env, 11)
    for t in range(3):
        assert python_trial(env, task, a) == lara.run_episode(env, task, b, seed=0, stream=t).cost
    q = np.random.default_rng(0).uniform(-1, 1, size=(20, 3))
    assert np.array_equal(a.q.predict(q), b.q.predict(q))


def test_sarsa_accessors_and_errors():
    env = lara.DoubleIntegrator()
    agent = small_sarsa(env, 1)
    assert agent.name == "sarsa" and agent.learning
    u = agent.start(np.array([1.0, 0.0]))
    assert u.shape == (1,) and -1.0 <= u[0] <= 1.0
    u, v = agent.greedy_action(np.array([0.5, 0.0]))
    assert v == agent.value(np.array([0.5, 0.0]), u)
    with pytest.raises(ValueError, match=r"z must have shape \(2,\), got \(3,\)"):
        agent.step(0.0, np.zeros(3))
    with pytest.raises(ValueError, match="reward must be finite"):
        agent.step(float("nan"), np.zeros(2))
    with pytest.raises(ValueError, match="alpha"):
        lara.SarsaAgent(agent.q, env.observation_space, env.action_space, lara.SarsaParams(alpha=2.0))
    with pytest.raises(ValueError):
        lara.SarsaAgent(lara.Cmac(env.state_space), env.observation_space, env.action_space)  # q over 2 inputs, not 3
    with pytest.raises(TypeError, match="have no serialisation"):
        pickle.dumps(agent)


def test_lqr_agent_reaches_the_reference_optimum():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    lqr = lara.double_integrator_lqr(env, task)
    assert lqr.cost(np.array([1.0, 0.0])) == pytest.approx(lara.reference_cost("double-integrator"), rel=1e-12)
    result = lara.run_episode(env, task, lara.LqrAgent(lqr))
    assert result.cost == pytest.approx(1.439432, abs=1e-6) and result.steps == 200
    A, B = env.discrete_model()
    mine = lara.FiniteHorizonLqr(lara.LqrProblem(A=A, B=B, Q=task.state_cost() if hasattr(task, "state_cost") else
                                                  np.diag([0.05, 0.0]), R=np.array([[0.05]]), horizon=200))
    np.testing.assert_allclose(mine.gain(0), lqr.gain(0), rtol=1e-12)
    with pytest.raises(ValueError):
        lara.FiniteHorizonLqr(lara.LqrProblem(A=A, B=np.zeros((3, 1)), Q=np.eye(2), R=np.eye(1), horizon=5))


def test_lookahead_agents_learn_with_known_and_learned_models():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    v = lara.Cmac(env.state_space, lara.TileCoderParams(tilings=8, resolution=[8]))
    params = lara.LookaheadParams(alpha=0.5, search=lara.ActionSearchParams(count=5, exploration=lara.ExplorationKind.GREEDY))
    known = lara.KnownTransitionModel(lara.DoubleIntegrator(), lara.DoubleIntegratorTask())
    agent = lara.LookaheadAgent(v, known, env.observation_space, env.action_space, params, seed=3)
    costs = [lara.run_episode(env, task, agent, stream=t).cost for t in range(5)]
    assert all(np.isfinite(costs)) and agent.name == "lookahead" and agent.model_size == 0
    assert agent.value_function.size == v.size
    learned = lara.LearnedTransitionModel(env.state_space, env.action_space, lara.LearnedModelParams(k=2))
    assert learned.predict(np.array([0.0, 0.0]), np.array([0.0])) is None
    agent2 = lara.LookaheadAgent(v, learned, env.observation_space, env.action_space, params, seed=3)
    lara.run_episode(env, task, agent2)
    assert agent2.model_size > 0


def test_value_and_policy_iteration_on_a_regular_grid():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    model = lara.KnownModel(lara.DoubleIntegrator(), task)
    states = lara.RegularGrid(env.state_space, 41)
    actions = lara.RegularGrid(env.action_space, [11])
    table = lara.TransitionTable(model, states, actions)
    assert (table.state_count, table.action_count) == (41 * 41, 11)
    x_next, r, terminal = model.transition(np.array([0.5, 0.0]), np.array([1.0]))
    assert not terminal and x_next[1] > 0 and r < 0

    fh = lara.finite_horizon_value_iteration(table, lara.FiniteHorizonParams(horizon=200))
    v0 = fh.values(0)
    assert v0.shape == (41 * 41,) and fh.horizon == 200 and fh.convergence.converged
    policy = fh.policy(0)
    assert policy.shape == (41 * 41,) and policy.min() >= 0 and policy.max() < 11
    start = np.array([1.0, 0.0])
    # A coarse 41 x 41 grid: interpolation diffuses V by about 8% (1.552 against the LQR's 1.4394)
    # while the greedy policy on it costs within 1% (dynamic_programming.hpp has the fine-grid figures).
    assert -fh.value(start) == pytest.approx(1.552, abs=1e-3)
    assert fh.value(start) == pytest.approx(states.interpolate(v0, start))
    result = lara.evaluate_greedy_policy(lara.DoubleIntegrator(), task, model, fh)
    assert 1.4394 < result.cost < 1.4394 * 1.01
    greedy = lara.ValueGreedyAgent(model, fh)
    assert lara.run_episode(lara.DoubleIntegrator(), task, greedy).cost == result.cost

    vi = lara.value_iteration(table, lara.ValueIterationParams(gamma=0.9, tolerance=1e-9))
    pi = lara.policy_iteration(table, lara.PolicyIterationParams(gamma=0.9))
    assert vi.convergence.converged and pi.convergence.converged and vi.horizon == 0
    np.testing.assert_allclose(vi.values(), pi.values(), atol=1e-6)
    with pytest.raises(ValueError, match="gamma"):
        lara.value_iteration(table, lara.ValueIterationParams(gamma=1.0))
    with pytest.raises(ValueError, match="grid"):
        lara.RegularGrid(env.state_space, [1, 5])
    assert states.nodes().shape == (41 * 41, 2)
