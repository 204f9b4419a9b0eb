"""Radio model bindings: path loss (eqs. 3-4), J(v), channel gain (eqs. 1-2)."""
import math

import numpy as np
import pytest

import uavrelay

C = 299792458.0


def test_knife_edge_reference_values_and_vectorised():
    assert uavrelay.knife_edge_loss_db(0.0) == pytest.approx(6.0329, abs=1e-4)
    assert uavrelay.knife_edge_loss_db(1.0) == pytest.approx(13.9257, abs=1e-4)
    v = np.array([[-2.0, -0.78], [0.0, 1.0]])
    j = uavrelay.knife_edge_loss_db(v)
    assert j.shape == (2, 2)
    np.testing.assert_allclose(j, [[0.0, 0.0], [6.0329, 13.9257]], atol=1e-4)


def test_knife_edge_rejects_nan():
    with pytest.raises(ValueError, match="v: must be finite, got nan"):
        uavrelay.knife_edge_loss_db(np.array([0.0, np.nan]))


@pytest.mark.parametrize("d", [10.0, 1e3, 2.5e4])
def test_bs_path_loss_is_free_space(d):
    f = 2.0e9
    fspl = 20 * math.log10(4 * math.pi * d * f / C)
    assert uavrelay.path_loss_db(d, f, link="bs") == pytest.approx(-fspl, abs=0.01)


def test_uav_path_loss_as_printed_and_vectorised():
    d = np.array([100.0, 1000.0])
    expected = -(21.3 * np.log10(d) + 21.3 * np.log10(2e9) - 157.2)
    np.testing.assert_allclose(uavrelay.path_loss_db(d, 2e9, link="uav"), expected)


@pytest.mark.parametrize("args, match", [
    ((0.0, 2e9, "uav"), "distance_m"),
    ((-3.0, 2e9, "uav"), "distance_m"),
    ((10.0, -1.0, "uav"), "carrier_hz"),
    ((10.0, 2e9, "lte"), "link"),
])
def test_path_loss_rejects_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        uavrelay.path_loss_db(*args)


def test_radio_model_fields_and_validation():
    r = uavrelay.RadioModel(carrier_hz=3.5e9, diffraction="deygout", earth_k=1.0,
                            forest_loss_db=7.0)
    assert r.diffraction == "deygout"
    assert r.wavelength_m == pytest.approx(C / 3.5e9)
    assert "deygout" in repr(r)
    with pytest.raises(ValueError, match="diffraction.*'?egli"):
        uavrelay.RadioModel(diffraction="egli")
    with pytest.raises(ValueError, match="carrier_hz: .*got 0"):
        uavrelay.RadioModel(carrier_hz=0.0)
    with pytest.raises(ValueError, match="carrier_hz.*nan"):
        uavrelay.RadioModel(carrier_hz=float("nan"))
    with pytest.raises(ValueError, match="earth_k"):
        uavrelay.RadioModel(earth_k=-1)
    with pytest.raises(ValueError, match="forest_loss_db"):
        uavrelay.RadioModel(forest_loss_db=-5)


def test_flat_line_of_sight_has_no_diffraction(flat):
    t = flat(height=50.0)
    for method in ("single", "bullington", "deygout"):
        g = uavrelay.channel_gain_db(t, uavrelay.RadioModel(diffraction=method),
                                     (100, 100, 200), (1900, 1500, 1.5), details=True)
        assert g["diffraction_db"] == 0.0
        assert g["total_db"] == pytest.approx(uavrelay.path_loss_db(g["distance_m"], 2e9))


def test_ridge_blocks_and_loss_grows(flat):
    losses = []
    for h in (40.0, 80.0, 160.0):
        e = np.zeros((60, 60), np.float32)
        e[:, 30] = h
        t = uavrelay.Terrain.from_array(e, 50.0)
        g = uavrelay.channel_gain_db(t, uavrelay.RadioModel(diffraction="single"),
                                     (200, 1500, 20), (2800, 1500, 1.5), details=True)
        losses.append(-g["diffraction_db"])
    assert losses[0] > 6.0
    assert losses == sorted(losses)


def test_reciprocity(terrain):
    a, b = (500, 700, 30.0), (7000, 6100, 30.0)
    for method in ("single", "bullington", "deygout"):
        r = uavrelay.RadioModel(diffraction=method)
        ab = uavrelay.channel_gain_db(terrain, r, a, b, details=True)["diffraction_db"]
        ba = uavrelay.channel_gain_db(terrain, r, b, a, details=True)["diffraction_db"]
        assert ab == pytest.approx(ba, abs=1e-9)


def test_forest_adds_exactly_its_loss(flat):
    forest = np.zeros((40, 40), bool)
    forest[10, 20] = True
    user = (20.5 * 50, 10.5 * 50, 1.5)
    r = uavrelay.RadioModel(forest_loss_db=5.0)
    open_ = uavrelay.channel_gain_db(flat(), r, (100, 100, 100), user)
    wooded = uavrelay.channel_gain_db(flat(forest=forest), r, (100, 100, 100), user)
    assert wooded == pytest.approx(open_ - 5.0, abs=1e-12)


def test_terrain_profile_has_earth_bulge(flat):
    t = flat(cells=200, cell=100.0)
    p = uavrelay.terrain_profile(t, uavrelay.RadioModel(), (50, 10000, 10), (19950, 10000, 1.5))
    d = p["distances_m"]
    bulge = d * (p["distance_m"] - d) / (2 * 4 / 3 * 6371e3)
    np.testing.assert_allclose(p["heights_m"], bulge, atol=1e-9)


@pytest.mark.parametrize("tx, match", [
    ((np.nan, 10, 10), "tx_xyz.x: must be finite, got nan"),
    ((10, np.inf, 10), "tx_xyz.y: must be finite, got inf"),
    ((10, 10, -1.0), "tx_xyz.z: .*below ground"),
    ((99999, 10, 10), "tx_xyz: .*outside the area"),
    ((10, 10), r"tx_xyz: must have shape \(3,\), got \(2,\)"),
    ("abc", "tx_xyz"),
])
def test_channel_gain_rejects_bad_coordinates(terrain, tx, match):
    with pytest.raises(ValueError, match=match):
        uavrelay.channel_gain_db(terrain, uavrelay.RadioModel(), tx, (100, 100, 1.5))
