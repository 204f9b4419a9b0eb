"""Corrupt PCA and compressor state files, state paths that are not files,
bad fit input and options raise uavrelay.Error or ValueError naming the
problem, and the objects stay usable.

The errors are those of docs/usage.md, "Python API"."""

import numpy as np
import pytest

import uavrelay

from .common import NAN, corrupt


def _fitted_pca():
    x = np.random.default_rng(0).normal(size=(40, 12))
    return uavrelay.IncrementalPCA(n_components=3).fit(x), x


def _fitted_compressor():
    rng = np.random.default_rng(0)
    maps = rng.normal(-90.0, 5.0, size=(12, 8, 8)).astype(np.float32)
    c = uavrelay.MapCompressor(8, n_components=3)
    c.fit_batch(maps)
    return c, maps


CORRUPTIONS = ["empty", "truncated_header", "truncated", "truncated_last_byte", "flipped_magic",
               "flipped_middle", "flipped_size", "version", "trailing", "text"]


@pytest.mark.parametrize("how", CORRUPTIONS)
def test_corrupt_pca_state(tmp_path, how):
    pca, x = _fitted_pca()
    good = tmp_path / "good.pca"
    pca.save(str(good))
    bad = tmp_path / f"{how}.pca"
    bad.write_bytes(corrupt(good.read_bytes(), how))
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.IncrementalPCA.load(str(bad))
    assert bad.name in str(info.value), str(info.value)
    back = uavrelay.IncrementalPCA.load(str(good))
    np.testing.assert_allclose(back.transform(x), pca.transform(x))


@pytest.mark.parametrize("how", CORRUPTIONS)
def test_corrupt_compressor_state(tmp_path, how):
    c, maps = _fitted_compressor()
    good = tmp_path / "good.mc"
    c.save(str(good))
    bad = tmp_path / f"{how}.mc"
    bad.write_bytes(corrupt(good.read_bytes(), how))
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.MapCompressor.load(str(bad))
    assert bad.name in str(info.value), str(info.value)
    back = uavrelay.MapCompressor.load(str(good))
    np.testing.assert_allclose(back.compress(maps[0]), c.compress(maps[0]), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("kwargs, words", [
    ({"stack_depth": 10 ** 9}, ["stack_depth"]),
    ({"stack_depth": 0}, ["stack_depth"]),
    ({"fit_batch_maps": 2 ** 31 - 1}, ["fit_batch_maps"]),
    ({"fit_batch_maps": 0}, ["fit_batch_maps"]),
    ({"n_components": 0}, ["n_components"]),
    ({"variance": 1.5}, ["variance"]),
    ({"variance": NAN}, ["variance"]),
    ({"mode": "nope"}, ["mode"]),
])
def test_bad_compressor_options(kwargs, words):
    """stack_depth 10**9 and fit_batch_maps 2**31 - 1 were std::bad_alloc (MemoryError)."""
    args = {"n_components": 3}
    args.update(kwargs)
    if "variance" in kwargs:
        args.pop("n_components")
    with pytest.raises(ValueError) as info:
        uavrelay.MapCompressor(8, **args).observe(np.zeros((8, 8), np.float32))
    for word in words:
        assert word in str(info.value), str(info.value)


def test_large_fit_batch_allocates_as_maps_arrive():
    """fit_batch_maps of 10**7 at 64 x 64 allocated 10**7 * 64**2 doubles on the first map."""
    c = uavrelay.MapCompressor(64, n_components=3, fit_batch_maps=10_000_000)
    maps = np.random.default_rng(0).normal(-90, 5, size=(5, 64, 64)).astype(np.float32)
    for m in maps:
        assert c.observe(m) is False
    assert c.flush_pending() is True
    assert c.compress(maps[0]).shape == tuple(c.image_shape)


def test_state_of_the_other_kind(tmp_path):
    pca, _ = _fitted_pca()
    c, _ = _fitted_compressor()
    pca.save(str(tmp_path / "a.pca"))
    c.save(str(tmp_path / "b.mc"))
    with pytest.raises(uavrelay.Error, match="a.pca"):
        uavrelay.MapCompressor.load(str(tmp_path / "a.pca"))
    with pytest.raises(uavrelay.Error, match="b.mc"):
        uavrelay.IncrementalPCA.load(str(tmp_path / "b.mc"))


@pytest.mark.parametrize("kind", ["directory", "missing"])
def test_state_path_not_a_file(tmp_path, kind):
    path = tmp_path / "state.pca"
    if kind == "directory":
        path.mkdir()
    for load in (uavrelay.IncrementalPCA.load, uavrelay.MapCompressor.load):
        with pytest.raises(uavrelay.Error, match="state.pca"):
            load(str(path))


def test_save_into_a_directory(tmp_path):
    pca, _ = _fitted_pca()
    with pytest.raises(uavrelay.Error, match="nodir"):
        pca.save(str(tmp_path / "nodir" / "x.pca"))
    with pytest.raises(uavrelay.Error):
        pca.save(str(tmp_path))


@pytest.mark.parametrize("data, words", [
    (np.full((5, 4), np.nan), ["X"]),
    (np.full((5, 4), np.inf), ["X"]),
    (np.zeros((5, 4), complex), ["X"]),
    (np.full((5, 4), "a"), ["X"]),
    (np.zeros(5), ["X"]),
])
def test_bad_pca_fit_input(data, words):
    pca = uavrelay.IncrementalPCA(n_components=2)
    with pytest.raises(ValueError) as info:
        pca.partial_fit(data)
    for word in words:
        assert word in str(info.value), str(info.value)
    pca.partial_fit(np.random.default_rng(0).normal(size=(5, 4)))
    assert pca.n_samples_seen_ == 5


@pytest.mark.parametrize("m", [np.full((8, 8), np.nan), np.zeros((7, 8)), np.zeros((8, 8), complex),
                               np.full((8, 8), "x"), np.zeros(64)])
def test_bad_compressor_map(m):
    c, maps = _fitted_compressor()
    with pytest.raises(ValueError, match="map"):
        c.compress(m)
    assert c.compress(maps[0]).shape == tuple(c.image_shape)
