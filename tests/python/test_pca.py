"""IncrementalPCA against scikit-learn's, fed the same batches."""
import numpy as np
import pytest

import uavrelay

sklearn_decomposition = pytest.importorskip("sklearn.decomposition")
SkIncrementalPCA = sklearn_decomposition.IncrementalPCA


def coverage_rows(n_maps=40, cells=24, seed=0):
    """Rows-mode data: each map contributes its rows as samples."""
    rng = np.random.default_rng(seed)
    t = uavrelay.Terrain.synthetic(size_m=10000, cells=cells, seed=seed)
    r = uavrelay.RadioModel()
    maps = [uavrelay.coverage_map(t, r, (rng.uniform(0, 10000), rng.uniform(0, 10000),
                                         rng.uniform(10, 300))) for _ in range(n_maps)]
    return np.stack(maps)


@pytest.fixture(scope="module")
def maps():
    return coverage_rows()


def fit_both(x, batch, **kwargs):
    ours, theirs = uavrelay.IncrementalPCA(**kwargs), SkIncrementalPCA(**kwargs)
    for i in range(0, len(x), batch):
        ours.partial_fit(x[i:i + batch])
        theirs.partial_fit(x[i:i + batch])
    return ours, theirs


def assert_matches(ours, theirs, k=None):
    k = ours.n_components_ if k is None else k
    np.testing.assert_allclose(ours.mean_, theirs.mean_, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(ours.var_, theirs.var_, rtol=1e-8)
    np.testing.assert_allclose(ours.explained_variance_, theirs.explained_variance_[:k], rtol=1e-6)
    np.testing.assert_allclose(ours.explained_variance_ratio_,
                               theirs.explained_variance_ratio_[:k], rtol=1e-6)
    np.testing.assert_allclose(ours.singular_values_, theirs.singular_values_[:k], rtol=1e-6)
    # Components up to sign (both apply svd_flip, so signs agree in practice).
    signs = np.sign(np.sum(ours.components_ * theirs.components_[:k], axis=1))
    np.testing.assert_allclose(ours.components_ * signs[:, None], theirs.components_[:k],
                               atol=1e-6)
    assert ours.n_samples_seen_ == theirs.n_samples_seen_


@pytest.mark.parametrize("n_components", [1, 5, 12])
def test_rows_mode_fixed_count_matches_sklearn(maps, n_components):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    ours, theirs = fit_both(x, batch=24 * 5, n_components=n_components)
    assert ours.n_components_ == theirs.n_components_ == n_components
    assert_matches(ours, theirs)
    assert ours.noise_variance_ == pytest.approx(theirs.noise_variance_, rel=1e-6)


def test_none_matches_sklearn_none(maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    ours, theirs = fit_both(x, batch=100)
    assert ours.n_components_ == theirs.n_components_ == 24
    assert_matches(ours, theirs)
    assert ours.noise_variance_ == theirs.noise_variance_ == 0.0


def test_maps_mode_wide_batches_match_sklearn(maps):
    x = maps.reshape(len(maps), -1).astype(np.float64)  # 40 samples x 576 features
    for kwargs in (dict(n_components=6), dict()):
        ours, theirs = fit_both(x, batch=10, **kwargs)
        assert_matches(ours, theirs)
        np.testing.assert_allclose(ours.transform(x), theirs.transform(x), atol=1e-6 * np.abs(
            theirs.transform(x)).max())


def test_variance_target_picks_fewest_components(maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    ours, theirs = fit_both(x, batch=120)  # sklearn with n_components=None: full basis
    target = 0.995
    sel = uavrelay.IncrementalPCA(variance=target)
    for i in range(0, len(x), 120):
        sel.partial_fit(x[i:i + 120])
    cumulative = np.cumsum(theirs.explained_variance_ratio_)
    expected = int(np.searchsorted(cumulative, target) + 1)
    assert sel.n_components_ == expected
    assert sel.explained_variance_ratio_.sum() >= target
    assert sel.explained_variance_ratio_[:-1].sum() < target
    assert_matches(sel, theirs, k=expected)


def test_fraction_of_features(maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    ours = uavrelay.IncrementalPCA(fraction=0.22).partial_fit(x)
    assert ours.n_components_ == int(np.ceil(0.22 * 24))
    theirs = SkIncrementalPCA(n_components=ours.n_components_).partial_fit(x)
    assert_matches(ours, theirs)


def test_fit_uses_sklearn_batches(maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)[:203]
    ours = uavrelay.IncrementalPCA(n_components=4).fit(x, batch_size=50)
    theirs = SkIncrementalPCA(n_components=4, batch_size=50).fit(x)
    assert_matches(ours, theirs)
    z = ours.fit_transform(x, batch_size=50)
    np.testing.assert_allclose(np.abs(z), np.abs(theirs.transform(x)), rtol=1e-6, atol=1e-6)
    default = uavrelay.IncrementalPCA(n_components=4).fit(x)  # batch_size 5 * n_features
    assert_matches(default, SkIncrementalPCA(n_components=4).fit(x))


def test_transform_inverse_round_trip(maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    full = uavrelay.IncrementalPCA().partial_fit(x)
    np.testing.assert_allclose(full.inverse_transform(full.transform(x)), x, atol=1e-8)
    few = uavrelay.IncrementalPCA(n_components=3).partial_fit(x)
    err_few = np.abs(few.inverse_transform(few.transform(x)) - x).mean()
    assert err_few > 1e-3


def test_count_evolves_and_freezes():
    rng = np.random.default_rng(2)
    low = rng.normal(size=(200, 3)) @ rng.normal(size=(3, 20))  # rank 3
    pca = uavrelay.IncrementalPCA(variance=0.999)
    pca.partial_fit(low + 1e-3 * rng.normal(size=(200, 20)))
    k_low = pca.n_components_
    assert k_low <= 4
    pca.freeze()
    assert pca.frozen
    pca.partial_fit(rng.normal(size=(200, 20)))  # full-rank data would need more
    assert pca.n_components_ == k_low
    unfrozen = uavrelay.IncrementalPCA(variance=0.999)
    unfrozen.partial_fit(low + 1e-3 * rng.normal(size=(200, 20)))
    unfrozen.partial_fit(rng.normal(size=(200, 20)))
    assert unfrozen.n_components_ > k_low


def test_save_load_round_trip(tmp_path, maps):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    pca = uavrelay.IncrementalPCA(variance=0.99).partial_fit(x[:300]).partial_fit(x[300:600])
    pca.freeze()
    path = tmp_path / "encoder.pca"
    pca.save(str(path))
    loaded = uavrelay.IncrementalPCA.load(str(path))
    assert loaded.frozen and loaded.variance == 0.99
    assert loaded.n_components_ == pca.n_components_
    np.testing.assert_array_equal(loaded.transform(x), pca.transform(x))
    loaded.partial_fit(x[600:900])
    pca.partial_fit(x[600:900])
    np.testing.assert_array_equal(loaded.components_, pca.components_)
    assert path.stat().st_size < 64 * 1024


@pytest.mark.parametrize("damage", ["truncate", "flip", "magic", "version", "empty"])
def test_corrupt_state_files(tmp_path, maps, damage):
    x = maps.reshape(-1, maps.shape[2]).astype(np.float64)
    path = tmp_path / "encoder.pca"
    uavrelay.IncrementalPCA(n_components=4).partial_fit(x).save(str(path))
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "flip":
        data[len(data) // 2] ^= 0xFF
    elif damage == "magic":
        data[0:4] = b"JUNK"
    elif damage == "version":
        data[8] = 99
    else:
        data = b""
    path.write_bytes(bytes(data))
    with pytest.raises(uavrelay.Error, match=str(path)):
        uavrelay.IncrementalPCA.load(str(path))
    with pytest.raises(uavrelay.Error, match="cannot open"):
        uavrelay.IncrementalPCA.load(str(tmp_path / "missing.pca"))


def test_bad_input():
    with pytest.raises(ValueError, match="at most one"):
        uavrelay.IncrementalPCA(n_components=3, variance=0.9)
    for bad in (0.0, 1.5, -0.1, float("nan")):
        with pytest.raises(ValueError, match="variance: must be in"):
            uavrelay.IncrementalPCA(variance=bad)
        with pytest.raises(ValueError, match="fraction: must be in"):
            uavrelay.IncrementalPCA(fraction=bad)
    with pytest.raises(ValueError, match="n_components: must be >= 1"):
        uavrelay.IncrementalPCA(n_components=0)
    pca = uavrelay.IncrementalPCA(n_components=3)
    with pytest.raises(uavrelay.NotFittedError, match="not fitted"):
        pca.transform(np.zeros((2, 5)))
    with pytest.raises(AttributeError, match="not fitted"):
        pca.components_
    assert not hasattr(pca, "mean_")
    x = np.random.default_rng(0).normal(size=(10, 5))
    bad = x.copy()
    bad[3, 2] = np.inf
    with pytest.raises(ValueError, match="X: must be finite, got inf at row 3, column 2"):
        pca.partial_fit(bad)
    with pytest.raises(ValueError, match="2-D"):
        pca.partial_fit(np.zeros(5))
    with pytest.raises(ValueError, match="at least as many samples"):
        pca.partial_fit(x[:2])
    with pytest.raises(ValueError, match="exceed the 2 features"):
        pca.partial_fit(x[:, :2])
    pca.partial_fit(x)  # the object is still usable
    with pytest.raises(ValueError, match="has 4 features, but the PCA was fitted with 5"):
        pca.partial_fit(x[:, :4])
    with pytest.raises(ValueError, match="has 4 features"):
        pca.transform(x[:, :4])
    with pytest.raises(ValueError, match="must be numeric"):
        pca.transform(np.array([["a", "b"]]))
    assert pca.transform(x).shape == (10, 3)


def test_float32_input_is_accepted(maps):
    x32 = maps.reshape(-1, maps.shape[2])
    assert x32.dtype == np.float32
    a = uavrelay.IncrementalPCA(n_components=4).partial_fit(x32)
    b = uavrelay.IncrementalPCA(n_components=4).partial_fit(x32.astype(np.float64))
    np.testing.assert_array_equal(a.components_, b.components_)
