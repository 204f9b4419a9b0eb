"""Terrain bindings: synthetic and array terrains, numpy views, the grid frame."""
import numpy as np
import pytest

import uavrelay


def test_synthetic_properties_and_determinism():
    a = uavrelay.Terrain.synthetic(size_m=28000, cells=64, seed=11, relief_m=400,
                                   forest_fraction=0.25)
    b = uavrelay.Terrain.synthetic(size_m=28000, cells=64, seed=11, relief_m=400,
                                   forest_fraction=0.25)
    assert a.shape == (64, 64)
    assert a.cells == 64
    assert a.size_m == pytest.approx(28000)
    assert a.cell_size_m == pytest.approx(28000 / 64)
    assert a.elevation.dtype == np.float32
    assert a.forest.dtype == np.bool_
    np.testing.assert_array_equal(a.elevation, b.elevation)
    np.testing.assert_array_equal(a.forest, b.forest)
    assert a.elevation.min() == pytest.approx(0.0)
    assert a.elevation.max() == pytest.approx(400.0, abs=1e-3)
    assert a.forest.mean() == pytest.approx(0.25, abs=0.01)
    assert a.crs_wkt == "" and a.origin is None
    other = uavrelay.Terrain.synthetic(cells=64, seed=12)
    assert not np.array_equal(a.elevation, other.elevation)


def test_elevation_view_is_read_only_and_outlives_terrain():
    view = uavrelay.Terrain.synthetic(cells=16, seed=1).elevation
    with pytest.raises(ValueError):
        view[0, 0] = 1.0
    assert np.isfinite(view).all()


def test_from_array_round_trip_and_frame():
    e = np.arange(25, dtype=np.float64).reshape(5, 5)
    forest = np.zeros((5, 5), bool)
    forest[0, 4] = True
    t = uavrelay.Terrain.from_array(e, 10.0, forest=forest)
    np.testing.assert_array_equal(t.elevation, e.astype(np.float32))
    np.testing.assert_array_equal(t.forest, forest)
    # Cell (i, j) centre is at x = (j + 0.5) * cell, y = (i + 0.5) * cell.
    assert t.ground_at(45.0, 5.0) == pytest.approx(e[0, 4])
    assert t.ground_at(5.0, 45.0) == pytest.approx(e[4, 0])
    assert t.ground_at(10.0, 5.0) == pytest.approx((e[0, 0] + e[0, 1]) / 2)


@pytest.mark.parametrize("kwargs, match", [
    (dict(cells=1), "cells: must be >= 2, got 1"),
    (dict(size_m=0.0), "size_m"),
    (dict(size_m=-1.0), "size_m"),
    (dict(relief_m=-3.0), "relief_m"),
    (dict(forest_fraction=2.0), "forest_fraction"),
])
def test_synthetic_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        uavrelay.Terrain.synthetic(**kwargs)


def test_from_array_rejects_bad_arrays():
    with pytest.raises(ValueError, match="square"):
        uavrelay.Terrain.from_array(np.zeros((4, 5)), 1.0)
    with pytest.raises(ValueError, match="2-D"):
        uavrelay.Terrain.from_array(np.zeros(16), 1.0)
    with pytest.raises(ValueError, match="2 x 2"):
        uavrelay.Terrain.from_array(np.zeros((1, 1)), 1.0)
    with pytest.raises(ValueError, match="cell_size_m"):
        uavrelay.Terrain.from_array(np.zeros((4, 4)), 0.0)
    bad = np.zeros((4, 4))
    bad[2, 3] = np.nan
    with pytest.raises(ValueError, match="row 2, column 3"):
        uavrelay.Terrain.from_array(bad, 1.0)
    with pytest.raises(ValueError, match="forest: shape"):
        uavrelay.Terrain.from_array(np.zeros((4, 4)), 1.0, forest=np.zeros((3, 3)))
