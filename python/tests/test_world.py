# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import numpy as np
import pytest

from lara import world


def low_clutter(seed):
    params = world.WorldGeneratorParams()
    params.clutter = 0.05
    return world.generate_world(params, seed)


def test_generated_worlds_are_seeded_and_round_trip_through_json(tmp_path):
    a, b = low_clutter(11), low_clutter(11)
    assert world.world_to_json(a) == world.world_to_json(b)
    assert world.world_to_json(a) != world.world_to_json(low_clutter(12))
    path = tmp_path / "w.json"
    world.write_world_file(str(path), a)
    assert world.world_to_json(world.read_world_file(str(path))) == world.world_to_json(a)
    with pytest.raises((ValueError, RuntimeError)):
        world.world_from_json('{"lower": [0, 0]}')


def test_the_schema_baseline_drives_to_the_goal_in_an_open_world():
    layout = low_clutter(3)
    rover = world.RoverWorld(layout)
    task = world.NavigationTask(rover)
    r = world.run_navigation_trial(rover, task, agent_seed=1, seed=2, record=True)
    assert r["outcome"] == "terminated"  # the goal was reached before the time limit
    assert r["states"].shape[1] == 9
    svg = world.world_svg(layout)
    assert svg.lstrip().startswith("<") and "svg" in svg[:200]


def test_tasks_check_vector_sizes_and_keep_their_world_alive():
    rover = world.RoverWorld(low_clutter(5))
    task = world.NavigationTask(rover)
    del rover  # the task holds the world
    with pytest.raises(ValueError, match=r"x_next must have shape \(9,\), got \(3,\)"):
        task.is_terminal(np.zeros(3))
    with pytest.raises(ValueError, match=r"u must have shape \(2,\)"):
        task.reward(np.zeros(9), np.zeros(3), np.zeros(9))
