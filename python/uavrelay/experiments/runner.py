"""``run``: sweeps of (variant, seed) training runs on Dask distributed.

Each run is one Dask task that calls ``uavrelay.train`` into its own run
folder (``OUT/runs/<variant>/seed-<k>``, layout in
``uavrelay.experiments.layout``), on a LocalCluster of worker processes (one
thread each: a run is CPU-bound C++) or on an existing scheduler, so that
several machines share a sweep. Running the same sweep again skips finished
runs and resumes unfinished ones from their checkpoints. Every argument,
the configuration and the experiment folder are checked before any work
starts; a failing run is reported and the others go on. docs/experiments.md.
"""
from __future__ import annotations

import logging
import os
import socket
import sys
import time
import traceback
import warnings

from . import layout
from . import reuse as experiment_reuse
from .._validate import PROGRESS_MODES, check_int, progress_mode  # noqa: F401 (PROGRESS_MODES)
from ..training import ALGORITHMS
from ..training import FolderLockWarning

LOCK_FILE = ".lock"  # uavrelay._core.LOCK_FILE (io/folder_lock.hpp)

SCHEDULER_TIMEOUT_S = 5
SUMMARY_COLUMNS = ("variant", "algorithm", "seed", "status", "episodes", "wall_time_s", "error",
                   "resumed", "run_dir")


def _seconds(t):
    return f"{t:.0f} s" if t >= 10 else f"{t:.1f} s"


def _count(items, noun):
    return f"{len(items)} {noun}{'s' if len(items) != 1 else ''}"


def error_text(e):
    """``Type: message`` of an exception, as status.json and the commands report it."""
    text = str(e).strip() or repr(e)
    return f"{type(e).__name__}: {text}"


def run_task(task):
    """One run in a Dask worker: train (resuming from a checkpoint), then write status.json.

    Returns the status dict; a failure of the run is returned as status
    "failed" with the message, not raised, so that the sweep goes on.
    """
    start = time.monotonic()
    folder = task["run_dir"]
    status = {"status": "failed", "variant": task["variant"], "algorithm": task["algorithm"],
              "seed": task["seed"], "episodes": 0, "wall_time_s": 0.0, "error": None,
              "resumed": False, "host": socket.gethostname(), "blas_core": None,
              "finished": None}
    spec = os.path.join(task["out"], layout.EXPERIMENT_FILE)
    if not os.path.exists(spec):
        # Written by the client before any task: this worker sees another filesystem.
        status["error"] = (f"Error: worker on {status['host']} cannot see {spec}; the "
                           f"experiment folder must be on a filesystem every worker sees at "
                           f"the same path")
        status["wall_time_s"] = time.monotonic() - start
        status["finished"] = layout.now_iso()
        status["unwritten"] = True  # the client writes it
        return status
    try:
        import uavrelay
        from ..training import CHECKPOINT_FILE

        status["blas_core"] = uavrelay.blas_core()

        os.makedirs(folder, exist_ok=True)
        resume = os.path.exists(os.path.join(folder, CHECKPOINT_FILE))
        status["resumed"] = resume
        if resume:
            status["resumed_from"] = int(uavrelay.checkpoint_info(folder)["episodes_done"])
        config = uavrelay.config_from_yaml(task["config_yaml"], source=spec,
                                           overrides=task["overrides"] or None)
        with warnings.catch_warnings(record=True) as caught:
            # A re-run after a worker's death takes over its stale lock.
            warnings.simplefilter("always", FolderLockWarning)
            history = uavrelay.train(config, algo=task["algorithm"], seed=task["seed"],
                                     episodes=task["episodes"], out=folder, resume=resume,
                                     progress=False)
        status["warnings"] = [str(w.message) for w in caught]
        status.update(status="done", episodes=int(len(history)))
    except Exception as e:  # reported in the summary; the sweep goes on
        status["error"] = error_text(e)
        status["traceback"] = traceback.format_exc(limit=8)
        status["episodes"] = layout.episodes_written(folder)
    status["wall_time_s"] = time.monotonic() - start
    status["finished"] = layout.now_iso()
    _write_status(folder, status)
    return status


def _write_status(folder, status):
    """status.json; when it cannot be written (a full disk) the run counts as
    failed, with the reason in its error, and the sweep goes on."""
    try:
        layout.write_json_atomic(os.path.join(folder, layout.STATUS_FILE), status)
    except Exception as e:  # uavrelay.Error naming the file and the cause
        note = f"{layout.STATUS_FILE} not written: {error_text(e)}"
        status["error"] = f"{status['error']}; {note}" if status["error"] else note
        status["status"] = "failed"


