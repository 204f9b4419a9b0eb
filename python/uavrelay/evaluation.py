"""``uavrelay.evaluate``: a trained run against the scenario oracle and the baselines.

    doc = uavrelay.evaluate("runs/quick-etd3", episodes=10)
    doc["summary"]["mean_oracle_fraction"], doc["summary"]["baselines"]["hover"]

The summary ``uavrelay evaluate --json`` prints, as plain Python values
(NaN as None), so it can be written with ``json.dumps`` as it is. The
episodes run in C++ (``Agent.evaluate``); this module only shapes them.
"""
from __future__ import annotations

import math

import numpy as np

from .agent import EVALUATION_COLUMNS, Agent

SUMMARY_KEYS = ("mean_return", "mean_oracle_fraction", "mean_min_power_gap_db",
                "oracle_flight_fraction")


def json_value(v):
    """A numpy or Python scalar as a JSON value: non-finite floats as None."""
    if isinstance(v, (np.floating, float)):
        return None if not math.isfinite(v) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _uav_list(row, prefix, n):
    return [[json_value(row[f"{prefix}uav{i}_{a}"]) for a in "xyz"] for i in range(n)]


def evaluate(run, episodes=10, oracle=True, seed_offset=0, redraw=False):
    """Evaluate the trained policy of ``run`` (a run folder or a checkpoint file).

    ``episodes`` greedy episodes (no exploration noise) on the run's
    evaluation seeds (``Agent.evaluate``; ``seed_offset`` shifts them), and
    with ``oracle`` the scenario oracle and the random, hover and
    oracle-flight baselines on the same episodes. A run whose scenario is
    drawn once (``env.scenario.redraw: per_run``) has one scenario for every
    seed; ``redraw`` evaluates it with ``per_episode`` instead, so that each
    seed draws its own users and BS (uavrelay.evaluation_redraw). Returns a
    dict:

    run, checkpoint (the file read), algorithm, seed, episodes_trained,
    oracle (bool), scenario_redraw (the run's env.scenario.redraw), redraw
    (bool), uav_start (the run's env.uavs.start), summary ({mean_return, mean_oracle_fraction,
    mean_min_power_gap_db, oracle_flight_fraction, baselines: {random,
    hover, oracle_flight: {return, min_power_dbm}}}; without ``oracle`` the
    oracle values are None and baselines is empty) and episodes (one dict
    per episode: the columns of Agent.evaluate, final_uavs and oracle_uavs
    as [[x, y, z], ...] in metres, grid frame, z above ground; oracle_uavs
    None without ``oracle``). Non-finite values (a fraction of a
    non-positive oracle value) are None.

    Errors: ValueError for episodes < 1, uavrelay.Error naming the path for
    a missing or unreadable run.
    """
    agent = Agent.load(run)
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) \
            or episodes < 1:
        raise ValueError(f"episodes: must be an integer >= 1, got {episodes!r}")
    head = {"run": str(run), "checkpoint": agent.source, "algorithm": agent.algorithm,
            "seed": int(agent.seed), "episodes_trained": int(agent.episodes_trained),
            "oracle": bool(oracle), "scenario_redraw": agent.config.get("env.scenario.redraw"),
            "redraw": bool(redraw), "uav_start": agent.config.get("env.uavs.start")}
    if redraw:
        return dict(head, **_redrawn(agent, int(episodes), bool(oracle), seed_offset))
    df = agent.evaluate(episodes=episodes, oracle=bool(oracle), baselines=bool(oracle),
                        seed_offset=seed_offset)
    n_uavs = agent.num_uavs
    summary = {k: json_value(df.attrs[k]) for k in SUMMARY_KEYS}
    summary["baselines"] = {k: {kk: json_value(vv) for kk, vv in v.items()}
                            for k, v in df.attrs["baselines"].items()}
    rows = []
    for i, (_, row) in enumerate(df.iterrows()):
        e = {k: json_value(row[k]) for k in EVALUATION_COLUMNS}
        # A row of mixed columns is float64: the integer columns are read
        # from their own (int64 / uint64) columns, or 64-bit seeds would round.
        e["episode"] = int(df["episode"].iat[i])
        e["seed"] = int(df["seed"].iat[i])
        e["steps"] = int(df["steps"].iat[i])
        e["final_uavs"] = _uav_list(row, "", n_uavs)
        e["oracle_uavs"] = _uav_list(row, "oracle_", n_uavs) if oracle else None
        rows.append(e)
    return dict(head, summary=summary, episodes=rows)


def _redrawn(agent, episodes, oracle, seed_offset):
    from .evaluation_redraw import evaluate_redrawn

    rows, s = evaluate_redrawn(agent, episodes, oracle=oracle, seed_offset=seed_offset)
    summary = {k: json_value(s[k]) for k in SUMMARY_KEYS}
    summary["baselines"] = {k: {kk: json_value(vv) for kk, vv in v.items()}
                            for k, v in s["baselines"].items()}
    episodes_out = []
    for e in rows:
        out = {k: json_value(e[k]) for k in EVALUATION_COLUMNS}
        out["final_uavs"] = [[json_value(v) for v in p] for p in e["final_uavs"]]
        out["oracle_uavs"] = e["oracle_uavs"]
        episodes_out.append(out)
    return {"summary": summary, "episodes": episodes_out}
