"""Bad input never crashes.

Malformed and adversarial configuration text, rasters, coordinates, actions,
state files, checkpoints and command-line arguments raise the documented
exception (docs/usage.md: ValueError for bad arguments, IndexError for cell
indices, uavrelay.Error for I/O and data faults; the command line exits
non-zero with one line on stderr), with a message that names the problem,
and leave the process and the object usable.
"""
import os
import shutil
import struct
import subprocess
import sys

import numpy as np
import pytest

import uavrelay

GOOD_YAML = "env:\n  grid:\n    cells: 8\n"


def assert_usable_config():
    """A good configuration still loads after a failed one."""
    assert uavrelay.config_from_yaml(GOOD_YAML).get("env.grid.cells") == 8


# -- configuration text -------------------------------------------------------

def _nested_lists(n):
    return "env:\n  grid:\n    cells: " + "[" * n + "]" * n + "\n"


def _nested_maps(n):
    return "env:\n  grid:\n    cells: " + "{a: " * n + "1" + "}" * n + "\n"


def _billion_laughs():
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"a{i}: &a{i} [{refs}]")
    lines.append("env: {grid: {cells: *a9}}")
    return "\n".join(lines) + "\n"


def _billion_laughs_extra():
    """The bomb inside a free-form section (experiment), which is copied as text."""
    lines = ["experiment:", '  a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 10):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"  a{i}: &a{i} [{refs}]")
    return "\n".join(lines) + "\n"


# (yaml text, words the message must contain)
BAD_YAML = {
    "wrong_type_string": ("env:\n  grid:\n    cells: abc\n", ["env.grid.cells"]),
    "wrong_type_quoted_number": ("env:\n  grid:\n    cells: '8'\n", ["env.grid.cells"]),
    "wrong_type_sequence": ("env:\n  grid:\n    cells: [1, 2]\n", ["env.grid.cells"]),
    "wrong_type_mapping": ("env:\n  area_m: {x: 1}\n", ["env.area_m"]),
    "wrong_type_bool": ("env:\n  grid:\n    cells: true\n", ["env.grid.cells"]),
    "float_for_int": ("env:\n  grid:\n    cells: 8.5\n", ["env.grid.cells"]),
    "unknown_key": ("env:\n  grdi:\n    cells: 8\n", ["env.grdi", "unknown"]),
    "unknown_top_key": ("bogus: 1\n", ["bogus", "unknown"]),
    "huge_float": ("env:\n  area_m: 1e400\n", ["env.area_m"]),
    "huge_negative_float": ("env:\n  area_m: -1e400\n", ["env.area_m"]),
    "huge_int": ("env:\n  grid:\n    cells: %d\n" % 2 ** 70, ["env.grid.cells"]),
    "int64_overflow": ("seed: %d\n" % 2 ** 64, ["seed"]),
    "nan_float": ("env:\n  area_m: .nan\n", ["env.area_m"]),
    "inf_float": ("env:\n  area_m: .inf\n", ["env.area_m"]),
    "negative_cells": ("env:\n  grid:\n    cells: -8\n", ["env.grid.cells"]),
    "zero_cells": ("env:\n  grid:\n    cells: 0\n", ["env.grid.cells"]),
    "huge_cells": ("env:\n  grid:\n    cells: 2000000000\n", ["env.grid.cells"]),
    "deep_lists": (_nested_lists(10_000), ["deep"]),
    "deep_maps": (_nested_maps(10_000), ["deep"]),
    "deep_lists_top": ("[" * 10_000 + "]" * 10_000 + "\n", ["deep"]),
    "billion_laughs": (_billion_laughs(), ["a0"]),
    "billion_laughs_extra": (_billion_laughs_extra(), ["experiment"]),
    "self_merge": ("env: &e\n  <<: *e\n", ["env"]),
    "undefined_alias": ("env: *nope\n", ["line 1"]),
    "top_level_list": ("- 1\n- 2\n", ["top level"]),
    "top_level_scalar": ("hello\n", ["top level"]),
    "two_documents": ("seed: 1\n---\nseed: 2\n", ["document"]),
    "duplicate_key": ("seed: 1\nseed: 2\n", ["seed", "duplicate"]),
    "stray_comma": (",\n", ["line 1"]),
    "tab_indent": ("env:\n\tgrid: 1\n", ["line 2"]),
    "unclosed_flow": ("env: {grid: {cells: 8\n", ["line"]),
    "binary_junk": (bytes(range(256)).decode("latin-1") * 4, ["config"]),
    "nul_bytes": ("seed: 1\x00\x00\x00\n", ["config"]),
}


@pytest.mark.parametrize("name", sorted(BAD_YAML))
def test_bad_yaml_text(name):
    text, words = BAD_YAML[name]
    with pytest.raises(ValueError) as info:
        uavrelay.config_from_yaml(text)
    message = str(info.value)
    for word in words:
        assert word in message, message
    assert len(message) < 2000
    assert_usable_config()


@pytest.mark.parametrize("name", ["wrong_type_string", "huge_float", "huge_int", "deep_lists",
                                  "billion_laughs", "binary_junk", "unknown_key"])
def test_bad_yaml_file_names_the_file(tmp_path, name):
    text, words = BAD_YAML[name]
    path = tmp_path / f"{name}.yaml"
    path.write_bytes(text.encode("utf-8"))
    with pytest.raises(ValueError) as info:
        uavrelay.load_config(str(path))
    message = str(info.value)
    assert path.name in message, message
    for word in words if name != "binary_junk" else []:
        assert word in message, message
    assert_usable_config()


@pytest.mark.parametrize("data", [b"env:\n  na\xffme: 1\n", b"seed: \xfe\xff\n",
                                  b"\xff\xfe\x00\x00garbage"])
def test_invalid_utf8_file(tmp_path, data):
    path = tmp_path / "utf8.yaml"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="utf8.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


def test_binary_file(tmp_path):
    path = tmp_path / "junk.yaml"
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with pytest.raises(ValueError, match="junk.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


def test_empty_file_is_the_default_config(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_bytes(b"")
    assert uavrelay.load_config(str(path)).to_yaml() == uavrelay.default_config().to_yaml()


@pytest.mark.parametrize("kind", ["directory", "missing"])
def test_config_path_not_a_file(tmp_path, kind):
    path = tmp_path / "conf.yaml"
    if kind == "directory":
        path.mkdir()
    with pytest.raises(uavrelay.Error, match="conf.yaml"):
        uavrelay.load_config(str(path))
    assert_usable_config()


@pytest.mark.parametrize("override, words", [
    ({"env.grid.cells": "abc"}, ["env.grid.cells"]),
    ({"env.grid.cells": 2 ** 70}, ["env.grid.cells"]),
    ({"env.area_m": float("inf")}, ["env.area_m"]),
    ({"env.area_m": float("nan")}, ["env.area_m"]),
    ({"env.nope": 1}, ["env.nope"]),
    ({"env.grid.cells": "[" * 10_000}, ["env.grid.cells"]),
    ({"env.grid.cells": [[1, 2]] * 3}, ["env.grid.cells"]),
    ("env.grid.cells", ["KEY=VALUE"]),
    (["=5"], ["empty key"]),
])
def test_bad_overrides(override, words):
    with pytest.raises(ValueError) as info:
        uavrelay.default_config(overrides=override)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert_usable_config()


@pytest.mark.parametrize("value", [object(), 1 + 2j, {1, 2}, b"8"])
def test_unwritable_override_values(value):
    """A Python value YAML cannot hold is a TypeError naming the key (test_config.py)."""
    with pytest.raises(TypeError, match="env.grid.cells: cannot write a value"):
        uavrelay.default_config(overrides={"env.grid.cells": value})
    with pytest.raises(TypeError, match=r"env.users.count: cannot write"):
        uavrelay.config_from_dict({"env": {"users": {"count": value}}})
    with pytest.raises(TypeError, match=r"agent.dense\[1\]: cannot write"):
        uavrelay.config_from_dict({"agent": {"dense": [8, value]}})
    assert_usable_config()


@pytest.mark.parametrize("d, words", [
    ({"env": {"grid": {"cells": "x"}}}, ["env.grid.cells"]),
    ({"env": {"grid": {"cells": 2 ** 70}}}, ["env.grid.cells"]),
    ({"env": {"area_m": float("nan")}}, ["env.area_m"]),
    ({"env": {"grid": 5}}, ["env.grid"]),
    ({1: 2}, ["1"]),
])
def test_bad_config_dicts(d, words):
    with pytest.raises(ValueError) as info:
        uavrelay.config_from_dict(d)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert_usable_config()


def test_deeply_nested_dict():
    d = inner = {}
    for _ in range(10_000):
        inner["a"] = {}
        inner = inner["a"]
    with pytest.raises((ValueError, RecursionError)):
        uavrelay.config_from_dict({"experiment": d})
    assert_usable_config()


# -- rasters -------------------------------------------------------------------

def _good_tif(tmp_path, terrain):
    path = tmp_path / "dem.tif"
    uavrelay.write_geotiff(str(path), terrain.elevation, terrain)
    return path


def _gdal():
    return pytest.importorskip("osgeo.gdal")


def _write_gdal(path, array, crs=True, nodata=None):
    gdal = _gdal()
    from osgeo import osr

    ds = gdal.GetDriverByName("GTiff").Create(str(path), array.shape[1], array.shape[0], 1,
                                              gdal.GDT_Float32)
    ds.SetGeoTransform((500000.0, 100.0, 0.0, 4000000.0, 0.0, -100.0))
    if crs:
        srs = osr.SpatialReference()
        srs.ImportFromEPSG(32633)
        ds.SetProjection(srs.ExportToWkt())
    band = ds.GetRasterBand(1)
    if nodata is not None:
        band.SetNoDataValue(nodata)
    band.WriteArray(array)
    ds = None


def _huge_tiff(path, width=1_000_000, height=1_000_000):
    """A 200-byte little-endian TIFF that declares width x height float32 pixels."""
    entries = [
        (256, 4, 1, width),        # ImageWidth (LONG)
        (257, 4, 1, height),       # ImageLength
        (258, 3, 1, 32),           # BitsPerSample
        (259, 3, 1, 1),            # Compression: none
        (262, 3, 1, 1),            # Photometric: min-is-black
        (273, 4, 1, 8),            # StripOffsets (one strip, at the header)
        (277, 3, 1, 1),            # SamplesPerPixel
        (278, 4, 1, height),       # RowsPerStrip
        (279, 4, 1, 16),           # StripByteCounts
        (339, 3, 1, 3),            # SampleFormat: IEEE float
    ]
    ifd = struct.pack("<H", len(entries))
    for tag, typ, count, value in entries:
        if typ == 3:
            ifd += struct.pack("<HHIHH", tag, typ, count, value, 0)
        else:
            ifd += struct.pack("<HHII", tag, typ, count, value)
    ifd += struct.pack("<I", 0)
    path.write_bytes(b"II*\x00" + struct.pack("<I", 8 + 16) + b"\x00" * 16 + ifd)


RASTERS = ["empty", "truncated", "truncated_header", "text", "no_crs", "all_nodata",
           "single_cell", "huge_dimensions", "directory", "missing", "flipped_bytes"]


@pytest.mark.parametrize("kind", RASTERS)
def test_bad_rasters(tmp_path, terrain, kind):
    path = tmp_path / f"{kind}.tif"
    if kind == "empty":
        path.write_bytes(b"")
    elif kind in ("truncated", "truncated_header", "flipped_bytes"):
        data = _good_tif(tmp_path, terrain).read_bytes()
        if kind == "truncated":
            data = data[: len(data) // 2]
        elif kind == "truncated_header":
            data = data[:40]
        else:
            data = bytearray(data)
            for i in range(8, len(data), 7):
                data[i] ^= 0xFF
            data = bytes(data)
        path.write_bytes(data)
    elif kind == "text":
        path.write_text("this is not a GeoTIFF\n" * 10)
    elif kind == "no_crs":
        _write_gdal(path, np.zeros((16, 16), np.float32), crs=False)
    elif kind == "all_nodata":
        _write_gdal(path, np.full((16, 16), -9999.0, np.float32), nodata=-9999.0)
    elif kind == "single_cell":
        _write_gdal(path, np.full((1, 1), 10.0, np.float32))
    elif kind == "huge_dimensions":
        _huge_tiff(path)
        assert path.stat().st_size < 300
    elif kind == "directory":
        path.mkdir()
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.Terrain.from_file(str(path), size_m=1000.0, cells=8)
    assert path.name in str(info.value), str(info.value)
    # A good raster still loads.
    good = tmp_path / "good.tif"
    _write_gdal(good, np.arange(64 * 64, dtype=np.float32).reshape(64, 64))
    assert uavrelay.Terrain.from_file(str(good), size_m=3200.0, cells=8).shape == (8, 8)


def test_bad_forest_raster(tmp_path):
    dem = tmp_path / "dem.tif"
    _write_gdal(dem, np.zeros((64, 64), np.float32))
    forest = tmp_path / "forest.tif"
    forest.write_text("junk")
    with pytest.raises(uavrelay.Error, match="forest.tif"):
        uavrelay.Terrain.from_file(str(dem), forest_path=str(forest), size_m=3200.0, cells=8)


@pytest.mark.parametrize("kwargs, words", [
    ({"cells": 0}, ["cells"]),
    ({"cells": -5}, ["cells"]),
    ({"size_m": float("nan")}, ["size_m"]),
    ({"size_m": -1.0}, ["size_m"]),
    ({"size_m": float("inf")}, ["size_m"]),
    ({"band": 0}, ["band"]),
    ({"band": 99}, ["band"]),
    ({"center": (float("nan"), 0.0)}, ["center"]),
])
def test_bad_from_file_arguments(tmp_path, kwargs, words):
    dem = tmp_path / "dem.tif"
    _write_gdal(dem, np.zeros((64, 64), np.float32))
    args = {"size_m": 3200.0, "cells": 8}
    args.update(kwargs)
    with pytest.raises((ValueError, uavrelay.Error)) as info:
        uavrelay.Terrain.from_file(str(dem), **args)
    for word in words:
        assert word in str(info.value), str(info.value)


@pytest.mark.parametrize("elevation, words", [
    (np.zeros((0, 0), np.float32), ["elevation"]),
    (np.zeros((4, 5), np.float32), ["elevation"]),
    (np.zeros(16, np.float32), ["elevation"]),
    (np.full((4, 4), np.nan, np.float32), ["elevation"]),
    (np.full((4, 4), np.inf, np.float32), ["elevation"]),
    (np.full((4, 4), "a"), ["elevation"]),
    (np.full((4, 4), 1 + 1j), ["elevation"]),
    (np.full((4, 4), None, dtype=object), ["elevation"]),
])
def test_bad_from_array(elevation, words):
    with pytest.raises(ValueError) as info:
        uavrelay.Terrain.from_array(elevation, 50.0)
    for word in words:
        assert word in str(info.value), str(info.value)


@pytest.mark.parametrize("cell", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_from_array_cell_size(cell):
    with pytest.raises(ValueError, match="cell_size_m"):
        uavrelay.Terrain.from_array(np.zeros((4, 4), np.float32), cell)


# -- coordinates -----------------------------------------------------------------

NAN, INF = float("nan"), float("inf")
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


# -- environment actions ------------------------------------------------------------

ENV_OVERRIDES = {"env.grid.cells": 8, "env.episode.steps": 50, "env.users.count": 3,
                 "env.observation.mode": "raw"}

BAD_ACTIONS = {
    "nan": [NAN, 0.0, 0.0],
    "inf": [INF, 0.0, 0.0],
    "minus_inf": [0.0, -INF, 0.0],
    "shape_2": [0.0, 0.0],
    "shape_4": [0.0, 0.0, 0.0, 0.0],
    "shape_2d": np.zeros((2, 3)),
    "empty": [],
    "strings": ["a", "b", "c"],
    "numeric_strings": ["0", "0", "0"],
    "objects": np.array([object()] * 3, dtype=object),
    "none": None,
    "complex": np.array([0.5 + 1j, 0j, 0j]),
    "scalar": 0.5,
}


@pytest.fixture(scope="module")
def env():
    e = uavrelay.UavRelayEnv(overrides=ENV_OVERRIDES)
    e.reset(seed=1)
    return e


@pytest.mark.parametrize("name", sorted(BAD_ACTIONS))
def test_bad_env_actions(env, name):
    with pytest.raises(ValueError) as info:
        env.step(BAD_ACTIONS[name])
    assert "action" in str(info.value), str(info.value)
    obs, reward, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
    assert np.isfinite(reward)
    assert obs["map"].shape[-2:] == (8, 8)


def test_env_out_of_range_action_is_clipped(env):
    _, reward, _, _, _ = env.step(np.array([1e30, -1e30, 1e300]))
    assert np.isfinite(reward)


@pytest.fixture(scope="module")
def vec_env():
    v = uavrelay.VectorUavRelayEnv(num_envs=2, overrides=ENV_OVERRIDES)
    v.reset(seed=1)
    return v


BAD_VEC_ACTIONS = {
    "nan": np.array([[0.0, 0.0, 0.0], [NAN, 0.0, 0.0]]),
    "inf": np.array([[INF, 0.0, 0.0], [0.0, 0.0, 0.0]]),
    "wrong_batch": np.zeros((3, 3)),
    "wrong_width": np.zeros((2, 2)),
    "flat": np.zeros(6),
    "shape_3d": np.zeros((2, 1, 3)),
    "strings": np.full((2, 3), "a"),
    "objects": np.full((2, 3), None, dtype=object),
    "complex": np.full((2, 3), 1j),
    "none": None,
}


@pytest.mark.parametrize("name", sorted(BAD_VEC_ACTIONS))
def test_bad_vector_env_actions(vec_env, name):
    with pytest.raises(ValueError) as info:
        vec_env.step(BAD_VEC_ACTIONS[name])
    assert "action" in str(info.value), str(info.value)
    _, rewards, _, _, _ = vec_env.step(np.zeros((2, 3), np.float32))
    assert np.all(np.isfinite(rewards))


@pytest.mark.parametrize("kwargs, words", [
    ({"grid_xy": 2 ** 31 - 1}, ["grid_xy"]),        # was std::bad_alloc
    ({"grid_xy": 1000, "grid_z": 1000}, ["grid_z", "10000000"]),
    ({"grid_xy": 1}, ["grid_xy"]),
    ({"grid_z": 0}, ["grid_z"]),
    ({"refinements": 2 ** 31 - 1}, ["refinements"]),  # never ended
    ({"refinements": -1}, ["refinements"]),
    ({"sweeps": 2 ** 31 - 1}, ["sweeps"]),
    ({"num_threads": 2 ** 31 - 1}, ["num_threads"]),
    ({"objective": "nope"}, ["objective"]),
])
def test_bad_oracle_arguments(env, kwargs, words):
    with pytest.raises(ValueError) as info:
        uavrelay.best_position(env, **kwargs)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert np.isfinite(uavrelay.best_position(env, grid_xy=3, grid_z=2, refinements=0)["objective"])


@pytest.mark.parametrize("num_envs", [0, -1, 10 ** 12, "2", 2.5])
def test_bad_num_envs(num_envs):
    with pytest.raises((ValueError, TypeError)) as info:
        uavrelay.VectorUavRelayEnv(num_envs=num_envs, overrides=ENV_OVERRIDES)
    assert "num_envs" in str(info.value), str(info.value)


# -- PCA state files ------------------------------------------------------------------

def _fitted_pca():
    x = np.random.default_rng(0).normal(size=(40, 12))
    return uavrelay.IncrementalPCA(n_components=3).fit(x), x


def _fitted_compressor():
    rng = np.random.default_rng(0)
    maps = rng.normal(-90.0, 5.0, size=(12, 8, 8)).astype(np.float32)
    c = uavrelay.MapCompressor(8, n_components=3)
    c.fit_batch(maps)
    return c, maps


def _corrupt(data, how):
    data = bytearray(data)
    if how == "empty":
        return b""
    if how == "truncated_header":
        return bytes(data[:6])
    if how == "truncated":
        return bytes(data[: len(data) // 2])
    if how == "truncated_last_byte":
        return bytes(data[:-1])
    if how == "flipped_magic":
        data[0] ^= 0xFF
    elif how == "flipped_middle":
        data[len(data) // 2] ^= 0x55
    elif how == "flipped_size":
        data[12:20] = struct.pack("<q", 2 ** 62)
    elif how == "version":
        data[8:12] = struct.pack("<I", 999)
    elif how == "trailing":
        data += b"junk"
    elif how == "text":
        return b"hello, I am not a state file\n"
    return bytes(data)


CORRUPTIONS = ["empty", "truncated_header", "truncated", "truncated_last_byte", "flipped_magic",
               "flipped_middle", "flipped_size", "version", "trailing", "text"]


@pytest.mark.parametrize("how", CORRUPTIONS)
def test_corrupt_pca_state(tmp_path, how):
    pca, x = _fitted_pca()
    good = tmp_path / "good.pca"
    pca.save(str(good))
    bad = tmp_path / f"{how}.pca"
    bad.write_bytes(_corrupt(good.read_bytes(), how))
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
    bad.write_bytes(_corrupt(good.read_bytes(), how))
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


# -- training checkpoints ----------------------------------------------------------------

TINY_TRAIN = {"env.grid.cells": 8, "env.episode.steps": 5, "train.episodes": 1,
              "agent.warmup_steps": 5, "env.users.count": 3, "env.pca.warmup_maps": 10,
              "env.pca.fit_batch_maps": 10, "agent.dense": [16, 16],
              "agent.conv_channels": [2, 2, 2], "agent.batch_size": 4,
              "agent.replay_capacity": 200, "train.eval_every": 1, "train.eval_episodes": 1,
              "train.checkpoint_every": 1}


def _quick_yaml():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    return os.path.join(root, "configs", "quick.yaml")


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    out = tmp_path_factory.mktemp("bad_input_runs") / "run"
    uavrelay.train(_quick_yaml(), algo="etd3", seed=0, out=str(out), progress=False,
                   overrides=TINY_TRAIN)
    assert (out / "checkpoint.bin").is_file()
    return out


CKPT_CORRUPTIONS = ["empty", "truncated_header", "truncated", "truncated_last_byte",
                    "flipped_magic", "flipped_middle", "flipped_size", "version", "trailing",
                    "text"]


@pytest.mark.parametrize("how", CKPT_CORRUPTIONS)
def test_corrupt_checkpoint(tmp_path, tiny_run, how):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    ckpt = run / "checkpoint.bin"
    ckpt.write_bytes(_corrupt(ckpt.read_bytes(), how))
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.checkpoint_info(str(run))
    assert "checkpoint.bin" in str(info.value), str(info.value)
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.Agent.load(str(run))
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.train(_quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=dict(TINY_TRAIN, **{"train.episodes": 2}))
    # The good run still loads.
    assert uavrelay.checkpoint_info(str(tiny_run))["episodes_done"] == 1


@pytest.mark.parametrize("change, words", [
    ({"env.grid.cells": 16}, ["another configuration", "cells: 8", "cells: 16"]),
    ({"agent.dense": [8, 8]}, ["another configuration", "dense"]),
    ({"env.users.count": 4}, ["another configuration", "count"]),
])
def test_resume_with_other_settings(tmp_path, tiny_run, change, words):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    overrides = dict(TINY_TRAIN, **{"train.episodes": 2})
    overrides.update(change)
    with pytest.raises(uavrelay.Error) as info:
        uavrelay.train(_quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_resume_with_other_algorithm_and_seed(tmp_path, tiny_run):
    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    overrides = dict(TINY_TRAIN, **{"train.episodes": 2})
    with pytest.raises(uavrelay.Error, match="td3"):
        uavrelay.train(_quick_yaml(), algo="td3", seed=0, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    with pytest.raises(uavrelay.Error, match="seed"):
        uavrelay.train(_quick_yaml(), algo="etd3", seed=7, out=str(run), progress=False,
                       resume=True, overrides=overrides)
    with pytest.raises(uavrelay.Error, match="checkpoint"):
        uavrelay.train(_quick_yaml(), algo="etd3", seed=0, out=str(run), progress=False,
                       overrides=overrides)


def test_checkpoint_of_a_directory_or_missing(tmp_path):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    (tmp_path / "empty_run").mkdir()
    with pytest.raises(uavrelay.Error, match="empty_run"):
        uavrelay.checkpoint_info(str(tmp_path / "empty_run"))
    (tmp_path / "dir_run" / "checkpoint.bin").mkdir(parents=True)
    with pytest.raises(uavrelay.Error, match="checkpoint.bin"):
        uavrelay.Agent.load(str(tmp_path / "dir_run"))


@pytest.mark.parametrize("kwargs, words", [
    ({"episodes": -1}, ["episodes"]),
    ({"episodes": 0}, ["episodes"]),
    ({"algo": "nope"}, ["algo"]),
    ({"overrides": {"train.episodes": 2 ** 70}}, ["train.episodes"]),
    ({"overrides": {"agent.actor_lr": float("nan")}}, ["agent.actor_lr"]),
    ({"overrides": {"agent.batch_size": -4}}, ["agent.batch_size"]),
])
def test_bad_train_arguments(tmp_path, kwargs, words):
    if not uavrelay.HAS_RL:
        pytest.skip("built without the agents")
    args = {"algo": "etd3", "seed": 0, "out": str(tmp_path / "r"), "progress": False,
            "overrides": TINY_TRAIN}
    if "overrides" in kwargs:
        kwargs = {"overrides": dict(TINY_TRAIN, **kwargs["overrides"])}
    args.update(kwargs)
    with pytest.raises(ValueError) as info:
        uavrelay.train(_quick_yaml(), **args)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_agent_act_bad_observation(tiny_run):
    agent = uavrelay.Agent.load(str(tiny_run))
    env = agent.make_env()
    obs, _ = env.reset(seed=0)
    bad = {"map": np.full_like(obs["map"], np.nan), "vector": obs["vector"]}
    with pytest.raises(ValueError):
        agent.act(bad)
    with pytest.raises(ValueError):
        agent.act({"map": obs["map"][..., :-1], "vector": obs["vector"]})
    assert np.all(np.isfinite(agent.act(obs)))


# -- command line --------------------------------------------------------------------------

def _cli():
    venv = os.path.join(os.path.dirname(_quick_yaml()), "..", ".venv", "bin", "uavrelay")
    if os.path.exists(venv):
        return [os.path.abspath(venv)]
    return [sys.executable, "-m", "uavrelay"]


COV = ["coverage", "--terrain", "synthetic", "--cells", "8"]
OUT = ["--out", "{tmp}/a.npy"]
UAV = ["--uav", "100,100,50"]
TRAIN = ["train", "--config", "{quick}", "--algo", "etd3"]
EXP = ["experiment", "--config", "{quick}"]

# name: (arguments, exit status, words of the message)
CLI_CASES = {
    "coverage_negative_cells": (COV[:3] + ["--cells", "-4"] + UAV + OUT, 2, ["cells", "-4"]),
    "coverage_huge_cells": (COV[:3] + ["--cells", "99999999999"] + UAV + OUT, 2,
                            ["--cells", "99999999999"]),
    "coverage_word_cells": (COV[:3] + ["--cells", "many"] + UAV + OUT, 2, ["--cells", "many"]),
    "coverage_nan_uav": (COV + ["--uav", "nan,100,50"] + OUT, 2, ["uav", "nan"]),
    "coverage_short_uav": (COV + ["--uav", "100,50"] + OUT, 2, ["--uav", "100,50"]),
    "coverage_outside_uav": (COV + ["--uav", "1e30,100,50"] + OUT, 2, ["uav", "outside"]),
    "coverage_negative_size": (COV + ["--size-m", "-5"] + UAV + OUT, 2, ["size_m", "-5"]),
    "coverage_inf_power": (COV + ["--tx-power-dbm", "inf"] + UAV + OUT, 2, ["tx_power_dbm"]),
    "coverage_huge_threads": (COV + ["--threads", str(2 ** 40)] + UAV + OUT, 2, ["--threads"]),
    "coverage_bad_suffix": (COV + UAV + ["--out", "{tmp}/a.xyz"], 2, ["--out", ".xyz"]),
    "coverage_missing_terrain": (["coverage", "--terrain", "{tmp}/nope.tif", "--cells", "8"]
                                 + UAV + OUT, 1, ["nope.tif"]),
    "coverage_text_terrain": (["coverage", "--terrain", "{tmp}/text.tif", "--cells", "8"]
                              + UAV + OUT, 1, ["text.tif"]),
    "train_negative_episodes": (TRAIN + ["--episodes", "-3", "--out", "{tmp}/run"], 2,
                                ["episodes", "-3"]),
    "train_huge_episodes": (TRAIN + ["--episodes", str(2 ** 70), "--out", "{tmp}/run"], 2,
                            ["--episodes"]),
    "train_huge_seed": (TRAIN + ["--seed", str(2 ** 70), "--out", "{tmp}/run"], 2, ["--seed"]),
    "train_word_seed": (TRAIN + ["--seed", "x", "--out", "{tmp}/run"], 2, ["--seed", "'x'"]),
    "train_bad_set": (TRAIN + ["--set", "env.grid.cells=-1", "--out", "{tmp}/run"], 2,
                      ["env.grid.cells", "-1"]),
    "train_bad_set_syntax": (TRAIN + ["--set", "env.grid.cells", "--out", "{tmp}/run"], 2,
                             ["env.grid.cells", "KEY=VALUE"]),
    "train_bomb_config": (["train", "--config", "{tmp}/bomb.yaml", "--out", "{tmp}/run"], 2,
                          ["bomb.yaml"]),
    "train_directory_config": (["train", "--config", "{tmp}", "--out", "{tmp}/run"], 1,
                               ["a directory"]),
    "evaluate_negative_episodes": (["evaluate", "--run", "{tmp}", "--episodes", "-1"], 2,
                                   ["episodes", "-1"]),
    "evaluate_missing_run": (["evaluate", "--run", "{tmp}/nope"], 1, ["nope"]),
    "evaluate_corrupt_run": (["evaluate", "--run", "{tmp}/corrupt"], 1, ["checkpoint.bin"]),
    "experiment_negative_episodes": (EXP + ["--episodes", "-2", "--seeds", "0", "--out",
                                            "{tmp}/exp"], 2, ["episodes", "-2"]),
    "experiment_reversed_seeds": (EXP + ["--seeds", "9-0", "--out", "{tmp}/exp"], 2,
                                  ["seeds", "9-0"]),
    "experiment_huge_seeds": (EXP + ["--seeds", "0-999999999999", "--out", "{tmp}/exp"], 2,
                              ["seeds", "0-999999999999"]),
    "experiment_negative_workers": (EXP + ["--seeds", "0", "--workers", "-1", "--out",
                                           "{tmp}/exp"], 2, ["workers", "-1"]),
    "experiment_bad_algo": (EXP + ["--seeds", "0", "--algos", "nope", "--out", "{tmp}/exp"], 2,
                            ["nope"]),
    "config_deep_set": (["config", "--set", "env.grid.cells=" + "[" * 5000], 2,
                        ["env.grid.cells"]),
}


def _cli_files(tmp_path):
    (tmp_path / "bomb.yaml").write_text(_billion_laughs())
    (tmp_path / "text.tif").write_text("not a raster\n")
    (tmp_path / "corrupt").mkdir()
    (tmp_path / "corrupt" / "checkpoint.bin").write_bytes(b"UAVRCKPT\x01\x00\x00\x00junk")


def _check_cli_result(tmp_path, name, status, stderr):
    _, expected, words = CLI_CASES[name]
    assert status == expected, (status, stderr)
    assert "Traceback" not in stderr, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    for word in words:
        assert word in lines[0], stderr
    assert not list(tmp_path.glob("a.*")), "output written despite the error"
    assert not (tmp_path / "exp").exists() or not list((tmp_path / "exp").rglob("*.bin"))


@pytest.mark.parametrize("name", sorted(CLI_CASES))
def test_cli_bad_arguments(tmp_path, capsys, name):
    """In-process (uavrelay.cli.main, what the program runs): fast."""
    from uavrelay import cli

    if name.startswith(("train", "evaluate", "experiment")) and not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    _cli_files(tmp_path)
    args = [a.format(tmp=tmp_path, quick=_quick_yaml()) for a in CLI_CASES[name][0]]
    status = cli.main(args)
    _check_cli_result(tmp_path, name, status, capsys.readouterr().err)


@pytest.mark.parametrize("name", ["coverage_huge_cells", "experiment_huge_seeds",
                                  "evaluate_corrupt_run", "train_bomb_config"])
def test_cli_program_bad_arguments(tmp_path, name):
    """The installed program itself: exit status, one line, no traceback."""
    if name.startswith(("train", "evaluate", "experiment")) and not uavrelay.HAS_RL:
        pytest.skip("built without the agents (UAVRELAY_BUILD_RL=OFF)")
    _cli_files(tmp_path)
    args = [a.format(tmp=tmp_path, quick=_quick_yaml()) for a in CLI_CASES[name][0]]
    # The program runs the package under test (not a possibly older install).
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(uavrelay.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [package_root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    r = subprocess.run(_cli() + args, capture_output=True, text=True, timeout=60, env=env)
    _check_cli_result(tmp_path, name, r.returncode, r.stderr)


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
@pytest.mark.parametrize("content, message", [
    (None, "no episodes.csv"),
    (b"", "not an episodes file"),
    (b"a,b\n1,2\n", "not an episodes file: columns"),
    (b"\xff\xfe\x00junk\n\x00\x01", "not an episodes file"),
])
def test_read_history_of_a_folder_that_is_not_a_run(tmp_path, content, message):
    if content is not None:
        (tmp_path / "episodes.csv").write_bytes(content)
    with pytest.raises(uavrelay.Error, match=message):
        uavrelay.read_history(tmp_path)
