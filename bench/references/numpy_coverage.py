"""NumPy references of ``uavrelay.coverage_map`` (bench/ only).

Written from the radio model (docs/model.md, cpp/include/uavrelay/
radio.hpp, diffraction.hpp), diffraction "none" and "single" (J(v) at the
intermediate profile point of largest v), in two ways:

* ``coverage_map_numpy_vectorised``: the map as a NumPy expert writes it for
  speed, vectorised over all cells and profile points at once. It is the
  baseline of the speed-ups and targets of docs/performance.md.
* ``coverage_map_numpy``: the per-cell loop a typical user writes (a Python
  loop over the G^2 cells, each profile vectorised). A second, slower
  reference: its time is a dozen NumPy calls per cell, not the profile work.

Both take the SAME sample points as the library: ceil(d / cell - 1e-9)
segments per cell, the intermediate points k = 1 .. m - 1 at t = k / m,
bilinear ground between cell centres as ``ground_at`` (Terrain::GroundAt),
Earth bulge d1 d2 / (2 k a), the straight line tx -> rx,
v = e sqrt(2/lambda (1/d1 + 1/d2)), J(max v), eq. 4 path loss on the 3-D
distance clamped to >= 1 m, forest loss. bench/parts/coverage_vs_numpy.py checks
uavrelay against both to 1e-3 dB. The vectorised one is in
bench/references/numpy_coverage_vectorised.py (how it is written, and the
formulations measured, in its docstring).

Frame: row i of the grid is y = (i + 0.5) * cell, column j is x = (j + 0.5) * cell;
elevation[i, j] is the ground height of that cell centre (metres a.s.l.).
"""
from __future__ import annotations

import math

import numpy as np

EARTH_RADIUS_M = 6371.0e3
SPEED_OF_LIGHT = 299792458.0


def ground_at(elevation, cell_size_m, x, y):
    """Bilinear ground height at (x, y) (scalars or arrays), as Terrain::GroundAt.

    Interpolates between the four nearest cell centres ((j + 0.5) * cell);
    points outside the outermost centres are clamped to them.
    """
    g = elevation.shape[0]
    u = np.clip(np.asarray(x, dtype=np.float64) / cell_size_m - 0.5, 0.0, g - 1)
    v = np.clip(np.asarray(y, dtype=np.float64) / cell_size_m - 0.5, 0.0, g - 1)
    j = np.minimum(u.astype(np.int64), g - 2)
    i = np.minimum(v.astype(np.int64), g - 2)
    fu = u - j
    fv = v - i
    z00 = elevation[i, j].astype(np.float64)
    z01 = elevation[i, j + 1].astype(np.float64)
    z10 = elevation[i + 1, j].astype(np.float64)
    z11 = elevation[i + 1, j + 1].astype(np.float64)
    top = z00 + fu * (z01 - z00)
    bottom = z10 + fu * (z11 - z10)
    return top + fv * (bottom - top)


def knife_edge_loss_db(v):
    """J(v) of ITU-R P.526 eq. 31 (dB, >= 0); 0 for v <= -0.78."""
    if not v > -0.78:
        return 0.0
    t = v - 0.1
    return 6.9 + 20.0 * math.log10(math.sqrt(t * t + 1.0) + t)


def coverage_map_numpy(elevation, forest, cell_size_m, uav_xyz,
                       tx_power_dbm=36.98, rx_height_m=1.5, carrier_hz=2.0e9,
                       diffraction="single", earth_k=4.0 / 3.0,
                       forest_loss_db=5.0, canopy_height_m=20.0):
    """Received power (dBm, float32 (G, G)) at every cell centre from one UAV.

    elevation: (G, G) ground heights (m); forest: (G, G) bool (or None);
    uav_xyz: (x, y, z) with z above the ground under the UAV. Path loss is
    eq. 4 (UAV -> user link).
    """
    if diffraction not in ("none", "single"):
        raise ValueError(f"diffraction: 'none' or 'single', got {diffraction!r}")
    elevation = np.asarray(elevation)
    g = elevation.shape[0]
    if forest is None:
        forest = np.zeros((g, g), dtype=bool)
    forest = np.asarray(forest, dtype=bool)
    cell = float(cell_size_m)
    tx_x, tx_y, tx_z = (float(c) for c in uav_xyz)
    tx_abs = float(ground_at(elevation, cell, tx_x, tx_y)) + tx_z
    wavelength = SPEED_OF_LIGHT / carrier_hz
    log10_fc = math.log10(carrier_hz)
    inv_2ka = 1.0 / (2.0 * earth_k * EARTH_RADIUS_M)
    forest_db = forest_loss_db if rx_height_m < canopy_height_m else 0.0

    out = np.empty((g, g), dtype=np.float32)
    for i in range(g):
        for j in range(g):
            rx_x = (j + 0.5) * cell
            rx_y = (i + 0.5) * cell
            rx_abs = float(ground_at(elevation, cell, rx_x, rx_y)) + rx_height_m
            dx = rx_x - tx_x
            dy = rx_y - tx_y
            d = math.sqrt(dx * dx + dy * dy)

            loss_db = 0.0
            if diffraction == "single":
                m = max(1, math.ceil(d / cell - 1e-9))
                if m >= 2:
                    t = np.arange(1, m) / m
                    d1 = t * d
                    d2 = d - d1
                    terrain = ground_at(elevation, cell, tx_x + t * dx, tx_y + t * dy)
                    terrain = terrain + d1 * d2 * inv_2ka  # Earth bulge
                    line = tx_abs + (rx_abs - tx_abs) * t  # straight line tx -> rx
                    e = terrain - line
                    v = e * np.sqrt(2.0 / wavelength * (1.0 / d1 + 1.0 / d2))
                    loss_db = knife_edge_loss_db(float(v.max()))

            dz = rx_abs - tx_abs
            d3 = max(math.sqrt(d * d + dz * dz), 1.0)
            path_loss = -(21.3 * math.log10(d3) + 21.3 * log10_fc - 157.2)
            f = forest_db if forest[i, j] else 0.0
            out[i, j] = tx_power_dbm + path_loss - loss_db - f
    return out


def knife_edge_loss_db_array(v):
    """knife_edge_loss_db over an array (float64): 0 where v <= -0.78 (or NaN)."""
    v = np.asarray(v, dtype=np.float64)
    out = np.zeros_like(v)
    on = v > -0.78
    t = v[on] - 0.1
    out[on] = 6.9 + 20.0 * np.log10(np.sqrt(t * t + 1.0) + t)
    return out
