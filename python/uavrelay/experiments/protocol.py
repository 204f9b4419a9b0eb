"""Protocol files: a sweep (or a study) and its report, stated in YAML.

    protocol = uavrelay.experiments.load_protocol("configs/protocols/compare.yaml")
    summary = uavrelay.experiments.run_protocol(protocol, out_root="results", workers=2)

A protocol file is one YAML mapping; its keys (any other is a ValueError
naming the file and the key):

    description  text (optional)
    kind         "sweep" (default): ``uavrelay.experiments.run``, then the report;
                 "study": a command of a study script (``study``), no report
    config       the configuration file, relative to the protocol file
                 (default: the built-in defaults)
    algos        variant names, a list or "td3,etd3" (default the three algorithms)
    seeds        "0-19", "0,3,7" or a list of integers (default "0-4")
    episodes     training episodes per run (default: the configuration's)
    out          the experiment folder, relative to the results root (required)
    set          ["KEY=VALUE", ...], overrides on top of ``config``
    set_from     a file, relative to the results root, that holds more
                 overrides as ``--set KEY=VALUE ...`` (written by another
                 protocol, e.g. a study that tunes); a missing or empty file is
                 a ValueError
    after        the protocol (a file name in the same folder, without .yaml)
                 that writes ``set_from``, named in that error
    reuse        experiment folders, relative to the results root, whose
                 identically trained finished runs are copied (``run(reuse=)``)
    report       {oracle_episodes: N, pca_maps: M} (write_report's arguments;
                 {} for its defaults), or false for no report (default)
    study        kind "study" only: {script: PATH relative to the protocol
                 file, command: NAME}; it runs as
                 ``python SCRIPT NAME --config C --algos A --seeds S
                 --episodes E --out ROOT/OUT --workers W``

``Protocol.commands`` gives the equivalent command lines (``uavrelay
experiment ...``, ``uavrelay report ...``), which ``uavrelay experiment
--protocol`` prints before it runs them. docs/experiments.md.
"""
from __future__ import annotations

import dataclasses
import os
import shlex
import subprocess
import sys

from .._validate import check_int
from ..training import ALGORITHMS
from . import layout

KINDS = ("sweep", "study")
KEYS = ("description", "kind", "config", "algos", "seeds", "episodes", "out", "set", "set_from",
        "after", "reuse", "report", "study")
SWEEP_ONLY = ("set", "set_from", "after", "reuse", "report")
REPORT_KEYS = ("oracle_episodes", "pca_maps")
STUDY_KEYS = ("script", "command")
DEFAULT_SEEDS = "0-4"


@dataclasses.dataclass(frozen=True)
class Protocol:
    """A parsed protocol file (load_protocol); paths resolved against the file's folder."""

    path: str
    name: str
    description: str
    kind: str
    config: str | None
    algos: tuple
    seeds: tuple
    seeds_text: str
    episodes: int | None
    out: str
    overrides: tuple
    set_from: str | None
    after: str | None
    reuse: tuple
    report: dict | None
    study: dict | None

    def out_dir(self, out_root="results"):
        """The experiment folder: OUT_ROOT/out."""
        return os.path.join(os.fspath(out_root), self.out)

    def all_overrides(self, out_root="results"):
        """``set``, then the overrides of the ``set_from`` file (read now)."""
        extra = [] if self.set_from is None else _read_set_from(self, out_root)
        return [*self.overrides, *extra]

    def sweep_arguments(self, out_root="results", workers=None, scheduler=None, progress=True):
        """The keyword arguments of ``uavrelay.experiments.run`` for a sweep."""
        self._require("sweep")
        reuse = [os.path.join(os.fspath(out_root), r) for r in self.reuse] or None
        return {"config": self.config, "algos": list(self.algos), "seeds": list(self.seeds),
                "episodes": self.episodes, "out": self.out_dir(out_root), "workers": workers,
                "scheduler": scheduler, "overrides": self.all_overrides(out_root),
                "progress": progress, "reuse": reuse}

    def study_command(self, out_root="results", workers=None):
        """The argv of a study (kind "study"), run with this interpreter."""
        from ..machine import nproc

        self._require("study")
        argv = [sys.executable, self.study["script"], self.study["command"]]
        if self.config is not None:
            argv += ["--config", self.config]
        argv += ["--algos", ",".join(self.algos), "--seeds", self.seeds_text]
        if self.episodes is not None:
            argv += ["--episodes", str(self.episodes)]
        return argv + ["--out", self.out_dir(out_root),
                       "--workers", str(nproc() if workers is None else workers)]

    def commands(self, out_root="results", workers=None):
        """The command lines this protocol amounts to, as argv lists: the study's,
        or ``uavrelay experiment ...`` and (with ``report``) ``uavrelay report ...``."""
        if self.kind == "study":
            return [self.study_command(out_root, workers)]
        argv = ["uavrelay", "experiment"]
        if self.config is not None:
            argv += ["--config", self.config]
        for o in self.all_overrides(out_root):
            argv += ["--set", o]
        argv += ["--algos", ",".join(self.algos), "--seeds", self.seeds_text]
        if self.episodes is not None:
            argv += ["--episodes", str(self.episodes)]
        argv += ["--out", self.out_dir(out_root)]
        if self.reuse:
            argv += ["--reuse", ",".join(os.path.join(os.fspath(out_root), r)
                                         for r in self.reuse)]
        if workers is not None:
            argv += ["--workers", str(workers)]
        out = [argv]
        if self.report is not None:
            out.append(["uavrelay", "report", self.out_dir(out_root),
                        *(a for k, v in self.report.items()
                          for a in (f"--{k.replace('_', '-')}", str(v)))])
        return out

    def _require(self, kind):
        if self.kind != kind:
            raise ValueError(f"{self.path}: kind is {self.kind!r}, not {kind!r}")


