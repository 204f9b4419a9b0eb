"""The experiment folder of a sweep: variants, seeds, experiment.json, run folders, status.

An experiment (``uavrelay.experiments.run``, ``uavrelay experiment``) is the
set of runs (variant, seed) of one resolved configuration and one episode
count, laid out as::

    OUT/experiment.json                        the sweep spec (below)
    OUT/runs/<variant>/seed-<k>/run.json       the Trainer's run folder
    OUT/runs/<variant>/seed-<k>/episodes.csv
    OUT/runs/<variant>/seed-<k>/checkpoint.bin
    OUT/runs/<variant>/seed-<k>/status.json    written atomically when the run ends

experiment.json (format_version 1): ``format`` ("uavrelay-experiment"),
``format_version``, ``library_version``, ``config_yaml`` (the resolved
configuration, what ``uavrelay.config_from_yaml`` reads back; a run's seed
replaces its ``seed``), ``episodes``, ``variants`` (a list of ``{"name",
"algorithm", "overrides"}``, overrides as dotted keys on top of
``config_yaml``), ``seeds`` (a list of ints), ``created`` and ``updated``
(UTC, ISO 8601). status.json: ``status`` ("done" or "failed"), ``variant``,
``algorithm``, ``seed``, ``episodes`` (rows of episodes.csv), ``wall_time_s``
(of the attempt that wrote it), ``error`` (null or the message), plus
``resumed``, ``host``, ``finished`` and ``warnings``. While a sweep runs it holds
``OUT/.lock`` and each training run its run folder's ``.lock`` (one writer per
folder, uavrelay._core.FolderLock).

A run is finished when its status.json says done and its episodes.csv has
the experiment's episodes. This module holds no Dask: it is what the
analysis reads too.
"""
from __future__ import annotations

import datetime
import difflib
import json
import os

# The library's one atomic writer (cpp/include/uavrelay/io/file.hpp): a
# temporary file in the same folder, fsync'ed and renamed over the path;
# uavrelay.Error "<path>: cannot write: No space left on device" on a full disk.
from .._core import write_file_atomic

FORMAT = "uavrelay-experiment"
FORMAT_VERSION = 1
EXPERIMENT_FILE = "experiment.json"
STATUS_FILE = "status.json"
RUNS_DIR = "runs"

# Each variant is a base algorithm plus configuration overrides. The E-TD3
# ablations remove one element of E-TD3 at a time (docs/training.md).
VARIANTS = {
    "td3": ("td3", {}),
    "td3_pca": ("td3_pca", {}),
    "etd3": ("etd3", {}),
    "etd3-no_stack": ("etd3", {"agent.etd3.observation": "pca"}),
    "etd3-no_per": ("etd3", {"agent.etd3.per": False}),
    "etd3-no_huber": ("etd3", {"agent.etd3.huber": False}),
    "etd3-no_decay": ("etd3", {"agent.etd3.noise_decay": 1.0}),
}
# Names that stand for several variants.
SHORTHANDS = {"ablations": ("etd3-no_stack", "etd3-no_per", "etd3-no_huber", "etd3-no_decay")}
SEED_FORMS = "'0-99' (a range, both ends included), '0,3,7' (a list) or '0-4,9' (both)"
# More seeds than this in one experiment is a typo (0-999999999), not a plan:
# the list of runs would not fit in memory.
MAX_SEEDS = 100_000


def _valid_names():
    return ", ".join([*VARIANTS, *SHORTHANDS])


def variant_spec(name):
    """``{"name", "algorithm", "overrides"}`` of a variant name."""
    algorithm, overrides = VARIANTS[name]
    return {"name": name, "algorithm": algorithm, "overrides": dict(overrides)}


