# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Problems and agents by name from the registries, and every Params class generated from its
one description: keywords, ranges, repr, ==, pickling."""
import copy
import pickle

import numpy as np
import pytest

import lara
from lara import _core, world

PARAMS_CLASSES = sorted(name for name in dir(_core)
                        if isinstance(getattr(_core, name), type) and hasattr(getattr(_core, name), "describe"))


def test_every_params_class_is_generated_from_its_description():
    # The simulators' and the rover world's too.
    for name in ("DoubleIntegratorParams", "PendulumParams", "RoverWorldParams", "RoverParams",
                 "WorldGeneratorParams", "NavigationTaskParams", "MotorSchemaParams", "SarsaParams", "TileCoderParams"):
        assert name in PARAMS_CLASSES
    assert len(PARAMS_CLASSES) >= 25


@pytest.mark.parametrize("name", PARAMS_CLASSES)
def test_params_take_keywords_and_round_trip_through_pickle(name):
    cls = getattr(_core, name)
    default = cls()
    fields = default._fields()
    assert fields, name
    # Every field by keyword, set to its own default value, gives an equal object.
    assert cls(**fields) == default
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        assert pickle.loads(pickle.dumps(default, protocol)) == default
    assert copy.deepcopy(default) == default
    assert repr(default).startswith(name + "(")
    rows = cls.describe()
    assert rows and all(set(r) == {"key", "type", "default", "range", "unit", "doc"} for r in rows)
    with pytest.raises(TypeError, match="has no field 'no_such_field'"):
        cls(no_such_field=1)


def test_params_check_their_ranges_and_name_the_field():
    with pytest.raises(ValueError, match=r"SarsaParams.alpha must be in \(0, 1\], got 2"):
        lara.SarsaParams(alpha=2.0)
    with pytest.raises(ValueError, match=r"DoubleIntegratorParams.substeps must be in \[1, 1000\], got 2000000000"):
        lara.DoubleIntegratorParams(substeps=2000000000)
    with pytest.raises(ValueError, match=r"RoverParams.radius must be > 0, got -1"):
        world.RoverParams(radius=-1.0)
    p = lara.PendulumParams(max_torque=4.0, integrator=lara.Integrator.EULER)
    assert p.max_torque == 4.0 and p.integrator == lara.Integrator.EULER
    assert p != lara.PendulumParams()
    assert pickle.loads(pickle.dumps(p)) == p
    w = world.RoverWorldParams(rover=world.RoverParams(radius=0.3))
    assert w.rover.radius == 0.3 and pickle.loads(pickle.dumps(w)) == w
    assert "default 0.5; (0, 1]" in lara.SarsaParams.alpha.__doc__
    assert "max_torque" in lara.PendulumParams.__doc__


def test_params_of_a_running_object_are_copies():
    env = lara.DoubleIntegrator()
    p = env.params
    p.mass = 5.0  # changes the copy only: the simulator keeps its validated parameters
    assert env.params.mass == 1.0
    q = lara.Cmac(lara.BoxSpace([-1.0], [1.0]))
    q.params.tilings = 2
    assert q.params.tilings == 8 and q.tilings == 8


def test_problems_and_agents_by_name_with_keyword_parameters():
    s = lara.make_problem("pendulum", preset="doya", max_torque=4.0)
    assert s.problem == "pendulum" and s.environment.params.max_torque == 4.0
    assert s.environment.params.decision_interval == 0.01
    agent = lara.make_agent("sarsa", s, seed=3, alpha=0.3, approximator={"kind": "cmac", "resolution": [8, 8, 4]})
    assert isinstance(agent, lara.SarsaAgent) and agent.params.alpha == 0.3
    r = lara.run_episode(s.environment, s.task, agent, seed=1)
    assert r.steps == 2000
    assert lara.make_problem("pendulum", integrator=lara.Integrator.SEMI_IMPLICIT_EULER).environment.params.integrator \
        == lara.Integrator.SEMI_IMPLICIT_EULER
    d = lara.make_problem("double-integrator", start=np.array([0.5, 0.0]))
    assert d.task.initial_state(lara.Rng(0), 2).tolist() == [0.5, 0.0]
    with pytest.raises(ValueError, match="unknown key 'gravit'"):
        lara.make_problem("pendulum", gravit=3.0)
    with pytest.raises(ValueError, match=r"max_torque must be > 0, got -1"):
        lara.make_problem("pendulum", max_torque=-1)
    with pytest.raises(ValueError, match="agent 'lqr' needs a linear problem"):
        lara.make_agent("lqr", s)
    di = lara.make_problem("double-integrator")
    lqr = lara.make_agent("lqr", di)
    assert isinstance(lqr, lara.LqrAgent)
    assert lara.run_episode(di.environment, di.task, lqr).cost == pytest.approx(lara.reference_cost(di), rel=1e-12)
    # The same seed gives the same numbers as the command line's runner would.
    sensed = lara.make_problem("double-integrator", sensor={"keep": [0], "noise": [0.005]})
    observer = lara.make_agent("lqr", sensed, perception={"kind": "observer", "gain": [0.5, 5.0]})
    cost = lara.run_episode(sensed.environment, sensed.task, observer, seed=2).cost
    assert 1.4394 < cost < 1.47


def test_the_registry_lists_every_entry_with_its_parameters():
    entries = lara.registry.entries()
    problems = {p["name"]: p for p in entries["problems"]}
    assert {"double-integrator", "pendulum", "rover-navigation"} <= set(problems)
    assert problems["pendulum"]["presets"] == ["swingup", "gymnasium-v1", "doya"]
    assert problems["rover-navigation"]["metrics"] == ["reached_goal", "path_length", "collisions"]
    assert {"sarsa", "lookahead", "lqr", "value-iteration", "zero", "motor-schemas"} <= {a["name"] for a in entries["agents"]}
    assert {"cmac", "lookup-table", "instance-based", "case-based"} == {a["name"] for a in entries["approximators"]}
    mass = next(r for r in problems["double-integrator"]["params"] if r["key"] == "mass")
    assert mass == {"key": "mass", "type": "number", "default": "1", "range": "> 0", "unit": "kg", "doc": "m in v' = u / m"}
    assert lara.describe("cmac")["kind"] == "approximator"
    with pytest.raises(KeyError, match="no registered problem"):
        lara.describe("moon-lander")
    assert lara.agent_names("rover-navigation") == ["hand-cases", "learning-momentum", "motor-schemas", "sarsa", "sins", "zero"]


def test_rover_navigation_worlds_follow_the_seed():
    a = lara.make_problem("rover-navigation", seed=1)
    b = lara.make_problem("rover-navigation", seed=1)
    c = lara.make_problem("rover-navigation", seed=2)
    fixed = lara.make_problem("rover-navigation", seed=2, world_seed=7)
    assert a.seeded and not fixed.seeded
    layout = world.world_to_json
    assert layout(a.environment.layout) == layout(b.environment.layout) != layout(c.environment.layout)
    assert layout(fixed.environment.layout) == layout(lara.make_problem("rover-navigation", world_seed=7).environment.layout)
    agent = lara.make_agent("motor-schemas", a, seed=4)
    r = lara.run_episode(a.environment, a.task, agent, seed=0)
    assert r.steps > 0
    assert np.all(np.isfinite(a.environment.state))
