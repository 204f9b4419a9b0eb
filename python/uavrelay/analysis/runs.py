"""Runs of an experiment folder: reading them, learning curves and convergence
(part of ``uavrelay.analysis``; definitions in docs/analysis.md)."""
from __future__ import annotations

import math
import warnings

import numpy as np

from .. import _core
from .._validate import check_columns, check_confidence, check_int
from ..experiments import layout
from .sources import open_source

EXPERIMENT_FILE = layout.EXPERIMENT_FILE
STATUS_FILE = layout.STATUS_FILE
RUNS_DIR = layout.RUNS_DIR
REFERENCE = "etd3"
# The E-TD3 element each ablation variant removes.
ABLATIONS = {
    "etd3-no_stack": "PCA stack (one compressed map, not the last 4)",
    "etd3-no_per": "prioritized replay (uniform instead)",
    "etd3-no_huber": "Huber critic loss (MSE instead)",
    "etd3-no_decay": "exploration-noise decay (constant sigma)",
}
RUN_KEYS = ["variant", "algorithm", "seed"]


class ExperimentWarning(UserWarning):
    """A run of an experiment that is skipped (failed or unfinished)."""


# -- loading ------------------------------------------------------------------------------
def read_experiment(path):
    """The parsed ``experiment.json`` of an experiment folder (experiments.layout)
    or of an archived experiment (``NAME.csv.gz``, ``NAME.csv.gz/SUB``).

    ``variants`` is normalised to a dict ``{name: {"algorithm", "overrides"}}``
    (experiment.json stores a list). uavrelay.Error naming the path when the
    folder does not exist, holds no experiment.json, or the file is not an
    uavrelay experiment.
    """
    return _read_experiment(open_source(path))


def _read_experiment(source):
    doc = source.read_experiment()
    variants = doc["variants"]
    if isinstance(variants, list):
        variants = {v["name"]: {"algorithm": v.get("algorithm", v["name"]),
                                "overrides": v.get("overrides", {})} for v in variants}
    if not isinstance(variants, dict) or not variants:
        raise _core.Error(f"{source.path}/{EXPERIMENT_FILE}: variants: expected a non-empty "
                          f"list, got {doc['variants']!r}")
    doc["variants"] = variants
    return doc


def _read_status(folder):
    return layout.read_status(folder)


def _recorded_blas_core(source, variant, seed):
    """run.json's blas_core (the kernels of the process that last started or
    resumed the run), or "" (no run.json, or one written before it was recorded)."""
    return str((source.run_json(variant, seed) or {}).get("blas_core", ""))


def list_runs(path):
    """Every run of an experiment with its status, as a DataFrame.

    ``path``: an experiment folder or an archived experiment (as
    read_experiment). Columns: variant, algorithm, seed, status ("done";
    "failed"; "unfinished": a folder without status.json or with fewer
    episodes than the experiment's; "missing": a planned run without a
    folder), episodes (rows of episodes.csv), wall_time_s (status.json's, of
    the attempt that finished), error, blas_core (the OpenBLAS kernels
    run.json records, "" when it records none), folder (in an archive:
    NAME.csv.gz/runs/<variant>/seed-<k>). Runs are those of
    experiment.json's variants and seeds, plus any other seed-<k> folder found.
    """
    return list_runs_of(open_source(path))


def list_runs_of(source):
    """list_runs for an opened source (analysis/sources.py: a folder or an archive)."""
    import pandas as pd

    doc = _read_experiment(source)
    planned = int(doc.get("episodes", 0))
    rows = []
    for variant, spec in doc["variants"].items():
        seeds = [int(s) for s in doc.get("seeds", [])]
        seeds += [s for s in source.seeds_found(variant) if s not in seeds]
        for seed in seeds:
            exists = source.has_run(variant, seed)
            status = (source.status(variant, seed) or {}) if exists else {}
            written = source.episodes_written(variant, seed) if exists else 0
            if not exists:
                state = "missing"
            elif status.get("status") == "failed":
                state = "failed"
            elif status.get("status") == "done" and written >= planned:
                state = "done"
            else:
                state = "unfinished"
            error = status.get("error") or ""
            if state == "unfinished" and status.get("status") == "done":
                error = f"status done but episodes.csv holds {written} of {planned} episodes"
            rows.append({"variant": variant,
                         "algorithm": status.get("algorithm", spec.get("algorithm", variant)),
                         "seed": seed, "status": state, "episodes": written,
                         "wall_time_s": float(status.get("wall_time_s", np.nan) or np.nan),
                         "error": error, "blas_core": _recorded_blas_core(source, variant, seed),
                         "folder": str(source.folder(variant, seed))})
    columns = ["variant", "algorithm", "seed", "status", "episodes", "wall_time_s", "error",
               "blas_core", "folder"]
    return pd.DataFrame(rows, columns=columns)


