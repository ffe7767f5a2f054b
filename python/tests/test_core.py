# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import math

import numpy as np
import pytest

import lara

M = (1 << 64) - 1


def _mix64(z):
    z = (z + 0x9E3779B97F4A7C15) & M
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return z ^ (z >> 31)


def test_rng_gives_the_same_numbers_as_cpp():
    # The C++ test suite pins the same hash of 1000 draws of Rng(2026) (tests/core/test_rng.cpp).
    rng = lara.Rng(2026)
    h = 0
    for _ in range(1000):
        h = _mix64(h ^ rng.next_u64())
    assert h == 3926801378804288315


def test_rng_streams_are_reproducible_and_independent():
    a = lara.Rng(5).split("exploration")
    b = lara.Rng(5).split("exploration")
    c = lara.Rng(5).split("sensor-noise")
    xs = [a.uniform() for _ in range(100)]
    assert xs == [b.uniform() for _ in range(100)]
    assert xs != [c.uniform() for _ in range(100)]
    assert all(0.0 <= x < 1.0 for x in xs)
    assert 0 <= lara.Rng(1).below(10) < 10
    assert math.isfinite(lara.Rng(3).normal())


def test_box_space_clamps_scales_and_validates():
    box = lara.BoxSpace([-1.0, -2.0], [1.0, 2.0], ["p", "v"])
    assert box.dim == 2
    assert box.names == ["p", "v"]
    np.testing.assert_array_equal(box.clamp(np.array([3.0, -5.0])), [1.0, -2.0])
    np.testing.assert_allclose(box.to_unit(np.array([0.5, -1.0])), [0.75, 0.25])
    np.testing.assert_allclose(box.from_unit(np.array([0.75, 0.25])), [0.5, -1.0])
    assert box.contains(np.array([0.0, 0.0]))
    assert not box.contains(np.array([0.0, 2.5]))
    with pytest.raises(ValueError, match=r"x\[1\] must be finite"):
        box.clamp(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="must have 2 entries, got 3"):
        box.to_unit(np.array([0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="low 1 exceeds high 0"):
        lara.BoxSpace([1.0], [0.0])
    sample = box.sample(lara.Rng(0))
    assert box.contains(sample)
