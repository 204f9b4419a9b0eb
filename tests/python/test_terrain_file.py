"""Tests of uavrelay.Terrain.from_file and uavrelay.write_geotiff.

Mirrors tests/cpp/terrain/terrain_file_test.cpp and raster_writer_test.cpp: rasters
are written with GDAL's Python bindings (python3-gdal) into tmp_path, in a
projected CRS (EPSG:32629 plane, which bilinear resampling must reproduce), a
geographic CRS (EPSG:4326, warped to the local UTM zone), with nodata holes,
as an SRTM-like int16 tile, and as forest class maps; broken inputs raise
uavrelay.Error (I/O and data faults) or ValueError (bad options).
"""
import math

import numpy as np
import pytest

import uavrelay

gdal = pytest.importorskip("osgeo.gdal")
osr = pytest.importorskip("osgeo.osr")
gdal.UseExceptions()

X0, Y0 = 500000.0, 4500000.0  # south-west corner of the projected raster


def plane(x, y):
    """z = 100 + 0.01 (x - X0) + 0.02 (y - Y0), metres."""
    return 100.0 + 0.01 * (x - X0) + 0.02 * (y - Y0)


def geo_plane(lon, lat):
    """z = 1000 (lon - 9) + 2000 (lat - 45), metres."""
    return 1000.0 * (lon - 9.0) + 2000.0 * (lat - 45.0)


def srs(epsg):
    s = osr.SpatialReference()
    s.ImportFromEPSG(epsg)
    s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return s


def transform(from_epsg, to_epsg, x, y):
    ct = osr.CoordinateTransformation(srs(from_epsg), srs(to_epsg))
    out = ct.TransformPoint(x, y)
    return out[0], out[1]


def write_raster(path, values, geotransform, epsg=None, nodata=None,
                 dtype=gdal.GDT_Float32):
    """Writes a (bands, rows, cols) or (rows, cols) array as a GeoTIFF."""
    values = np.asarray(values)
    if values.ndim == 2:
        values = values[np.newaxis]
    bands, rows, cols = values.shape
    ds = gdal.GetDriverByName("GTiff").Create(str(path), cols, rows, bands,
                                              dtype)
    ds.SetGeoTransform(geotransform)
    if epsg is not None:
        ds.SetProjection(srs(epsg).ExportToWkt())
    for b in range(bands):
        band = ds.GetRasterBand(b + 1)
        if nodata is not None:
            band.SetNoDataValue(nodata)
        band.WriteArray(values[b])
    ds.FlushCache()
    ds = None
    return str(path)


def pixel_centres(geotransform, rows, cols):
    gt = geotransform
    x = gt[0] + (np.arange(cols) + 0.5) * gt[1]
    y = gt[3] + (np.arange(rows) + 0.5) * gt[5]
    return np.meshgrid(x, y)


PROJECTED_GT = (X0, 30.0, 0.0, Y0 + 12000.0, 0.0, -30.0)  # 400 x 400, 12 km
GEOGRAPHIC_GT = (9.0, 0.5 / 600, 0.0, 45.5, 0.0, -0.5 / 600)  # 600 x 600


@pytest.fixture
def plane_tif(tmp_path):
    x, y = pixel_centres(PROJECTED_GT, 400, 400)
    return write_raster(tmp_path / "plane.tif", plane(x, y), PROJECTED_GT,
                        epsg=32629)


@pytest.fixture
def geographic_tif(tmp_path):
    lon, lat = pixel_centres(GEOGRAPHIC_GT, 600, 600)
    return write_raster(tmp_path / "geo.tif", geo_plane(lon, lat),
                        GEOGRAPHIC_GT, epsg=4326)


def cell_centres(terrain):
    """Projected (x, y) of every cell centre, row 0 north."""
    ox, oy = terrain.origin
    n = terrain.cells
    c = (np.arange(n) + 0.5) * terrain.cell_size_m
    return np.meshgrid(ox + c, oy - c)


def same_crs(wkt, epsg):
    s = osr.SpatialReference()
    s.ImportFromWkt(wkt)
    return bool(s.IsSame(srs(epsg)))


# ---- projected CRS -------------------------------------------------------


def test_projected_plane_is_reproduced(plane_tif):
    t = uavrelay.Terrain.from_file(plane_tif, size_m=6000.0, cells=60)
    assert t.shape == (60, 60)
    assert t.cell_size_m == pytest.approx(100.0)
    assert t.size_m == pytest.approx(6000.0)
    assert t.elevation.dtype == np.float32
    assert t.elevation.shape == (60, 60)
    assert t.forest.dtype == np.bool_ and not t.forest.any()
    assert same_crs(t.crs_wkt, 32629)
    # Default centre: the raster's centre; origin is the north-west corner.
    assert t.origin == pytest.approx((X0 + 3000.0, Y0 + 9000.0))
    x, y = cell_centres(t)
    np.testing.assert_allclose(t.elevation, plane(x, y), atol=0.02)
    assert t.elevation[0, 30] > t.elevation[-1, 30]  # row 0 is north


