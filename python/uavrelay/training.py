"""``uavrelay.train``: TD3, TD3-PCA and E-TD3 training from Python.

    history = uavrelay.train("configs/quick.yaml", algo="etd3", seed=0,
                             out="runs/quick-etd3")
    history.plot(x="episode", y=["return", "eval_return"])

The loop runs in C++ (``uavrelay._rl.Trainer``, cpp/include/uavrelay/rl/
trainer.hpp) with the GIL released; this module resolves the arguments and
turns the per-episode history into a pandas DataFrame with the columns of
``episodes.csv`` (``uavrelay.EPISODE_COLUMNS``). Ctrl-C stops training at
an environment-step boundary and raises ``KeyboardInterrupt``; the last
checkpoint of the run folder is intact and ``resume=True`` continues from it.
"""
from __future__ import annotations

import os
import warnings

import numpy as np

from . import _core
from ._rl_loader import require_rl, rl
from ._validate import PROGRESS_MODES, check_int, progress_mode  # noqa: F401 (PROGRESS_MODES)

ALGORITHMS = tuple(_core.agent_algorithms())
# Columns of the history that hold counts (int64 in the DataFrame, as
# pandas.read_csv reads them from episodes.csv).
INT_COLUMNS = ("episode", "steps", "updates", "total_steps")

CHECKPOINT_FILE = _core.CHECKPOINT_FILE
EPISODES_FILE = _core.EPISODES_FILE
RUN_FILE = _core.RUN_FILE

# Raised by the trainer; registered by _core so that it exists before _rl is loaded.
TrainingError = _core.TrainingError


class FolderLockWarning(UserWarning):
    """A run or experiment folder's lock, left by a process that ended without
    releasing it (killed, crashed), was taken over."""


EPISODE_COLUMNS = _core.EPISODE_COLUMNS


class RunFolderError(ValueError):
    """A run folder that cannot take the run asked for (check_run_folder).

    ``kind`` says why: "no_checkpoint" (resume, but the folder holds no
    checkpoint), "holds_run" (a new run, but the folder holds one) or
    "not_a_directory"; ``path`` is the folder and ``field`` the argument at
    fault ("resume" or "out")."""

    def __init__(self, kind, path, field, message):
        super().__init__(message)
        self.kind, self.path, self.field = kind, path, field


def check_run_folder(out, resume=False, command="uavrelay.check_run_folder"):
    """Check before training that the run folder ``out`` can take the run.

    First another writer: when ``out`` is a folder its lock is taken and
    released at once (uavrelay.FolderBusyError naming the holder's host and
    pid; a lock left by a killed process is taken over with a
    FolderLockWarning; ``command`` is what the lock file records meanwhile).
    Then the folder's content: RunFolderError (a ValueError) when
    ``resume`` is set and ``out`` holds no checkpoint.bin, when it is not
    set and ``out`` holds one, or when ``out`` exists and is not a folder.
    Returns ``out`` as a Path. train() makes the same checks while it holds
    the lock; this one lets a caller refuse before building the
    configuration and the agent (``uavrelay train`` does).
    """
    from pathlib import Path

    out = Path(out)
    checkpoint = out / CHECKPOINT_FILE
    if out.is_dir():
        with _core.FolderLock(out, command=command) as probe:
            if probe.taken_over:
                warnings.warn(probe.taken_over_message, FolderLockWarning, stacklevel=2)
    if resume and not checkpoint.exists():
        raise RunFolderError("no_checkpoint", out, "resume",
                             f"resume: '{out}' holds no {CHECKPOINT_FILE} to continue; "
                             f"call with resume=False to start a new run")
    if not resume and checkpoint.exists():
        raise RunFolderError("holds_run", out, "out",
                             f"out: '{out}' already holds a run ({CHECKPOINT_FILE}); "
                             f"pass resume=True to continue it, or choose another out")
    if out.exists() and not out.is_dir():
        raise RunFolderError("not_a_directory", out, "out",
                             f"out: '{out}' exists and is not a directory")
    return out


def episode_columns():
    """The columns of episodes.csv and of train()'s DataFrame, in order."""
    return list(EPISODE_COLUMNS)


def tune_allocator():
    """Tune the process's allocators for the agents' updates, once; returns
    whether they are tuned.

    glibc malloc keeps freed blocks up to 32 MiB in its heap and LibTorch's
    CPU allocator is replaced by a caching one, so that an update's
    temporaries are not faulted in afresh each time: updates about 10% faster
    at 16 x 16 maps and 3x at 64 x 64, for up to 1 GiB of freed heap the
    process keeps (also for ``torch`` in the same process). ``uavrelay.train``
    and the CLI do it themselves unless ``train.tune_allocator`` is false;
    call it before updating agents another way. Nothing happens with
    ``UAVRELAY_MALLOC=default`` in the environment. Loads the agents' module
    (LibTorch).
    """
    require_rl()
    return bool(rl().tune_allocator())


