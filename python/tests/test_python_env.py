# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Environments, tasks and agents written in Python inside lara's C++ episode loop, and Python
agents driving C++ simulators."""

import numpy as np
import pytest

import lara
from python_double_integrator import PyDoubleIntegrator, PyDoubleIntegratorTask


def sarsa(env, seed=7):
    q = lara.Cmac(lara.product(env.observation_space, env.action_space),
                  lara.TileCoderParams(tilings=8, resolution=[8, 8, 4]))
    params = lara.SarsaParams(alpha=0.5, lambda_=0.9,
                              search=lara.ActionSearchParams(count=9, exploration=lara.ExplorationKind.EPSILON_GREEDY,
                                                             epsilon=0.1))
    return lara.SarsaAgent(q, env.observation_space, env.action_space, params, seed)


def learn(env, task, trials=6):
    agent = sarsa(lara.DoubleIntegrator())
    results = [lara.run_episode(env, task, agent, seed=5, stream=t) for t in range(1, trials + 1)]
    return [(r.steps, r.cost, r.outcome) for r in results], agent


def test_sarsa_on_a_python_double_integrator_gives_the_cpp_numbers():
    cpp, cpp_agent = learn(lara.DoubleIntegrator(), lara.DoubleIntegratorTask())
    py_env, py_agent = learn(PyDoubleIntegrator(), lara.DoubleIntegratorTask())
    py_both, _ = learn(lara.PythonEnvironment(PyDoubleIntegrator()), PyDoubleIntegratorTask())
    assert cpp == py_env == py_both  # bit for bit: the Python RK4 repeats the C++ arithmetic
    assert len({steps for steps, _, _ in cpp}) > 1  # it is learning, not repeating one trial
    q = np.random.default_rng(0).uniform(-1, 1, size=(50, 3))
    assert np.array_equal(cpp_agent.q.predict(q), py_agent.q.predict(q))


def test_the_python_simulator_steps_like_the_cpp_one():
    py, cpp = PyDoubleIntegrator(), lara.DoubleIntegrator()
    py.reset([0.3, -0.2])
    cpp.reset(np.array([0.3, -0.2]))
    for u in np.linspace(-1.5, 1.5, 31):
        assert tuple(py.step([u])) == tuple(cpp.step(np.array([u])))


class ProportionalAgent:
    """A Python agent: u = -k p - d v."""

    name = "pd"

    def __init__(self):
        self.ends = []

    def start(self, z):
        return self.step(0.0, z)

    def step(self, reward, z):
        return np.array([-1.0 * z[0] - 1.5 * z[1]])

    def end(self, reward, z, outcome):
        self.ends.append(outcome)


def test_a_python_agent_drives_a_cpp_simulator():
    agent = ProportionalAgent()
    result = lara.run_episode(lara.DoubleIntegrator(), lara.DoubleIntegratorTask(), agent)
    assert agent.ends == [lara.Outcome.TRUNCATED] and result.steps == 200
    # The same controller stepped by hand through the raw simulator.
    env, task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
    env.reset(np.array([1.0, 0.0]))
    x, out, total = np.array([1.0, 0.0]), np.empty(2), 0.0
    for _ in range(200):
        u = np.clip(agent.step(0.0, x), -1.0, 1.0)
        env.step_into(u, out)
        total += task.reward(x, u, out)
        x = out.copy()
    assert -total == result.cost
    assert 1.4394 < result.cost < 3.0


def test_dynamic_programming_on_a_python_simulator_equals_the_cpp_one():
    task = lara.DoubleIntegratorTask()
    values = []
    for sim in (lara.DoubleIntegrator(), lara.PythonEnvironment(PyDoubleIntegrator())):
        table = lara.TransitionTable(lara.KnownModel(sim, task), lara.RegularGrid(sim.state_space, 15),
                                     lara.RegularGrid(sim.action_space, [5]))
        values.append(lara.finite_horizon_value_iteration(table, lara.FiniteHorizonParams(horizon=50)).values(0))
    np.testing.assert_array_equal(values[0], values[1])


def test_gymnasium_style_spaces_are_accepted():
    gymnasium = pytest.importorskip("gymnasium")

    class Env(PyDoubleIntegrator):
        def __init__(self):
            super().__init__()
            self.state_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(2,))
            self.action_space = gymnasium.spaces.Box(-1.0, 1.0, shape=(1,))

    env = lara.PythonEnvironment(Env())
    assert env.state_space.dim == 2 and env.action_space.dim == 1 and env.decision_interval == 0.05


def test_bad_python_objects_raise_clear_errors():
    class WrongShape(PyDoubleIntegrator):
        def step(self, u):
            return [0.0, 0.0, 0.0]

    class Broken(PyDoubleIntegrator):
        def step(self, u):
            raise KeyError("boom")

    class NanState(PyDoubleIntegrator):
        def step(self, u):
            return [float("nan"), 0.0]

    task, agent = lara.DoubleIntegratorTask(), ProportionalAgent()
    with pytest.raises(ValueError, match=r"env.step\(\) result \(the new state\) must have shape \(2,\), got \(3,\)"):
        lara.run_episode(WrongShape(), task, agent)
    with pytest.raises(KeyError, match="boom"):
        lara.run_episode(Broken(), task, agent)
    with pytest.raises(ValueError, match=r"env.step\(\) result \(the new state\)\[0\] must be finite"):
        lara.run_episode(NanState(), task, agent)
    with pytest.raises(TypeError, match="a Python environment needs 'state_space'"):
        lara.PythonEnvironment(object())
    with pytest.raises(TypeError, match="a Python agent needs 'start'"):
        lara.run_episode(lara.DoubleIntegrator(), task, object())

    class BadAgent(ProportionalAgent):
        def step(self, reward, z):
            return np.array([np.nan])

    with pytest.raises(ValueError, match=r"agent.start\(\) result \(the action\)\[0\] must be finite"):
        lara.run_episode(lara.DoubleIntegrator(), task, BadAgent())
    with pytest.raises(ValueError, match="dimensions"):
        lara.run_episode(lara.Pendulum(lara.PendulumParams.preset("gymnasium-v1")), lara.PendulumTask(),
                         sarsa(lara.DoubleIntegrator()))


def test_step_into_checks_its_buffers():
    env = lara.DoubleIntegrator()
    env.reset(np.array([0.0, 0.0]))
    out = np.empty(2)
    env.step_into(np.array([1.0]), out)
    assert out[1] > 0
    with pytest.raises(ValueError, match=r"out must have shape \(2,\), got \(3,\)"):
        env.step_into(np.array([1.0]), np.empty(3))
    with pytest.raises(TypeError):
        env.step_into(np.array([1.0]), np.empty(2, dtype=np.float32))
    readonly = np.empty(2)
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="writeable"):
        env.step_into(np.array([1.0]), readonly)
    with pytest.raises(ValueError, match=r"action\[0\] must be finite"):
        env.step_into(np.array([np.nan]), out)
