"""What the commands of ``uavrelay`` share: the parser class and its one-line
errors, bounded integer types, and the terrain, radio and configuration
arguments with the library objects they build."""
from __future__ import annotations

import argparse

PROGRESS_CHOICES = ("auto", "bar", "lines", "none")


class UsageError(Exception):
    """A bad command-line argument; reported in one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one UsageError line, without the usage dump."""

    def error(self, message):  # one line, no usage dump
        raise UsageError(f"{self.prog}: error: {message} (see --help)")


def bounded_int(lo, hi):
    """An argparse type: an integer in [lo, hi], so that a huge value is a usage
    error instead of an overflow in the C++ call behind the command."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid int value: '{text}'") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is out of range [{lo}, {hi}]")
        return value
    parse.__name__ = "int"
    return parse


INT = bounded_int(-2 ** 31, 2 ** 31 - 1)      # counts and sizes: C++ int
SEED = bounded_int(-2 ** 63, 2 ** 63 - 1)     # seeds: C++ int64


def floats(text: str, count: int, name: str):
    """``count`` comma-separated numbers of the argument ``name``."""
    parts = text.split(",")
    if len(parts) != count:
        raise UsageError(f"{name}: expected {count} comma-separated numbers, got '{text}'")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"{name}: expected numbers, got '{text}'") from None
    return values


def int_list(text: str, name: str):
    """Comma-separated integers of the argument ``name`` ('' is the empty list)."""
    if text.strip() == "":
        return []
    try:
        return [int(p) for p in text.split(",")]
    except ValueError:
        raise UsageError(f"{name}: expected comma-separated integers, got '{text}'") from None


def check_at_least(name, value, minimum):
    """A UsageError unless the parsed ``value`` of ``name`` is >= ``minimum``."""
    if value < minimum:
        raise UsageError(f"{name}: must be >= {minimum}, got {value}")


# Options the command line does not give stay None, so the library's
# default applies; the help texts show those defaults, read from the library.
def given(args, names):
    """The arguments of ``names`` the command line gave (not None)."""
    return {n: getattr(args, n) for n in names if getattr(args, n) is not None}


def add_terrain_args(p):
    """--terrain, --forest, --cells, ... (the help shows the library's defaults)."""
    from .. import _core

    d = _core.terrain_defaults()
    g = p.add_argument_group("terrain")
    g.add_argument("--terrain", default="synthetic",
                   help="'synthetic' (default) or the path of a DEM raster GDAL can open")
    g.add_argument("--forest", default=None, metavar="PATH",
                   help="forest raster (boolean, or classes; see --forest-classes)")
    g.add_argument("--forest-classes", default=None, metavar="C1,C2",
                   help="forest raster values meaning forest ('' = any non-zero; default "
                        f"{','.join(map(str, d['forest_classes']))})")
    g.add_argument("--forest-resampling", default=None, choices=("mode", "nearest"),
                   help=f"default {d['forest_resampling']}")
    g.add_argument("--cells", type=INT, default=None,
                   help=f"cells per side (default {d['cells']})")
    g.add_argument("--size-m", type=float, default=None,
                   help=f"side of the square area in metres (default {d['size_m']:g})")
    g.add_argument("--center", default=None, metavar="A,B",
                   help="window centre for a DEM: lon,lat (default) or x,y with "
                        "--center-crs projected; default the raster's centre")
    g.add_argument("--center-crs", default="lonlat", choices=("lonlat", "projected"))
    g.add_argument("--seed", type=SEED, default=0, help="synthetic terrain seed (default 0)")
    g.add_argument("--relief-m", type=float, default=None,
                   help=f"synthetic relief in metres (default {d['relief_m']:g})")
    g.add_argument("--forest-fraction", type=float, default=None,
                   help=f"synthetic forest fraction in [0, 1] (default {d['forest_fraction']:g})")


def load_terrain(args):
    """Terrain from parsed --terrain/--forest/... arguments."""
    import uavrelay

    if args.terrain == "synthetic":
        if args.forest:
            raise UsageError("--forest: only applies to a DEM given with --terrain PATH")
        return uavrelay.Terrain.synthetic(
            seed=args.seed, **given(args, ("size_m", "cells", "relief_m", "forest_fraction")))
    center = floats(args.center, 2, "--center") if args.center else None
    options = given(args, ("size_m", "cells", "forest_resampling"))
    if args.forest_classes is not None:
        options["forest_classes"] = int_list(args.forest_classes, "--forest-classes")
    return uavrelay.Terrain.from_file(
        args.terrain, forest_path=args.forest, center=center,
        center_is_lonlat=args.center_crs == "lonlat", **options)


RADIO_ARGS = ("carrier_hz", "diffraction", "earth_k", "forest_loss_db", "canopy_height_m")


def add_radio_args(p):
    """--carrier-hz, --diffraction, ... (the help shows RadioModel's defaults)."""
    import uavrelay

    d = uavrelay.RadioModel()
    g = p.add_argument_group("radio model")
    g.add_argument("--carrier-hz", type=float, default=None,
                   help=f"carrier frequency (default {d.carrier_hz:g} Hz)")
    g.add_argument("--diffraction", default=None, choices=uavrelay.DIFFRACTION_METHODS,
                   help=f"terrain diffraction (default {d.diffraction})")
    g.add_argument("--earth-k", type=float, default=None,
                   help=f"effective Earth radius factor (default {d.earth_k:.4g})")
    g.add_argument("--forest-loss-db", type=float, default=None,
                   help=f"forest loss (default {d.forest_loss_db:g} dB)")
    g.add_argument("--canopy-height-m", type=float, default=None,
                   help="receivers below this height in forest see the forest loss "
                        f"(default {d.canopy_height_m:g} m)")


def radio_from_args(args):
    """The RadioModel of parsed radio arguments (the library's defaults for the others)."""
    import uavrelay

    return uavrelay.RadioModel(**given(args, RADIO_ARGS))


def add_config_args(p):
    """--config YAML and repeatable --set KEY=VALUE."""
    p.add_argument("--config", default=None, metavar="YAML",
                   help="configuration file (default: the built-in defaults)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="KEY=VALUE",
                   help="override a key, e.g. --set env.grid.cells=64 (repeatable)")


def config_from_args(args):
    """The uavrelay.Config of --config and --set."""
    import uavrelay

    for o in args.overrides:
        if "=" not in o:
            raise UsageError(f"--set: expected KEY=VALUE, got '{o}'")
    if args.config:
        return uavrelay.load_config(args.config, overrides=args.overrides)
    return uavrelay.default_config(overrides=args.overrides)


def command_line(argv):
    """The ``uavrelay ...`` command line of ``argv``, quoted for a shell."""
    import shlex

    return shlex.join(["uavrelay", *argv])