def _resolve_config(config, overrides):
    from .._core import Config

    if isinstance(overrides, (list, tuple)):
        for o in overrides:
            if not isinstance(o, str) or "=" not in o:
                raise ValueError(f"overrides: expected KEY=VALUE, got {o!r}")
    return Config.from_any(config, overrides)


def _check_variants(config, variants):
    """Every variant's configuration resolves (unknown keys, bad values: ValueError)."""
    from ..training import agent_options

    for name in variants:
        spec = layout.variant_spec(name)
        try:
            agent_options(config.with_overrides(spec["overrides"]) if spec["overrides"]
                          else config, algo=spec["algorithm"])
        except ValueError as e:
            raise ValueError(f"variant {name}: {e}") from None


def _check_out(out):
    """The experiment.json already in OUT (or None); errors for a folder that is not one."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out: '{out}' exists and is not a directory")
    if os.path.exists(os.path.join(out, layout.EXPERIMENT_FILE)):
        return layout.read_experiment(out)
    if os.path.isdir(out) and set(os.listdir(out)) - {LOCK_FILE}:
        raise ValueError(f"out: '{out}' is not empty and holds no {layout.EXPERIMENT_FILE}; "
                         f"choose a new or empty folder for an experiment")
    return None


def _connect(scheduler, workers, n_runs):
    """(client, cluster, where): a Client of the scheduler, or of a new LocalCluster."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S, set_as_default=False)
        except ValueError as e:
            raise ValueError(f"scheduler: '{scheduler}' is not a scheduler address like "
                             f"tcp://HOST:PORT ({e})") from None
        except (OSError, TimeoutError) as e:
            from .._core import Error

            raise Error(f"scheduler: cannot reach the Dask scheduler at {scheduler} within "
                        f"{SCHEDULER_TIMEOUT_S} s ({e}); start one with `uavrelay scheduler` and "
                        f"workers with `uavrelay worker {scheduler}`, or omit scheduler for "
                        f"a local cluster") from None
        return client, None, f"the scheduler at {scheduler}"
    n = min(workers, n_runs)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, memory_limit=0,
                           silence_logs=logging.ERROR)
    try:
        client = Client(cluster, set_as_default=False)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, f"a local cluster of {n} worker process{'es' if n > 1 else ''}"