def _config(config, overrides):
    return _core.Config.from_any(config, overrides)


def history_frame(columns):
    """A DataFrame of ``{column: array}`` (Trainer.history), counts as int64."""
    import pandas as pd

    df = pd.DataFrame({name: np.asarray(values) for name, values in columns.items()})
    for name in INT_COLUMNS:
        if name in df.columns:
            df[name] = df[name].astype(np.int64)
    return df


def read_history(run_folder):
    """The episodes.csv of a run folder as a DataFrame (empty fields: NaN).

    Raises uavrelay.Error when the folder has no episodes.csv, or when the
    file is not one the trainer wrote (other columns, non-numeric values)."""
    path = os.path.join(os.fspath(run_folder), EPISODES_FILE)
    if not os.path.isfile(path):
        raise _core.Error(f"{os.fspath(run_folder)}: no {EPISODES_FILE} (not a training run "
                          "folder, or no episode written yet)")
    return parse_history(path, path)


def parse_history(source, name):
    """An episodes.csv (a path or a binary file object) as read_history reads it;
    ``name`` is the file its errors name."""
    import pandas as pd

    try:
        # round_trip: pandas' default float parser is off by an ulp at times;
        # the file's 17 digits then give back the trainer's doubles exactly.
        df = pd.read_csv(source, float_precision="round_trip")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise _core.Error(f"{name}: not an episodes file: {e}") from None
    expected = episode_columns()
    if list(df.columns) != expected:
        raise _core.Error(f"{name}: not an episodes file: columns {list(df.columns)[:4]}..., "
                          f"expected {expected[:4]}...")
    bad = [c for c in df.columns if not pd.api.types.is_numeric_dtype(df[c])]
    if bad:
        raise _core.Error(f"{name}: not an episodes file: column {bad[0]!r} is not numeric")
    return df


def agent_defaults(algo="etd3"):
    """The defaults of an algorithm (Table 3 and its switches) as a dict."""
    return _core.agent_defaults(algo)


def agent_options(config=None, algo="etd3", overrides=None):
    """The resolved options ``algo`` trains with under ``config``'s agent section.

    ``config`` and ``overrides`` as in train(); ValueError naming the key for
    an unknown key or a bad value (``agent.etd3.actor_lr: must be > 0``).
    """
    _check_algo(algo)
    return _core.agent_options(_config(config, overrides), algo)


def train_options(config=None, overrides=None):
    """The training schedule (the train section) of a configuration as a dict."""
    return _core.train_options(_config(config, overrides))


def checkpoint_info(run_folder_or_checkpoint):
    """What a checkpoint holds (algorithm, seed, episodes_done, ...), read and checked.

    uavrelay.Error naming the path for a missing, corrupt, truncated or
    foreign file.
    """
    require_rl()
    return rl().checkpoint_info(run_folder_or_checkpoint)


def _check_algo(algo):
    if algo not in ALGORITHMS:
        raise ValueError(f"algo: must be one of {', '.join(ALGORITHMS)}, got {algo!r}")


def make_trainer(config=None, algo="etd3", seed=0, episodes=None, out=None, progress=True,
                 resume=False, overrides=None, callback=None, init=None):
    """The ``_rl.Trainer`` of a run, built but not run (train() runs it)."""
    require_rl()
    _check_algo(algo)
    seed = check_int("seed", seed, 0, allow_none=True)
    episodes = check_int("episodes", episodes, 1, allow_none=True)
    out = "" if out is None else os.fspath(out)
    if resume and not out:
        raise ValueError("resume: needs out, the run folder to continue")
    init = "" if init is None else os.fspath(init)
    cfg = _config(config, overrides)
    trainer = rl().Trainer(cfg, algorithm=algo, seed=seed, episodes=episodes, out=out,
                           resume=bool(resume), progress=progress_mode(progress),
                           on_episode=callback, init=init)
    for note in trainer.warnings:  # a stale lock of the run folder taken over
        warnings.warn(note, FolderLockWarning, stacklevel=3)
    return trainer


