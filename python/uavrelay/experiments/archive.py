"""A sweep's run folders as one compressed archive: NAME.csv.gz beside NAME.json.gz.

    from uavrelay.experiments import archive
    archive.pack("results/quick-compare", "docs/results/quick-compare.csv.gz")
    a = archive.open_archive("docs/results/quick-compare.csv.gz")
    a.experiment().history("runs/td3/seed-0")      # as uavrelay.read_history(folder)
    archive.unpack("docs/results/quick-compare.csv.gz", "results/quick-compare")

The source is an experiment folder (experiments.layout) or a folder of
experiment folders (one level down, as bench/studies/learning_study.py's ``tune``
writes). NAME.csv.gz holds every run's episodes.csv rows, a run's rows
together, each prefixed by the columns ``experiment`` ("." for the source
itself, else the sub-folder's name), ``variant``, ``algorithm`` and ``seed``.
NAME.json.gz (the index) holds the text of every other file, verbatim: the
source's own files (tune.md, chosen.txt), each experiment's (experiment.json,
baselines.json, evaluation.json) and each run's (run.json, status.json), and
per run its number of episode rows and the SHA-256 of its episodes.csv.
Checkpoints, locks, hidden files and sub-folders other than runs/ (a report/)
are left out; everything else unpacks byte for byte. Format in
docs/reproduction.md, "Archive format".
"""
from __future__ import annotations

import gzip
import hashlib
import io
import json
import os
import re

from . import layout
from .archive_reader import (  # noqa: F401  (the reading side of the format)
    EPISODES_FILE,
    FORMAT,
    FORMAT_VERSION,
    ID_COLUMNS,
    INDEX_SUFFIX,
    ROOT,
    SUFFIX,
    Archive,
    ArchivedExperiment,
    experiments_at,
    index_path,
    is_archive_path,
    open_archive,
    open_experiment,
    split_path,
)

LEFT_OUT = ("checkpoint.bin",)  # binary, and about 20 MB a run
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+=-]*$")


def _error(message):
    from .._core import Error

    return Error(message)


# -- packing ------------------------------------------------------------------------------
def _text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise _error(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise _error(f"{path}: not a UTF-8 text file; an archive keeps text files only "
                     f"(move it out of the folder, or archive without it)") from None


def _files(folder, skip=()):
    """{name: text} of the regular, non-hidden files directly in ``folder``."""
    out = {}
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name.startswith(".") or name in skip or name in LEFT_OUT or not os.path.isfile(path):
            continue
        out[name] = _text(path)
    return out


def _check_name(what, name, where):
    if not _NAME.match(name):
        raise _error(f"{where}: {what} {name!r} cannot be archived (letters, digits and "
                     f"_.+=- only, so that it stays one CSV field)")


def _episodes(path, header):
    """(header, rows, sha256, lines) of an episodes.csv written by the trainer;
    uavrelay.Error naming the file when it would not unpack byte for byte."""
    with open(path, "rb") as f:
        data = f.read()
    why = None
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        text, why = "", "not ASCII"
    lines = text.split("\n")
    if why is None and (not text.endswith("\n") or "\r" in text):
        why = "lines must end in a newline (\\n)"
    lines = lines[:-1]
    if why is None and (not lines or any(not line for line in lines)):
        why = "an empty line" if lines else "no header"
    if why is None and header is not None and lines[0] != header:
        why = f"columns {lines[0][:60]!r}... differ from the other runs' {header[:60]!r}..."
    if why is not None:
        raise _error(f"{path}: cannot archive it losslessly: {why}")
    return lines[0], len(lines) - 1, hashlib.sha256(data).hexdigest(), lines[1:]


def _experiments(src):
    """[(name, folder)] of the experiments under ``src``, and the source's own files."""
    if os.path.isfile(os.path.join(src, layout.EXPERIMENT_FILE)):
        return [(ROOT, src)], {}
    subs = sorted(d for d in os.listdir(src)
                  if os.path.isfile(os.path.join(src, d, layout.EXPERIMENT_FILE)))
    if not subs:
        raise _error(f"{src}: not an experiment folder (no {layout.EXPERIMENT_FILE}, and no "
                     f"sub-folder with one)")
    for d in subs:
        _check_name("experiment folder", d, src)
    return [(d, os.path.join(src, d)) for d in subs], _files(src)


def _run_folders(folder):
    """[(variant, seed, path)] of OUT/runs/<variant>/seed-<k>, in (variant, seed) order."""
    runs_dir = os.path.join(folder, layout.RUNS_DIR)
    found = []
    if not os.path.isdir(runs_dir):
        return found
    for variant in sorted(os.listdir(runs_dir)):
        vdir = os.path.join(runs_dir, variant)
        if variant.startswith(".") or not os.path.isdir(vdir):
            continue
        _check_name("variant folder", variant, runs_dir)
        for name in os.listdir(vdir):
            try:
                seed = int(name[len("seed-"):]) if name.startswith("seed-") else None
            except ValueError:
                seed = None
            if seed is not None and f"seed-{seed}" == name and os.path.isdir(
                    os.path.join(vdir, name)):
                found.append((variant, seed, os.path.join(vdir, name)))
    return sorted(found, key=lambda r: (r[0], r[1]))


def _pack_experiment(name, folder, finished_only, state):
    """The index entry of one experiment; its CSV lines are appended to state["lines"]."""
    doc = layout.read_experiment(folder)
    specs = {v["name"]: v.get("algorithm", v["name"]) for v in doc["variants"]}
    runs = []
    for variant, seed, path in _run_folders(folder):
        if finished_only and not layout.is_finished(path, doc["episodes"]):
            continue
        files = _files(path, skip=(EPISODES_FILE,))
        status = layout.read_status(path) or {}
        algorithm = str(status.get("algorithm", specs.get(variant, variant)))
        _check_name("algorithm", algorithm, path)
        entry = {"run": f"{layout.RUNS_DIR}/{variant}/seed-{seed}", "variant": variant,
                 "algorithm": algorithm, "seed": seed, "files": files, "episodes": None}
        csv = os.path.join(path, EPISODES_FILE)
        if os.path.isfile(csv):
            header, rows, digest, lines = _episodes(csv, state["header"])
            state["header"] = header
            prefix = f"{name},{variant},{algorithm},{seed},"
            state["lines"] += [prefix + line for line in lines]
            entry["episodes"] = {"rows": rows, "sha256": digest}
        runs.append(entry)
    return {"name": name, "files": _files(folder), "runs": runs}


def _gzip(data):
    """gzip bytes without a time stamp or file name: the same input packs to the same bytes."""
    buf = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buf, compresslevel=9, mtime=0) as f:
        f.write(data)
    return buf.getvalue()