def _error(path, key, message):
    return ValueError(f"{path}: {key}: {message}")


def _read_yaml(path):
    import yaml

    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise ValueError(f"{path}: cannot read the protocol file: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not YAML: {e}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a mapping of protocol keys, got "
                         f"{type(doc).__name__}")
    unknown = [k for k in doc if k not in KEYS]
    if unknown:
        import difflib

        near = difflib.get_close_matches(str(unknown[0]), KEYS, n=1)
        hint = f" (did you mean {near[0]}?)" if near else ""
        raise ValueError(f"{path}: unknown key {unknown[0]!r}{hint}; known keys: "
                         f"{', '.join(KEYS)}")
    return doc


def _string(path, doc, key, required=False):
    value = doc.get(key)
    if value is None:
        if required:
            raise _error(path, key, "required")
        return None
    if not isinstance(value, str) or not value.strip():
        raise _error(path, key, f"expected a non-empty string, got {value!r}")
    return value


def _strings(path, doc, key):
    value = doc.get(key, [])
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise _error(path, key, f"expected a list of strings, got {value!r}")
    return tuple(value)


def _relative(path, key, value):
    if value is not None and (os.path.isabs(value) or ".." in value.split("/")):
        raise _error(path, key, f"expected a path inside the results root, got {value!r}")
    return value


def _beside(path, value):
    """``value`` resolved against the protocol file's folder (normalised)."""
    if value is None or os.path.isabs(value):
        return value
    return os.path.normpath(os.path.join(os.path.dirname(path), value))


def _options(path, doc, key, names, check):
    value = doc.get(key)
    if value is None or value is False:
        return None
    if not isinstance(value, dict):
        raise _error(path, key, f"expected a mapping of {', '.join(names)}, got {value!r}")
    for k in value:
        if k not in names:
            raise _error(path, f"{key}.{k}", f"unknown key; known keys: {', '.join(names)}")
    return check(value)


def _report(path, doc):
    def check(value):
        out = {}
        for k, minimum in (("oracle_episodes", 0), ("pca_maps", 6)):
            if k in value:
                try:
                    out[k] = check_int(k, value[k], minimum)
                except ValueError as e:
                    raise ValueError(f"{path}: report.{e}") from None
        return out
    return _options(path, doc, "report", REPORT_KEYS, check)


def _study(path, doc, kind):
    def check(value):
        for k in STUDY_KEYS:
            if not isinstance(value.get(k), str) or not value[k]:
                raise _error(path, f"study.{k}", f"expected a non-empty string, "
                                                 f"got {value.get(k)!r}")
        return {"script": _beside(path, value["script"]), "command": value["command"]}
    study = _options(path, doc, "study", STUDY_KEYS, check)
    if kind == "study" and study is None:
        raise _error(path, "study", "required with kind: study ({script: ..., command: ...})")
    if kind == "sweep" and study is not None:
        raise _error(path, "study", "only with kind: study")
    return study