def parse_variants(algos):
    """Variant names from ``"td3,etd3,ablations"`` or a list of names, in order, unique.

    ValueError naming the bad name, the nearest valid one and every valid name.
    """
    if isinstance(algos, str):
        names = [a.strip() for a in algos.split(",")]
    else:
        try:
            names = [a.strip() if isinstance(a, str) else a for a in algos]
        except TypeError:
            raise ValueError(f"algos: expected a comma-separated string or a list of names, "
                             f"got {algos!r}") from None
    result = []
    for name in names:
        if not isinstance(name, str) or name == "":
            raise ValueError(f"algos: empty or non-string name {name!r} in {algos!r}; "
                             f"valid names: {_valid_names()}")
        if name in SHORTHANDS:
            expanded = SHORTHANDS[name]
        elif name in VARIANTS:
            expanded = (name,)
        else:
            near = difflib.get_close_matches(name, [*VARIANTS, *SHORTHANDS], n=1)
            hint = f" (did you mean {near[0]}?)" if near else ""
            raise ValueError(f"algos: unknown algorithm or variant '{name}'{hint}; "
                             f"valid names: {_valid_names()}")
        result += [n for n in expanded if n not in result]
    if not result:
        raise ValueError(f"algos: no algorithm given; valid names: {_valid_names()}")
    return result


def parse_seeds(seeds):
    """Seeds from ``"0-99"``, ``"0,3,7"``, ``"0-4,9"``, an int or an iterable of ints.

    Order kept, duplicates dropped; ValueError naming the bad part and the
    valid forms for anything else (negative seeds, reversed ranges, ...).
    """
    if isinstance(seeds, bool):
        raise ValueError(f"seeds: expected {SEED_FORMS}, or a list of integers; got {seeds!r}")
    if isinstance(seeds, int):
        seeds = [seeds]
    if isinstance(seeds, str):
        values = []
        for part in seeds.split(","):
            text = part.strip()
            where = f" in '{seeds}'" if text != seeds.strip() else ""
            bounds = text.split("-")
            try:
                if len(bounds) == 1:
                    values.append(int(bounds[0]))
                    continue
                if len(bounds) != 2:
                    raise ValueError
                lo, hi = int(bounds[0]), int(bounds[1])
            except ValueError:
                raise ValueError(f"seeds: cannot read '{text}'{where}; expected "
                                 f"{SEED_FORMS}, seeds >= 0") from None
            if hi < lo:
                raise ValueError(f"seeds: range '{text}'{where} ends before it starts; "
                                 f"write it as '{hi}-{lo}'")
            if hi - lo + 1 + len(values) > MAX_SEEDS:
                raise ValueError(f"seeds: range '{text}'{where} holds {hi - lo + 1} seeds; "
                                 f"an experiment takes at most {MAX_SEEDS}")
            values += range(lo, hi + 1)
    else:
        try:
            values = list(seeds)
        except TypeError:
            raise ValueError(f"seeds: expected {SEED_FORMS}, or a list of integers; "
                             f"got {seeds!r}") from None
        for v in values:
            if isinstance(v, bool) or not hasattr(v, "__index__"):
                raise ValueError(f"seeds: {v!r} in {seeds!r} is not an integer")
        values = [int(v.__index__()) for v in values]
    for v in values:
        if v < 0:
            raise ValueError(f"seeds: {v} in {seeds!r} is negative; seeds are integers >= 0")
    result = list(dict.fromkeys(values))
    if not result:
        raise ValueError(f"seeds: no seed given in {seeds!r}; expected {SEED_FORMS}")
    return result


def run_dir(out, variant, seed):
    """The run folder of (variant, seed): OUT/runs/<variant>/seed-<k>."""
    return os.path.join(os.fspath(out), RUNS_DIR, variant, f"seed-{int(seed)}")


def now_iso():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def write_json_atomic(path, doc):
    """Write ``doc`` as JSON to ``path`` atomically (write_file_atomic; uavrelay.Error
    naming the path and the cause when the disk is full)."""
    write_file_atomic(path, json.dumps(doc, indent=2) + "\n")


def _read_json(path, what):
    from .._core import Error

    try:
        with open(path) as f:
            doc = json.load(f)
    except json.JSONDecodeError as e:
        raise Error(f"{path}: not a valid {what} ({e})") from None
    if not isinstance(doc, dict):
        raise Error(f"{path}: not a valid {what} (a JSON object expected)")
    return doc


