"""The ``uavrelay`` command line (also ``python -m uavrelay``).

Subcommands:
  coverage   render the coverage map of a UAV over terrain (.png, .npy, .tif)

A bad argument exits with status 2 and one line on stderr, never a traceback.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

OUTPUT_SUFFIXES = (".png", ".npy", ".tif", ".tiff")


class UsageError(Exception):
    """A bad command-line argument; reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message} (see --help)")


def _floats(text: str, count: int, name: str):
    parts = text.split(",")
    if len(parts) != count:
        raise UsageError(f"{name}: expected {count} comma-separated numbers, got '{text}'")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"{name}: expected numbers, got '{text}'") from None
    return values


def _int_list(text: str, name: str):
    if text.strip() == "":
        return []
    try:
        return [int(p) for p in text.split(",")]
    except ValueError:
        raise UsageError(f"{name}: expected comma-separated integers, got '{text}'") from None


def _add_terrain_args(p):
    g = p.add_argument_group("terrain")
    g.add_argument("--terrain", default="synthetic",
                   help="'synthetic' (default) or the path of a DEM raster GDAL can open")
    g.add_argument("--forest", default=None, metavar="PATH",
                   help="forest raster (boolean, or classes; see --forest-classes)")
    g.add_argument("--forest-classes", default="1", metavar="C1,C2",
                   help="forest raster values meaning forest ('' = any non-zero; default 1)")
    g.add_argument("--forest-resampling", default="mode", choices=("mode", "nearest"))
    g.add_argument("--cells", type=int, default=128, help="cells per side (default 128)")
    g.add_argument("--size-m", type=float, default=28000.0,
                   help="side of the square area in metres (default 28000)")
    g.add_argument("--center", default=None, metavar="A,B",
                   help="window centre for a DEM: lon,lat (default) or x,y with "
                        "--center-crs projected; default the raster's centre")
    g.add_argument("--center-crs", default="lonlat", choices=("lonlat", "projected"))
    g.add_argument("--seed", type=int, default=0, help="synthetic terrain seed (default 0)")
    g.add_argument("--relief-m", type=float, default=300.0,
                   help="synthetic relief in metres (default 300)")
    g.add_argument("--forest-fraction", type=float, default=0.3,
                   help="synthetic forest fraction in [0, 1] (default 0.3)")


def _add_radio_args(p):
    g = p.add_argument_group("radio model")
    g.add_argument("--carrier-hz", type=float, default=2.0e9, help="carrier (default 2e9 Hz)")
    g.add_argument("--diffraction", default="bullington",
                   choices=("none", "single", "bullington", "deygout"))
    g.add_argument("--earth-k", type=float, default=4.0 / 3.0,
                   help="effective Earth radius factor (default 4/3)")
    g.add_argument("--forest-loss-db", type=float, default=5.0, help="default 5 dB")
    g.add_argument("--canopy-height-m", type=float, default=20.0,
                   help="receivers below this height in forest see the forest loss")


def load_terrain(args):
    """Terrain from parsed --terrain/--forest/... arguments."""
    import uavrelay

    if args.terrain == "synthetic":
        if args.forest:
            raise UsageError("--forest: only applies to a DEM given with --terrain PATH")
        return uavrelay.Terrain.synthetic(size_m=args.size_m, cells=args.cells, seed=args.seed,
                                          relief_m=args.relief_m,
                                          forest_fraction=args.forest_fraction)
    center = _floats(args.center, 2, "--center") if args.center else None
    return uavrelay.Terrain.from_file(
        args.terrain, forest_path=args.forest, size_m=args.size_m, cells=args.cells,
        center=center, center_is_lonlat=args.center_crs == "lonlat",
        forest_classes=_int_list(args.forest_classes, "--forest-classes"),
        forest_resampling=args.forest_resampling)


def radio_from_args(args):
    import uavrelay

    return uavrelay.RadioModel(carrier_hz=args.carrier_hz, diffraction=args.diffraction,
                               earth_k=args.earth_k, forest_loss_db=args.forest_loss_db,
                               canopy_height_m=args.canopy_height_m)


