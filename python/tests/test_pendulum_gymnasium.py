# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The gymnasium-v1 pendulum preset against Gymnasium's own Pendulum-v1, step for step."""
import numpy as np
import pytest

import lara

gymnasium = pytest.importorskip("gymnasium")


def test_gymnasium_v1_matches_pendulum_v1_step_for_step():
    params = lara.PendulumParams.preset("gymnasium-v1")
    ours = lara.Pendulum(params)
    task = lara.PendulumTask(params)
    theirs = gymnasium.make("Pendulum-v1")
    rng = np.random.default_rng(7)
    steps = 0
    for episode in range(5):
        obs, _ = theirs.reset(seed=episode)
        th, thdot = theirs.unwrapped.state
        ours.reset(np.array([th, thdot]))
        np.testing.assert_allclose(ours.observe(), obs, atol=1e-6)  # Gymnasium's observation is float32
        for t in range(200):
            # Gymnasium multiplies the float32 action in float32 (NumPy 2 promotion rules), so
            # long runs drift apart by rounding; each transition starts from Gymnasium's state.
            ours.reset(np.array(theirs.unwrapped.state, dtype=np.float64))
            u = rng.uniform(-2.5, 2.5, size=1)  # beyond the bound too: both clip
            x = ours.state.copy()
            obs, reward, terminated, truncated, _ = theirs.step(u.astype(np.float32))
            x_next = ours.step(u.astype(np.float32).astype(np.float64))
            applied = np.clip(u.astype(np.float32).astype(np.float64), -2.0, 2.0)  # as run_episode does
            ours_reward = task.reward(x, applied, x_next)
            assert reward == pytest.approx(ours_reward, rel=1e-6, abs=1e-6)
            np.testing.assert_allclose(ours.observe(), obs, atol=1e-5)
            th_g, thdot_g = theirs.unwrapped.state
            assert lara.pendulum_wrap_angle(th_g) == pytest.approx(x_next[0], abs=1e-6)
            assert thdot_g == pytest.approx(x_next[1], abs=1e-6)
            steps += 1
            assert not terminated
            if truncated:
                break
    assert steps == 5 * 200
    assert task.time_limit == 200
