"""The coverage map of one relay UAV over terrain (eqs. 1-4, 6 and 8 of the paper).

    python examples/python/coverage_map.py --out coverage.png
    python examples/python/coverage_map.py --cells 128 --uav 9000,14000,200 --diffraction deygout
    python examples/python/coverage_map.py --dem dem.tif --forest forest.tif --out map.png

Builds the terrain (seeded synthetic terrain, or a DEM any GDAL driver opens),
the radio model (path loss of eqs. 3-4, ITU-R P.526 knife-edge diffraction,
5 dB forest loss), computes the received power at every ground cell for the
relay at --uav, prints the coverage summary, and writes the map over a
hillshade of the terrain as a PNG (or the float32 array as .npy).
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

import uavrelay
from uavrelay.plotting import save_coverage_png


def xyz(text):
    """'X,Y,Z' in metres (Z above ground) as a tuple of 3 floats."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}")
    return values


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dem", help="a DEM raster (GDAL); synthetic terrain without it")
    parser.add_argument("--forest", help="a forest raster for the DEM (class 1 = forest)")
    parser.add_argument("--cells", type=int, default=64, help="cells per side (default 64)")
    parser.add_argument("--size-m", type=float, default=28000.0,
                        help="side of the area in metres (default 28000, Table 2)")
    parser.add_argument("--seed", type=int, default=0, help="synthetic terrain seed")
    parser.add_argument("--uav", type=xyz, default=None,
                        help="relay position X,Y,Z (m, Z above ground); default: centre, 120 m")
    parser.add_argument("--diffraction", default="bullington",
                        choices=uavrelay.DIFFRACTION_METHODS)
    parser.add_argument("--carrier-hz", type=float, default=2.0e9)
    parser.add_argument("--tx-power-dbm", type=float, default=36.98)
    parser.add_argument("--threshold-dbm", type=float, default=-90.0,
                        help="receiver sensitivity for the covered fraction")
    parser.add_argument("--out", default="coverage.png", help="output .png or .npy")
    args = parser.parse_args(argv)
    if not args.out.endswith((".png", ".npy")):
        parser.error(f"--out: must end in .png or .npy, got {args.out!r}")

    try:
        if args.dem:
            terrain = uavrelay.Terrain.from_file(args.dem, forest_path=args.forest,
                                                 size_m=args.size_m, cells=args.cells)
        else:
            terrain = uavrelay.Terrain.synthetic(size_m=args.size_m, cells=args.cells,
                                                 seed=args.seed)
        radio = uavrelay.RadioModel(carrier_hz=args.carrier_hz, diffraction=args.diffraction)
        uav = args.uav or (terrain.size_m / 2, terrain.size_m / 2, 120.0)
        cmap = uavrelay.coverage_map(terrain, radio, uav, tx_power_dbm=args.tx_power_dbm)
    except (ValueError, uavrelay.Error) as e:
        print(f"coverage_map.py: {e}", file=sys.stderr)
        return 2 if isinstance(e, ValueError) else 1

    s = uavrelay.coverage_summary(cmap, threshold_dbm=args.threshold_dbm)
    print(f"terrain {terrain.shape[0]} x {terrain.shape[1]} cells of {terrain.cell_size_m:.0f} m, "
          f"relay at ({uav[0]:.0f}, {uav[1]:.0f}) m, {uav[2]:.0f} m above ground, "
          f"{args.diffraction} diffraction")
    print(f"mean {s['mean_power_dbm']:.2f} dBm (linear), min {s['min_dbm']:.2f}, "
          f"max {s['max_dbm']:.2f} dBm; {s['covered_fraction']:.1%} of the area "
          f">= {args.threshold_dbm:g} dBm")
    if args.out.endswith(".npy"):
        np.save(args.out, cmap)
    else:
        save_coverage_png(args.out, terrain, cmap, uav_xyz=uav,
                          title=f"relay at {uav[2]:.0f} m, {args.diffraction} diffraction")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
