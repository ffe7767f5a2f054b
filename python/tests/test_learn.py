# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Agents and algorithms from Python: SARSA gives the runner's (and so the CLI's) numbers for
the same seeds, the start/step/end protocol drives a C++ simulator, lookahead, LQR, and value /
policy iteration on a regular grid."""

import copy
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
    trials = result.trials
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
    with pytest.raises(ValueError, match="during a trial"):  # its traces are not saved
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


# ---- save/load and pickling of agents ------------------------------------------------------------

def exploring_sarsa(env, seed, alpha=0.3):
    """SARSA whose actions depend on its generator (epsilon-greedy), so that its state matters."""
    q = lara.Cmac(lara.product(env.observation_space, env.action_space), lara.TileCoderParams(tilings=4, resolution=[6]))
    params = lara.SarsaParams(alpha=alpha, lambda_=0.8, search=lara.ActionSearchParams(count=5, epsilon=0.2))
    return lara.SarsaAgent(q, env.observation_space, env.action_space, params, seed)


def learned_lookahead(env, seed):
    v = lara.Cmac(env.state_space, lara.TileCoderParams(tilings=4, resolution=[6]))
    params = lara.LookaheadParams(alpha=0.3, gamma=0.98, horizon=3,
                                  search=lara.ActionSearchParams(count=5, epsilon=0.1))
    model = lara.LearnedTransitionModel(env.state_space, env.action_space)
    return lara.LookaheadAgent(v, model, env.observation_space, env.action_space, params, seed)


def trials(agent, streams):
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    return [(r.steps, r.total_reward) for r in (lara.run_episode(env, task, agent, seed=5, stream=t) for t in streams)]


def test_a_pickled_sarsa_agent_continues_learning_identically(tmp_path):
    env = lara.DoubleIntegrator()
    agent = exploring_sarsa(env, 7)
    trials(agent, range(3))
    clone = pickle.loads(pickle.dumps(agent))
    assert type(clone) is lara.SarsaAgent and not clone.in_trial
    assert clone.to_bytes() == agent.to_bytes() and clone.params == agent.params
    fresh = exploring_sarsa(env, 7)  # the control: the same seed without the experience
    expected = trials(agent, range(3, 6))
    assert trials(clone, range(3, 6)) == expected
    assert trials(fresh, range(3, 6)) != expected
    assert clone.q.to_bytes() == agent.q.to_bytes()
    # from_bytes into an agent with another seed, save/load, deepcopy, the learning flag.
    agent.learning = False
    other = exploring_sarsa(env, 99)
    other.from_bytes(agent.to_bytes())
    assert other.to_bytes() == agent.to_bytes() and not other.learning
    path = tmp_path / "sarsa.bin"
    agent.save(str(path))
    third = exploring_sarsa(env, 1)
    third.load(str(path))
    deep = copy.deepcopy(agent)
    for protocol in range(0, pickle.HIGHEST_PROTOCOL + 1):  # 0 and 1 through lara's __reduce__
        assert pickle.loads(pickle.dumps(agent, protocol=protocol)).to_bytes() == agent.to_bytes()
    expected = trials(agent, [6])
    assert trials(other, [6]) == expected and trials(third, [6]) == expected and trials(deep, [6]) == expected


def test_bad_agent_bytes_raise_runtime_error_and_leave_the_agent_unchanged(tmp_path):
    env = lara.DoubleIntegrator()
    source = exploring_sarsa(env, 7)
    trials(source, range(2))
    good = source.to_bytes()
    target = exploring_sarsa(env, 3)
    trials(target, range(1))
    before = target.to_bytes()
    corrupt = bytearray(good)
    corrupt[len(good) // 2] ^= 0x10
    for bad, match in [(good[: len(good) // 2], "truncated"), (bytes(corrupt), "checksum"),
                       (source.q.to_bytes(), "expected a 'sarsa-agent'"), (b"", "bad magic")]:
        with pytest.raises(RuntimeError, match=match):
            target.from_bytes(bad)
        assert target.to_bytes() == before
    other_shape = exploring_sarsa(env, 3, alpha=0.25)
    with pytest.raises(RuntimeError, match="sarsa.alpha"):
        other_shape.from_bytes(good)
    with pytest.raises(RuntimeError, match="cannot open"):
        target.load(str(tmp_path / "missing.bin"))
    assert target.to_bytes() == before
    with pytest.raises(RuntimeError, match="bad pickle state"):
        lara.SarsaAgent.__new__(lara.SarsaAgent).__setstate__((1, 2))
    # A lookahead agent's bytes are another kind.
    with pytest.raises(RuntimeError, match="expected a 'sarsa-agent'"):
        target.from_bytes(learned_lookahead(env, 1).to_bytes())


def test_a_pickled_lookahead_agent_with_a_learned_model_continues_identically():
    env = lara.DoubleIntegrator()
    agent = learned_lookahead(env, 2)
    trials(agent, range(3))
    assert agent.model_size > 50
    clone = pickle.loads(pickle.dumps(agent))
    assert clone.model_size == agent.model_size and clone.to_bytes() == agent.to_bytes()
    fresh = learned_lookahead(env, 2)
    expected = trials(agent, range(3, 5))
    assert trials(clone, range(3, 5)) == expected
    assert trials(fresh, range(3, 5)) != expected
    assert clone.value_function.to_bytes() == agent.value_function.to_bytes()
    # The learned model on its own.
    model = lara.LearnedTransitionModel(env.state_space, env.action_space)
    model.observe(np.array([0.1, 0.2]), np.array([0.5]), -1.0, np.array([0.11, 0.25]), False)
    again = pickle.loads(pickle.dumps(model))
    assert again.size == 1 and again.to_bytes() == model.to_bytes()
    assert again.predict(np.array([0.1, 0.2]), np.array([0.5]))[1] == -1.0
    with pytest.raises(RuntimeError, match="learned_model.k"):
        lara.LearnedTransitionModel(env.state_space, env.action_space, lara.LearnedModelParams(k=2)).from_bytes(
            model.to_bytes())


def test_a_lookahead_agent_with_a_known_model_saves_a_marker_but_does_not_pickle():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    v = lara.Cmac(env.state_space, lara.TileCoderParams(tilings=4, resolution=[6]))
    known = lara.KnownTransitionModel(lara.DoubleIntegrator(), lara.DoubleIntegratorTask())
    params = lara.LookaheadParams(search=lara.ActionSearchParams(count=5, epsilon=0.1))
    a = lara.LookaheadAgent(v, known, env.observation_space, env.action_space, params, seed=1)
    b = lara.LookaheadAgent(v, known, env.observation_space, env.action_space, params, seed=2)
    lara.run_episode(env, task, a)
    b.from_bytes(a.to_bytes())
    assert trials(a, [1, 2]) == trials(b, [1, 2])
    with pytest.raises(TypeError, match="KnownTransitionModel"):
        pickle.dumps(a)
    c = lara.LookaheadAgent(v, lara.LearnedTransitionModel(env.state_space, env.action_space), env.observation_space,
                            env.action_space, params, seed=1)
    with pytest.raises(RuntimeError, match="needs a KnownTransitionModel"):
        c.from_bytes(a.to_bytes())


def test_lqr_agents_pickle_during_a_trial():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    agent = lara.LqrAgent(lara.double_integrator_lqr(env, task))
    z = np.array([0.5, -0.2])
    agent.start(z)
    for _ in range(4):
        agent.step(0.0, z)
    clone = pickle.loads(pickle.dumps(agent))
    assert clone.decisions == agent.decisions == 5
    for _ in range(3):
        assert np.array_equal(agent.step(0.0, z), clone.step(0.0, z))
    small = lara.LqrAgent(lara.FiniteHorizonLqr(lara.LqrProblem(A=np.eye(1), B=np.eye(1), Q=np.eye(1), R=np.eye(1))))
    with pytest.raises(RuntimeError, match="shape mismatch"):
        small.from_bytes(agent.to_bytes())


def test_agents_without_serialisation_still_refuse_to_pickle():
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    model = lara.KnownModel(lara.DoubleIntegrator(), task)
    states = lara.RegularGrid(env.state_space, 5)
    actions = lara.RegularGrid(env.action_space, 3)
    solution = lara.value_iteration(lara.TransitionTable(model, states, actions),
                                    lara.ValueIterationParams(gamma=0.5, max_iterations=3))
    agent = lara.ValueGreedyAgent(model, solution)
    with pytest.raises(TypeError, match="has no serialisation"):
        pickle.dumps(agent)