def test_projected_centre_in_crs_units_and_lonlat(plane_tif):
    t = uavrelay.Terrain.from_file(plane_tif, size_m=2000.0, cells=20,
                                   center=(X0 + 3000.0, Y0 + 8000.0),
                                   center_is_lonlat=False)
    assert t.origin == pytest.approx((X0 + 2000.0, Y0 + 9000.0))
    lon, lat = transform(32629, 4326, X0 + 3000.0, Y0 + 8000.0)
    u = uavrelay.Terrain.from_file(plane_tif, size_m=2000.0, cells=20,
                                   center=(lon, lat))
    assert u.origin == pytest.approx((X0 + 2000.0, Y0 + 9000.0), abs=1e-3)
    np.testing.assert_allclose(u.elevation, t.elevation, atol=1e-3)


# ---- geographic CRS ------------------------------------------------------


def test_geographic_raster_is_warped_to_utm(geographic_tif):
    t = uavrelay.Terrain.from_file(geographic_tif, size_m=20000.0, cells=64)
    assert "UTM" in t.crs_wkt
    assert same_crs(t.crs_wkt, 32632)  # 9.25 E, northern hemisphere
    cx, cy = transform(4326, 32632, 9.25, 45.25)
    assert t.origin == pytest.approx((cx - 10000.0, cy + 10000.0), abs=1e-3)
    centre = t.elevation[31:33, 31:33].mean()
    assert centre == pytest.approx(geo_plane(9.25, 45.25), abs=1.0)
    x, y = cell_centres(t)
    ct = osr.CoordinateTransformation(srs(32632), srs(4326))
    points = ct.TransformPoints(np.column_stack([x.ravel(), y.ravel()]).tolist())
    lonlat = np.asarray(points)[:, :2]
    expected = geo_plane(lonlat[:, 0], lonlat[:, 1]).reshape(64, 64)
    np.testing.assert_allclose(t.elevation, expected, atol=0.5)


def test_geographic_raster_with_lonlat_centre(geographic_tif):
    t = uavrelay.Terrain.from_file(geographic_tif, size_m=10000.0, cells=32,
                                   center=(9.1, 45.4))
    assert same_crs(t.crs_wkt, 32632)
    assert t.elevation[15:17, 15:17].mean() == pytest.approx(
        geo_plane(9.1, 45.4), abs=1.0)


def test_southern_hemisphere_uses_south_zone(tmp_path):
    gt = (-70.5, 0.5 / 600, 0.0, -33.0, 0.0, -0.5 / 600)
    path = write_raster(tmp_path / "south.tif", np.full((600, 600), 500.0),
                        gt, epsg=4326)
    t = uavrelay.Terrain.from_file(path, size_m=5000.0, cells=16)
    assert same_crs(t.crs_wkt, 32719)
    np.testing.assert_allclose(t.elevation, 500.0, atol=1e-3)


# ---- nodata and SRTM-like tiles -----------------------------------------


def test_nodata_holes_are_filled(tmp_path):
    x, y = pixel_centres(PROJECTED_GT, 400, 400)
    z = plane(x, y)
    z[150:250, 150:250] = -9999.0
    z[::37, ::41] = -9999.0
    path = write_raster(tmp_path / "holes.tif", z, PROJECTED_GT, epsg=32629,
                        nodata=-9999.0)
    t = uavrelay.Terrain.from_file(path, size_m=9000.0, cells=90)
    assert np.isfinite(t.elevation).all()
    lo = plane(X0 + 1500.0, Y0 + 1500.0)
    hi = plane(X0 + 10500.0, Y0 + 10500.0)
    assert t.elevation.min() >= lo - 1.0
    assert t.elevation.max() <= hi + 1.0
    cx, cy = cell_centres(t)
    assert t.elevation[5, 5] == pytest.approx(plane(cx[5, 5], cy[5, 5]),
                                              abs=0.05)


def test_window_without_valid_data_is_an_error(tmp_path):
    x, y = pixel_centres(PROJECTED_GT, 400, 400)
    z = plane(x, y)
    z[:200, :200] = -9999.0
    path = write_raster(tmp_path / "void.tif", z, PROJECTED_GT, epsg=32629,
                        nodata=-9999.0)
    with pytest.raises(uavrelay.Error, match="no valid elevation data"):
        uavrelay.Terrain.from_file(path, size_m=2000.0, cells=10,
                                   center=(X0 + 2000.0, Y0 + 10000.0),
                                   center_is_lonlat=False)


