"""uavrelay.MapCompressor: shapes, round trips, the history stack, the fit
strategy of Algorithm 1, freezing, state files and bad input, on real
coverage maps."""

import numpy as np
import pytest

import uavrelay


from map_samples import coverage_maps  # noqa: E402


@pytest.fixture(scope="module")
def maps():
    return coverage_maps(40, seed=1)


@pytest.fixture(scope="module")
def fitted(maps):
    c = uavrelay.MapCompressor(16, n_components=4, stack_depth=3)
    c.fit_batch(maps)
    return c


def test_defaults_and_selection_arguments(maps):
    c = uavrelay.MapCompressor(16)
    assert (c.grid, c.mode, c.stack_depth, c.fit_batch_maps) == (16, "rows", 4, 100)
    assert not c.fitted and c.pending == 0 and c.n_components is None
    assert c.pca.variance == 0.995
    # n_components or fraction alone switch the default variance off.
    five = uavrelay.MapCompressor(16, n_components=5)
    five.fit_batch(maps)
    assert five.n_components == 5 and five.image_shape == (16, 5)
    quarter = uavrelay.MapCompressor(16, fraction=0.25)
    quarter.fit_batch(maps)
    assert quarter.image_shape == (16, 4)
    everything = uavrelay.MapCompressor(16, variance=None)
    everything.fit_batch(maps)
    assert everything.image_shape == (16, 16)
    with pytest.raises(ValueError, match="at most one|only one|one of"):
        uavrelay.MapCompressor(16, n_components=5, variance=0.9)
    assert "0.995" in uavrelay.MapCompressor.__init__.__doc__


def test_shapes_of_both_modes(maps):
    rows = uavrelay.MapCompressor(16, n_components=5)
    rows.fit_batch(maps)
    assert rows.image_shape == (16, 5) and rows.stack_shape == (16, 20)
    image = rows.compress(maps[0])
    assert image.shape == (16, 5) and image.dtype == np.float32
    flat = uavrelay.MapCompressor(16, mode="maps", n_components=20, fit_batch_maps=40)
    flat.fit_batch(maps)
    assert flat.image_shape == (16, 2) and flat.stack_shape == (16, 8)  # ceil(20 / 16) = 2
    image = flat.compress(maps[0])
    assert image.shape == (16, 2)
    # Score s sits at (s % G, s // G); the rest is zero padding.
    scores = flat.pca.transform(maps[0].reshape(1, -1).astype(np.float64))[0]
    np.testing.assert_allclose(image.T.ravel()[:20], scores, rtol=1e-4, atol=1e-3)
    assert (image.T.ravel()[20:] == 0).all()
    assert flat.decompress(image).shape == (16, 16)
    assert "maps" in repr(flat) and "n_components=20" in repr(flat)


def test_round_trips(maps):
    every = uavrelay.MapCompressor(16, variance=None)
    every.fit_batch(maps)
    unseen = coverage_maps(3, seed=77)
    for m in unseen:
        np.testing.assert_allclose(every.decompress(every.compress(m)), m, atol=1e-3)
    many = uavrelay.MapCompressor(16, variance=0.99)
    many.fit_batch(maps)
    assert many.n_components < 16
    err = np.mean([np.abs(many.decompress(many.compress(m)) - m).mean() for m in maps])
    assert err < 2.0  # dB
    # float64 input and nested lists convert at the boundary.
    np.testing.assert_array_equal(many.compress(maps[0].astype(np.float64)),
                                  many.compress(maps[0]))
    np.testing.assert_array_equal(many.compress(maps[0].tolist()), many.compress(maps[0]))


def test_history_is_oldest_left_and_the_first_push_fills(fitted, maps):
    c = fitted
    c.reset_history()
    assert c.stack.shape == (0, 0)
    img = [c.compress(m) for m in maps[:5]]
    s = c.push(maps[0])
    assert s.shape == (16, 12) and s.dtype == np.float32
    np.testing.assert_array_equal(s, np.hstack([img[0]] * 3))
    c.push(maps[1])
    np.testing.assert_array_equal(c.stack, np.hstack([img[0], img[0], img[1]]))
    c.push(maps[2])
    s = c.push(maps[3])
    np.testing.assert_array_equal(s, np.hstack([img[1], img[2], img[3]]))
    s[:] = 0  # push returns a copy
    np.testing.assert_array_equal(c.stack, np.hstack([img[1], img[2], img[3]]))
    c.reset_history()
    np.testing.assert_array_equal(c.push(maps[4]), np.hstack([img[4]] * 3))


def test_history_is_recompressed_after_a_basis_update(maps):
    c = uavrelay.MapCompressor(16, variance=0.99, stack_depth=2)
    c.fit_batch(maps[:15])
    c.push(maps[30])
    before = c.push(maps[31])
    c.fit_batch(maps[15:30])
    w = c.image_shape[1]
    assert c.stack.shape == (16, 2 * w)
    np.testing.assert_array_equal(c.stack, np.hstack([c.compress(maps[30]), c.compress(maps[31])]))
    if before.shape == c.stack.shape:
        assert not np.array_equal(before, c.stack)