def load_experiment(path):
    """The finished runs of an experiment as one long DataFrame.

    ``path``: an experiment folder or an archived experiment (as
    read_experiment). One row per (variant, seed, episode): columns variant,
    algorithm, seed, then those of episodes.csv (episode, steps, return, ...,
    eval_return, eval_min_user_power_dbm). Runs that are not finished
    (finished: status.json says "done" and episodes.csv holds the
    experiment's episodes) are skipped with an ExperimentWarning naming each
    and why (failed with its error, unfinished, missing). ``attrs``: path,
    name (the folder's name, also of an archived one), experiment (the
    parsed experiment.json), runs (list_runs()).

    uavrelay.Error for a folder that is not an experiment, or one with no
    finished run (naming how many failed or are unfinished).
    """
    import pandas as pd

    source = open_source(path)
    root = source.path
    runs = list_runs_of(source)
    skipped = runs[runs["status"] != "done"]
    for _, r in skipped.iterrows():
        why = f": {r['error']}" if r["error"] else ""
        warnings.warn(f"{root}: skipping {r['variant']} seed {r['seed']} ({r['status']}{why})",
                      ExperimentWarning, stacklevel=2)
    done = runs[runs["status"] == "done"]
    if done.empty:
        counts = ", ".join(f"{n} {s}" for s, n in runs["status"].value_counts().items())
        raise _core.Error(f"{root}: no finished runs ({counts or 'no run folders'} under "
                          f"{root}/{RUNS_DIR})")
    frames = []
    for _, r in done.iterrows():
        h = source.history(r["variant"], int(r["seed"]))
        h.insert(0, "seed", int(r["seed"]))
        h.insert(0, "algorithm", r["algorithm"])
        h.insert(0, "variant", r["variant"])
        frames.append(h)
    df = pd.concat(frames, ignore_index=True)
    df.attrs.update({"path": str(root), "name": source.name,
                     "experiment": _read_experiment(source), "runs": runs})
    return df


# -- statistics ---------------------------------------------------------------------------
def t_interval(values, confidence=0.95):
    """(mean, lower, upper) of the Student t interval of the mean of ``values``.

    NaNs are dropped; with fewer than 2 values the bounds are NaN.
    """
    from scipy import stats

    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return math.nan, math.nan, math.nan
    mean = float(x.mean())
    if len(x) < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + confidence / 2, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))
    return mean, mean - half, mean + half


def moving_average(values, window):
    """Trailing moving average over ``window`` episodes (NaN before a full window)."""
    import pandas as pd

    return pd.Series(np.asarray(values, dtype=float)).rolling(window, min_periods=window) \
        .mean().to_numpy()


def learning_curves(df, column="return", smooth=1, confidence=0.95):
    """Per variant and episode: the mean of ``column`` over seeds and its t band.

    Each run's curve is first smoothed by a trailing moving average of
    ``smooth`` episodes (1: none; the first smooth-1 episodes average what
    there is). The band is the Student t confidence interval of the mean
    over seeds (``confidence``, 95% by default): mean +- t(n-1) s / sqrt(n);
    it is NaN with one seed, and of zero width when every seed has the same
    value. Returns a DataFrame: variant, episode, mean, lower, upper, std, n.
    """
    import pandas as pd

    check_columns(df, "variant", "seed", "episode", column)
    smooth = check_int("smooth", smooth)
    confidence = check_confidence(confidence)
    d = df.sort_values(["variant", "seed", "episode"])[["variant", "seed", "episode", column]]
    d = d.assign(value=d.groupby(["variant", "seed"], sort=False)[column].transform(
        lambda s: s.rolling(smooth, min_periods=1).mean()))
    rows = []
    for (variant, episode), g in d.groupby(["variant", "episode"], sort=True):
        mean, lo, hi = t_interval(g["value"].to_numpy(), confidence)
        x = g["value"].dropna()
        rows.append({"variant": variant, "episode": int(episode), "mean": mean, "lower": lo,
                     "upper": hi, "std": float(x.std(ddof=1)) if len(x) > 1 else math.nan,
                     "n": int(len(x))})
    out = pd.DataFrame(rows, columns=["variant", "episode", "mean", "lower", "upper", "std", "n"])
    out.attrs.update({"column": column, "smooth": smooth, "confidence": confidence,
                      "interval": "student-t"})
    return out


