# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The integrator with an unknown gain from Python: the belief step, the dual program and the
registered problem and agent, against closed forms and the C++ runner's own numbers."""
import math

import numpy as np
import pytest

import lara


def small_grid() -> "lara.GainDualParams":
    return lara.GainDualParams(output_nodes=41, belief_nodes=21, controls=41)


def test_posterior_gain_is_the_least_squares_posterior():
    # Prior N(m, s^2) and observations dy_k = b u_k + e: the posterior precision adds u_k^2 / sigma^2.
    rng = np.random.default_rng(5)
    mean, std, noise = 0.4, 1.3, 0.7
    us = rng.uniform(-2, 2, 6)
    dys = 1.1 * us + noise * rng.standard_normal(6)
    m, s = mean, std
    for u, dy in zip(us, dys):
        m, s = lara.posterior_gain(m, s, u, dy, noise)
    precision = 1 / std ** 2 + np.sum(us ** 2) / noise ** 2
    expected = (mean / std ** 2 + np.sum(us * dys) / noise ** 2) / precision
    assert m == pytest.approx(expected, rel=1e-12)
    assert s == pytest.approx(1 / math.sqrt(precision), rel=1e-12)
    with pytest.raises(ValueError, match="noise must be positive"):
        lara.posterior_gain(0.0, 1.0, 1.0, 0.0, -1.0)


def test_one_decision_to_go_is_the_closed_form():
    solution = lara.GainDualSolution(2, small_grid())
    assert solution.horizon == 2
    h = 2 * 8.0 / 40
    # Grid nodes (eta every 0.3, beta every 0.4), where the value carries no interpolation error.
    for eta, beta in ((0.0, 0.0), (1.5, 0.4), (4.2, 0.8)):
        exact = eta ** 2 / (1 + beta ** 2) + 1
        assert exact - 1e-9 <= solution.value(eta, beta, 1) <= exact + (1 + beta ** 2) * h * h / 4 + 1e-9
        assert solution.action_cost(eta, beta, 0.0, 1) == pytest.approx(eta ** 2 + 1)
    assert lara.gain_law_control("cautious", 2.0, 0.5) == pytest.approx(-0.8)
    assert lara.gain_law_control("certainty-equivalence", 2.0, 0.5) == pytest.approx(-4.0)
    with pytest.raises(ValueError, match="needs a solution"):
        lara.gain_law_control("dual", 2.0, 0.5)
    with pytest.raises(ValueError, match="law"):
        lara.gain_law_control("bold", 2.0, 0.5)
    with pytest.raises(ValueError, match="decisions to go"):
        solution.value(0.0, 1.0, 3)


def test_registered_problem_runs_the_laws_and_orders_them(tmp_path):
    pd = pytest.importorskip("pandas")
    means = {}
    for law in ("certainty-equivalence", "cautious", "dual"):
        config = {"experiment": {"trials": 100, "replications": 2, "seed": 3},
                  "problem": {"name": "integrator-unknown-gain", "time_limit": 10},
                  "agent": {"name": "unknown-gain", "law": law, "output_nodes": 61, "belief_nodes": 41,
                            "controls": 81}}
        result = lara.run_experiment(config, out=tmp_path / law)
        trials = result.trials
        assert isinstance(trials, pd.DataFrame) and len(trials) == 200
        # The same seed meets the same gains whichever law runs.
        means[law] = trials["cost"].mean()
        gains = trials["gain"].to_numpy()
        if law == "certainty-equivalence":
            first = gains
        else:
            assert np.array_equal(gains, first)
    # Measured 23.7 (certainty equivalence), 20.2 (cautious), 15.1 (dual) at this seed and grid.
    assert means["dual"] < 0.85 * min(means["certainty-equivalence"], means["cautious"])
    assert means["dual"] > 10.0  # the known-gain floor, N sigma^2
