# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The dual learning agent of the unknown-mass problem from Python: save, load and freeze."""
import pickle

import pytest

import lara


def test_a_dual_agent_saved_between_trials_goes_on_as_the_original(tmp_path):
    s = lara.make_problem("double-integrator-unknown-mass")
    a = lara.make_agent("dual", s, seed=1)
    assert isinstance(a, lara.DualAgent)
    for t in range(3):
        lara.run_episode(s.environment, s.task, a, seed=2, stream=t)
    path = tmp_path / "dual.bin"
    a.save(str(path))
    b = lara.make_agent("dual", s, seed=7)
    b.load(str(path))
    assert b.to_bytes() == a.to_bytes() == path.read_bytes()
    for t in range(3, 6):
        ra = lara.run_episode(s.environment, s.task, a, seed=2, stream=t)
        rb = lara.run_episode(s.environment, s.task, b, seed=2, stream=t)
        assert (ra.steps, ra.cost) == (rb.steps, rb.cost)
    assert b.to_bytes() == a.to_bytes()
    # Frozen, V stays as it is: the bytes do not move over a trial.
    b.learning = False
    frozen = b.to_bytes()
    lara.run_episode(s.environment, s.task, b, seed=2, stream=9)
    assert b.to_bytes() == frozen and not b.in_trial and not b.learning
    # Another planning problem is refused by name, and the agent keeps its state.
    other = lara.make_agent("dual", lara.make_problem("double-integrator-unknown-mass", velocity_noise=0.2), seed=1)
    before = other.to_bytes()
    with pytest.raises(RuntimeError, match="problem.velocity_noise"):
        other.from_bytes(a.to_bytes())
    with pytest.raises(RuntimeError):
        other.from_bytes(b"LARAbin\0 not a dual agent")
    assert other.to_bytes() == before
    with pytest.raises(TypeError, match="pickle"):
        pickle.dumps(a)


def test_prior_light_tilts_the_belief_not_the_draws():
    # With the mass fixed, telling the agent P(light) = 0.9 on a 0.8 problem is the 0.9 problem's
    # agent, trial for trial; out of range or under a Gaussian prior it is refused by name.
    s08 = lara.make_problem("double-integrator-unknown-mass", prior_light=0.8, true_mass=0.5)
    s09 = lara.make_problem("double-integrator-unknown-mass", prior_light=0.9, true_mass=0.5)
    told = lara.make_agent("dual", s08, seed=1, prior_light=0.9)
    own = lara.make_agent("dual", s09, seed=1)
    plain = lara.make_agent("dual", s08, seed=1)
    runs = [[lara.run_episode(s.environment, s.task, a, seed=3, stream=t).cost for t in range(3)]
            for s, a in ((s08, told), (s09, own), (s08, plain))]
    assert runs[0] == runs[1] and runs[0] != runs[2]
    with pytest.raises(ValueError, match="prior_light"):
        lara.make_agent("dual", s08, seed=1, prior_light=1.0)
    gaussian = lara.make_problem("double-integrator-unknown-mass", preset="unknown-parameter")
    with pytest.raises(ValueError, match="two-hypothesis prior"):
        lara.make_agent("dual", gaussian, seed=1, prior_light=0.9)