def test_srtm_like_int16_tile(tmp_path):
    step = 1.0 / 1200  # 3 arc-second posts
    gt = (9.0 - step / 2, step, 0.0, 45.5 + step / 2, 0.0, -step)
    lon, lat = pixel_centres(gt, 601, 601)
    z = np.round(200.0 + 150.0 * np.sin(lon * 20.0) * np.cos(lat * 15.0))
    z = z.astype(np.int16)
    z[281:320, 291:330] = -32768  # a lake
    rows, cols = np.indices(z.shape)
    z[(rows * 7 + cols) % 97 == 0] = -32768  # scattered voids
    path = write_raster(tmp_path / "N45E009.tif", z, gt, epsg=4326,
                        nodata=-32768, dtype=gdal.GDT_Int16)
    t = uavrelay.Terrain.from_file(path, size_m=20000.0, cells=100)
    assert "UTM" in t.crs_wkt
    assert np.isfinite(t.elevation).all()
    assert t.elevation.min() >= 49.0
    assert t.elevation.max() <= 351.0


def test_band_selection(tmp_path):
    x, y = pixel_centres(PROJECTED_GT, 400, 400)
    z = plane(x, y)
    path = write_raster(tmp_path / "bands.tif", np.stack([z, z + 1000.0]),
                        PROJECTED_GT, epsg=32629)
    t = uavrelay.Terrain.from_file(path, size_m=3000.0, cells=10, band=2)
    cx, cy = cell_centres(t)
    np.testing.assert_allclose(t.elevation, plane(cx, cy) + 1000.0,
                               atol=0.05)
    with pytest.raises(ValueError, match="band"):
        uavrelay.Terrain.from_file(path, size_m=3000.0, cells=10, band=3)


# ---- errors --------------------------------------------------------------


def test_raster_without_crs_is_an_error(tmp_path):
    path = write_raster(tmp_path / "nocrs.tif", np.zeros((50, 50)),
                        PROJECTED_GT)
    with pytest.raises(uavrelay.Error,
                       match="no coordinate reference system"):
        uavrelay.Terrain.from_file(path)


