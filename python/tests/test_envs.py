# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import lara  # noqa: E402
import lara.envs  # noqa: E402,F401  (registers the environments)
import lara.world  # noqa: E402


LARA_IDS = sorted(i for i in gymnasium.registry if i.startswith("lara/"))


def test_every_problem_and_preset_is_registered_with_its_time_limit():
    assert LARA_IDS == ["lara/DoubleIntegrator-v0", "lara/DoubleIntegratorUnknownMass-v0",
                        "lara/DoubleIntegratorUnknownMassUnknownParameter-v0", "lara/IntegratorUnknownGain-v0",
                        "lara/IntegratorUnknownGainUncertain-v0", "lara/MarsRover-v0", "lara/Pendulum-v0",
                        "lara/PendulumDoya-v0", "lara/PendulumGymnasiumV1-v0", "lara/RoverNavigation-v0"]
    assert gymnasium.spec("lara/DoubleIntegratorUnknownMass-v0").max_episode_steps == 60
    assert gymnasium.spec("lara/IntegratorUnknownGain-v0").max_episode_steps == 30
    assert gymnasium.spec("lara/Pendulum-v0").max_episode_steps == 400
    assert gymnasium.spec("lara/PendulumGymnasiumV1-v0").max_episode_steps == 200
    assert gymnasium.spec("lara/PendulumDoya-v0").max_episode_steps == 2000
    assert gymnasium.spec("lara/MarsRover-v0").max_episode_steps == 3000
    # 1.5 times the exact LQR optimum, the thesis's target for learners.
    assert gymnasium.spec("lara/DoubleIntegrator-v0").reward_threshold == pytest.approx(-1.5 * 1.439432, rel=1e-6)
    assert gymnasium.spec("lara/RoverNavigation-v0").reward_threshold is None


@pytest.mark.parametrize("env_id", LARA_IDS)
def test_environments_pass_check_env(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    env.reset(seed=0)
    assert env.render().dtype == np.uint8


@pytest.mark.parametrize("make", [
    lambda: gymnasium.make("lara/DoubleIntegrator-v0", random_start=True),
    lambda: gymnasium.make("lara/RoverNavigation-v0", clutter=0.2, world_seed=5),
])
def test_environments_with_parameters_pass_check_env(make):
    check_env(make().unwrapped)


@pytest.mark.parametrize("env_id", LARA_IDS)
def test_the_vector_env_gives_sync_vector_env_numbers(env_id):
    # The same seeds and actions through lara's vector env (one C++ call per step) and through
    # Gymnasium's SyncVectorEnv over LaraEnv copies: equal to the last bit, autoresets included.
    n, steps = 4, 250
    ours = gymnasium.make_vec(env_id, num_envs=n)
    assert isinstance(ours, lara.envs.VectorEnv)
    theirs = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="sync")
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space
    a, _ = ours.reset(seed=11)
    b, _ = theirs.reset(seed=11)
    np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(5)
    low, high = ours.single_action_space.low, ours.single_action_space.high
    resets = 0
    for t in range(steps):
        actions = rng.uniform(low, high, size=(n, low.size)).astype(np.float32)
        oa, ra, ta, ua, _ = ours.step(actions)
        ob, rb, tb, ub, _ = theirs.step(actions)
        np.testing.assert_array_equal(oa, ob)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(ta, tb)
        np.testing.assert_array_equal(ua, ub)
        assert oa.dtype == ob.dtype == np.float32
        resets += int((ta | ua).sum())
    if env_id == "lara/DoubleIntegrator-v0":
        assert resets > 10  # random forces leave the box: autoreset was exercised
    # A partial reset by mask, with seeds, agrees too.
    mask = np.array([True, False, True, False])
    a, _ = ours.reset(seed=[1, 2, 3, 4], options={"reset_mask": mask})
    b, _ = theirs.reset(seed=[1, 2, 3, 4], options={"reset_mask": mask})
    np.testing.assert_array_equal(a, b)
    ours.close()
    theirs.close()


def test_gymnasium_v1_preset_is_pendulum_v1_to_1e6_over_10k_random_transitions():
    ours = gymnasium.make("lara/PendulumGymnasiumV1-v0")
    theirs = gymnasium.make("Pendulum-v1")
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    assert ours.spec.max_episode_steps == theirs.spec.max_episode_steps == 200
    rng = np.random.default_rng(3)
    transitions = 0
    for episode in range(50):
        theirs.reset(seed=episode)
        for t in range(200):
            state = np.array(theirs.unwrapped.state, dtype=np.float64)
            ours.reset(options={"state": state})
            action = rng.uniform(-2.5, 2.5, size=1).astype(np.float32)  # beyond the bound too: both clip
            o1, r1, te1, tr1, _ = ours.step(action)
            o2, r2, te2, tr2, _ = theirs.step(action)
            assert o1.dtype == o2.dtype == np.float32
            np.testing.assert_allclose(o1, o2, atol=1e-6)
            assert r1 == pytest.approx(r2, abs=1e-6)
            assert not te1 and not te2
            transitions += 1
            if tr2:
                break
    assert transitions == 10_000


def test_double_integrator_env_reproduces_the_lqr_trial():
    env = gymnasium.make("lara/DoubleIntegrator-v0")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [1.0, 0.0])
    reference = lara.run_trial("double-integrator", agent="lqr", record=True)
    total, steps = 0.0, 0
    for u in reference.actions:
        obs, reward, terminated, truncated, _ = env.step(u.astype(np.float32))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert steps == 200 and truncated and not terminated
    # float32 actions: the cost agrees to float32 rounding.
    assert -total == pytest.approx(reference.cost, rel=1e-5)


def test_seeded_resets_repeat_and_options_set_the_state():
    env = gymnasium.make("lara/PendulumGymnasiumV1-v0")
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
    with pytest.raises(ValueError, match="num_envs must be at least 1"):
        lara.envs.VectorEnv("pendulum", num_envs=0)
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
