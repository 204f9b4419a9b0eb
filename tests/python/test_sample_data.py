"""The Jacksboro sample DEM (matplotlib's) written as a GeoTIFF and loaded."""
import numpy as np
import pytest

import uavrelay
from uavrelay import sample_data

pytest.importorskip("osgeo.gdal")


def test_jacksboro_loads_as_utm_terrain(tmp_path):
    path = sample_data.write_jacksboro_geotiff(tmp_path / "jacksboro.tif")
    t = uavrelay.Terrain.from_file(str(path), size_m=28000, cells=48)
    assert t.shape == (48, 48)
    assert "UTM zone 16N" in t.crs_wkt
    raw = np.load(sample_data.jacksboro_npz_path())["elevation"]
    assert raw.min() - 1 <= t.elevation.min() and t.elevation.max() <= raw.max() + 1
    assert t.elevation.std() > 50  # real relief, not a flat fill
    cmap = uavrelay.coverage_map(t, uavrelay.RadioModel(), (14000, 14000, 120))
    assert np.isfinite(cmap).all()
    centred = uavrelay.Terrain.from_file(str(path), size_m=10000, cells=16,
                                         center=sample_data.JACKSBORO_CENTER_LONLAT)
    assert centred.shape == (16, 16)