def convergence_episode(values, window=10, tolerance=0.05, plateau_fraction=0.1,
                        relative_to="range"):
    """The convergence episode (1-based) of one learning curve, or None.

    ``values[i]`` is episode i + 1. m = the trailing ``window``-episode
    moving average (defined from episode ``window`` on); plateau = the mean
    of the last ceil(plateau_fraction * N) episodes (at least one); the band
    is plateau +- tolerance * scale, with scale = max(m) - min(m) (the
    span the curve covers, ``relative_to="range"``, default: invariant to a
    constant offset of the reward) or |plateau| (``"plateau"``). The run
    converges at the first episode e >= window such that m stays in the
    band at every episode from e to N. A run that enters the band only
    inside its plateau window (e > N - plateau length), or whose curve is
    shorter than window + plateau length, has not converged: None.
    """
    if relative_to not in ("range", "plateau"):
        raise ValueError(f"relative_to: must be 'range' or 'plateau', got {relative_to!r}")
    y = np.asarray(values, dtype=float)
    n = len(y)
    tail = max(1, int(math.ceil(plateau_fraction * n)))
    if n < window + tail or not np.isfinite(y).all():
        return None
    m = moving_average(y, window)[window - 1:]
    plateau = float(y[-tail:].mean())
    scale = float(m.max() - m.min()) if relative_to == "range" else abs(plateau)
    inside = np.abs(m - plateau) <= tolerance * scale + 1e-12 * max(1.0, abs(plateau))
    if not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    first = 0 if len(outside) == 0 else int(outside[-1]) + 1  # index into m
    episode = first + window  # m[0] is episode `window`
    return episode if episode <= n - tail else None


def plateau_convergence(df, column="return", window=10, tolerance=0.05, plateau_fraction=0.1,
                        relative_to="range"):
    """The plateau definition of convergence (convergence_episode), one row
    per run: variant, algorithm, seed, episodes, converged (bool),
    convergence_episode (NaN when not converged), plateau. Named option
    ``definition="plateau"`` of episodes_to_convergence (convergence.py)."""
    import pandas as pd

    check_columns(df, "variant", "seed", "episode", column)
    window = check_int("window", window)
    if not 0 < plateau_fraction < 1:
        raise ValueError(f"plateau_fraction: must be in (0, 1), got {plateau_fraction!r}")
    if not tolerance > 0:
        raise ValueError(f"tolerance: must be > 0, got {tolerance!r}")
    rows = []
    keys = ["variant", "algorithm", "seed"] if "algorithm" in df.columns else ["variant", "seed"]
    for key, g in df.sort_values("episode").groupby(keys, sort=True):
        key = dict(zip(keys, key))
        y = g[column].to_numpy(dtype=float)
        e = convergence_episode(y, window, tolerance, plateau_fraction, relative_to)
        tail = max(1, int(math.ceil(plateau_fraction * len(y))))
        rows.append({**key, "algorithm": key.get("algorithm", key["variant"]),
                     "episodes": len(y), "converged": e is not None,
                     "convergence_episode": math.nan if e is None else float(e),
                     "plateau": float(np.mean(y[-tail:]))})
    runs = pd.DataFrame(rows, columns=["variant", "algorithm", "seed", "episodes", "converged",
                                       "convergence_episode", "plateau"])
    runs.attrs.update({"definition": "plateau", "column": column, "window": window,
                       "tolerance": tolerance, "plateau_fraction": plateau_fraction,
                       "relative_to": relative_to})
    return runs