def _atomic_path(out: Path):
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=out.suffix, dir=out.parent)
    os.close(fd)
    return Path(tmp)


def cmd_coverage(args) -> int:
    import uavrelay
    from . import plotting

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise UsageError(f"--out: unsupported file type '{out.suffix}' of '{out}'; "
                         f"use one of {', '.join(OUTPUT_SUFFIXES)}")
    if not out.parent.exists():
        raise UsageError(f"--out: directory '{out.parent}' does not exist")
    uavs = np.array([_floats(u, 3, "--uav") for u in (args.uav or ["14000,14000,120"])])
    bs = _floats(args.bs, 2, "--bs") if args.bs else None
    terrain = load_terrain(args)
    radio = radio_from_args(args)
    cmap = uavrelay.coverage_map(terrain, radio, uavs if len(uavs) > 1 else uavs[0],
                                 tx_power_dbm=args.tx_power_dbm, rx_height_m=args.rx_height_m,
                                 num_threads=args.threads)
    summary = uavrelay.coverage_summary(cmap, threshold_dbm=args.threshold_dbm)
    tmp = _atomic_path(out)
    try:
        if suffix == ".png":
            plotting.save_coverage_png(
                tmp, terrain, cmap, uav_xyz=uavs, bs_xy=bs,
                title=f"Coverage, {radio.diffraction} diffraction, {terrain.cells}x{terrain.cells}")
        elif suffix == ".npy":
            with open(tmp, "wb") as f:
                np.save(f, cmap)
        else:
            uavrelay.write_geotiff(str(tmp), cmap, terrain, description="received power (dBm)")
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    print(f"wrote {out.resolve()}")
    print(f"coverage: mean {summary['mean_power_dbm']:.2f} dBm (linear average), "
          f"{100 * summary['covered_fraction']:.1f}% of cells >= {args.threshold_dbm:g} dBm, "
          f"range [{summary['min_dbm']:.1f}, {summary['max_dbm']:.1f}] dBm")
    return 0


def build_parser() -> argparse.ArgumentParser:
    import uavrelay

    parser = _Parser(prog="uavrelay", description="Relay-UAV planning over terrain.")
    parser.add_argument("--version", action="version", version=f"uavrelay {uavrelay.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    cov = sub.add_parser("coverage", help="render a coverage map to .png, .npy or GeoTIFF",
                         description="Received power (dBm) at every cell from one or more UAVs "
                                     "(eqs. 1-2, 6 of the paper).")
    _add_terrain_args(cov)
    _add_radio_args(cov)
    g = cov.add_argument_group("scenario")
    g.add_argument("--uav", action="append", metavar="X,Y,Z",
                   help="UAV position in metres (grid frame; Z above ground); repeat for "
                        "several UAVs (best server). Default 14000,14000,120")
    g.add_argument("--bs", default=None, metavar="X,Y", help="base station, drawn as a marker")
    g.add_argument("--tx-power-dbm", type=float, default=36.98)
    g.add_argument("--rx-height-m", type=float, default=1.5)
    g.add_argument("--threshold-dbm", type=float, default=-90.0,
                   help="sensitivity for the covered fraction (default -90 dBm)")
    g.add_argument("--threads", type=int, default=0, help="0 = all cores")
    cov.add_argument("--out", required=True, metavar="FILE", help=".png, .npy, .tif or .tiff")
    cov.set_defaults(func=cmd_coverage)
    return parser


def main(argv=None) -> int:
    try:
        import uavrelay
    except ImportError as e:  # pragma: no cover - broken install
        print(f"uavrelay: error: cannot import the library: {e}", file=sys.stderr)
        return 1
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return args.func(args)
    except UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except (ValueError, IndexError) as e:
        print(f"uavrelay: error: {e}", file=sys.stderr)
        return 2
    except (uavrelay.Error, OSError) as e:
        print(f"uavrelay: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("uavrelay: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
