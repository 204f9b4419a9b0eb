"""Reading a sweep archive (NAME.csv.gz and its index NAME.json.gz, written by
``uavrelay.experiments.archive.pack``) without unpacking it to disk.

    a = open_archive("docs/results/tune.csv.gz")
    [e.name for e in a.experiments()]                 # ['a1e-3_c3e-4', 'lr1e-3', ...]
    e = open_experiment("docs/results/tune.csv.gz/lr1e-3")
    e.read_json("experiment.json"), e.run_keys(), e.history("runs/td3/seed-100")

A path names an archived experiment as ``NAME.csv.gz`` (an archive of one
experiment) or ``NAME.csv.gz/SUB`` (the experiment that was the sub-folder
SUB of the packed folder). uavrelay.Error, naming the file, for a missing
or foreign archive and for an index that does not match its CSV.
"""
from __future__ import annotations

import gzip
import hashlib
import io
import json
import os

FORMAT = "uavrelay-archive"
FORMAT_VERSION = 1
SUFFIX = ".csv.gz"
INDEX_SUFFIX = ".json.gz"
ROOT = "."
ID_COLUMNS = ("experiment", "variant", "algorithm", "seed")
EPISODES_FILE = "episodes.csv"


def _error(message):
    from .._core import Error

    return Error(message)


def index_path(archive):
    """NAME.json.gz of NAME.csv.gz; ValueError for a path without the .csv.gz suffix."""
    archive = os.fspath(archive)
    if not archive.endswith(SUFFIX):
        raise ValueError(f"archive: expected a path ending in {SUFFIX}, got {archive!r}")
    return archive[:-len(SUFFIX)] + INDEX_SUFFIX


def split_path(path):
    """(archive, experiment) of ``NAME.csv.gz`` (experiment None: the only one)
    or ``NAME.csv.gz/SUB``; None for a path that names no archive."""
    text = os.fspath(path).rstrip("/")
    if text.endswith(SUFFIX):
        return text, None
    head, sep, tail = text.rpartition(SUFFIX + "/")
    if sep and tail and "/" not in tail:
        return head + SUFFIX, tail
    return None


def is_archive_path(path):
    """Whether ``path`` names an archive or an experiment inside one (by its form)."""
    return split_path(path) is not None


def _read_gzip(path, what):
    try:
        with open(path, "rb") as f:
            return gzip.decompress(f.read())
    except FileNotFoundError:
        raise _error(f"{path}: no such {what}") from None
    except (OSError, EOFError) as e:
        raise _error(f"{path}: not a gzip {what}: {getattr(e, 'strerror', None) or e}") from None


class Archive:
    """The index of an archive, and its episodes read on first use."""

    def __init__(self, path):
        self.path = os.fspath(path)
        self.index_file = index_path(self.path)
        if not os.path.isfile(self.path):
            raise _error(f"{self.path}: no such archive")
        try:
            doc = json.loads(_read_gzip(self.index_file, "archive index").decode("utf-8"))
        except (ValueError, UnicodeDecodeError) as e:
            raise _error(f"{self.index_file}: not an archive index ({e})") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise _error(f"{self.index_file}: not an uavrelay archive index (format "
                         f"{doc.get('format') if isinstance(doc, dict) else None!r}, expected "
                         f"{FORMAT!r})")
        if doc.get("format_version") != FORMAT_VERSION:
            raise _error(f"{self.index_file}: format_version {doc.get('format_version')!r}; "
                         f"this uavrelay reads version {FORMAT_VERSION}")
        self.index = doc
        self.columns = list(doc["columns"])
        self.files = dict(doc.get("files", {}))
        self._experiments = [ArchivedExperiment(self, e) for e in doc["experiments"]]
        self._lines = None

    @property
    def name(self):
        """The archive's file name without .csv.gz (the packed folder's name)."""
        return os.path.basename(self.path)[:-len(SUFFIX)]

    def experiments(self):
        return list(self._experiments)

    def experiment(self, name=None):
        """The archived experiment ``name`` (a sub-folder's name, or "."); None:
        the only one. uavrelay.Error naming the names there are otherwise."""
        names = [e.name_in_archive for e in self._experiments]
        if name is None:
            if len(self._experiments) == 1:
                return self._experiments[0]
            raise _error(f"{self.path}: holds {len(names)} experiments ({', '.join(names)}); "
                         f"name one as {self.path}/{names[0] if names else 'NAME'}")
        for e in self._experiments:
            if e.name_in_archive == name:
                return e
        raise _error(f"{self.path}/{name}: no such experiment in the archive (it holds: "
                     f"{', '.join(names) or 'none'})")

    def _episode_lines(self):
        """The CSV's lines without their id columns, and where each run's rows start."""
        if self._lines is not None:
            return self._lines
        try:
            text = _read_gzip(self.path, "archive").decode("ascii")
        except UnicodeDecodeError:
            raise _error(f"{self.path}: not an archive's CSV (not ASCII)") from None
        lines = text.split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        if not lines or lines[0] != ",".join(self.columns):
            raise _error(f"{self.path}: its columns do not match {self.index_file}'s; the two "
                         f"files are not one archive")
        if len(lines) - 1 != self.index.get("rows"):
            raise _error(f"{self.path}: {len(lines) - 1} episode rows, {self.index_file} "
                         f"lists {self.index.get('rows')}; the two files are not one archive")
        starts, body, at = {}, [], 1
        for e in self._experiments:
            for key in e.run_keys():
                run = e.run(key)
                rows = (run["episodes"] or {}).get("rows", 0)
                prefix = f"{e.name_in_archive},{run['variant']},{run['algorithm']},{run['seed']},"
                chunk = lines[at:at + rows]
                if len(chunk) != rows or not all(line.startswith(prefix) for line in chunk):
                    raise _error(f"{self.path}: the rows of {e.path}/{key} are not where "
                                 f"{self.index_file} puts them (lines {at + 1}-{at + rows})")
                starts[(e.name_in_archive, key)] = len(body)
                body += [line[len(prefix):] for line in chunk]
                at += rows
        self._lines = (",".join(self.columns[len(ID_COLUMNS):]), body, starts)
        return self._lines

    def episodes(self):
        """Every run's episodes as one DataFrame: the id columns, then episodes.csv's."""
        import pandas as pd

        return pd.read_csv(self.path, float_precision="round_trip",
                           dtype={"experiment": str, "variant": str, "algorithm": str})


