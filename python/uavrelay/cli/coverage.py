"""``uavrelay coverage``: the coverage map of one or more UAVs over terrain,
written as .png, .npy or GeoTIFF."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .common import (
    INT,
    UsageError,
    add_radio_args,
    add_terrain_args,
    floats,
    given,
    load_terrain,
    radio_from_args,
)

OUTPUT_SUFFIXES = (".png", ".npy", ".tif", ".tiff")


def add_parser(sub):
    import uavrelay

    cov = sub.add_parser("coverage", help="render a coverage map to .png, .npy or GeoTIFF",
                         description="Received power (dBm) at every cell from one or more UAVs "
                                     "(eqs. 1-2, 6 of the paper).")
    add_terrain_args(cov)
    add_radio_args(cov)
    g = cov.add_argument_group("scenario")
    g.add_argument("--uav", action="append", metavar="X,Y,Z",
                   help="UAV position in metres (grid frame; Z above ground); repeat for "
                        "several UAVs (best server). Default 14000,14000,120")
    g.add_argument("--bs", default=None, metavar="X,Y", help="base station, drawn as a marker")
    coverage = uavrelay.coverage_defaults()
    g.add_argument("--tx-power-dbm", type=float, default=None,
                   help=f"UAV transmit power (default {coverage['tx_power_dbm']:g} dBm)")
    g.add_argument("--rx-height-m", type=float, default=None,
                   help=f"receiver height above ground (default {coverage['rx_height_m']:g} m)")
    g.add_argument("--threshold-dbm", type=float, default=-90.0,
                   help="sensitivity for the covered fraction (default -90 dBm)")
    g.add_argument("--threads", type=INT, default=0, help="0 = all cores")
    cov.add_argument("--out", required=True, metavar="FILE", help=".png, .npy, .tif or .tiff")
    cov.set_defaults(func=run)


def _atomic_path(out: Path):
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=out.suffix, dir=out.parent)
    os.close(fd)
    return Path(tmp)


def _write(tmp, suffix, terrain, radio, cmap, uavs, bs):
    import uavrelay
    from .. import plotting

    if suffix == ".png":
        plotting.save_coverage_png(
            tmp, terrain, cmap, uav_xyz=uavs, bs_xy=bs,
            title=f"Coverage, {radio.diffraction} diffraction, {terrain.cells}x{terrain.cells}")
    elif suffix == ".npy":
        with open(tmp, "wb") as f:
            np.save(f, cmap)
    else:
        uavrelay.write_geotiff(str(tmp), cmap, terrain, description="received power (dBm)")


def run(args) -> int:
    import uavrelay

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise UsageError(f"--out: unsupported file type '{out.suffix}' of '{out}'; "
                         f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    if not out.parent.exists():
        raise UsageError(f"--out: directory '{out.parent}' does not exist")
    uavs = np.array([floats(u, 3, "--uav") for u in (args.uav or ["14000,14000,120"])])
    bs = floats(args.bs, 2, "--bs") if args.bs else None
    terrain = load_terrain(args)
    radio = radio_from_args(args)
    cmap = uavrelay.coverage_map(terrain, radio, uavs if len(uavs) > 1 else uavs[0],
                                 num_threads=args.threads,
                                 **given(args, ("tx_power_dbm", "rx_height_m")))
    summary = uavrelay.coverage_summary(cmap, threshold_dbm=args.threshold_dbm)
    tmp = _atomic_path(out)
    try:
        _write(tmp, suffix, terrain, radio, cmap, uavs, bs)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    print(f"wrote {out.resolve()}")
    print(f"coverage: mean {summary['mean_power_dbm']:.2f} dBm (linear average), "
          f"{100 * summary['covered_fraction']:.1f}% of cells >= {args.threshold_dbm:g} dBm, "
          f"range [{summary['min_dbm']:.1f}, {summary['max_dbm']:.1f}] dBm")
    return 0
