# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The case memory from Python: batch k-NN and radius queries against a NumPy brute force,
modifications, persistence and the errors of bad input."""

import pickle

import numpy as np
import pytest

import lara


def brute_knn(points, ids, queries, k):
    # The same sum, in dimension order, as the C++ memory: bit-identical squared distances.
    d2 = np.zeros((len(queries), len(points)))
    for j in range(points.shape[1]):
        d2 = d2 + (queries[:, j:j + 1] - points[None, :, j]) ** 2
    order = np.lexsort((np.broadcast_to(ids, d2.shape), d2), axis=1)[:, :k]
    return ids[order], np.take_along_axis(d2, order, axis=1)


@pytest.mark.parametrize("dim", [1, 2, 3, 4, 6])
def test_k_nearest_equals_brute_force(dim):
    rng = np.random.default_rng(dim)
    points = rng.uniform(size=(1500, dim))
    points[100:110] = points[0]  # exact ties, broken by id
    ids = rng.permutation(10_000)[:1500].astype(np.int64)
    mem = lara.CaseMemory(dim)
    mem.insert_many(ids, points)
    q = np.vstack([rng.uniform(size=(200, dim)), points[:5]])
    got_ids, got_d2 = mem.k_nearest(q, 8, squared=True)
    want_ids, want_d2 = brute_knn(points, ids, q, 8)
    assert got_ids.shape == (205, 8) and got_ids.dtype == np.int64 and got_d2.dtype == np.float64
    np.testing.assert_array_equal(got_ids, want_ids)
    np.testing.assert_array_equal(got_d2, want_d2)
    ids4, d4 = mem.k_nearest(q, 8, workers=4)
    np.testing.assert_array_equal(ids4, want_ids)
    np.testing.assert_array_equal(d4, np.sqrt(want_d2))
    one_ids, one_d = mem.k_nearest(q[3], 8)
    assert one_ids.shape == (8,)
    np.testing.assert_array_equal(one_ids, want_ids[3])


def test_radius_search_equals_brute_force_after_removals_and_moves():
    rng = np.random.default_rng(7)
    points = rng.uniform(size=(800, 3))
    mem = lara.CaseMemory(3, leaf_size=8)
    mem.insert_many(np.arange(800), points)
    for i in range(0, 800, 3):
        mem.remove(i)
    for i in range(1, 800, 3):
        points[i] = rng.uniform(size=3)
        mem.move(i, points[i])
    mem.verify_structure()
    keep = np.array(sorted(set(range(800)) - set(range(0, 800, 3))))
    assert len(mem) == len(keep) and list(mem.ids()) == list(keep)
    np.testing.assert_array_equal(mem.points(), points[keep])
    q = rng.uniform(size=(50, 3))
    ids, d, offsets = mem.radius_search(q, 0.2, workers=3)
    assert offsets.shape == (51,) and offsets[-1] == len(ids) == len(d)
    for i in range(50):
        d2 = ((points[keep] - q[i]) ** 2).sum(axis=1)
        inside = d2 <= 0.04
        want = keep[inside][np.lexsort((keep[inside], d2[inside]))]
        np.testing.assert_array_equal(ids[offsets[i]:offsets[i + 1]], want)
    single_ids, single_d = mem.radius_search(q[0], 0.2)
    np.testing.assert_array_equal(single_ids, ids[:offsets[1]])


def test_insert_remove_move_and_point():
    mem = lara.CaseMemory(2)
    mem.insert(5, [0.5, 0.5])
    assert 5 in mem and mem.contains(5) and 6 not in mem and len(mem) == 1
    mem.move(5, np.array([0.1, 0.2]))
    np.testing.assert_array_equal(mem.point(5), [0.1, 0.2])
    with pytest.raises(ValueError):
        mem.insert(5, [0.0, 0.0])  # already stored
    mem.remove(5)
    with pytest.raises(ValueError):
        mem.remove(5)
    mem.insert(5, [0.3, 0.3])  # re-adding a removed id does not duplicate it
    assert len(mem) == 1 and mem.k_nearest([0.0, 0.0], 1)[0][0] == 5
    assert mem.stats()["size"] == 1


def test_pickle_bytes_and_files_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    mem = lara.CaseMemory(5)
    mem.insert_many(np.arange(300), rng.uniform(size=(300, 5)))
    q = rng.uniform(size=(20, 5))
    expected = mem.k_nearest(q, 4)
    pickled = [pickle.loads(pickle.dumps(mem, protocol=p)) for p in range(pickle.HIGHEST_PROTOCOL + 1)]
    for copy in (*pickled, lara.CaseMemory.from_bytes(mem.to_bytes())):
        assert copy.dim == 5 and len(copy) == 300
        for a, b in zip(copy.k_nearest(q, 4), expected):
            np.testing.assert_array_equal(a, b)
    mem.save(str(tmp_path / "m.bin"))
    other = lara.CaseMemory(5)
    other.load(str(tmp_path / "m.bin"))
    np.testing.assert_array_equal(other.k_nearest(q, 4)[0], expected[0])
    wrong_dim = lara.CaseMemory(3)
    with pytest.raises(RuntimeError):
        wrong_dim.load(str(tmp_path / "m.bin"))
    assert len(wrong_dim) == 0
    data = bytearray(mem.to_bytes())
    data[40] ^= 1
    with pytest.raises(RuntimeError):
        lara.CaseMemory.from_bytes(bytes(data))


def test_bad_queries_and_arguments_raise_value_error():
    mem = lara.CaseMemory(3)
    mem.insert_many(np.arange(10), np.random.default_rng(0).uniform(size=(10, 3)))
    with pytest.raises(ValueError, match=r"queries must have shape \(3,\) or \(n, 3\), got \(5, 2\)"):
        mem.k_nearest(np.zeros((5, 2)), 2)
    with pytest.raises(ValueError, match=r"queries\[1, 0\] must be finite, got nan"):
        mem.k_nearest(np.array([[0.0, 0, 0], [np.nan, 0, 0]]), 2)
    with pytest.raises(ValueError, match="must hold real numbers"):
        mem.k_nearest(np.array([["a", "b", "c"]]), 2)
    with pytest.raises(ValueError, match=r"k must be <= the number of stored points \(10\), got 11"):
        mem.k_nearest(np.zeros(3), 11)
    with pytest.raises(ValueError, match="k must be >= 1"):
        mem.k_nearest(np.zeros(3), 0)
    with pytest.raises(ValueError, match="radius must be finite"):
        mem.radius_search(np.zeros(3), float("inf"))
    with pytest.raises(ValueError, match="workers"):
        mem.k_nearest(np.zeros((4, 3)), 2, workers=0)
    with pytest.raises(ValueError, match="id must be in"):
        mem.insert(-1, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"ids\[1\] must be in"):
        mem.insert_many(np.array([20, -3]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"ids must have shape \(2,\)"):
        mem.insert_many(np.array([20]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"point\[2\] must be finite"):
        mem.insert(30, [0.0, 0.0, np.inf])
    with pytest.raises(ValueError, match="leaf_size"):
        lara.CaseMemory(3, leaf_size=1)
    with pytest.raises(ValueError, match="dim must be >= 1"):
        lara.CaseMemory(0)
    assert len(mem) == 10


def test_large_batches_answered_in_locality_order_equal_brute_force():
    # Batches of 4096 rows or more are answered along a Z-order curve; results keep row order.
    rng = np.random.default_rng(11)
    points = rng.normal(size=(1000, 3))
    mem = lara.CaseMemory(3)
    mem.insert_many(np.arange(1000), points)
    q = rng.normal(size=(6000, 3))
    want_ids, want_d2 = brute_knn(points, np.arange(1000), q, 3)
    for workers in (1, 2):
        ids, d2 = mem.k_nearest(q, 3, squared=True, workers=workers)
        np.testing.assert_array_equal(ids, want_ids)
        np.testing.assert_array_equal(d2, want_d2)