def _trainer_columns():
    """The trainer's episodes.csv columns (an archive of runs without any episode)."""
    from ..training import episode_columns

    return episode_columns()


def pack(src, out, finished_only=False):
    """Write the archive ``out`` (NAME.csv.gz and NAME.json.gz beside it) of the
    experiment folder, or folder of experiment folders, ``src``.

    ``finished_only`` keeps only the finished runs (layout.is_finished);
    otherwise every run folder is kept, failed and unfinished ones too.
    Returns a dict: archive, index, experiments, runs, rows. uavrelay.Error
    naming the file for a folder that is not an experiment, a file that is
    not text, or an episodes.csv that would not unpack byte for byte;
    ValueError for an ``out`` without the .csv.gz suffix.
    """
    from .. import __version__

    out = os.fspath(out)
    index_file = index_path(out)
    src = os.fspath(src)
    if not os.path.isdir(src):
        raise _error(f"{src}: not an experiment folder (no such directory)")
    found, top_files = _experiments(src)
    state = {"header": None, "lines": []}
    experiments = [_pack_experiment(n, f, finished_only, state) for n, f in found]
    header = state["header"] or ",".join(_trainer_columns())
    csv = "\n".join([",".join(ID_COLUMNS) + "," + header, *state["lines"]]) + "\n"
    index = {"format": FORMAT, "format_version": FORMAT_VERSION, "library_version": __version__,
             "columns": [*ID_COLUMNS, *header.split(",")],
             "rows": len(state["lines"]), "files": top_files, "experiments": experiments}
    folder = os.path.dirname(os.path.abspath(out))
    os.makedirs(folder, exist_ok=True)
    layout.write_file_atomic(out, _gzip(csv.encode("ascii")))
    layout.write_file_atomic(index_file, _gzip(
        (json.dumps(index, indent=1, sort_keys=False) + "\n").encode("utf-8")))
    return {"archive": out, "index": index_file, "experiments": len(experiments),
            "runs": sum(len(e["runs"]) for e in experiments), "rows": len(state["lines"])}


def unpack(archive, out):
    """Re-create the archived folders under ``out``, byte for byte (no checkpoints).

    uavrelay.Error when a file to write exists already (nothing is
    overwritten), or when an episodes.csv does not match the SHA-256 the
    index recorded. Returns the number of run folders written.
    """
    a = open_archive(archive)
    out = os.fspath(out)
    targets = []
    for name, text in a.files.items():
        targets.append((os.path.join(out, name), text.encode("utf-8")))
    for exp in a.experiments():
        base = out if exp.name_in_archive == ROOT else os.path.join(out, exp.name_in_archive)
        for name, text in exp.files.items():
            targets.append((os.path.join(base, name), text.encode("utf-8")))
        for key in exp.run_keys():
            folder = os.path.join(base, *key.split("/"))
            targets.append((folder, None))
            for name, text in exp.run(key)["files"].items():
                targets.append((os.path.join(folder, name), text.encode("utf-8")))
            data = exp.episodes_bytes(key)
            if data is not None:
                targets.append((os.path.join(folder, EPISODES_FILE), data))
    for path, data in targets:
        if data is not None and os.path.exists(path):
            raise _error(f"{path}: exists already; unpack into an empty or new folder")
    for path, data in targets:
        if data is None:
            os.makedirs(path, exist_ok=True)
        else:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            layout.write_file_atomic(path, data)
    return sum(len(e.run_keys()) for e in a.experiments())
