"""Coverage-map bindings (eqs. 6 and 8)."""
import numpy as np
import pytest

import uavrelay


def test_map_shape_dtype_and_cells_equal_channel_gain(terrain):
    r = uavrelay.RadioModel(diffraction="bullington")
    uav = (3000.0, 5000.0, 80.0)
    m = uavrelay.coverage_map(terrain, r, uav)
    assert m.shape == terrain.shape and m.dtype == np.float32
    assert np.isfinite(m).all()
    cell = terrain.cell_size_m
    for i, j in [(0, 0), (5, 17), (31, 31), (12, 3)]:
        user = ((j + .5) * cell, (i + .5) * cell, 1.5)
        expected = 36.98 + uavrelay.channel_gain_db(terrain, r, uav, user)
        assert m[i, j] == pytest.approx(expected, abs=1e-3)


def test_tx_power_and_rx_height(terrain):
    r = uavrelay.RadioModel(diffraction="none")
    base = uavrelay.coverage_map(terrain, r, (4000, 4000, 100))
    np.testing.assert_allclose(uavrelay.coverage_map(terrain, r, (4000, 4000, 100),
                                                     tx_power_dbm=46.98), base + 10, atol=1e-4)


def test_best_server(terrain):
    r = uavrelay.RadioModel()
    a, b = (500, 500, 80), (7000, 7000, 150)
    both = uavrelay.coverage_map(terrain, r, np.array([a, b]))
    np.testing.assert_array_equal(both, np.maximum(uavrelay.coverage_map(terrain, r, a),
                                                   uavrelay.coverage_map(terrain, r, b)))


def test_methods_order_on_rough_terrain(terrain):
    maps = {m: uavrelay.coverage_map(terrain, uavrelay.RadioModel(diffraction=m),
                                     (4000, 4000, 50)) for m in uavrelay.DIFFRACTION_METHODS}
    assert (maps["none"] >= maps["single"] - 1e-4).all()
    assert (maps["none"] > maps["single"] + 1).any()


@pytest.mark.parametrize("uav, match", [
    ((np.nan, 10, 10), "uav_xyz.x: must be finite"),
    ((10, 10, -5), "below ground"),
    ((1e6, 10, 10), "outside the area"),
    (np.zeros((2, 2)), "uav_xyz: must have shape"),
    (np.array([[10, 10, 10], [10, 1e9, 10]]), r"uav_xyz\[1\]"),
])
def test_rejects_bad_uav(terrain, uav, match):
    with pytest.raises(ValueError, match=match):
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), uav)


def test_rejects_bad_options(terrain):
    with pytest.raises(ValueError, match="tx_power_dbm"):
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (10, 10, 10), tx_power_dbm=np.inf)
    with pytest.raises(ValueError, match="rx_height_m"):
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (10, 10, 10), rx_height_m=-1)
    with pytest.raises(ValueError, match="link"):
        uavrelay.coverage_map(terrain, uavrelay.RadioModel(), (10, 10, 10), link="x")


def test_summary_linear_aggregation():
    m = np.array([[-60.0, -70.0], [-80.0, -90.0]], np.float32)
    s = uavrelay.coverage_summary(m, threshold_dbm=-75.0)
    mean_mw = np.mean(10 ** (m.astype(float) / 10))
    assert s["mean_power_dbm"] == pytest.approx(10 * np.log10(mean_mw))
    assert s["covered_fraction"] == 0.5
    assert (s["min_dbm"], s["max_dbm"]) == (-90.0, -60.0)
    with pytest.raises(ValueError, match="map_dbm"):
        uavrelay.coverage_summary(np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="map_dbm"):
        uavrelay.coverage_summary(np.array([]))


def test_error_type_is_exported():
    assert issubclass(uavrelay.Error, RuntimeError)


def test_simd_switch_changes_speed_not_maps(terrain):
    kernel = uavrelay.simd_kernel()
    assert kernel in ("avx512", "avx2", "scalar")
    assert (kernel != "scalar") == uavrelay.simd_available()
    uavs = np.array([(3000.0, 5000.0, 80.0), (0.0, 8000.0, 20.0)])
    try:
        for method in uavrelay.DIFFRACTION_METHODS:
            r = uavrelay.RadioModel(diffraction=method)
            assert uavrelay.set_simd(False) is True
            assert uavrelay.simd_kernel() == "scalar"
            ref = uavrelay.coverage_map(terrain, r, uavs)
            assert uavrelay.set_simd(True) is False
            fast = uavrelay.coverage_map(terrain, r, uavs)
            # One float32 step at most (the vector log10/exp are not libm's).
            np.testing.assert_array_less(np.abs(fast - ref),
                                         np.spacing(np.abs(ref)) * 1.0001 + 1e-12)
    finally:
        uavrelay.set_simd(True)