def read_experiment(out):
    """The experiment.json of OUT as a dict; uavrelay.Error when unreadable or foreign."""
    from .._core import Error

    path = os.path.join(os.fspath(out), EXPERIMENT_FILE)
    doc = _read_json(path, EXPERIMENT_FILE)
    if doc.get("format") != FORMAT:
        raise Error(f"{path}: not an uavrelay experiment (format {doc.get('format')!r}, "
                    f"expected {FORMAT!r})")
    if doc.get("format_version") != FORMAT_VERSION:
        raise Error(f"{path}: format_version {doc.get('format_version')!r}; this uavrelay "
                    f"reads version {FORMAT_VERSION}")
    for key in ("config_yaml", "episodes", "variants", "seeds"):
        if key not in doc:
            raise Error(f"{path}: missing the key '{key}'")
    return doc


def new_experiment(config_yaml, episodes, variants, seeds, library_version):
    created = now_iso()
    return {"format": FORMAT, "format_version": FORMAT_VERSION,
            "library_version": library_version, "config_yaml": config_yaml,
            "episodes": int(episodes), "variants": [variant_spec(v) for v in variants],
            "seeds": list(seeds), "created": created, "updated": created}


def _first_difference(old, new):
    a, b = old.splitlines(), new.splitlines()
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return f"line {i + 1}: '{x.strip()}' there, '{y.strip()}' here"
    i = min(len(a), len(b))
    if len(a) > len(b):
        return f"line {i + 1}: '{a[i].strip()}' there, nothing here"
    return f"line {i + 1}: nothing there, '{b[i].strip()}' here"


def merge_experiment(existing, out, config_yaml, episodes, variants, seeds, library_version):
    """experiment.json extended by this sweep's variants and seeds (``existing`` if none are new).

    ValueError saying what differs when the existing experiment has another
    resolved configuration, episode count or definition of a variant.
    """
    path = os.path.join(os.fspath(out), EXPERIMENT_FILE)
    other = (f"{path} belongs to another experiment; use another out folder, or the same "
             f"configuration, episodes and variants to continue or extend it")
    if existing["config_yaml"] != config_yaml:
        where = _first_difference(existing["config_yaml"], config_yaml)
        raise ValueError(f"out: the resolved configuration differs from the one in "
                         f"{EXPERIMENT_FILE} at {where}; {other}")
    if int(existing["episodes"]) != int(episodes):
        raise ValueError(f"out: episodes is {episodes} here and {existing['episodes']} in "
                         f"{EXPERIMENT_FILE}; {other}")
    known = {v["name"]: v for v in existing["variants"]}
    for name in variants:
        spec = variant_spec(name)
        old = known.get(name)
        if old is not None and (old.get("algorithm") != spec["algorithm"] or
                                old.get("overrides") != spec["overrides"]):
            raise ValueError(f"out: variant '{name}' is {old.get('algorithm')} with overrides "
                             f"{old.get('overrides')} in {EXPERIMENT_FILE} but "
                             f"{spec['algorithm']} with {spec['overrides']} here; {other}")
    new_variants = [variant_spec(v) for v in variants if v not in known]
    new_seeds = [s for s in seeds if s not in existing["seeds"]]
    if not (new_variants or new_seeds):
        return existing
    merged = dict(existing)
    merged["variants"] = [*existing["variants"], *new_variants]
    merged["seeds"] = [*existing["seeds"], *new_seeds]
    merged["updated"] = now_iso()
    merged["library_version"] = library_version
    return merged


def read_status(folder):
    """The status.json of a run folder as a dict, or None without one (or unreadable)."""
    path = os.path.join(os.fspath(folder), STATUS_FILE)
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError):
        return None
    return doc if isinstance(doc, dict) else None


def episodes_written(folder):
    """Rows of a run folder's episodes.csv (0 without one)."""
    from ..training import EPISODES_FILE

    path = os.path.join(os.fspath(folder), EPISODES_FILE)
    try:
        with open(path) as f:
            return max(0, sum(1 for line in f if line.strip()) - 1)
    except OSError:
        return 0


def is_finished(folder, episodes):
    """Whether status.json says done and episodes.csv holds ``episodes`` rows (or more)."""
    status = read_status(folder)
    return (status is not None and status.get("status") == "done" and
            episodes_written(folder) >= int(episodes))
