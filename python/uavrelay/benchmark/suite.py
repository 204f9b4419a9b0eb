"""Benchmark suites: a fixed set of scenarios with the oracle's answers.

A suite is one JSON document (``NAME.json``, or ``NAME.json.gz``), shipped in
``uavrelay/benchmark/suites/`` or anywhere on disk::

    {"format": "uavrelay-suite", "version": 1, "name": ..., "description": ...,
     "overrides": {dotted key: value, ...},     # what every scenario fixes
     "oracle": {"grid_xy", "grid_z", "refinements", "objective", "num_threads"},
     "scenarios": [{"index", "seed", "terrain": {dotted key: value},
                    "drawn": {"bs": [x, y, z], "users": [[x, y, z], ...],
                              "uavs": [[x, y, z], ...], "terrain_mean_m": m},
                    "best_position": {"uav_xyz", "min_user_power_dbm",
                                      "evaluations", "seconds"},
                    "hover": {"min_user_power_dbm", "return"},
                    "oracle_flight": {"min_user_power_dbm", "return"}}, ...]}

A scenario is the environment of ``overrides`` plus its ``terrain``
reference, reset with ``seed``. A terrain reference holds the keys that make
the terrain (``env.terrain.seed`` for synthetic terrain; ``dem_path``,
``center`` and ``center_is_lonlat`` for a DEM tile); a DEM path of the form
``<sample:NAME>`` names a DEM of ``uavrelay.sample_data`` so that no
absolute path is stored. ``drawn`` is what the environment drew (BS, users,
UAV start, metres, z above ground; the terrain's mean height): a suite whose
stored draw differs from what the environment draws now is stale and must be
rebuilt.
"""
from __future__ import annotations

import gzip
import json
import os
import tempfile
from pathlib import Path

import numpy as np

FORMAT = "uavrelay-suite"
VERSION = 1
SUITES_DIR = Path(__file__).resolve().parent / "suites"
SAMPLE_PREFIX = "<sample:"
# Position tolerance of the staleness check (metres).
DRAW_TOLERANCE_M = 1e-6


def shipped_suites():
    """The names of the suites shipped in the package."""
    names = []
    for p in sorted(SUITES_DIR.glob("*.json*")):
        names.append(p.name.split(".json")[0])
    return names


def suite_path(name_or_path):
    """The file of a suite given by shipped name or by path (ValueError if none)."""
    p = Path(os.fspath(name_or_path))
    if p.suffix in (".json", ".gz") or p.is_file():
        if not p.exists():
            raise ValueError(f"suite: no such file: {p}")
        return p
    for candidate in (SUITES_DIR / f"{p.name}.json", SUITES_DIR / f"{p.name}.json.gz"):
        if candidate.exists():
            return candidate
    raise ValueError(f"suite: no shipped suite named {str(name_or_path)!r} (shipped: "
                     f"{', '.join(shipped_suites()) or 'none'}) and no such file")


def read_suite(name_or_path):
    """The suite document (a dict) of a shipped name or a path; checks its format."""
    path = suite_path(name_or_path)
    opener = gzip.open if path.name.endswith(".gz") else open
    with opener(path, "rt", encoding="utf-8") as f:
        try:
            doc = json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"suite {path}: not JSON: {e}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ValueError(f"suite {path}: format: must be {FORMAT!r}, "
                         f"got {doc.get('format') if isinstance(doc, dict) else doc!r}")
    if doc.get("version") != VERSION:
        raise ValueError(f"suite {path}: version: must be {VERSION}, got {doc.get('version')!r}")
    for key in ("name", "overrides", "oracle", "scenarios"):
        if key not in doc:
            raise ValueError(f"suite {path}: missing key {key!r}")
    if not doc["scenarios"]:
        raise ValueError(f"suite {path}: scenarios: must not be empty")
    doc["path"] = str(path)
    return doc


def write_suite(doc, path):
    """Write ``doc`` to ``path`` (gzip when the name ends in .gz); returns the path."""
    path = Path(os.fspath(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    body = {k: v for k, v in doc.items() if k != "path"}
    text = json.dumps(body, indent=1, allow_nan=False) + "\n"
    if path.name.endswith(".gz"):
        with gzip.open(path, "wt", encoding="utf-8") as f:
            f.write(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def _sample_dem(name):
    """The path of the shipped sample DEM ``name``, written once to a cache folder."""
    from .. import sample_data

    writers = {"jacksboro": sample_data.write_jacksboro_geotiff}
    if name not in writers:
        raise ValueError(f"env.terrain.dem_path: unknown sample DEM <sample:{name}> "
                         f"(known: {', '.join(sorted(writers))})")
    folder = Path(tempfile.gettempdir()) / f"uavrelay-samples-{os.getuid()}"
    folder.mkdir(exist_ok=True)
    path = folder / f"{name}.tif"
    if not path.exists():
        tmp = folder / f".{name}.{os.getpid()}.tif"
        writers[name](tmp)
        os.replace(tmp, path)
    return str(path)


def resolve_terrain(terrain_ref):
    """The config overrides of a terrain reference, with <sample:NAME> resolved."""
    out = dict(terrain_ref)
    dem = out.get("env.terrain.dem_path")
    if isinstance(dem, str) and dem.startswith(SAMPLE_PREFIX) and dem.endswith(">"):
        out["env.terrain.dem_path"] = _sample_dem(dem[len(SAMPLE_PREFIX):-1])
    return out


def drawn(env, info):
    """The stored form of a reset's scenario: BS, users and UAV start as lists,
    and the terrain's mean height (m), a fingerprint of the terrain."""
    s = info["scenario"]
    return {"bs": np.asarray(s["bs"], float).tolist(),
            "users": np.asarray(s["users"], float).tolist(),
            "uavs": np.asarray(s["uavs"], float).tolist(),
            "terrain_mean_m": float(np.mean(np.asarray(env.terrain.elevation, dtype=float)))}


def check_drawn(suite, scenario, env, info):
    """ValueError unless the environment drew the scenario the suite stores."""
    now = drawn(env, info)
    for key, label in (("bs", "bs"), ("users", "users"), ("uavs", "uavs"),
                       ("terrain_mean_m", "terrain")):
        a, b = np.asarray(scenario["drawn"][key], float), np.asarray(now[key], float)
        if a.shape != b.shape or not np.allclose(a, b, rtol=0.0, atol=DRAW_TOLERANCE_M):
            raise ValueError(f"suite {suite['name']} scenario {scenario['index']}: the "
                             f"environment draws another scenario ({label} differs); rebuild "
                             "the suite")