def interruption(trainer):
    """Where an interrupted run stopped, and what its run folder still holds.

    A dict: ``episode`` (the unfinished one, 1-based), ``step`` (its steps
    taken), ``episodes_done``, ``episodes`` (the run's total),
    ``checkpoint`` (path or None), ``checkpoint_episode`` (the episodes it
    holds, or None without a checkpoint), ``checkpoint_every`` and ``out``.
    """
    done = int(trainer.episodes_done)
    info = {"episode": done + 1, "step": int(trainer.steps_in_episode), "episodes_done": done,
            "episodes": int(trainer.train_options["episodes"]), "checkpoint": None,
            "checkpoint_episode": None,
            "checkpoint_every": int(trainer.train_options["checkpoint_every"]),
            "out": trainer.out or None}
    if trainer.out:
        path = os.path.join(trainer.out, CHECKPOINT_FILE)
        if os.path.exists(path):
            info["checkpoint"] = path
            try:
                info["checkpoint_episode"] = int(rl().checkpoint_info(path)["episodes_done"])
            except _core.Error:  # pragma: no cover - the trainer never leaves a bad file
                info["checkpoint"] = None
    return info


def interruption_message(info, resume_hint):
    """Two lines for an interrupted run (the CLI and train() use them)."""
    where = (f"interrupted in episode {info['episode']} of {info['episodes']} "
             f"(after {info['step']} of its steps)")
    if not info["out"]:
        return f"{where}; nothing was saved (no run folder, out=None)"
    if info["checkpoint"] is None:
        every = info["checkpoint_every"]
        when = (f"every {every} episodes" if every > 0 else "at the end of the run")
        return (f"{where}; no checkpoint was written yet (one is written {when}), "
                f"so a new run starts over")
    return (f"{where}; the last checkpoint {info['checkpoint']} holds episode "
            f"{info['checkpoint_episode']}.\nresume with: {resume_hint}")


def train(config=None, algo="etd3", seed=0, episodes=None, out=None, progress=True,
          resume=False, overrides=None, callback=None, init=None):
    """Train an agent and return its per-episode history (a pandas DataFrame).

    config     a uavrelay.Config, a dict, the path of a YAML file, or None for
               the defaults; ``overrides`` (dotted keys, as load_config) apply
               on top, e.g. {"agent.critic_lr": 1e-4, "train.eval_every": 5}.
    algo       "td3" (raw map), "td3_pca" (PCA map) or "etd3" (the paper's
               E-TD3: PCA stack, prioritized replay, Huber loss, noise decay).
    seed       the run seed (replaces config.seed; None keeps config's).
    episodes   train.episodes in all, counting those before a resume.
    out        the run folder (episodes.csv, run.json, checkpoint.bin); None
               writes nothing. One writer per folder: while this call runs
               it holds out/.lock, and another train(out=...) or
               ``uavrelay train --out`` on the same folder raises
               uavrelay.FolderBusyError naming this process's host and pid; a
               lock left by a killed process is taken over with a
               FolderLockWarning.
    progress   True (a bar on a terminal, else plain lines), False, or one of
               "auto", "bar", "lines", "none"; written to sys.stderr.
    resume     continue the run in ``out`` from its checkpoint (same resolved
               configuration, algorithm and seed; uavrelay.Error otherwise).
    callback   optional ``f(record: dict)`` after every training episode; an
               exception it raises stops training and is re-raised.
    init       fine-tuning: a run folder (or its checkpoint.bin) whose actor,
               critics and target networks the new run starts from (not its
               replay, optimiser state or episode count; docs/training.md).
               The observation and action shapes must match (ValueError
               naming both); run.json records it as ``init_from``.

    The DataFrame has one row per training episode, columns
    ``uavrelay.episode_columns()`` (those of episodes.csv), and ``attrs``
    algorithm, seed, out. Errors: ValueError for bad arguments or
    configuration keys, uavrelay.Error for unreadable or mismatched
    checkpoints and for a file of the run folder that cannot be written (a
    full disk: the message names the file and the cause; the previous
    files are intact and resume=True continues once there is space),
    uavrelay.FolderBusyError when another writer holds ``out``,
    uavrelay.TrainingError when a loss becomes NaN (naming the episode and
    step; the last good checkpoint is kept). Ctrl-C stops at a
    step boundary and raises KeyboardInterrupt with a note on where it
    stopped and how to resume.
    """
    trainer = make_trainer(config, algo=algo, seed=seed, episodes=episodes, out=out,
                           progress=progress, resume=resume, overrides=overrides,
                           callback=callback, init=init)
    try:
        trainer.run()
    except KeyboardInterrupt as e:
        if hasattr(e, "add_note"):  # Python >= 3.11
            e.add_note("uavrelay.train: " + interruption_message(
                interruption(trainer),
                f"uavrelay.train(..., out={trainer.out!r}, resume=True)"))
        raise
    finally:
        # The run folder's lock goes now, not when the Trainer is collected
        # (a traceback kept by the caller would hold it).
        trainer.close()
    df = history_frame(trainer.history)
    df.attrs.update({"algorithm": trainer.algorithm, "seed": int(trainer.seed),
                     "out": trainer.out or None})
    return df