def load_protocol(path):
    """The Protocol of a YAML file, every key checked (ValueError naming the file
    and the key: an unknown key, a wrong type, a bad seed or variant name)."""
    path = os.fspath(path)
    doc = _read_yaml(path)
    kind = doc.get("kind", "sweep")
    if kind not in KINDS:
        raise _error(path, "kind", f"must be one of {', '.join(KINDS)}, got {kind!r}")
    if kind == "study":
        for key in SWEEP_ONLY:
            if key in doc:
                raise _error(path, key, "only with kind: sweep (a study has no overrides, "
                                        "reuse or report)")
    algos = doc.get("algos", ",".join(ALGORITHMS))
    seeds = doc.get("seeds", DEFAULT_SEEDS)
    try:
        layout.parse_variants(algos)
        seed_list = layout.parse_seeds(seeds)
        episodes = check_int("episodes", doc.get("episodes"), 1, allow_none=True)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
    seeds_text = seeds if isinstance(seeds, str) else ",".join(map(str, seed_list))
    overrides = _strings(path, doc, "set")
    for o in overrides:
        if "=" not in o:
            raise _error(path, "set", f"expected KEY=VALUE, got {o!r}")
    name = os.path.splitext(os.path.basename(path))[0]
    return Protocol(
        path=path, name=name, description=_string(path, doc, "description") or "", kind=kind,
        config=_beside(path, _string(path, doc, "config")),
        algos=tuple(a.strip() for a in algos.split(",")) if isinstance(algos, str)
        else tuple(algos),
        seeds=tuple(seed_list), seeds_text=seeds_text, episodes=episodes,
        out=_relative(path, "out", _string(path, doc, "out", required=True)),
        overrides=overrides,
        set_from=_relative(path, "set_from", _string(path, doc, "set_from")),
        after=_string(path, doc, "after"),
        reuse=tuple(_relative(path, "reuse", r) for r in _strings(path, doc, "reuse")),
        report=_report(path, doc), study=_study(path, doc, kind))


def _read_set_from(protocol, out_root):
    file = os.path.join(os.fspath(out_root), protocol.set_from)
    try:
        with open(file) as f:
            text = f.read()
    except FileNotFoundError:
        text = ""
    if not text.strip():
        first = ""
        if protocol.after:
            writer = os.path.join(os.path.dirname(protocol.path), protocol.after + ".yaml")
            first = (f"; run `uavrelay experiment --protocol {writer} --out-root "
                     f"{os.fspath(out_root)}` first")
        raise ValueError(f"{protocol.path}: set_from: {file} is missing or empty{first}")
    tokens = shlex.split(text)
    if len(tokens) % 2 or any(t != "--set" for t in tokens[::2]) \
            or any("=" not in t for t in tokens[1::2]):
        raise ValueError(f"{protocol.path}: set_from: {file}: expected '--set KEY=VALUE' "
                         f"pairs, got {text.strip()!r}")
    return tokens[1::2]


def run_protocol(protocol, out_root="results", workers=None, scheduler=None, progress=True,
                 on_summary=None):
    """Run a protocol (a Protocol or the path of its file) under ``out_root``.

    A sweep runs ``uavrelay.experiments.run`` (finished runs are skipped,
    unfinished ones resumed), calls ``on_summary(summary)`` if given, and
    writes the report unless a run failed; it returns the summary DataFrame,
    with ``attrs["report"]`` the path of report.md (None without one). A
    study runs its script with this interpreter and returns None;
    uavrelay.Error when the script exits with a non-zero status.
    """
    from .. import _core

    if not isinstance(protocol, Protocol):
        protocol = load_protocol(protocol)
    if protocol.kind == "study":
        argv = protocol.study_command(out_root, workers)
        status = subprocess.run(argv).returncode
        if status:
            raise _core.Error(f"{protocol.path}: {shlex.join(argv)} exited with status {status}")
        return None
    from .runner import run

    summary = run(**protocol.sweep_arguments(out_root, workers, scheduler, progress))
    if on_summary is not None:
        on_summary(summary)
    summary.attrs["report"] = None
    if protocol.report is not None and not summary.attrs["failed"]:
        from ..report import write_report

        report_argv = protocol.commands(out_root, workers)[-1]
        summary.attrs["report"] = write_report(protocol.out_dir(out_root), **protocol.report,
                                               command=shlex.join(report_argv))
    return summary