class _Progress:
    """A bar over runs on a terminal (tqdm), else one plain line per run, on stderr."""

    def __init__(self, mode, total, header):
        self.total, self.count, self.bar = total, 0, None
        if mode == "auto":
            mode = "bar" if sys.stderr.isatty() else "lines"
        self.mode = mode
        self.say(header)
        if mode == "bar" and total:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="run", desc="runs", file=sys.stderr,
                            dynamic_ncols=True)

    def say(self, line):
        if self.mode == "none":
            return
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def run_ended(self, status):
        self.count += 1
        what = f"{status['variant']} seed {status['seed']}"
        t = _seconds(status["wall_time_s"])
        if status["status"] == "done":
            resumed = (f", resumed from episode {status['resumed_from']}"
                       if status.get("resumed_from") is not None else "")
            line = f"run {self.count}/{self.total} done: {what} ({t}{resumed})"
        else:
            line = f"run {self.count}/{self.total} failed: {what} ({t}): {status['error']}"
        if self.bar is not None:
            if status["status"] != "done":
                self.bar.write(line, file=sys.stderr)
            self.bar.set_postfix_str(f"last: {what} {status['status']}", refresh=False)
            self.bar.update(1)
        elif self.mode == "lines":
            print(line, file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _summary(rows):
    import pandas as pd

    df = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    df["seed"] = df["seed"].astype("int64")
    df["episodes"] = df["episodes"].astype("int64")
    df["wall_time_s"] = df["wall_time_s"].astype("float64")
    return df


def run(config=None, algos=ALGORITHMS, seeds=range(5), episodes=None,
        out=None, workers=None, scheduler=None, overrides=None, progress=True, reuse=None):
    """Train every (variant, seed) of a sweep on Dask and return a summary DataFrame.

    config     a uavrelay.Config, a dict, a YAML path or None (the defaults);
               ``overrides`` (dotted keys, a dict or ["KEY=VALUE", ...]) apply on top.
    algos      variant names (default the three algorithms, uavrelay.ALGORITHMS):
               td3, td3_pca, etd3, the E-TD3 ablations
               etd3-no_stack, etd3-no_per, etd3-no_huber, etd3-no_decay, or
               "ablations" for the four; a list or a comma-separated string.
    seeds      run seeds: an iterable of ints, an int, or "0-99", "0,3,7", "0-4,9".
    episodes   training episodes per run (default: the config's train.episodes).
    out        the experiment folder (experiment.json, runs/<variant>/seed-<k>/);
               it must be on a filesystem every worker sees at the same path.
    workers    worker processes of the LocalCluster (default: the cores).
    scheduler  the address ("tcp://HOST:PORT") of a running Dask scheduler
               instead of a LocalCluster; not together with workers.
    progress   True (a bar on a terminal, else a line per run), False, or
               "auto", "bar", "lines", "none"; on sys.stderr.
    reuse      other experiment folders (a list, or one string, comma-separated):
               a run not finished in ``out`` that one of them holds finished,
               trained identically (same algorithm, seed, episodes, resolved
               agent and training options, environment and library version;
               uavrelay.experiments.reuse), is copied instead of trained.

    The summary has one row per (variant, seed) of this call: variant,
    algorithm, seed, status ("done", "failed", "skipped": finished before, or
    "reused": copied from a ``reuse`` folder),
    episodes, wall_time_s, error (None or the message), resumed, run_dir;
    ``attrs`` out, failed (the number of failed runs). A failed run does not
    stop the sweep or raise. Errors before any work, with nothing written:
    ValueError for bad seeds, names, episodes, workers, configuration keys, or
    an out folder holding another experiment (saying what differs);
    uavrelay.Error for an unreachable scheduler or unreadable experiment.json;
    uavrelay.FolderBusyError (at once) when another sweep or train(out=...)
    holds ``out`` (one writer per folder: the sweep holds OUT/.lock while it
    runs, each run its own run folder's). A run whose files cannot be
    written (a full disk) fails with the file and the cause in its error;
    the same call once there is space resumes it.
    """
    import uavrelay

    variants, seeds, episodes, mode, out, workers = _check_arguments(
        algos, seeds, episodes, progress, out, workers, scheduler)
    cfg = _resolve_config(config, overrides)
    if episodes is None:
        episodes = int(uavrelay.train_options(cfg)["episodes"])
    _check_variants(cfg, variants)
    config_yaml = cfg.to_yaml()
    _check_out(out)
    lock, created = _lock_out(out)
    try:
        return _run_locked(out, config_yaml, variants, seeds, episodes, mode, workers,
                           scheduler, reuse)
    finally:
        lock.release()
        if created and not os.listdir(out):  # refused before writing anything
            os.rmdir(out)


def _lock_out(out):
    """One writer per experiment folder: the sweep holds OUT/.lock while it runs (its
    tasks lock their own run folders). FolderBusyError naming the holder's host and
    pid when another sweep or train(out=OUT) holds it; a stale lock of a killed
    process is taken over with a FolderLockWarning. Returns (lock, whether OUT was made)."""
    from .._core import FolderLock

    created = not os.path.isdir(out)
    os.makedirs(out, exist_ok=True)
    try:
        lock = FolderLock(out)
    except BaseException:
        if created and not os.listdir(out):
            os.rmdir(out)
        raise
    if lock.taken_over is not None:
        warnings.warn(lock.taken_over_message, FolderLockWarning, stacklevel=3)
    return lock, created


def _run_locked(out, config_yaml, variants, seeds, episodes, mode, workers, scheduler, reuse):
    """run() once OUT is locked: the experiment folder read again (another
    writer may have ended in between), then the sweep."""
    import uavrelay

    existing = _check_out(out)
    reuse = experiment_reuse.check_folders(reuse, out)
    if existing is None:
        spec = layout.new_experiment(config_yaml, episodes, variants, seeds,
                                     uavrelay.__version__)
    else:
        spec = layout.merge_experiment(existing, out, config_yaml, episodes, variants, seeds,
                                       uavrelay.__version__)
    rows, todo, sources = _plan(out, variants, seeds, episodes, config_yaml, reuse)

    client = cluster = None
    if todo:
        client, cluster, where = _connect(scheduler, workers, len(todo))
    try:
        # Everything is checked: write (or extend) experiment.json, then start.
        if existing is None or spec is not existing:
            os.makedirs(out, exist_ok=True)
            layout.write_json_atomic(os.path.join(out, layout.EXPERIMENT_FILE), spec)
        for (name, seed), source in sources.items():
            folder = layout.run_dir(out, name, seed)
            status = experiment_reuse.copy_run(source, {"run_dir": folder, "variant": name})
            rows[(name, seed)] = [name, layout.VARIANTS[name][0], seed, "reused",
                                  layout.episodes_written(folder),
                                  float(status.get("wall_time_s") or 0.0), None, False, folder]
        n = len(variants) * len(seeds)
        report = _Progress(mode, len(todo), (
            f"experiment {out}: {n} run{'s' if n > 1 else ''} ({_count(variants, 'variant')} x "
            f"{_count(seeds, 'seed')}, {episodes} episodes), "
            f"{n - len(todo) - len(sources)} finished already"
            + (f", {len(sources)} reused from {', '.join(reuse)}" if sources else "")
            + (f", {len(todo)} to run on {where}" if todo else "")))
        if todo:
            try:
                _run_all(client, todo, rows, report)
            except KeyboardInterrupt as e:
                if hasattr(e, "add_note"):  # Python >= 3.11
                    e.add_note(f"uavrelay.experiments.run: interrupted; the same call skips "
                               f"the finished runs in {out} and resumes the others from "
                               f"their checkpoints")
                raise
        report.close()
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    ordered = [rows[(name, seed)] for name in variants for seed in seeds]
    df = _summary(ordered)
    df.attrs.update({"out": out, "failed": int((df["status"] == "failed").sum())})
    return df


def _check_arguments(algos, seeds, episodes, progress, out, workers, scheduler):
    """run()'s arguments checked, in the order of its docstring; returns
    (variants, seeds, episodes or None, progress mode, out as an absolute
    path, workers or None with a scheduler)."""
    from ..machine import nproc
    from ..training import require_rl

    require_rl()
    variants = layout.parse_variants(algos)
    seeds = layout.parse_seeds(seeds)
    episodes = check_int("episodes", episodes, 1, allow_none=True)
    mode = progress_mode(progress)
    if out is None:
        raise ValueError("out: the experiment folder is required, e.g. out='results/quick'")
    out = os.path.abspath(os.fspath(out))
    if scheduler is not None and workers is not None:
        raise ValueError(f"workers: give workers (a local cluster) or scheduler (an existing "
                         f"one), not both; got workers={workers!r}, scheduler={scheduler!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise ValueError(f"scheduler: expected an address like tcp://HOST:PORT, "
                         f"got {scheduler!r}")
    if scheduler is None:
        workers = check_int("workers", workers, 1, allow_none=True)
        if workers is None:
            workers = nproc()
    return variants, seeds, episodes, mode, out, workers


def _plan(out, variants, seeds, episodes, config_yaml, reuse):
    """The runs of a sweep: the summary rows of those finished before, the
    tasks to train, and {(variant, seed): folder} of those a ``reuse`` folder
    holds finished."""
    import uavrelay

    rows, todo = {}, []
    for seed in seeds:  # seed-major: the first results cover every variant
        for name in variants:
            folder = layout.run_dir(out, name, seed)
            algorithm = layout.VARIANTS[name][0]
            if layout.is_finished(folder, episodes):
                old = layout.read_status(folder)
                rows[(name, seed)] = [name, algorithm, seed, "skipped",
                                      layout.episodes_written(folder),
                                      float(old.get("wall_time_s") or 0.0), None, False, folder]
            else:
                todo.append({"out": out, "run_dir": folder, "variant": name,
                             "algorithm": algorithm, "seed": seed, "episodes": episodes,
                             "config_yaml": config_yaml,
                             "overrides": layout.variant_spec(name)["overrides"]})
    sources = {}
    for task in todo:
        source = experiment_reuse.find(task, reuse, uavrelay.__version__)
        if source is not None:
            sources[(task["variant"], task["seed"])] = source
    todo = [t for t in todo if (t["variant"], t["seed"]) not in sources]
    return rows, todo, sources


def _run_all(client, todo, rows, report):
    from distributed import as_completed

    futures = {}
    for i, task in enumerate(todo):  # in order: the first seeds of every variant first
        key = f"uavrelay-run-{task['variant']}-seed-{task['seed']}-{os.urandom(4).hex()}"
        futures[client.submit(run_task, task, key=key, pure=False,
                              priority=len(todo) - i)] = task
    try:
        for future in as_completed(list(futures), loop=client.loop):
            task = futures[future]
            try:
                status = future.result()
            except Exception as e:  # the worker died, or could not run the task
                status = _lost_run(task, error_text(e))
            if status.pop("unwritten", False):
                status = _lost_run(task, status["error"])
            rows[(task["variant"], task["seed"])] = [
                task["variant"], task["algorithm"], task["seed"], status["status"],
                int(status["episodes"]), float(status["wall_time_s"]), status["error"],
                bool(status.get("resumed")), task["run_dir"]]
            report.run_ended(status)
    except BaseException:
        client.cancel(list(futures))
        report.close()
        raise


def _lost_run(task, error):
    """The status of a run whose task raised (a killed worker): written unless done."""
    status = {"status": "failed", "variant": task["variant"], "algorithm": task["algorithm"],
              "seed": task["seed"], "episodes": layout.episodes_written(task["run_dir"]),
              "wall_time_s": 0.0, "error": error, "resumed": False, "host": None,
              "finished": layout.now_iso()}
    old = layout.read_status(task["run_dir"])
    if old is None or old.get("status") != "done":
        os.makedirs(task["run_dir"], exist_ok=True)
        _write_status(task["run_dir"], status)
    return status
