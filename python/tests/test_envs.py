# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import lara  # noqa: E402
import lara.envs  # noqa: E402,F401  (registers the environments)
import lara.world  # noqa: E402


@pytest.mark.parametrize("make", [
    lambda: gymnasium.make("lara/DoubleIntegrator-v0", render_mode="rgb_array"),
    lambda: gymnasium.make("lara/DoubleIntegrator-v0", random_start=True),
    lambda: gymnasium.make("lara/Pendulum-v0", render_mode="rgb_array"),
    lambda: gymnasium.make("lara/Pendulum-v0", preset="gymnasium-v1"),
    lambda: gymnasium.make("lara/Pendulum-v0", preset="doya"),
    lambda: gymnasium.make("lara/RoverNavigation-v0", render_mode="rgb_array"),
    lambda: gymnasium.make("lara/RoverNavigation-v0", clutter=0.2, world_seed=5),
])
def test_environments_pass_check_env(make):
    env = make()
    check_env(env.unwrapped, skip_render_check=False)


def test_double_integrator_env_reproduces_the_lqr_trial():
    env = gymnasium.make("lara/DoubleIntegrator-v0")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [1.0, 0.0])
    reference = lara.run_trial("double-integrator", agent="lqr", record=True)
    total, steps = 0.0, 0
    for u in reference["actions"]:
        obs, reward, terminated, truncated, _ = env.step(u.astype(np.float32))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert steps == 200 and truncated and not terminated
    # float32 actions: the cost agrees to float32 rounding.
    assert -total == pytest.approx(reference["cost"], rel=1e-5)


def test_seeded_resets_repeat_and_options_set_the_state():
    env = gymnasium.make("lara/Pendulum-v0", preset="gymnasium-v1")
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    obs, info = env.reset(options={"state": [0.0, 0.0]})
    np.testing.assert_allclose(obs, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"velocity": 1.0})
    with pytest.raises(ValueError, match="render_mode must be one of"):
        lara.envs.LaraEnv("pendulum", render_mode="human")
    frame = lara.envs.LaraEnv("pendulum", render_mode="rgb_array")
    frame.reset(seed=0)
    img = frame.render()
    assert img.shape == (128, 128, 3) and img.dtype == np.uint8 and img.min() < 255


def test_leaving_the_box_terminates_with_the_exit_reward():
    env = gymnasium.make("lara/DoubleIntegrator-v0")
    env.reset(seed=0)
    _, reward, terminated, truncated, _ = env.step(np.array([1.0], dtype=np.float32))
    assert terminated and not truncated and reward == -50.0


def test_rover_navigation_worlds_follow_the_seed_and_frames_are_pictures(tmp_path):
    env = gymnasium.make("lara/RoverNavigation-v0", render_mode="rgb_array", clutter=0.15)
    a, _ = env.reset(seed=4)
    layout_a = lara.world.world_to_json(env.unwrapped.environment.layout)
    b, _ = env.reset(seed=4)
    np.testing.assert_array_equal(a, b)
    assert lara.world.world_to_json(env.unwrapped.environment.layout) == layout_a
    env.reset(seed=5)
    assert lara.world.world_to_json(env.unwrapped.environment.layout) != layout_a
    # Drive toward the goal for a while; the frames are RGB pictures with the world in them.
    env.reset(seed=4)
    frame = env.render()
    assert frame.shape == (200, 200, 3) and frame.dtype == np.uint8
    assert (frame == (0, 160, 0)).all(axis=2).any()  # the goal is drawn
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    png = tmp_path / "frame.png"
    plt.imsave(png, frame)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
