"""Non-finite and mis-shaped coordinates, bad coverage options and absurd
thread counts raise ValueError (IndexError for cell indices) naming the
argument, and the terrain stays usable.

The errors are those of docs/usage.md, "Python API"."""

import numpy as np
import pytest

import uavrelay

from .common import ENV_OVERRIDES, INF, NAN


BAD_POINTS = {
    "nan": (NAN, 100.0, 50.0),
    "inf_x": (INF, 100.0, 50.0),
    "minus_inf_y": (100.0, -INF, 50.0),
    "inf_z": (100.0, 100.0, INF),
    "nan_many": [(100.0, 100.0, 50.0), (100.0, NAN, 50.0)],
    "shape_2": (1.0, 2.0),
    "shape_4": (1.0, 2.0, 3.0, 4.0),
    "shape_3d": np.zeros((1, 1, 3)),
    "shape_empty": np.zeros((0, 3)),
    "scalar": 5.0,
    "strings": ("1", "2", "3"),
    "string": "abc",
    "objects": np.array([object(), object(), object()], dtype=object),
    "none": None,
    "complex": np.array([100 + 1j, 100 + 0j, 50 + 0j]),
    "dict": {"x": 1},
}


@pytest.mark.parametrize("name", sorted(BAD_POINTS))
def test_bad_coverage_map_points(terrain, name):
    radio = uavrelay.RadioModel()
    with pytest.raises(ValueError, match="uav_xyz"):
        uavrelay.coverage_map(terrain, radio, BAD_POINTS[name])
    assert uavrelay.coverage_map(terrain, radio, (1000.0, 1000.0, 50.0)).shape == terrain.shape


@pytest.mark.parametrize("name", sorted(set(BAD_POINTS) - {"nan_many", "shape_empty"}))
@pytest.mark.parametrize("which", ["tx_xyz", "rx_xyz"])
def test_bad_channel_gain_points(terrain, name, which):
    radio = uavrelay.RadioModel()
    good = {"tx_xyz": (1000.0, 1000.0, 50.0), "rx_xyz": (3000.0, 2000.0, 1.5)}
    args = dict(good)
    args[which] = BAD_POINTS[name]
    with pytest.raises(ValueError, match=which):
        uavrelay.channel_gain_db(terrain, radio, args["tx_xyz"], args["rx_xyz"])
    assert np.isfinite(uavrelay.channel_gain_db(terrain, radio, good["tx_xyz"], good["rx_xyz"]))


@pytest.mark.parametrize("kwargs, words", [
    ({"tx_power_dbm": NAN}, ["tx_power_dbm"]),
    ({"tx_power_dbm": INF}, ["tx_power_dbm"]),
    ({"rx_height_m": -1.0}, ["rx_height_m"]),
    ({"rx_height_m": NAN}, ["rx_height_m"]),
    ({"link": "nope"}, ["link"]),
    ({"num_threads": -1}, ["num_threads"]),
])
def test_bad_coverage_map_options(terrain, kwargs, words):
    with pytest.raises(ValueError) as info:
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (1000.0, 1000.0, 50.0), **kwargs)
    for word in words:
        assert word in str(info.value), str(info.value)


@pytest.mark.parametrize("threads", [2 ** 31 - 1, 100_000])
def test_absurd_thread_counts(terrain, threads):
    """OpenMP aborted the process (out of memory) for 2**31 - 1 threads."""
    with pytest.raises(ValueError, match="num_threads"):
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (1000.0, 1000.0, 50.0),
                              num_threads=threads)
    with pytest.raises(ValueError, match="num_threads"):
        uavrelay.VectorUavRelayEnv(num_envs=2, overrides=ENV_OVERRIDES, num_threads=threads)
    assert uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (1000.0, 1000.0, 50.0),
                                 num_threads=1).shape == terrain.shape


BAD_ARRAYS = {
    "complex": np.array([100.0 + 1j, 200.0 + 0j]),
    "strings": np.array(["100", "200"]),
    "word": "abc",
    "objects": np.array([object(), object()], dtype=object),
    "none": None,
}


@pytest.mark.parametrize("name", sorted(BAD_ARRAYS))
def test_bad_vectorised_inputs(terrain, tmp_path, name):
    value = BAD_ARRAYS[name]
    with pytest.raises(ValueError, match="distance_m"):
        uavrelay.path_loss_db(value)
    with pytest.raises(ValueError, match="carrier_hz"):
        uavrelay.path_loss_db(1000.0, carrier_hz=value)
    with pytest.raises(ValueError, match="v:"):
        uavrelay.knife_edge_loss_db(value)
    grid = np.full(terrain.shape, value[0] if isinstance(value, np.ndarray) else value)
    with pytest.raises(ValueError, match="map_dbm"):
        uavrelay.coverage_summary(grid)
    with pytest.raises(ValueError, match="values"):
        uavrelay.write_geotiff(str(tmp_path / "x.tif"), grid, terrain)
    assert not (tmp_path / "x.tif").exists()
    assert uavrelay.path_loss_db(1000.0) < 0
    assert uavrelay.knife_edge_loss_db(0.0) > 0


@pytest.mark.parametrize("x, y", [(NAN, 0.0), (INF, 0.0), (0.0, -INF)])
def test_ground_at_non_finite(terrain, x, y):
    with pytest.raises((ValueError, IndexError)):
        terrain.ground_at(x, y)
    assert np.isfinite(terrain.ground_at(100.0, 100.0))