def test_unreadable_files_are_errors(tmp_path, plane_tif):
    missing = tmp_path / "missing.tif"
    with pytest.raises(uavrelay.Error, match="cannot open"):
        uavrelay.Terrain.from_file(str(missing))
    text = tmp_path / "notes.txt"
    text.write_text("this is not a raster\n")
    with pytest.raises(uavrelay.Error, match="notes.txt"):
        uavrelay.Terrain.from_file(str(text))
    data = open(plane_tif, "rb").read()
    for keep in (200, len(data) // 2):
        cut = tmp_path / f"cut{keep}.tif"
        cut.write_bytes(data[:keep])
        with pytest.raises(uavrelay.Error, match=f"cut{keep}.tif"):
            uavrelay.Terrain.from_file(str(cut), size_m=11000.0, cells=50)


def test_window_outside_the_raster_is_an_error(plane_tif):
    with pytest.raises(uavrelay.Error, match="outside"):
        uavrelay.Terrain.from_file(plane_tif, size_m=5000.0,
                                   center=(X0 + 100000.0, Y0),
                                   center_is_lonlat=False)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(cells=1), "cells: must be >= 2, got 1"),
    (dict(size_m=0.0), "size_m"),
    (dict(size_m=math.nan), "size_m"),
    (dict(forest_resampling="bilinear"), "forest_resampling"),
    (dict(band=0), "band: must be >= 1, got 0"),
    (dict(center=(math.nan, 45.0)), r"center\[0\]"),
    (dict(center=(9.0, 95.0)), "latitude"),
])
def test_invalid_options_are_value_errors(plane_tif, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        uavrelay.Terrain.from_file(plane_tif, **kwargs)


# ---- forest --------------------------------------------------------------


def stripe_class(col):
    """Forest classes in vertical stripes of 50 source pixels: 0, 1, 2, ..."""
    return (col // 50) % 3


@pytest.fixture
def forest_tif(tmp_path):
    cols = np.broadcast_to(np.arange(400), (400, 400))
    return write_raster(tmp_path / "forest.tif", stripe_class(cols),
                        PROJECTED_GT, epsg=32629, dtype=gdal.GDT_Byte)


def check_forest(t, is_forest):
    """Compares cells whose centre is > 100 m from a stripe boundary."""
    x, _ = cell_centres(t)
    source_col = (x - X0) / 30.0
    to_boundary = np.abs(source_col / 50.0 - np.round(source_col / 50.0))
    inside = to_boundary * 1500.0 >= 100.0
    expected = is_forest(stripe_class(source_col.astype(int)))
    assert inside.sum() > 100 * 120
    np.testing.assert_array_equal(t.forest[inside], expected[inside])


def test_forest_classes(plane_tif, forest_tif):
    t = uavrelay.Terrain.from_file(plane_tif, forest_path=forest_tif,
                                   size_m=12000.0, cells=120,
                                   forest_classes=(1,))
    check_forest(t, lambda c: c == 1)


def test_empty_forest_classes_mean_non_zero(plane_tif, forest_tif):
    t = uavrelay.Terrain.from_file(plane_tif, forest_path=forest_tif,
                                   size_m=12000.0, cells=120,
                                   forest_classes=())
    check_forest(t, lambda c: c != 0)


def test_forest_nearest_resampling(plane_tif, forest_tif):
    t = uavrelay.Terrain.from_file(plane_tif, forest_path=forest_tif,
                                   size_m=12000.0, cells=120,
                                   forest_classes=(0, 2),
                                   forest_resampling="nearest")
    check_forest(t, lambda c: c != 1)


def test_forest_errors_name_forest_path(tmp_path, plane_tif):
    with pytest.raises(uavrelay.Error, match="^forest_path: cannot open"):
        uavrelay.Terrain.from_file(plane_tif,
                                   forest_path=str(tmp_path / "none.tif"))
    no_crs = write_raster(tmp_path / "forest_nocrs.tif",
                          np.ones((400, 400)), PROJECTED_GT,
                          dtype=gdal.GDT_Byte)
    with pytest.raises(uavrelay.Error,
                       match="forest_path.*no coordinate reference system"):
        uavrelay.Terrain.from_file(plane_tif, forest_path=no_crs)


# ---- write_geotiff -------------------------------------------------------


def test_write_geotiff_round_trip(tmp_path, plane_tif):
    t = uavrelay.Terrain.from_file(plane_tif, size_m=3200.0, cells=32)
    values = (np.arange(32 * 32, dtype=np.float32).reshape(32, 32) * 0.5
              - 100.0)
    path = tmp_path / "coverage.tif"
    uavrelay.write_geotiff(str(path), values, t,
                           description="received power (dBm)")
    assert path.exists()
    assert not (tmp_path / "coverage.tif.tmp").exists()
    ds = gdal.Open(str(path))
    assert ds.GetDriver().ShortName == "GTiff"
    assert (ds.RasterXSize, ds.RasterYSize, ds.RasterCount) == (32, 32, 1)
    band = ds.GetRasterBand(1)
    assert band.DataType == gdal.GDT_Float32
    assert band.GetDescription() == "received power (dBm)"
    assert ds.GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE") == "DEFLATE"
    np.testing.assert_array_equal(band.ReadAsArray(), values)
    ox, oy = t.origin
    assert ds.GetGeoTransform() == pytest.approx((ox, 100.0, 0.0, oy, 0.0,
                                                  -100.0))
    assert srs(32629).IsSame(ds.GetSpatialRef())


def test_write_geotiff_without_georeference(tmp_path):
    t = uavrelay.Terrain.from_array(np.zeros((16, 16), np.float32),
                                    cell_size_m=50.0)
    assert t.origin is None
    assert t.crs_wkt == ""
    path = tmp_path / "local.tif"
    uavrelay.write_geotiff(str(path), np.ones((16, 16), np.float32), t)
    ds = gdal.Open(str(path))
    assert ds.GetGeoTransform() == pytest.approx((0.0, 50.0, 0.0, 800.0, 0.0,
                                                  -50.0))
    assert ds.GetSpatialRef() is None


def test_write_geotiff_errors(tmp_path, plane_tif):
    t = uavrelay.Terrain.from_file(plane_tif, size_m=3200.0, cells=32)
    with pytest.raises(ValueError, match="values"):
        uavrelay.write_geotiff(str(tmp_path / "wrong.tif"),
                               np.zeros((10, 10), np.float32), t)
    unwritable = tmp_path / "no_such_dir" / "out.tif"
    with pytest.raises(uavrelay.Error, match="no_such_dir"):
        uavrelay.write_geotiff(str(unwritable), np.zeros((32, 32), np.float32),
                               t)
    assert not unwritable.exists()


def test_from_file_reads_back_write_geotiff(tmp_path, plane_tif):
    t = uavrelay.Terrain.from_file(plane_tif, size_m=3200.0, cells=32)
    path = tmp_path / "dem.tif"
    uavrelay.write_geotiff(str(path), t.elevation, t,
                           description="elevation (m)")
    u = uavrelay.Terrain.from_file(str(path), size_m=3200.0, cells=32)
    assert u.origin == pytest.approx(t.origin)
    assert same_crs(u.crs_wkt, 32629)
    np.testing.assert_allclose(u.elevation, t.elevation, atol=1e-3)
