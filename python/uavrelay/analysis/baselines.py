"""The reference policies of an experiment's runs, and convergence measured
against them (part of ``uavrelay.analysis``; definitions in docs/analysis.md).

    import uavrelay.analysis as ua
    b = ua.run_baselines("results/quick")              # random, hover, oracle flight per run
    conv = ua.oracle_convergence(df, b)                 # first episode at 90% of the flight
    ua.convergence_ratio(df, "td3", "etd3", baselines=b)  # with a bootstrap interval

A run's baselines are those of its own scenario: ``uavrelay.baseline_returns``
on the environment of the run's resolved configuration (run.json), over the
trainer's evaluation seeds, so they compare with the run's ``eval_return``.
They do not depend on the observation, which is built raw here (no PCA
warm-up), nor on the agent.
"""
from __future__ import annotations

import math

import numpy as np

from .. import _core
from .._validate import check_columns, check_int
from .runs import list_runs_of
from .sources import open_source

BASELINES_FILE = "baselines.json"


def _baselines_of_config(config_yaml, episodes):
    from ..env import UavRelayEnv, baseline_returns

    config = _core.config_from_yaml(config_yaml).with_overrides(["env.observation.mode=raw"])
    b = baseline_returns(UavRelayEnv(config), episodes=episodes,
                         random_seed=int(config.get("seed")))
    return {"random": b["random"]["return"], "hover": b["hover"]["return"],
            "oracle_flight": b["oracle_flight"]["return"],
            "oracle_min_power_dbm": b["oracle"]["min_power_dbm"],
            "oracle_flight_min_power_dbm": b["oracle_flight"]["min_power_dbm"]}


def run_baselines(path, episodes=1, cache=True):
    """Baseline returns per finished run: a DataFrame with variant, seed,
    random, hover, oracle_flight (mean returns over ``episodes`` evaluation
    episodes), oracle_min_power_dbm and oracle_flight_min_power_dbm.

    ``path``: an experiment folder or an archived experiment (as
    read_experiment). With ``cache`` the values are kept in PATH/baselines.json,
    keyed by the run's resolved configuration, so a report run twice
    computes them once; an archive's baselines.json is read, never written.
    """
    import pandas as pd

    episodes = check_int("episodes", episodes)
    source = open_source(path)
    known = (source.read_json(BASELINES_FILE) or {}) if cache else {}
    runs = list_runs_of(source)
    rows = []
    for _, run in runs[runs["status"] == "done"].iterrows():
        doc = source.run_json(run["variant"], int(run["seed"]))
        if doc is None:
            raise _core.Error(f"{run['folder']}: no readable run.json")
        text = doc["config_yaml"]
        key = f"{episodes}\n{text}"
        if key not in known:
            known[key] = _baselines_of_config(text, episodes)
        rows.append({"variant": run["variant"], "seed": int(run["seed"]), **known[key]})
    if cache and not source.read_only:
        source.write_json(BASELINES_FILE, known)
    columns = ["variant", "seed", "random", "hover", "oracle_flight", "oracle_min_power_dbm",
               "oracle_flight_min_power_dbm"]
    return pd.DataFrame(rows, columns=columns)


def oracle_convergence_episode(episodes, returns, target, window=3):
    """The first evaluation episode after which the moving average (over
    ``window`` evaluations) of the greedy return stays >= target to the end;
    None when it never does. ``episodes`` and ``returns`` are the evaluation
    points of one run, in order."""
    y = np.asarray(returns, dtype=float)
    e = np.asarray(episodes)
    if len(y) < window or not np.isfinite(target):
        return None
    m = np.convolve(y, np.ones(window) / window, mode="valid")  # m[k] ends at eval k+window-1
    above = m >= target
    if not above[-1]:
        return None
    below = np.flatnonzero(~above)
    first = 0 if len(below) == 0 else int(below[-1]) + 1
    return int(e[first + window - 1])


def oracle_convergence(df, baselines, fraction=0.9, window=3):
    """Episodes to convergence against the oracle flight, one row per run.

    A run converges at the first evaluation episode after which the moving
    average of ``window`` greedy evaluations (eval_return) stays at or above
    ``fraction`` x its scenario's oracle-flight return. Columns: variant,
    algorithm, seed, episodes, converged, convergence_episode (NaN when not),
    target, final_return (the last evaluation), hover, oracle_flight (the
    run's baselines) and final_fraction (final_return / oracle_flight).
    """
    import pandas as pd

    check_columns(df, "variant", "seed", "episode", "eval_return")
    window = check_int("window", window)
    if not 0 < fraction <= 1.5:
        raise ValueError(f"fraction: must be in (0, 1.5], got {fraction}")
    flight = {(r.variant, int(r.seed)): r.oracle_flight for r in baselines.itertuples()}
    hover = {(r.variant, int(r.seed)): r.hover for r in baselines.itertuples()}
    rows = []
    for (variant, seed), g in df.groupby(["variant", "seed"], sort=True):
        ev = g.dropna(subset=["eval_return"]).sort_values("episode")
        f = flight.get((variant, int(seed)), math.nan)
        target = fraction * f if f > 0 else math.nan
        ep = oracle_convergence_episode(ev["episode"], ev["eval_return"], target, window)
        last = float(ev["eval_return"].iloc[-1]) if len(ev) else math.nan
        rows.append({"variant": variant,
                     "algorithm": g["algorithm"].iloc[0] if "algorithm" in g else variant,
                     "seed": int(seed), "episodes": int(g["episode"].max()),
                     "converged": ep is not None,
                     "convergence_episode": float(ep) if ep is not None else math.nan,
                     "target": target, "final_return": last,
                     "hover": hover.get((variant, int(seed)), math.nan), "oracle_flight": f,
                     "final_fraction": last / f if f > 0 else math.nan})
    return pd.DataFrame(rows)
