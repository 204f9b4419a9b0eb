"""uavrelay.pca_variance_curve (Fig. 3) and uavrelay.reconstruction_mae_db
(Fig. 5) on real coverage maps."""
import numpy as np
import pytest

import uavrelay


from map_samples import coverage_maps  # noqa: E402


@pytest.fixture(scope="module")
def maps():
    return coverage_maps(150, seed=2)


def check_curve(curve, n_features, n):
    assert set(curve) == {"fraction", "cumulative_variance"}
    f, v = curve["fraction"], curve["cumulative_variance"]
    assert f.shape == v.shape == (n,)
    np.testing.assert_allclose(f, np.arange(1, n + 1) / n_features)
    assert (np.diff(v) >= 0).all() and v[0] > 0
    assert v[-1] == pytest.approx(1.0, abs=1e-9)


def test_rows_curve(maps):
    curve = uavrelay.pca_variance_curve(maps)  # two partial fits of 100 + 50 maps
    check_curve(curve, 16, 16)
    # The full rows-mode basis is exact: it matches a batch PCA of all rows.
    sklearn_decomposition = pytest.importorskip("sklearn.decomposition")
    pca = sklearn_decomposition.PCA().fit(maps.reshape(-1, 16).astype(np.float64))
    np.testing.assert_allclose(curve["cumulative_variance"],
                               np.cumsum(pca.explained_variance_ratio_), rtol=1e-8)


def test_maps_curve(maps):
    curve = uavrelay.pca_variance_curve(list(maps[:60]), mode="maps")
    check_curve(curve, 256, 60)  # min(60 maps, 256 features) components


def test_mae_falls_as_the_variance_target_rises(maps):
    previous = np.inf
    for target in (0.9, 0.99, 0.999):
        c = uavrelay.MapCompressor(16, variance=target)
        c.fit_batch(maps)
        mae = uavrelay.reconstruction_mae_db(c, maps)
        assert mae.shape == (len(maps),) and mae.dtype == np.float64 and (mae >= 0).all()
        assert mae.mean() < previous
        previous = mae.mean()
        expected = [np.abs(c.decompress(c.compress(m)).astype(np.float64) - m).mean()
                    for m in maps[:5]]
        np.testing.assert_allclose(mae[:5], expected, rtol=1e-5, atol=1e-6)
    every = uavrelay.MapCompressor(16, variance=None)
    every.fit_batch(maps)
    assert uavrelay.reconstruction_mae_db(every, maps).max() < 1e-3


def test_bad_input(maps):
    with pytest.raises(ValueError, match="at least 2 maps"):
        uavrelay.pca_variance_curve(maps[:1])
    with pytest.raises(ValueError, match="mode"):
        uavrelay.pca_variance_curve(maps, mode="cols")
    with pytest.raises(ValueError, match=r"maps\[1\]: expected 16 x 16, got 8 x 8"):
        uavrelay.pca_variance_curve([maps[0], np.zeros((8, 8)), maps[2]])
    c = uavrelay.MapCompressor(16)
    with pytest.raises(uavrelay.NotFittedError):
        uavrelay.reconstruction_mae_db(c, maps)
    c.fit_batch(maps)
    bad = maps[:3].copy()
    bad[1, 0, 0] = np.nan
    with pytest.raises(ValueError, match=r"maps\[1\]: must be finite"):
        uavrelay.reconstruction_mae_db(c, bad)
