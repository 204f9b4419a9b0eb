"""Bad rasters, terrain arrays and Terrain.from_file arguments raise
uavrelay.Error or ValueError naming the problem; no raster crashes the
reader or allocates what its header claims before it is checked.

The errors are those of docs/usage.md, "Python API"."""
import struct

import numpy as np
import pytest

import uavrelay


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
