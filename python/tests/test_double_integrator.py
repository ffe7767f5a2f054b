# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import os
import re
import subprocess

import numpy as np
import pytest

import lara


def test_lqr_trial_matches_the_riccati_optimum():
    result = lara.run_trial("double-integrator", agent="lqr", seed=0, record=True)
    optimum = lara.reference_cost("double-integrator")
    assert optimum == pytest.approx(1.4394, abs=5e-5)
    assert result.cost == pytest.approx(optimum, rel=1e-12)
    assert result.steps == 200
    assert result.outcome == "truncated"
    assert result.states.shape == (201, 2)
    assert result.actions.shape == (200, 1)
    assert np.abs(result.actions).max() < 1.0


def test_doing_nothing_costs_ten():
    assert lara.run_trial("double-integrator", agent="zero").cost == pytest.approx(10.0)


def test_bad_names_raise_value_error():
    with pytest.raises(ValueError, match="unknown problem 'moon-lander'"):
        lara.run_trial("moon-lander")
    with pytest.raises(ValueError, match="unknown agent 'oracle'"):
        lara.run_trial("double-integrator", agent="oracle")
    with pytest.raises(ValueError, match="integrator must be one of"):
        lara.run_trial("double-integrator", integrator="leapfrog")


def test_simulator_steps_and_rejects_bad_input():
    env = lara.DoubleIntegrator()
    env.reset(np.array([1.0, 0.0]))
    x = env.step(np.array([-0.5]))
    np.testing.assert_allclose(x, env.exact_flow(np.array([1.0, 0.0]), -0.5, 0.05), atol=1e-15)
    with pytest.raises(ValueError, match=r"action\[0\] must be finite"):
        env.step(np.array([np.nan]))
    with pytest.raises(ValueError, match="state must have 2 entries, got 3"):
        env.reset(np.zeros(3))
    params = lara.DoubleIntegratorParams()
    with pytest.raises(ValueError, match="DoubleIntegratorParams.mass must be > 0, got -1"):
        params.mass = -1.0  # a parameter object never holds a value its constructor would refuse
    assert params.mass == 1.0


@pytest.mark.skipif("LARA_CLI" not in os.environ, reason="set LARA_CLI to the lara program to compare")
def test_python_and_cli_give_the_same_numbers():
    out = subprocess.run(
        [os.environ["LARA_CLI"], "run", "double-integrator", "--agent", "lqr", "--seed", "3"],
        check=True, capture_output=True, text=True).stdout
    cli_cost = float(re.search(r"^cost: ([0-9.]+)$", out, re.M).group(1))
    cli_steps = int(re.search(r"^steps: (\d+)", out, re.M).group(1))
    result = lara.run_trial("double-integrator", agent="lqr", seed=3)
    assert cli_steps == result.steps
    assert cli_cost == pytest.approx(result.cost, abs=5e-7)  # the CLI prints 6 decimals
