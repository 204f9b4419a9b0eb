"""Finished runs of other experiment folders taken over instead of trained again.

Training is deterministic on one machine and build: a run is fixed by its
algorithm, its seed, its number of episodes, the agent options its algorithm
resolves to, the training options and the environment. Two sweeps whose
configurations differ only in keys a run does not read (another algorithm's
learning rates, say) therefore train that run identically, and
``uavrelay.experiments.run(..., reuse=[folder, ...])`` copies it from the
first folder that holds it finished instead of training it again.

The fingerprint compares exactly those inputs, each resolved by the library's
own readers (``agent_options``, ``train_options``, the configuration's
``env`` with the observation mode the algorithm sets), and the library
version of run.json. A run is copied without its checkpoint (the checkpoint
records the other experiment's whole configuration, which a resume would
refuse), and its status.json says where it came from.
"""
from __future__ import annotations

import json
import os
import shutil

from . import layout

COPIED_FILES = ("episodes.csv", "run.json")


def fingerprint(config_yaml, algorithm, seed, episodes, overrides=None):
    """What a run's result depends on, as plain data (equal dicts: equal runs)."""
    import uavrelay

    config = uavrelay.config_from_yaml(config_yaml, overrides=overrides or None)
    agent = uavrelay.agent_options(config, algorithm)
    train = dict(uavrelay.train_options(config), episodes=int(episodes))
    train.pop("tune_allocator", None)  # the speed of the process, not the result
    train.pop("env_threads", None)  # likewise (the numbers do not depend on it)
    env = config.get("env")
    env["observation"]["mode"] = agent["observation"]
    return {"algorithm": algorithm, "seed": int(seed), "agent": agent, "train": train,
            "env": env}


def _run_fingerprint(folder, library_version):
    """The fingerprint of a finished run folder trained by ``library_version``,
    or None (another version, or a run.json this version cannot read)."""
    import uavrelay

    try:
        with open(os.path.join(folder, "run.json")) as f:
            run = json.load(f)
        if run.get("library_version") != library_version:
            return None
        return fingerprint(run["config_yaml"], run["algorithm"], run["seed"], run["episodes"])
    except (OSError, ValueError, KeyError, TypeError, uavrelay.Error):
        return None


def check_folders(reuse, out):
    """The reuse folders as absolute paths; ValueError naming a bad one."""
    if reuse is None:
        return []
    if isinstance(reuse, (str, os.PathLike)):
        reuse = [p for p in os.fspath(reuse).split(",") if p]
    folders = []
    for p in reuse:
        path = os.path.abspath(os.fspath(p))
        if not os.path.isfile(os.path.join(path, layout.EXPERIMENT_FILE)):
            raise ValueError(f"reuse: {path} is not an experiment folder (no "
                             f"{layout.EXPERIMENT_FILE})")
        if path == out:
            raise ValueError(f"reuse: {path} is the experiment folder itself")
        folders.append(path)
    return folders


def find(task, folders, library_version):
    """The first run folder among ``folders`` that trained ``task`` identically, or None."""
    wanted = None
    for root in folders:
        candidate = layout.run_dir(root, task["variant"], task["seed"])
        if not layout.is_finished(candidate, task["episodes"]):
            continue
        found = _run_fingerprint(candidate, library_version)
        if found is None:
            continue
        if wanted is None:
            wanted = fingerprint(task["config_yaml"], task["algorithm"], task["seed"],
                                 task["episodes"], task["overrides"])
        if found == wanted:
            return candidate
    return None


def copy_run(source, task):
    """Copies a finished run into the task's folder; returns its status dict."""
    dest = task["run_dir"]
    os.makedirs(dest, exist_ok=True)
    for name in os.listdir(dest):  # an unfinished attempt's files
        path = os.path.join(dest, name)
        if os.path.isdir(path):
            shutil.rmtree(path)
        else:
            os.remove(path)
    for name in COPIED_FILES:
        shutil.copy2(os.path.join(source, name), os.path.join(dest, name))
    status = dict(layout.read_status(source))
    status.update(variant=task["variant"], reused_from=source, reused=layout.now_iso())
    layout.write_json_atomic(os.path.join(dest, layout.STATUS_FILE), status)
    return status
