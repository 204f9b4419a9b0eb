"""A real DEM without downloads: matplotlib's Jacksboro fault sample.

Debian's python3-matplotlib ships ``jacksboro_fault_dem.npz``: a 344 x 403
int16 elevation grid (metres) on a 3 arc-second (~75 m x 93 m) geographic
grid over the Jacksboro fault, Tennessee (84.41-84.08 W, 36.45-36.73 N),
from the USGS. ``write_jacksboro_geotiff`` writes it as a GeoTIFF in
EPSG:4326 so that ``Terrain.from_file`` (and ``uavrelay coverage --terrain``)
can load it like any DEM, warped to UTM zone 16N.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

JACKSBORO_CENTER_LONLAT = (-84.2458, 36.5896)


def jacksboro_npz_path() -> Path:
    import matplotlib

    path = Path(matplotlib.get_data_path()) / "sample_data" / "jacksboro_fault_dem.npz"
    if not path.exists():
        raise FileNotFoundError(f"matplotlib's sample DEM is missing: {path}")
    return path


def write_jacksboro_geotiff(path) -> Path:
    """Write the Jacksboro DEM to ``path`` (GeoTIFF, EPSG:4326); returns it."""
    from osgeo import gdal, osr

    data = np.load(jacksboro_npz_path())
    elevation = data["elevation"]
    west, east = float(data["xmin"]), float(data["xmax"])
    north = max(float(data["ymin"]), float(data["ymax"]))  # stored swapped
    dx, dy = float(data["dx"]), float(data["dy"])
    rows, cols = elevation.shape
    if abs(west + cols * dx - east) > 2 * dx:
        raise ValueError("unexpected layout of jacksboro_fault_dem.npz")
    path = Path(path)
    driver = gdal.GetDriverByName("GTiff")
    ds = driver.Create(str(path), cols, rows, 1, gdal.GDT_Int16)
    ds.SetGeoTransform((west, dx, 0.0, north, 0.0, -dy))
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    ds.SetProjection(srs.ExportToWkt())
    ds.GetRasterBand(1).WriteArray(elevation)
    ds.FlushCache()
    ds = None
    return path
