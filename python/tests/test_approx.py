# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The approximator bindings: predict (single and batch), active sets, update, size,
save/load, bytes, pickling, skewing, and the errors of bad input."""

import copy
import pickle

import numpy as np
import pytest

import lara

BOUNDS = lara.BoxSpace([-1.0, -2.0, 0.0], [1.0, 2.0, 1.0])


def make_all():
    skew = lara.Skewing.uniform(3, lara.SkewMap.power(0.5, 2.0))
    return [
        lara.LookupTable(BOUNDS, lara.LookupTableParams(resolution=[6, 5, 4])),
        lara.Cmac(BOUNDS, lara.TileCoderParams(tilings=4, resolution=[5])),
        lara.Cmac(BOUNDS, lara.TileCoderParams(tilings=4, resolution=[20], storage=lara.TileStorage.HASHED,
                                               hash_size=97)),
        lara.InstanceBased(BOUNDS, lara.InstanceBasedParams(k=4, rho=0.1), skew),
        lara.CaseBased(BOUNDS, lara.CaseBasedParams(cases=60, k=4, sigma=0.2), skew),
    ]


def train(a, n=300, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform(BOUNDS.low, BOUNDS.high)
        a.visit(q)
        f, idx, w = a.evaluate(q)
        a.update(idx, w, 0.3 * a.step_size_scale * (np.sin(3 * q[0]) + q[1] - f))
    return a


def queries(n=50, seed=1):
    return np.random.default_rng(seed).uniform(BOUNDS.low - 0.2, BOUNDS.high + 0.2, size=(n, 3))


@pytest.mark.parametrize("a", make_all(), ids=lambda a: a.name)
def test_batch_predict_equals_single_and_the_active_set(a):
    train(a)
    q = queries()
    batch = a.predict(q)
    assert batch.shape == (50,) and batch.dtype == np.float64
    assert list(batch) == [a.predict(row) for row in q]
    assert list(a(q)) == list(batch)
    for row in q[:10]:
        idx, w = a.active_set(row)
        assert idx.dtype == np.uint32 and w.dtype == np.float64 and len(idx) == len(w) <= a.max_active_size
        f, idx2, w2 = a.evaluate(row)
        assert f == a.predict(row)
        assert list(idx) == list(idx2) and list(w) == list(w2)
    assert 0 < a.size <= a.capacity and len(a) == a.size
    assert a.parameters().shape == (a.parameter_count,)


@pytest.mark.parametrize("a", make_all(), ids=lambda a: a.name)
def test_update_moves_the_prediction_toward_the_target(a):
    q = np.array([0.3, -0.5, 0.7])
    a.visit(q)
    before = a.predict(q)
    f, idx, w = a.evaluate(q)
    a.update(idx, w, 0.5 * a.step_size_scale * (1.0 - f))
    after = a.predict(q)
    assert abs(1.0 - after) < abs(1.0 - before)


@pytest.mark.parametrize("a", make_all(), ids=lambda a: a.name)
def test_pickle_bytes_and_files_round_trip_to_identical_predictions(a, tmp_path):
    train(a)
    q = queries()
    expected = a.predict(q)
    pickled = [pickle.loads(pickle.dumps(a, protocol=p)) for p in range(pickle.HIGHEST_PROTOCOL + 1)]
    for b in (*pickled, copy.deepcopy(a), a.clone()):
        assert type(b) is type(a)
        assert np.array_equal(b.predict(q), expected)
        assert b.to_bytes() == a.to_bytes()
    path = tmp_path / "q.bin"
    a.save(str(path))
    fresh = type(a)(a.bounds, a.params, a.skewing)
    fresh.load(str(path))
    assert np.array_equal(fresh.predict(q), expected)
    other = type(a)(a.bounds, a.params, a.skewing)
    other.from_bytes(a.to_bytes())
    assert np.array_equal(other.predict(q), expected)


def test_loading_bad_bytes_raises_and_leaves_the_object_unchanged(tmp_path):
    a = train(lara.Cmac(BOUNDS, lara.TileCoderParams(tilings=4, resolution=[5])))
    q = queries()
    expected = a.predict(q)
    data = a.to_bytes()
    corrupt = bytearray(data)
    corrupt[len(corrupt) // 2] ^= 0xFF
    with pytest.raises(RuntimeError, match="checksum"):
        a.from_bytes(bytes(corrupt))
    with pytest.raises(RuntimeError):
        a.from_bytes(data[:-9])
    other_shape = lara.Cmac(BOUNDS, lara.TileCoderParams(tilings=8, resolution=[5]))
    with pytest.raises(RuntimeError, match="tilings"):
        other_shape.from_bytes(data)
    table = lara.LookupTable(BOUNDS)
    with pytest.raises(RuntimeError, match="holds a 'tile-coder', expected a 'lookup-table'"):
        table.from_bytes(data)
    with pytest.raises(RuntimeError):
        a.load(str(tmp_path / "missing.bin"))
    assert np.array_equal(a.predict(q), expected)


def test_bad_inputs_name_the_argument_and_the_shape():
    a = lara.CaseBased(BOUNDS, lara.CaseBasedParams(cases=20, k=4))
    with pytest.raises(ValueError, match=r"q must have shape \(3,\) or \(n, 3\), got \(2,\)"):
        a.predict(np.zeros(2))
    with pytest.raises(ValueError, match=r"q must have shape \(3,\) or \(n, 3\), got \(4, 2\)"):
        a.predict(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"q\[1, 2\] must be finite, got nan"):
        a.predict(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.nan]]))
    with pytest.raises(ValueError, match=r"q\[0\] must be finite, got inf"):
        a.predict(np.array([np.inf, 0.0, 0.0]))
    with pytest.raises(ValueError, match="must hold real numbers"):
        a.predict(np.array(["a", "b", "c"]))
    with pytest.raises(ValueError, match="must hold real numbers"):
        a.predict(np.array([1j, 0, 0]))
    assert a.predict(np.array([0, 1, 0])) == a.predict(np.array([0.0, 1.0, 0.0]))  # integers convert
    with pytest.raises(ValueError, match=r"q must have shape \(3,\)"):
        a.active_set(np.zeros((1, 3)))
    idx, w = a.active_set(np.zeros(3))
    with pytest.raises(ValueError, match=r"indices\[0\] must be in \[0, 80\), got 80"):
        a.update(np.array([80]), np.array([1.0]), 0.1)
    with pytest.raises(ValueError, match=r"indices\[0\] must be in \[0, 80\), got -1"):
        a.update(np.array([-1]), np.array([1.0]), 0.1)
    with pytest.raises(ValueError, match=r"weights must have shape \(16,\), got \(2,\)"):
        a.update(idx, w[:2], 0.1)
    with pytest.raises(ValueError, match="alpha_delta"):
        a.update(idx, w, float("nan"))
    with pytest.raises(ValueError, match="indices must hold integers"):
        a.update(idx.astype(float), w, 0.1)


def test_out_of_range_parameters_raise_value_error_naming_the_field():
    with pytest.raises(ValueError, match="tilings"):
        lara.Cmac(BOUNDS, lara.TileCoderParams(tilings=0))
    with pytest.raises(ValueError, match="resolution"):
        lara.LookupTable(BOUNDS, lara.LookupTableParams(resolution=[3, 3]))
    with pytest.raises(ValueError, match="sigma"):
        lara.InstanceBased(BOUNDS, lara.InstanceBasedParams(sigma=-1.0))
    with pytest.raises(ValueError, match="k"):
        lara.CaseBased(BOUNDS, lara.CaseBasedParams(cases=4, k=8))
    with pytest.raises(ValueError, match="strength"):
        lara.SkewMap(lara.SkewParams(kind=lara.SkewKind.POWER, strength=0.5))
    with pytest.raises(TypeError, match="has no field 'tiling'"):
        lara.TileCoderParams(tiling=3)


def test_params_keywords_repr_equality_and_pickling():
    p = lara.CaseBasedParams(cases=300, sigma=0.2, placement=lara.CasePlacement.GRID)
    assert (p.cases, p.sigma, p.k) == (300, 0.2, 8)
    assert "cases=300" in repr(p)
    assert all(pickle.loads(pickle.dumps(p, protocol=k)) == p for k in range(pickle.HIGHEST_PROTOCOL + 1))
    assert p != lara.CaseBasedParams()


def test_skewing_maps_are_monotone_invertible_and_vectorised():
    s = lara.SkewMap.power(0.3, 2.0)
    x = np.linspace(0.0, 1.0, 101)
    y = s.apply(x)
    assert y.shape == x.shape and y[0] == 0.0 and y[-1] == 1.0 and s.apply(0.3) == pytest.approx(0.3)
    assert np.all(np.diff(y) > 0)
    np.testing.assert_allclose(s.inverse(y), x, atol=1e-12)
    assert s.apply(0.5) == y[50]
    sig = lara.SkewMap.sigmoid(0.5, 4.0)
    assert sig.derivative(0.5) > 1.0 > sig.derivative(0.0)
    sk = lara.Skewing([s, lara.SkewMap.identity(), sig])
    u = np.random.default_rng(0).uniform(size=(7, 3))
    np.testing.assert_allclose(sk.inverse(sk.apply(u)), u, atol=1e-12)
    assert pickle.loads(pickle.dumps(sk)) == sk and sk.dim == 3 and not sk.is_identity()
    with pytest.raises(ValueError, match="must be finite"):
        s.apply(np.array([0.1, np.nan]))


def test_a_skewed_table_is_finer_near_the_centre():
    box = lara.BoxSpace([0.0], [1.0])
    table = lara.LookupTable(box, lara.LookupTableParams(resolution=[10]),
                             lara.Skewing([lara.SkewMap.power(0.5, 2.0)]))
    cells = [table.cell(np.array([x])) for x in np.linspace(0, 1, 1001)]
    widths = np.bincount(cells) / 1000.0
    assert widths[4] < widths[0] / 4  # the centre cells are much narrower than the edge cells