class ArchivedExperiment:
    """One experiment of an archive: its files, its runs' files and episodes."""

    def __init__(self, archive, entry):
        self.archive = archive
        self.name_in_archive = entry["name"]
        self.files = dict(entry.get("files", {}))
        self._runs = {r["run"]: r for r in entry["runs"]}

    @property
    def path(self):
        """How to name it: NAME.csv.gz, or NAME.csv.gz/SUB."""
        if self.name_in_archive == ROOT:
            return self.archive.path
        return f"{self.archive.path}/{self.name_in_archive}"

    @property
    def name(self):
        """The experiment folder's name when it was packed."""
        return self.archive.name if self.name_in_archive == ROOT else self.name_in_archive

    def read_text(self, name):
        """The text of an experiment-level file (experiment.json, ...), or None."""
        return self.files.get(name)

    def read_json(self, name):
        text = self.files.get(name)
        if text is None:
            return None
        try:
            return json.loads(text)
        except ValueError as e:
            raise _error(f"{self.path}/{name}: not valid JSON ({e})") from None

    def run_keys(self):
        """The archived run folders, as runs/<variant>/seed-<k>, in archive order."""
        return list(self._runs)

    def run(self, key):
        """The index entry of a run: variant, algorithm, seed, files, episodes."""
        try:
            return self._runs[key]
        except KeyError:
            raise _error(f"{self.path}/{key}: no such run in the archive") from None

    def has_run(self, key):
        return key in self._runs

    def episodes_sha256(self, key):
        """The SHA-256 of the run's episodes.csv ("" without one)."""
        return (self.run(key)["episodes"] or {}).get("sha256", "")

    def episodes_bytes(self, key):
        """The run's episodes.csv as it was packed (None without one); uavrelay.Error
        when it does not match the SHA-256 of the index."""
        meta = self.run(key)["episodes"]
        if meta is None:
            return None
        header, body, starts = self.archive._episode_lines()
        at = starts[(self.name_in_archive, key)]
        data = ("\n".join([header, *body[at:at + meta["rows"]]]) + "\n").encode("ascii")
        if hashlib.sha256(data).hexdigest() != meta["sha256"]:
            raise _error(f"{self.path}/{key}/{EPISODES_FILE}: does not match the SHA-256 "
                         f"in {self.archive.index_file}")
        return data

    def history(self, key):
        """The run's episodes.csv as a DataFrame, as uavrelay.read_history reads the file."""
        from ..training import parse_history

        data = self.episodes_bytes(key)
        where = f"{self.path}/{key}"
        if data is None:
            raise _error(f"{where}: no {EPISODES_FILE} (not a training run folder, or no "
                         f"episode written yet)")
        return parse_history(io.BytesIO(data), f"{where}/{EPISODES_FILE}")


def open_archive(path):
    """The Archive at NAME.csv.gz (its index NAME.json.gz beside it)."""
    return Archive(path)


def experiments_at(path):
    """The experiments a path names: every one of NAME.csv.gz, or NAME.csv.gz/SUB alone."""
    parts = split_path(path)
    if parts is None:
        raise ValueError(f"path: {os.fspath(path)!r} names no archive (NAME{SUFFIX} or "
                         f"NAME{SUFFIX}/SUB)")
    archive = open_archive(parts[0])
    return [archive.experiment(parts[1])] if parts[1] else archive.experiments()


def open_experiment(path):
    """The ArchivedExperiment a path names (NAME.csv.gz or NAME.csv.gz/SUB);
    ValueError for a path that names no archive."""
    parts = split_path(path)
    if parts is None:
        raise ValueError(f"path: {os.fspath(path)!r} names no archive (NAME{SUFFIX} or "
                         f"NAME{SUFFIX}/SUB)")
    archive, name = parts
    return open_archive(archive).experiment(name)
