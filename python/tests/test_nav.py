# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Navigation from Python (nav/*.hpp): case-based perception against a brute-force oracle and
its learn rules by hand, the navigation signals, SINS's parameters and candidates, the schema
parameters and SINS state an agent shows while it drives, world sequences trial by trial, and
the same SINS experiment through lara.run_experiment and the command line."""

import os
import pickle
import subprocess

import numpy as np
import pytest

import lara
from lara import world

CLI = os.environ.get("LARA_CLI")


# ---- case-based perception ---------------------------------------------------------------------

def oracle_distance(case_inputs, j, history, window):
    """D(c, j) of the file comment of case_perception.hpp: both sides padded with their first entry."""
    n = len(history)
    total = 0.0
    for k in range(window):
        h = history[max(0, n - 1 - k)]
        c = case_inputs[:, max(0, j - k)]
        total += float(np.sum((h - c) ** 2))
    return np.sqrt(total / window)


def oracle_best(library, history, window):
    """The best (case, position, distance) by a scan in (case, position) order: ties keep the first."""
    best = (-1, -1, np.inf)
    for c, inputs in enumerate(library):
        for j in range(inputs.shape[1]):
            d = oracle_distance(inputs, j, history, window)
            if d < best[2]:
                best = (c, j, d)
    return best


def test_matches_equal_a_brute_force_oracle_over_a_random_library():
    rng = np.random.default_rng(7)
    dim, window = 3, 3
    params = lara.CasePerceptionParams(window=window, max_case_length=8, max_cases=30, match_threshold=0.15,
                                       keep_threshold=1e-3)
    p = lara.CasePerception(dim, 2, 4, params)
    library = []
    for _ in range(25):
        length = int(rng.integers(1, 9))
        inputs = rng.uniform(size=(dim, length))
        values = rng.normal(size=(4, length))
        c = p.add_case(inputs, rng.uniform(size=(2, length)), values)
        assert c == len(library)
        library.append(inputs)
        np.testing.assert_array_equal(p.values(c, length - 1), values[:, length - 1])
    assert p.case_count == 25 and p.positions == sum(x.shape[1] for x in library)

    checked = matched = 0
    for sequence in range(20):
        p.begin()
        assert p.history_size == 0
        history, following, along = [], None, 0
        for step in range(15):
            if following is None and rng.uniform() < 0.3:
                following, along = library[int(rng.integers(len(library)))], 0
            if following is not None:  # along a stored case, with noise: small distances, matched alignments
                x = following[:, along] + rng.normal(scale=0.01, size=dim)
                along += 1
                if along == following.shape[1]:
                    following = None
            else:
                x = rng.uniform(size=dim)
            history.append(x)
            m = p.observe(x, learning=False)
            c, j, d = oracle_best(library, history, window)
            brute = p.best_match_brute_force()
            assert (brute.case_index, brute.position) == (c, j)
            assert brute.distance == pytest.approx(d, abs=1e-12)
            assert p.distance(c, j) == pytest.approx(d, abs=1e-12)
            if not m.kept:
                assert (m.case_index, m.position) == (c, j), (sequence, step)
                assert m.distance == pytest.approx(d, abs=1e-12)
                assert m.matched == (m.distance <= params.match_threshold)
                assert not m.extending
                checked += 1
                matched += m.matched
            p.record(rng.uniform(size=2))  # the library stays as it is
            assert p.match.case_index == m.case_index
    assert p.case_count == 25
    assert checked >= 250 and matched >= 50
    assert p.similarity(0.15) == pytest.approx(np.exp(-1.0))


def test_with_a_half_life_a_case_settles_and_a_pickled_copy_adapts_alike():
    # adaptation_half_life h: the n-th adaptation of a position moves it by rate * h / (h + n).
    params = lara.CasePerceptionParams(window=1, match_threshold=2.0, keep_threshold=2.0, adaptation_rate=0.5,
                                       adaptation_half_life=1.0)
    p = lara.CasePerception(1, 0, 0, params)
    p.add_case(np.zeros((1, 1)), np.zeros((0, 1)))
    p.begin()
    expected = 0.0
    for n in range(6):
        p.observe([1.0])
        assert p.learn(np.zeros(0)) == lara.CaseEvent.ADAPTED
        expected += 0.5 / (1 + n) * (1.0 - expected)
        assert p.input(0, 0)[0] == pytest.approx(expected, abs=1e-14)
    copy = pickle.loads(pickle.dumps(p))
    assert copy.params.adaptation_half_life == 1.0
    for q in (p, copy):
        q.observe([1.0])
        q.learn(np.zeros(0))
    assert copy.input(0, 0)[0] == p.input(0, 0)[0]
    with pytest.raises(ValueError, match="adaptation_half_life"):
        lara.CasePerceptionParams(adaptation_half_life=-1.0).validate()


def test_create_adapt_and_extend_on_a_hand_made_history():
    params = lara.CasePerceptionParams(window=2, max_case_length=5, max_cases=10, match_threshold=0.1,
                                       keep_threshold=0.1, adaptation_rate=0.5, inherit_values=False)
    p = lara.CasePerception(1, 1, 2, params)
    assert repr(p) == "CasePerception(input_dim=1, output_dim=1, values_per_position=2, case_count=0, positions=0, " \
                      "window=2)"

    # An empty library matches nothing, so the first step creates a case of one position.
    m = p.observe([0.0])
    assert m.case_index == -1 and m.distance == np.inf and not m.matched
    assert p.learn([1.0]) == lara.CaseEvent.CREATED
    assert p.case_count == 1 and p.case_length(0) == 1
    assert p.input(0, 0).tolist() == [0.0] and p.output(0, 0).tolist() == [1.0]
    assert p.values(0, 0).tolist() == [0.0, 0.0]
    p.set_values(0, 0, np.array([0.5, -0.5]))

    # Close to the case's one position: kept there, and its input moves half-way to the history.
    m = p.observe([0.05])
    assert (m.case_index, m.position, m.kept) == (0, 0, True)
    assert m.distance == pytest.approx(np.sqrt(0.05 ** 2 / 2))
    assert p.learn([1.5]) == lara.CaseEvent.ADAPTED
    assert p.input(0, 0).tolist() == pytest.approx([0.025])
    assert p.output(0, 0).tolist() == [1.5]

    # A new input after a matched past: the case grows by it, with the values of the position before.
    m = p.observe([1.0])
    assert (m.case_index, m.position, m.extending) == (0, 1, True)
    assert m.distance == pytest.approx(0.025)
    assert p.learn([2.0]) == lara.CaseEvent.EXTENDED
    assert p.case_length(0) == 2 and p.positions == 2
    assert p.input(0, 1).tolist() == [1.0] and p.output(0, 1).tolist() == [2.0]
    assert p.values(0, 1).tolist() == [0.5, -0.5]

    # A new sequence far from the library: a second case.
    p.begin()
    m = p.observe([5.0])
    assert not m.matched and m.case_index == 0
    assert p.learn([3.0]) == lara.CaseEvent.CREATED
    assert p.case_count == 2 and p.match.case_index == 1 and p.match.matched
    assert p.values(1, 0).tolist() == [0.0, 0.0]  # inherit_values=False: initial_value

    # record changes nothing but the history.
    m = p.observe([9.0])
    p.record([0.0])
    assert p.case_count == 2 and p.positions == 3

    # Retuning between sequences: thresholds may change, the index's layout may not.
    p.set_params(lara.CasePerceptionParams(window=2, max_case_length=5, max_cases=2, match_threshold=0.3))
    assert p.params.match_threshold == 0.3 and p.params.max_cases == 2
    with pytest.raises(ValueError, match="case_perception.window cannot change"):
        p.set_params(lara.CasePerceptionParams(window=3, max_case_length=5))
    with pytest.raises(ValueError, match="max_cases must be at least the 2 cases held, got 1"):
        p.set_params(lara.CasePerceptionParams(window=2, max_case_length=5, max_cases=1))


def test_shared_values_are_one_vector_per_case():
    p = lara.CasePerception(1, 0, 3, lara.CasePerceptionParams(shared_values=True))
    p.add_case(np.array([[0.0, 1.0, 2.0]]), np.zeros((0, 3)))
    p.set_values(0, 2, [1.0, 2.0, 3.0])
    for j in range(3):
        assert p.values(0, j).tolist() == [1.0, 2.0, 3.0]


def test_case_perception_names_bad_arguments():
    p = lara.CasePerception(3, 2, 4)
    with pytest.raises(ValueError, match=r"input must have shape \(3,\), got \(2,\)"):
        p.observe(np.zeros(2))
    with pytest.raises(ValueError, match=r"input\[1\] must be finite, got nan"):
        p.observe(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(ValueError, match="input must hold real numbers"):
        p.observe("abc")
    with pytest.raises(ValueError, match="learn needs an observe first"):
        p.learn(np.zeros(2))
    p.observe(np.zeros(3))
    with pytest.raises(ValueError, match="observe called twice"):
        p.observe(np.zeros(3))
    with pytest.raises(ValueError, match=r"output must have shape \(2,\), got \(3,\)"):
        p.learn(np.zeros(3))
    with pytest.raises(ValueError, match=r"output\[0\] must be finite, got inf"):
        p.record(np.array([np.inf, 0.0]))
    with pytest.raises(ValueError, match=r"inputs must have shape \(3, n\), one column per position, got \(3,\)"):
        p.add_case(np.zeros(3), np.zeros((2, 1)))
    with pytest.raises(ValueError, match=r"outputs must have one column per position of inputs \(2\), got 1"):
        p.add_case(np.zeros((3, 2)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match=r"values\[1, 0\] must be finite, got nan"):
        p.add_case(np.zeros((3, 1)), np.zeros((2, 1)), np.array([[0.0], [np.nan], [0.0], [0.0]]))
    with pytest.raises(ValueError, match="no position 0 in case 0"):
        p.values(0, 0)
    p.add_case(np.zeros((3, 1)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match=r"values must have shape \(4,\), got \(2,\)"):
        p.set_values(0, 0, np.zeros(2))
    with pytest.raises(ValueError, match=r"input_dim must be in \[1, 4096\], got 0"):
        lara.CasePerception(0, 1)
    with pytest.raises(ValueError, match=r"values_per_position must be in \[0, 100000\], got -1"):
        lara.CasePerception(1, 1, -1)
    with pytest.raises(TypeError, match="input_dim"):
        lara.CasePerception("3", 1)
    with pytest.raises(ValueError, match=r"CasePerceptionParams.window must be in \[1, 64\], got 0"):
        lara.CasePerceptionParams(window=0)


# ---- navigation signals ------------------------------------------------------------------------

def test_signals_of_a_straight_line_at_full_speed():
    rover = world.RoverWorld(world.WorldLayout())
    layout, dt = rover.observation_layout, rover.decision_interval
    speed = rover.params.rover.max_speed
    tracker = lara.NavigationSignalTracker(layout, dt, lara.NavigationSignalParams(window=5))
    z = np.zeros(layout.size)
    z[layout.rays:layout.rays + layout.ray_count] = 100.0  # nothing near
    blocked = layout.ray_count // 4
    z[layout.rays:layout.rays + blocked] = 0.5  # a clearance of 0.25 m < density_radius
    goal = np.array([50.0, 3.0])
    for t in range(12):
        p = np.array([t * speed * dt, 3.0])
        z[layout.position:layout.position + 2] = p
        z[layout.goal:layout.goal + 2] = goal - p
        s = tracker.update(z)
        assert s.obstacle_density == pytest.approx(blocked / layout.ray_count)
        if t == 0:
            assert (s.absolute_motion, s.relative_motion, s.goal_motion) == (0.0, 0.0, 0.0)
        else:
            assert s.absolute_motion == pytest.approx(1.0, abs=1e-12)
            assert s.relative_motion == pytest.approx(1.0, abs=1e-12)
            assert s.goal_motion == pytest.approx(1.0, abs=1e-12)
    assert tracker.signals.vector().tolist() == pytest.approx([blocked / layout.ray_count, 1.0, 1.0, 1.0])
    for _ in range(6):  # standing still for a whole window: no motion
        s = tracker.update(z)
    assert (s.absolute_motion, s.relative_motion, s.goal_motion) == (0.0, 0.0, 0.0)
    tracker.begin()
    assert tracker.signals.absolute_motion == 0.0
    with pytest.raises(ValueError, match=rf"z must have shape \({layout.size},\), got \(3,\)"):
        tracker.update(np.zeros(3))
    z[layout.position] = np.nan
    with pytest.raises(ValueError, match=rf"z\[{layout.position}\] must be finite"):
        tracker.update(z)
    with pytest.raises(ValueError, match="decision_interval must be positive"):
        lara.NavigationSignalTracker(layout, 0.0)
    assert lara.NavigationSignals(absolute_motion=0.5).vector().tolist() == [0.0, 0.5, 0.0, 0.0]


# ---- SINS parameters, candidates, hand cases, learning momentum --------------------------------

def test_sins_params_candidates_and_the_adaptive_baselines():
    p = lara.SinsParams(selection=lara.SinsSelection.GREEDY, goal_levels=[0.2, 0.4, 0.8])
    assert p.selection == lara.SinsSelection.GREEDY and p.inputs == lara.SinsInputs.HISTORY
    assert p.reward == lara.SinsReward.TASK
    assert isinstance(p.cases, lara.CasePerceptionParams) and isinstance(p.signals, lara.NavigationSignalParams)
    candidates = lara.sins_candidates(p)
    assert len(candidates) == 3 * len(p.obstacle_levels) * len(p.sphere_levels) * len(p.noise_levels)
    first, last = candidates[0], candidates[-1]
    assert (first.goal_gain, first.obstacle_gain, first.sphere_of_influence, first.noise_gain) == \
        (0.2, p.obstacle_levels[0], p.sphere_levels[0], p.noise_levels[0])
    assert last.goal_gain == 0.8 and last.noise_persistence == p.noise_persistence
    with pytest.raises(ValueError, match="sins.goal_levels must hold 1 to 16 entries, got 0"):
        lara.SinsParams(goal_levels=[])

    cases = lara.hand_cases()
    assert len(cases) >= 5 and all(isinstance(c.schemas, world.MotorSchemaParams) for c in cases)
    assert cases[-1].applies(lara.NavigationSignals(), 1e9)
    assert repr(cases[0]).startswith(f"HandCase(name={cases[0].name!r}, schemas=MotorSchemaParams(")
    steps = {s: lara.momentum_step(s) for s in lara.MomentumSituation.__members__.values()}
    assert all(v.shape == (4,) for v in steps.values())
    assert not np.array_equal(steps[lara.MomentumSituation.PROGRESS], steps[lara.MomentumSituation.NO_MOVEMENT])


# ---- agents stepped by hand --------------------------------------------------------------------

def drive(scenario, agent, steps, seed=0, on_step=None):
    """A trial stepped from Python as run_episode runs it; on_step(t) after each decision."""
    env, task = scenario.environment, scenario.task
    x0 = task.initial_state(lara.Rng(seed), env.state_space.dim)
    env.reset(x0, seed)
    u = agent.start(env.observe())
    on_step(0)
    for t in range(1, steps + 1):
        x = env.state.copy()
        env.step(u)
        x_next = env.state.copy()
        r = task.reward(x, u, x_next)
        z = env.observe()
        if task.is_terminal(x_next) or t == steps:
            agent.end(r, z, lara.Outcome.TERMINATED if task.is_terminal(x_next) else lara.Outcome.TRUNCATED)
            return
        u = agent.step(r, z)
        on_step(t)


def test_schema_params_and_sins_state_follow_a_sins_trial():
    s = lara.make_problem("rover-navigation", seed=1, clutter=0.15)
    agent = lara.make_agent("sins", s, seed=3, epsilon=1.0, period=2)  # a uniform candidate every 2 decisions
    candidates = lara.sins_candidates(lara.SinsParams())
    assert agent.sins_state == {"case": -1, "position": -1, "candidate": -1, "cases": 0, "positions": 0,
                                "learning": True, "trials": 0, "created": 0, "extended": 0, "adapted": 0}
    seen, states = [], []

    def record(t):
        p, state = agent.schema_params, agent.sins_state
        assert p == candidates[state["candidate"]]
        assert state["case"] >= 0 and state["cases"] >= 1
        seen.append(p)
        states.append(state)

    drive(s, agent, 60, on_step=record)
    assert len({repr(p) for p in seen}) > 2
    assert states[-1]["trials"] == 1 and states[-1]["learning"]
    assert states[-1]["created"] == states[-1]["cases"] >= 1
    assert agent.memory_size == agent.sins_state["positions"]
    assert repr(lara.make_agent("zero", s)).startswith("Agent(name='zero'")
    assert lara.make_agent("zero", s).schema_params is None and lara.make_agent("zero", s).sins_state is None


def test_a_sins_agent_saved_between_trials_goes_on_as_the_original(tmp_path):
    s = lara.make_problem("rover-navigation", seed=4, clutter=0.15, time_limit=300)
    a = lara.make_agent("sins", s, seed=5)
    assert isinstance(a, lara.SinsAgent)
    for t in range(2):
        lara.run_episode(s.environment, s.task, a, seed=1, stream=t)
    path = tmp_path / "sins.bin"
    a.save(str(path))
    b = lara.make_agent("sins", s, seed=99)  # another seed: the loaded streams replace its own
    b.load(str(path))
    assert b.to_bytes() == a.to_bytes() == path.read_bytes()
    between_trials = ("cases", "positions", "learning", "trials", "created", "extended", "adapted")
    assert [b.sins_state[k] for k in between_trials] == [a.sins_state[k] for k in between_trials]
    assert b.sins_state["cases"] > 0 and b.sins_state["trials"] == 2
    for t in range(2, 4):
        ra = lara.run_episode(s.environment, s.task, a, seed=1, stream=t)
        rb = lara.run_episode(s.environment, s.task, b, seed=1, stream=t)
        assert (ra.steps, ra.cost) == (rb.steps, rb.cost)
    assert b.to_bytes() == a.to_bytes()
    fresh = lara.make_agent("sins", s, seed=99)
    with pytest.raises(RuntimeError):
        fresh.from_bytes(b"LARAbin\0 not a sins agent")
    assert fresh.sins_state["cases"] == 0  # unchanged by the refused load
    with pytest.raises(RuntimeError, match="input size is 4, this SINS agent's is 8"):
        lara.make_agent("sins", s, seed=5, inputs="history-parameters").from_bytes(a.to_bytes())
    with pytest.raises(TypeError, match="pickle"):
        pickle.dumps(a)


def test_a_case_library_saves_loads_and_pickles(tmp_path):
    rng = np.random.default_rng(3)
    params = lara.CasePerceptionParams(window=2, max_case_length=6, max_cases=10)
    p = lara.CasePerception(2, 1, 3, params)
    for _ in range(4):
        length = int(rng.integers(1, 7))
        p.add_case(rng.uniform(size=(2, length)), rng.uniform(size=(1, length)), rng.normal(size=(3, length)))
    path = tmp_path / "library.bin"
    p.save(str(path))
    loaded, unpickled = lara.CasePerception.load(str(path)), pickle.loads(pickle.dumps(p))
    for q in (loaded, unpickled, lara.CasePerception.from_bytes(p.to_bytes())):
        assert q.to_bytes() == p.to_bytes() == path.read_bytes()
        assert (q.case_count, q.positions) == (p.case_count, p.positions)
    history = rng.uniform(size=(8, 2))
    for q in (p, loaded):
        q.begin()
    for x in history:  # the same matches and the same learning from the same history
        m, n = p.observe(x, learning=True), loaded.observe(x, learning=True)
        assert (m.case_index, m.position, m.distance) == (n.case_index, n.position, n.distance)
        y = rng.uniform(size=1)
        assert p.learn(y) == loaded.learn(y)
    assert loaded.to_bytes() == p.to_bytes()
    damaged = bytearray(p.to_bytes())
    damaged[len(damaged) // 2] ^= 0xFF
    with pytest.raises(RuntimeError):
        lara.CasePerception.from_bytes(bytes(damaged))
    with pytest.raises(RuntimeError, match="missing.bin"):
        lara.CasePerception.load(str(tmp_path / "missing.bin"))


def test_schema_params_follow_a_learning_momentum_trial():
    s = lara.make_problem("rover-navigation", seed=2, clutter=0.15)
    agent = lara.make_agent("learning-momentum", s, seed=1, period=2)
    seen = []
    drive(s, agent, 40, on_step=lambda t: seen.append(agent.schema_params))
    assert seen[0] == world.MotorSchemaParams()  # the defaults until the first adjustment
    assert len({repr(p) for p in seen}) > 2
    assert agent.sins_state is None
    fixed = lara.make_agent("motor-schemas", s, goal_gain=0.7)
    assert fixed.schema_params == world.MotorSchemaParams(goal_gain=0.7)
    hand = lara.make_agent("hand-cases", s)
    drive(s, hand, 20, on_step=lambda t: seen.append(hand.schema_params))
    assert any(seen[-1] == c.schemas for c in lara.hand_cases())


# ---- world sequences ---------------------------------------------------------------------------

def test_begin_trial_switches_the_world_of_a_world_sequence():
    s = lara.make_problem("rover-navigation", world_sequence=[[0, 2], [100, 1]])
    env = s.environment

    def start_of(seed):
        return lara.make_problem("rover-navigation", world_seed=seed).environment.layout.start.tolist()

    first = env.layout.start.tolist()
    assert first == start_of(0)
    s.begin_trial(2)
    assert env.layout.start.tolist() == start_of(1) != first  # the same object, switched in place
    s.begin_trial(3)
    assert s.environment.layout.start.tolist() == start_of(100)
    s.begin_trial(4)  # the sequence cycles
    assert s.environment.layout.start.tolist() == first
    x0 = s.task.initial_state(lara.Rng(0), s.environment.state_space.dim)
    s.begin_trial(2)
    assert s.task.initial_state(lara.Rng(0), s.environment.state_space.dim)[:2].tolist() == start_of(1)
    assert x0[:2].tolist() == first
    with pytest.raises(ValueError, match="t must be >= 1, got 0"):
        s.begin_trial(0)
    plain = lara.make_problem("rover-navigation", seed=4)
    before = plain.environment.layout.start.tolist()
    plain.begin_trial(7)  # one world: nothing changes
    assert plain.environment.layout.start.tolist() == before


# ---- the same experiment from Python and the command line --------------------------------------

SINS = {
    "experiment": {"name": "sins-small", "trials": 3, "replications": 2, "seed": 5},
    "problem": {"name": "rover-navigation", "clutter": 0.15, "time_limit": 150,
                "world_sequence": [[10, 2], [20, 1]]},
    "agent": {"name": "sins", "period": 3, "selection": lara.SinsSelection.BOLTZMANN, "temperature": 0.5},
}


@pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")
def test_a_sins_experiment_gives_the_same_trials_from_python_and_the_cli(tmp_path):
    path = tmp_path / "sins.toml"
    path.write_text(lara.experiment.to_toml(SINS))
    subprocess.run([CLI, "run", str(path), "--out", str(tmp_path / "cli"), "--quiet", "--jobs", "1"], check=True)
    result = lara.run_experiment(path, out=tmp_path / "py", jobs=2)
    assert result.complete and len(result.trials) == 6
    assert (tmp_path / "cli" / "trials.csv").read_bytes() == (tmp_path / "py" / "trials.csv").read_bytes()
    again = lara.run_experiment(SINS, out=tmp_path / "dict", jobs=1)
    assert again.trials.equals(result.trials)