def test_observe_fits_every_fit_batch_maps(maps):
    c = uavrelay.MapCompressor(16, n_components=6, fit_batch_maps=5)
    assert [c.observe(m) for m in maps[:5]] == [False] * 4 + [True]
    assert c.fitted and c.pending == 0 and c.pca.n_samples_seen_ == 5 * 16
    assert [c.observe(m) for m in maps[5:12]] == [False] * 4 + [True, False, False]
    assert c.pending == 2
    assert c.flush_pending() is True and c.flush_pending() is False
    assert c.pca.n_samples_seen_ == 12 * 16
    ref = uavrelay.IncrementalPCA(n_components=6)
    for a, b in [(0, 5), (5, 10), (10, 12)]:
        ref.partial_fit(maps[a:b].reshape(-1, 16).astype(np.float64))
    np.testing.assert_allclose(c.pca.components_, ref.components_, atol=1e-9)


def test_freeze_keeps_the_shape_while_fitting_continues(maps):
    c = uavrelay.MapCompressor(16)
    c.fit_batch(maps)
    shape, basis = c.image_shape, c.pca.components_
    c.freeze()
    assert c.frozen and c.pca.frozen
    c.fit_batch(coverage_maps(30, seed=5, size_m=9000.0))
    c.fit_batch(list(maps[:2]))
    assert c.image_shape == shape
    assert c.pca.n_samples_seen_ == (40 + 30 + 2) * 16
    assert not np.allclose(c.pca.components_, basis)


@pytest.mark.parametrize("mode", ["rows", "maps"])
def test_save_load_round_trip(tmp_path, maps, mode):
    c = uavrelay.MapCompressor(16, mode=mode, variance=0.99, stack_depth=3, fit_batch_maps=40)
    c.fit_batch(maps)
    c.save(tmp_path / "c.uavrmc")  # os.PathLike and str both work
    back = uavrelay.MapCompressor.load(str(tmp_path / "c.uavrmc"))
    assert (back.grid, back.mode, back.stack_depth, back.fit_batch_maps) == (16, mode, 3, 40)
    assert back.image_shape == c.image_shape and back.n_components == c.n_components
    for m in maps[::7]:
        np.testing.assert_array_equal(back.compress(m), c.compress(m))


def test_bad_files_raise_error(tmp_path, fitted):
    good = tmp_path / "good.uavrmc"
    fitted.save(good)
    data = good.read_bytes()
    cases = {"missing": None, "truncated": data[: len(data) // 2], "tiny": data[:5],
             "corrupt": data[:40] + bytes([data[40] ^ 0x5A]) + data[41:],
             "magic": b"X" + data[1:]}
    for name, content in cases.items():
        path = tmp_path / name
        if content is not None:
            path.write_bytes(content)
        with pytest.raises(uavrelay.Error, match=name if name != "corrupt" else "corrupt"):
            uavrelay.MapCompressor.load(path)
    # A PCA state is not a compressor file, and vice versa.
    fitted.pca.save(str(tmp_path / "pca.state"))
    with pytest.raises(uavrelay.Error, match="magic"):
        uavrelay.MapCompressor.load(tmp_path / "pca.state")
    with pytest.raises(uavrelay.Error, match="magic"):
        uavrelay.IncrementalPCA.load(str(good))


def test_bad_input(maps):
    c = uavrelay.MapCompressor(16, n_components=4)
    with pytest.raises(uavrelay.NotFittedError, match="not fitted yet; call fit_batch or observe"):
        c.compress(maps[0])
    with pytest.raises(uavrelay.NotFittedError):
        c.image_shape
    with pytest.raises(uavrelay.NotFittedError):
        c.push(maps[0])
    with pytest.raises(ValueError, match=r"^map: expected 16 x 16, got 8 x 8$"):
        c.observe(np.zeros((8, 8)))
    with pytest.raises(ValueError, match=r"map: must be a 2-D array, got shape \(2, 16, 16\)"):
        c.observe(maps[:2])
    with pytest.raises(ValueError, match=r"maps\[1\]: expected 16 x 16, got 4 x 4"):
        c.fit_batch([maps[0], np.zeros((4, 4))])
    with pytest.raises(ValueError, match="maps: must be a 3-D array"):
        c.fit_batch(maps[0])
    with pytest.raises(ValueError, match="maps"):
        c.fit_batch(3)
    bad = maps[:3].copy()
    bad[2, 2, 3] = np.nan
    with pytest.raises(ValueError, match=r"maps\[2\]: must be finite, got nan at \(2, 3\)"):
        c.fit_batch(bad)
    assert not c.fitted
    c.fit_batch(maps)
    with pytest.raises(ValueError, match=r"map: must be finite, got inf at \(0, 5\)"):
        m = maps[0].copy()
        m[0, 5] = np.inf
        c.compress(m)
    with pytest.raises(ValueError, match=r"image: expected 16 x 4, got 16 x 3"):
        c.decompress(np.zeros((16, 3), np.float32))
    with pytest.raises(ValueError, match="map: must be numeric"):
        c.compress(np.array([["a"] * 16] * 16))
    with pytest.raises(ValueError, match="mode"):
        uavrelay.MapCompressor(16, mode="cols")
    with pytest.raises(ValueError, match="stack_depth"):
        uavrelay.MapCompressor(16, stack_depth=0)
    with pytest.raises(ValueError, match="fit_batch_maps: must be >= 50"):
        uavrelay.MapCompressor(16, mode="maps", n_components=50, fit_batch_maps=20)
    with pytest.raises(ValueError, match="n_components: 17 exceeds the 16 features"):
        uavrelay.MapCompressor(16, n_components=17)
