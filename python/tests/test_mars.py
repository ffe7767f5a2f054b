# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The Mars rover from Python: the problem and agents through the registry, the belief replay
against hand-computed posteriors, the exact reference, and the same numbers as the CLI."""
import os
import re
import subprocess

import numpy as np
import pytest

import lara


def test_every_mars_agent_delivers_the_rock():
    scenario = lara.make_problem("mars-rover")
    names = lara.agent_names(scenario)
    for agent in ("automaton", "passive-automaton", "active-rover", "mars-dp"):
        assert agent in names
    for agent in ("automaton", "passive-automaton", "active-rover"):
        result = lara.run_trial("mars-rover", agent=agent, seed=4)
        assert result.outcome == "terminated", agent
        # Energy (path + 0.2 per second) is what the reward charges besides the delivery bonus.
        assert 15 < 100 - result.total_reward < 60


def test_belief_replay_matches_bayes_by_hand():
    # Triangle: site 0 at (6, 4), site 1 at (16, 11); from 1.5 m east of site 0, site 1 out of
    # view: p(1.5) = 0.9 (1 - 0.25) = 0.675, so a silent look leaves 0.5 * 0.325 against 0.5.
    scenario = lara.make_problem("mars-rover")
    positions = np.array([[7.5, 4.0], [8.0, 4.0]])
    b = lara.replay_site_beliefs(scenario, positions, np.zeros(2), np.zeros((2, 2)))
    assert b[0, 0] == pytest.approx(0.5 * 0.325 / (0.5 * 0.325 + 0.5), rel=1e-12)
    # Then 2 m away: p(2) = 0.5.
    w0 = 0.5 * 0.325 * 0.5
    assert b[1, 0] == pytest.approx(w0 / (w0 + 0.5), rel=1e-12)
    # A detection without false reports is certain; carrying pins the nearest site.
    b = lara.replay_site_beliefs(scenario, positions, np.array([0.0, 1.0]), np.array([[1.0, 0.0], [0.0, 0.0]]))
    assert b[0].tolist() == [1.0, 0.0]
    assert b[1].tolist() == [1.0, 0.0]
    with pytest.raises(ValueError, match="one row per decision"):
        lara.replay_site_beliefs(scenario, positions, np.zeros(3), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="not a Mars-rover mission"):
        lara.replay_site_beliefs(lara.make_problem("double-integrator"), positions, np.zeros(2), np.zeros((2, 2)))


def test_exact_reference_lies_between_knowing_and_not_looking():
    scenario = lara.make_problem("mars-rover")
    params = lara.MarsReferenceParams(cell=1.0, belief_points=21)
    ref = lara.MarsExactReference(scenario, params)
    # From the base at (10, 18).
    c0, c1 = ref.known_energy(0, 10, 18), ref.known_energy(1, 10, 18)
    v = ref.expected_energy()
    assert 0.5 * (c0 + c1) < v < 0.5 * c0 + 0.5 * (c0 + c1)
    assert ref.value(10, 18, 1.0) == pytest.approx(c0)
    assert ref.value(10, 18, 0.0) == pytest.approx(c1)
    with pytest.raises(ValueError, match="needs exactly two sites"):
        lara.MarsExactReference(lara.make_problem("mars-rover", scenario="cluttered"), params)


@pytest.mark.skipif("LARA_CLI" not in os.environ, reason="set LARA_CLI to the lara program to compare")
def test_python_and_cli_give_the_same_mission():
    out = subprocess.run([os.environ["LARA_CLI"], "run", "mars-rover", "--agent", "active-rover", "--seed", "5"],
                         check=True, capture_output=True, text=True).stdout
    cli_cost = float(re.search(r"^cost: (-?[0-9.]+)$", out, re.M).group(1))
    cli_steps = int(re.search(r"^steps: (\d+)", out, re.M).group(1))
    result = lara.run_trial("mars-rover", agent="active-rover", seed=5)
    assert result.steps == cli_steps
    assert result.cost == pytest.approx(cli_cost, abs=5e-7)
