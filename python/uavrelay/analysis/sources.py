"""Where the analysis reads an experiment from: its folder, or an archive of it.

``open_source(path)`` gives the same questions the same answers for an
experiment folder (experiments.layout) and for an archived experiment
(``NAME.csv.gz`` or ``NAME.csv.gz/SUB``, experiments.archive): the
experiment's spec, which run folders exist, their status, run.json and
history, and the experiment-level JSON files (baselines.json). An archive
is read-only: caches are not written back into it.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from .. import _core
from ..experiments import archive_reader, layout


def _parse_json(text):
    """A JSON object from ``text``, or None (missing, unreadable, not an object)."""
    if text is None:
        return None
    try:
        doc = json.loads(text)
    except ValueError:
        return None
    return doc if isinstance(doc, dict) else None


class FolderSource:
    """An experiment folder on disk."""

    read_only = False

    def __init__(self, path):
        self.root = Path(path)
        self.path = str(self.root)
        self.name = self.root.name

    def read_experiment(self):
        root = self.root
        if not root.is_dir():
            raise _core.Error(f"{root}: not an experiment folder (no such directory)")
        if not (root / layout.EXPERIMENT_FILE).is_file():
            raise _core.Error(f"{root}: not an experiment folder (no {layout.EXPERIMENT_FILE}; "
                              f"write one with: uavrelay experiment ... --out {root})")
        return dict(layout.read_experiment(root))

    def seeds_found(self, variant):
        """The k of every runs/<variant>/seed-<k> folder, in name order."""
        vdir = self.root / layout.RUNS_DIR / variant
        seeds = []
        if vdir.is_dir():
            for folder in sorted(vdir.glob("seed-*")):
                try:
                    seeds.append(int(folder.name[len("seed-"):]))
                except ValueError:
                    continue
        return seeds

    def folder(self, variant, seed):
        return layout.run_dir(self.root, variant, seed)

    def has_run(self, variant, seed):
        return os.path.isdir(self.folder(variant, seed))

    def status(self, variant, seed):
        return layout.read_status(self.folder(variant, seed))

    def episodes_written(self, variant, seed):
        return layout.episodes_written(self.folder(variant, seed))

    def run_json(self, variant, seed):
        """The parsed run.json, or None (missing or unreadable)."""
        try:
            text = Path(self.folder(variant, seed), "run.json").read_text()
        except OSError:
            return None
        return _parse_json(text)

    def history(self, variant, seed):
        from ..training import read_history

        return read_history(self.folder(variant, seed))

    def read_json(self, name):
        """An experiment-level JSON file as a dict, or None (missing or unreadable)."""
        try:
            return _parse_json((self.root / name).read_text())
        except OSError:
            return None

    def write_json(self, name, doc):
        # uavrelay.Error naming the file and the cause on a full disk
        layout.write_file_atomic(self.root / name, json.dumps(doc))


class ArchiveSource:
    """An experiment inside an archive (NAME.csv.gz or NAME.csv.gz/SUB)."""

    read_only = True

    def __init__(self, path):
        self.experiment = archive_reader.open_experiment(path)
        self.path = self.experiment.path
        self.name = self.experiment.name

    def read_experiment(self):
        text = self.experiment.read_text(layout.EXPERIMENT_FILE)
        where = f"{self.path}/{layout.EXPERIMENT_FILE}"
        if text is None:
            raise _core.Error(f"{self.path}: the archive holds no {layout.EXPERIMENT_FILE}")
        doc = _parse_json(text)
        if doc is None or doc.get("format") != layout.FORMAT:
            raise _core.Error(f"{where}: not an uavrelay experiment")
        return doc

    def _key(self, variant, seed):
        return f"{layout.RUNS_DIR}/{variant}/seed-{int(seed)}"

    def seeds_found(self, variant):
        # In the order the folder's glob gives: by name, so seed-10 before seed-2.
        runs = [self.experiment.run(k) for k in self.experiment.run_keys()]
        return [r["seed"] for r in sorted((r for r in runs if r["variant"] == variant),
                                          key=lambda r: f"seed-{r['seed']}")]

    def folder(self, variant, seed):
        return f"{self.path}/{self._key(variant, seed)}"

    def has_run(self, variant, seed):
        return self.experiment.has_run(self._key(variant, seed))

    def _file(self, variant, seed, name):
        key = self._key(variant, seed)
        if not self.experiment.has_run(key):
            return None
        return self.experiment.run(key)["files"].get(name)

    def status(self, variant, seed):
        return _parse_json(self._file(variant, seed, layout.STATUS_FILE))

    def episodes_written(self, variant, seed):
        key = self._key(variant, seed)
        if not self.experiment.has_run(key):
            return 0
        return (self.experiment.run(key)["episodes"] or {}).get("rows", 0)

    def run_json(self, variant, seed):
        return _parse_json(self._file(variant, seed, "run.json"))

    def history(self, variant, seed):
        return self.experiment.history(self._key(variant, seed))

    def read_json(self, name):
        return _parse_json(self.experiment.read_text(name))

    def write_json(self, name, doc):
        raise _core.Error(f"{self.path}: an archive is read-only; cannot write {name}")


def open_source(path):
    """FolderSource or ArchiveSource, by the form of ``path`` (a .csv.gz names an archive)."""
    if archive_reader.is_archive_path(path):
        return ArchiveSource(path)
    return FolderSource(path)
