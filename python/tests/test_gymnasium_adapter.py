# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Gymnasium environments as lara problems: lara.from_gymnasium, the gymnasium:<id> family in
make_problem, experiment files, the runner and the command line."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium import spaces  # noqa: E402

import lara  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


class Point(gymnasium.Env):
    """A point on a line pushed towards 0: obs (x, v), action a in [-1, 1]; reward -(x^2 + 0.1 a^2)
    per step; terminated when |x| > 2 (reward -10); truncated by the `fence` steps of an outside
    limit when given (the TimeLimit wrapper adds its own)."""

    def __init__(self, fence=None):
        self.observation_space = spaces.Box(np.array([-2.0, -2.0]), np.array([2.0, 2.0]), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.fence, self.dt = fence, 0.1
        self.x = np.zeros(2)
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = np.array([self.np_random.uniform(-1.0, 1.0), 0.0])
        self.t = 0
        return self.x.copy(), {}

    def step(self, action):
        a = float(np.clip(action[0], -1.0, 1.0))
        self.x = np.array([self.x[0] + self.dt * self.x[1], self.x[1] + self.dt * a])
        self.t += 1
        terminated = bool(abs(self.x[0]) > 2.0)
        reward = -10.0 if terminated else -(self.x[0] ** 2 + 0.1 * a * a)
        truncated = self.fence is not None and self.t >= self.fence
        return self.x.copy(), reward, terminated, truncated, {}


gymnasium.register(id="lara-test/Point-v0", entry_point=Point, max_episode_steps=40)


class LaraDoubleIntegrator(gymnasium.Env):
    """lara's double integrator and its task written out as a Gymnasium environment (float64),
    starting at the task's start state."""

    def __init__(self):
        self.sim, self.task = lara.DoubleIntegrator(), lara.DoubleIntegratorTask()
        box = self.sim.state_space
        self.observation_space = spaces.Box(np.asarray(box.low), np.asarray(box.high), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.x = np.zeros(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = np.array([1.0, 0.0])
        self.sim.reset(self.x)
        return self.x.copy(), {}

    def step(self, action):
        u = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        nxt = np.empty(2)
        self.sim.step_into(u, nxt)
        reward = self.task.reward(self.x, u, nxt)
        self.x = nxt
        return self.x.copy(), reward, bool(self.task.is_terminal(nxt)), False, {}


def cmac_sarsa(observations, actions, seed=7):
    q = lara.Cmac(lara.product(observations, actions), lara.TileCoderParams(tilings=8, resolution=[8, 8, 4]))
    params = lara.SarsaParams(alpha=0.5, lambda_=0.9,
                              search=lara.ActionSearchParams(count=9, exploration=lara.ExplorationKind.EPSILON_GREEDY,
                                                             epsilon=0.1))
    return lara.SarsaAgent(q, observations, actions, params, seed)


def test_lara_double_integrator_adapted_back_gives_the_same_bits():
    di = lara.DoubleIntegrator()
    direct, adapted = cmac_sarsa(di.observation_space, di.action_space), cmac_sarsa(di.observation_space, di.action_space)
    problem = lara.from_gymnasium(gymnasium.wrappers.TimeLimit(LaraDoubleIntegrator(), 200))
    assert problem.time_limit == 200
    ours, theirs = [], []
    for t in range(1, 9):
        a = lara.run_episode(lara.DoubleIntegrator(), lara.DoubleIntegratorTask(), direct, seed=5, stream=t)
        b = lara.run_episode(problem.environment, problem.task, adapted, seed=5, stream=t)
        ours.append((a.steps, a.cost, a.outcome))
        theirs.append((b.steps, b.cost, b.outcome))
    assert ours == theirs  # bit for bit: costs compared exactly
    assert len({steps for steps, _, _ in ours}) > 1  # learning, not one trial repeated
    assert direct.to_bytes() == adapted.to_bytes()


def test_every_registry_agent_kind_acts_in_an_adapted_environment():
    scenario = lara.make_problem("gymnasium:lara-test/Point-v0")
    assert scenario.problem == "gymnasium:lara-test/Point-v0"
    names = lara.agent_names(scenario)
    assert set(names) == {"lookahead", "sarsa", "zero"}  # no value iteration: it cannot set the state
    with pytest.raises(ValueError, match=r'model.kind = "known" steps a copy.*use model.kind = "learned"'):
        lara.make_agent("lookahead", scenario)
    for name in names:
        for kind in (["cmac", "lookup-table", "instance-based", "case-based"] if name == "sarsa" else [None]):
            s = lara.make_problem("gymnasium:lara-test/Point-v0")
            params = {"approximator": {"kind": kind}} if kind else {}
            if name == "lookahead":
                params = {"model": {"kind": "learned"}}
            agent = lara.make_agent(name, s, seed=3, **params)
            first = [lara.run_episode(s.environment, s.task, agent, seed=11, stream=t).cost for t in range(1, 4)]
            s2 = lara.make_problem("gymnasium:lara-test/Point-v0")
            again = lara.make_agent(name, s2, seed=3, **params)
            second = [lara.run_episode(s2.environment, s2.task, again, seed=11, stream=t).cost for t in range(1, 4)]
            assert first == second, (name, kind)  # the same seeds, the same trials
            assert all(np.isfinite(first))


def test_trials_start_from_seeded_resets_and_end_as_the_environment_says():
    p = lara.from_gymnasium(Point(fence=7), time_limit=30)
    zero = lara.make_agent("zero", lara.make_problem("gymnasium:lara-test/Point-v0"))
    r = lara.run_episode(p.environment, p.task, zero, seed=2)
    assert (r.steps, r.outcome) == (7, lara.Outcome.TRUNCATED)  # the environment's own truncation
    p2 = lara.from_gymnasium(Point(), time_limit=12)
    assert lara.run_episode(p2.environment, p2.task, zero, seed=2).steps == 12  # lara's limit
    # a trial's start is env.reset(seed=s) with s from the trial's generator: same seed, same start
    class FirstSensation:
        def start(self, z):
            starts.append(float(z[0]))
            return np.zeros(1)

        def step(self, reward, z):
            return np.zeros(1)

        def end(self, reward, z, outcome):
            pass

    starts = []
    for seed in (2, 2, 3):
        p3 = lara.from_gymnasium(Point(), time_limit=1)
        lara.run_episode(p3.environment, p3.task, FirstSensation(), seed=seed)
    assert starts[0] == starts[1] != starts[2]


def test_pendulum_v1_needs_no_bounds_and_unbounded_spaces_name_the_missing_one():
    p = lara.from_gymnasium(gymnasium.make("Pendulum-v1"))
    assert list(p.state_space.high) == [1.0, 1.0, 8.0] and p.time_limit == 200
    assert p.decision_interval == pytest.approx(0.05)
    with pytest.raises(ValueError, match=r"observation space's low\[0\] is -inf.*give observation_low"):
        lara.from_gymnasium(_unbounded())
    ok = lara.from_gymnasium(_unbounded(), observation_low=[-5, -5], observation_high=[5, 5])
    assert list(ok.state_space.low) == [-5.0, -5.0]
    with pytest.raises(ValueError, match=r"observation_low must have 2 entries"):
        lara.from_gymnasium(_unbounded(), observation_low=[-5], observation_high=[5, 5])
    with pytest.raises(ValueError, match=r"observation_high\[1\] must be finite, got nan"):
        lara.from_gymnasium(_unbounded(), observation_low=[-5, -5], observation_high=[5, float("nan")])
    with pytest.raises(TypeError, match=r"action_space is a 1-D gymnasium.spaces.Box"):
        lara.from_gymnasium(gymnasium.make("CartPole-v1"))


def _unbounded():
    env = Point()
    env.observation_space = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
    return env


def test_gymnasium_problems_in_make_problem_name_their_errors():
    with pytest.raises(ValueError, match=r"problem 'gymnasium:NoSuchEnv-v9'"):
        lara.make_problem("gymnasium:NoSuchEnv-v9")
    with pytest.raises(ValueError, match=r"is a family"):
        lara.make_problem("gymnasium")
    s = lara.make_problem("gymnasium:Pendulum-v1", kwargs={"g": 5.0})
    assert s.environment.object.env.unwrapped.g == 5.0
    assert "gymnasium" not in [e["name"] for e in lara.registry.entries()["problems"] if not e["family"]]


EXPERIMENT = """
[experiment]
name = "gym-point"
trials = 4
replications = 2
seed = 9

[problem]
name = "gymnasium:Pendulum-v1"
kwargs = { g = 9.81 }

[agent]
name = "sarsa"
approximator = { kind = "cmac", tilings = 4, resolution = [6] }

[evaluation]
every = 2
episodes = 3
"""


def test_an_experiment_file_runs_from_python_and_the_command_line_alike(tmp_path):
    path = tmp_path / "gym.toml"
    path.write_text(EXPERIMENT)
    py = lara.run_experiment(path, out=tmp_path / "py")
    assert py.complete and len(py.trials) == 8
    assert len(py.evaluations) == 2 * 2 * 3 and set(py.evaluations.trial) == {2, 4}
    # greedy episodes e start alike at every point; training steps are the trials' own
    first = py.trials[(py.trials.replication == 0) & (py.trials.trial <= 2)].steps.sum()
    assert (py.evaluations[(py.evaluations.replication == 0) & (py.evaluations.trial == 2)].training_steps == first).all()
    # worker threads (jobs=2) call into Python as the main thread does: the same files
    two = lara.run_experiment(path, out=tmp_path / "two", jobs=2)
    assert (tmp_path / "two" / "trials.csv").read_text() == (tmp_path / "py" / "trials.csv").read_text()
    assert (tmp_path / "two" / "evaluations.csv").read_text() == (tmp_path / "py" / "evaluations.csv").read_text()
    manifest = json.loads((tmp_path / "py" / "manifest.json").read_text())
    assert json.dumps(manifest).count(gymnasium.__version__) >= 1
    # the compiled command line hands the file to this interpreter's lara
    import lara.__main__ as main

    exe = os.environ.get("LARA_CLI") or str(main.cli_path())
    env = dict(os.environ, LARA_PYTHON=sys.executable)
    done = subprocess.run([exe, "run", str(path), "--out", str(tmp_path / "cli"), "--quiet"], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    a = (tmp_path / "py" / "trials.csv").read_text()
    b = (tmp_path / "cli" / "trials.csv").read_text()
    assert a == b and len(a.splitlines()) == 9
    assert (tmp_path / "cli" / "evaluations.csv").read_text() == (tmp_path / "py" / "evaluations.csv").read_text()
    # without an interpreter that has lara, the message says what to do
    bad = subprocess.run([exe, "run", str(path), "--out", str(tmp_path / "no")], capture_output=True, text=True,
                         env=dict(os.environ, LARA_PYTHON="/nonexistent/python"), timeout=60)
    assert bad.returncode == 2 and "set LARA_PYTHON" in bad.stderr


def test_the_learner_api_trains_predicts_saves_and_continues_identically(tmp_path):
    def make():
        return lara.SarsaAgent.for_env(gymnasium.make("lara-test/Point-v0"), approximator="cmac-skewed", seed=4)

    model = make()
    assert model.params["search"]["count"] == 11 and model.params["approximator"]["resolution"] == [10]
    model.learn(total_steps=300)
    assert model.num_timesteps == 300 and sum(model.episode_lengths) == 300
    action, state = model.predict(np.array([0.5, 0.0]))
    assert state is None and action.shape == (1,) and -1.0 <= action[0] <= 1.0
    path = tmp_path / "point.lara"
    model.save(path)
    # the same arguments repeat the numbers; a loaded learner continues exactly as the original
    twin = make().learn(total_steps=300)
    assert twin.episode_returns == model.episode_returns
    loaded = lara.Learner.load(path, gymnasium.make("lara-test/Point-v0"))
    assert loaded.num_timesteps == 300 and loaded.episodes == model.episodes
    model.learn(total_steps=600)
    loaded.learn(total_steps=600)
    assert loaded.episode_returns == model.episode_returns
    assert np.array_equal(loaded.evaluate(3), model.evaluate(3))
    assert loaded.agent.learning  # evaluation switches learning back on
    # learning helps on this easy problem: the greedy return after training beats the untrained one
    fresh = make()
    assert model.evaluate(5).mean() > fresh.evaluate(5).mean()
    with pytest.raises(ValueError, match="not a saved lara learner"):
        (tmp_path / "junk").write_bytes(b"junk")
        lara.Learner.load(tmp_path / "junk", gymnasium.make("lara-test/Point-v0"))
    with pytest.raises(ValueError, match="approximator must be one of"):
        lara.SarsaAgent.for_env(gymnasium.make("lara-test/Point-v0"), approximator="net")
    with pytest.raises(ValueError, match="total_steps must be >= 0"):
        model.learn(total_steps=-1)


@pytest.mark.parametrize("path", sorted((ROOT / "experiments" / "gymnasium").glob("*.toml")), ids=lambda p: p.name)
def test_the_gymnasium_experiment_files_run(path, tmp_path):
    if "lunar" in path.name:
        pytest.importorskip("Box2D", reason='LunarLander needs pip install "gymnasium[box2d]"')
    r = lara.run_experiment(path, trials=2, replications=1, out=tmp_path / "out")
    assert r.complete and len(r.trials) == 2


def test_the_lookahead_agent_swings_the_pendulum_up_within_12000_steps(tmp_path):
    # The benchmark's file, shortened: 60 trials (12,000 steps) at tuning seed 1, then 20
    # greedy episodes with learning off. Measured: -158.5 (its first trial returns about -1400
    # at the benchmark's seed; the zoo's SAC -157 after 20,000 steps). The assertion leaves
    # room to -250.
    import tomllib

    sys.path.insert(0, str(ROOT / "experiments"))
    from seeds import dump_toml

    table = tomllib.loads((ROOT / "experiments" / "gymnasium" / "pendulum-v1-lookahead.toml").read_text())
    table["experiment"].update(trials=60, replications=1, seed=1)
    table["evaluation"] = {"every": 60, "episodes": 20}
    path = tmp_path / "pendulum.toml"
    path.write_text(dump_toml(table))
    r = lara.run_experiment(path, out=tmp_path / "out")
    assert len(r.evaluations) == 20 and set(r.evaluations.training_steps) == {12000}
    assert r.evaluations.total_reward.mean() > -250


def _trained_point_learner(seed=4):
    return lara.SarsaAgent.for_env(gymnasium.make("lara-test/Point-v0"), seed=seed).learn(total_steps=400)


def test_greedy_action_of_a_batch_is_its_rows_one_at_a_time():
    import pickle

    model = _trained_point_learner()
    twin = pickle.loads(pickle.dumps(model.agent))
    z = np.random.default_rng(0).uniform(-2.0, 2.0, size=(25, 2))
    u, v = model.agent.greedy_action(z)
    one = [twin.greedy_action(row) for row in z]  # the same tie-breaking draws, in the same order
    assert u.shape == (25, 1) and v.shape == (25,)
    assert np.array_equal(u, np.stack([a for a, _ in one])) and np.array_equal(v, [b for _, b in one])
    assert np.array_equal(model.predict(z[:3])[0], pickle.loads(pickle.dumps(twin)).greedy_action(z[:3])[0])
    with pytest.raises(ValueError, match=r"z must have shape \(2,\) or \(n, 2\), got \(4, 3\)"):
        model.agent.greedy_action(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"z\[1, 0\] must be finite, got nan"):
        model.agent.greedy_action(np.array([[0.0, 0.0], [np.nan, 0.0]]))


def _pushing(z):
    """A policy without ties or state: push towards 0, damped."""
    return np.clip(-(z[:, :1] + z[:, 1:2]), -1.0, 1.0)


def _one_env_at_a_time(episodes, n, seed, limit):
    """The oracle of evaluate_vector: sub-environment i's episodes run alone, in order, on a
    single environment seeded seed + i once and reset without a seed after."""
    out = []
    for i in range(n):
        env = gymnasium.wrappers.TimeLimit(Point(), limit)
        obs, _ = env.reset(seed=seed + i)
        for _ in range((episodes + i) // n):
            total, done = 0.0, False
            while not done:
                obs, r, term, trunc, _ = env.step(_pushing(np.asarray(obs)[None, :])[0])
                total += r
                done = term or trunc
            out.append(total)
            obs, _ = env.reset()
    return out


@pytest.mark.parametrize("mode", ["NextStep", "SameStep", "Disabled"])
def test_a_vector_environment_runs_the_episodes_of_its_sub_environments_one_at_a_time(mode):
    envs = gymnasium.vector.SyncVectorEnv([lambda: gymnasium.wrappers.TimeLimit(Point(), 40)] * 3,
                                          autoreset_mode=mode)
    got = lara.evaluate_vector(_pushing, envs, 8, seed=21)
    assert got.tolist() == _one_env_at_a_time(8, 3, 21, 40)  # episodes per sub-environment: 3, 3, 2
    # lara's own time limit ends episodes that the sub-environments' limits have not
    cut = lara.evaluate_vector(_pushing, envs, 7, seed=5, time_limit=9)
    assert cut.tolist() == _one_env_at_a_time(7, 3, 5, 9)
    assert lara.evaluate_vector(_pushing, envs, 0, seed=5).size == 0


def test_the_learner_on_one_sub_environment_plays_its_episodes_in_order():
    import pickle

    model = _trained_point_learner()
    twin = pickle.loads(pickle.dumps(model.agent))  # the same tie-breaking draws, in the same order
    got = model.evaluate(5, seed=8, env=gymnasium.make_vec("lara-test/Point-v0", num_envs=1))
    env = gymnasium.make("lara-test/Point-v0")
    obs, _ = env.reset(seed=8)
    want = []
    for _ in range(5):
        total, done = 0.0, False
        while not done:
            obs, r, term, trunc, _ = env.step(twin.greedy_action(np.asarray(obs))[0])
            total, done = total + r, term or trunc
        want.append(total)
        obs, _ = env.reset()
    assert got.tolist() == want and model.agent.learning


def test_the_learner_evaluates_on_a_vector_environment():
    envs = gymnasium.make_vec("lara-test/Point-v0", num_envs=4)
    # measured at seed 4 over 20 episodes: untrained -24.3, after 5000 steps -9.9
    # (learn counts the steps in all)
    fresh = lara.SarsaAgent.for_env(gymnasium.make("lara-test/Point-v0"), seed=4)
    assert fresh.evaluate(20, env=envs).mean() < -20
    model = _trained_point_learner().learn(total_steps=5000)
    returns = model.evaluate(20, env=envs)
    assert returns.shape == (20,) and model.agent.learning and returns.mean() > -12
    with pytest.raises(ValueError, match=r"sub-environments' observation_space must have shape \(2,\)"):
        model.evaluate(2, env=gymnasium.make_vec("Pendulum-v1", num_envs=2))
    with pytest.raises(TypeError, match="a vector environment; lara adapts one environment"):
        lara.from_gymnasium(envs)
    with pytest.raises(TypeError, match="evaluate_vector needs a gymnasium.vector.VectorEnv"):
        lara.evaluate_vector(_pushing, gymnasium.make("lara-test/Point-v0"), 2, seed=0)
    lookahead = lara.Learner(gymnasium.make("lara-test/Point-v0"), "lookahead", seed=1)
    with pytest.raises(TypeError, match="chooses one environment's action at a time"):
        lookahead.evaluate(2, env=envs)
