"""How far cheap shared obstacle choices are from the exact `single` map (a
study for a coverage algorithm that shares work between cells; not part of
`make bench`).

The exact model (docs/model.md) takes, for every cell, J(v) of the largest
Fresnel parameter v over the cell's own profile (ceil(d / cell) segments,
its intermediate points). An O(G^2) radial sweep outward from the UAV can
carry one quantity from cell to cell along a ray: the obstacle of largest
elevation angle seen from the UAV, (h - h_tx) / d1. This study computes, per
cell, J(v) of (A) that obstacle alone and (B) that obstacle or one of the K
profile points next to the receiver (which a sweep would still sample per
cell), and prints the distribution of |exact - approximation| in dB.

    .venv/bin/python bench/studies/shared_obstacle_study.py [--cells 64] [--k 0,2,4,8]
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # bench/
from references.numpy_coverage import EARTH_RADIUS_M, SPEED_OF_LIGHT, ground_at  # noqa: E402
from references.numpy_coverage import knife_edge_loss_db  # noqa: E402

import uavrelay  # noqa: E402

# The scenario of bench/cpp/coverage_bench.cpp and bench/parts/coverage_vs_numpy.py.
SIZE_M, SEED, RELIEF_M, FOREST = 28000.0, 1, 300.0, 0.3
UAV = (9000.0, 15000.0, 120.0)


def errors(cells: int, ks, uav=UAV) -> dict:
    """{K: |exact - approximation| in dB per cell with at least one profile point}."""
    terrain = uavrelay.Terrain.synthetic(SIZE_M, cells, SEED, RELIEF_M, FOREST)
    elev = np.asarray(terrain.elevation, dtype=np.float64)
    cell = SIZE_M / cells
    wavelength = SPEED_OF_LIGHT / 2.0e9
    inv_2ka = 1.0 / (2.0 * (4.0 / 3.0) * EARTH_RADIUS_M)
    tx, ty, tz = uav
    hts = float(ground_at(elev, cell, tx, ty)) + tz
    out = {k: [] for k in ks}
    for i in range(cells):
        for j in range(cells):
            rx, ry = (j + 0.5) * cell, (i + 0.5) * cell
            hrs = float(ground_at(elev, cell, rx, ry)) + 1.5
            dx, dy = rx - tx, ry - ty
            d = math.hypot(dx, dy)
            m = max(1, math.ceil(d / cell - 1e-9))
            if m < 2:
                continue
            t = np.arange(1, m) / m
            d1 = t * d
            d2 = d - d1
            h = ground_at(elev, cell, tx + t * dx, ty + t * dy) + d1 * d2 * inv_2ka
            v = (h - (hts + (hrs - hts) * t)) * np.sqrt(2.0 / wavelength * (1 / d1 + 1 / d2))
            exact = knife_edge_loss_db(float(v.max()))
            horizon = int(np.argmax((h - hts) / d1))
            for k in ks:
                candidates = [horizon] + list(range(max(0, len(v) - k), len(v)))
                out[k].append(abs(exact - knife_edge_loss_db(float(v[candidates].max()))))
    return {k: np.array(x) for k, x in out.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cells", type=int, default=64)
    parser.add_argument("--k", default="0,2,4,8",
                        help="numbers of profile points next to the receiver, comma-separated")
    args = parser.parse_args(argv)
    ks = [int(k) for k in args.k.split(",")]
    for k, x in errors(args.cells, ks).items():
        print(f"cells {args.cells}, K = {k}: {len(x)} cells; |exact - approximation| (dB): "
              f"median {np.median(x):.3f}, 95th percentile {np.percentile(x, 95):.2f}, "
              f"99th {np.percentile(x, 99):.2f}, max {x.max():.2f}; "
              f"{100 * np.mean(x > 1.0):.1f} % of the cells above 1 dB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
