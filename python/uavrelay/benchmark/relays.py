"""Several relays in a suite: the reference oracle, the sweep's error, separation.

The reference oracle of a suite of 2 relays is best_position's ``joint``
search (exhaustive over pairs of grid positions, exact on its grid, then
refined); of 3 or more the coordinate ``sweep`` (the joint search grows as
the grid size to the power of the relay count). The suite says which in
``reference``. For 2 relays each scenario also stores the sweep's answer
(``sweep``), and the results report the sweep's gap to the joint answer
(joint minus sweep weakest-user power, dB): the share within 0.5 dB and 3 dB,
median, 90th percentile, maximum, and both searches' times and evaluations.

Per policy: the steps on which the environment held a UAV to keep
``env.uavs.min_separation_m`` (``separation_blocked``), and the episodes
whose final positions put two relays closer than that (3-D distance), which
must be none.
"""
from __future__ import annotations

import numpy as np

from .episodes import oracle
from .metrics import share
from .setting import config_value


def suite_block(config):
    """The suite's relays block; its reference is best_position's method."""
    count = int(config.get("env.uavs.count"))
    return {"count": count, "reference": "joint" if count == 2 else "sweep",
            "min_separation_m": float(config_value(config, "env.uavs.min_separation_m", 0.0))}


def min_separation(uav_xyz, ground_m=None):
    """The smallest 3-D distance between two of the UAVs (m); inf for one UAV.
    With ``ground_m`` (the terrain under each UAV) heights are above sea level,
    as the environment's hold measures them; else above ground."""
    p = np.array(uav_xyz, dtype=float)
    if ground_m is not None:
        p[:, 2] += np.asarray(ground_m, dtype=float)
    if len(p) < 2:
        return float("inf")
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
    return float(np.min(d[np.triu_indices(len(p), k=1)]))


def build_scenario(suite, env, scenario):
    """For 2 relays, store the sweep's answer beside the joint reference."""
    if suite["relays"]["count"] == 2:
        settings = dict(suite["oracle"], method="sweep")
        scenario["sweep"] = oracle(env, scenario["seed"], settings)


def _median(x):
    return float(np.median(x)) if len(x) else None


def sweep_vs_joint(suite):
    """The sweep's gap to the joint oracle over the suite (None unless 2 relays)."""
    if suite["relays"]["count"] != 2:
        return None
    sc = suite["scenarios"]
    joint = np.array([s["best_position"]["min_user_power_dbm"] for s in sc])
    sweep = np.array([s["sweep"]["min_user_power_dbm"] for s in sc])
    gap = joint - sweep
    return {"scenarios": len(sc), "within_0_5db": share(gap <= 0.5),
            "within_3db": share(gap <= 3.0),
            "median_gap_db": float(np.median(gap)), "p90_gap_db": float(np.percentile(gap, 90)),
            "max_gap_db": float(np.max(gap)),
            "joint_median_seconds": _median([s["best_position"]["seconds"] for s in sc]),
            "sweep_median_seconds": _median([s["sweep"]["seconds"] for s in sc]),
            "joint_median_evaluations": _median([s["best_position"]["evaluations"] for s in sc]),
            "sweep_median_evaluations": _median([s["sweep"]["evaluations"] for s in sc])}


def separation(suite, entries):
    """A policy's separation record over the suite's episodes."""
    limit = suite["relays"]["min_separation_m"]
    blocked = np.array([e["separation_blocked_steps"] for e in entries], dtype=int)
    final = np.array([min_separation(e["final_uav_xyz"], e.get("final_uav_ground_m"))
                      for e in entries])
    return {"min_separation_m": limit, "blocked_steps": int(blocked.sum()),
            "episodes_with_blocked_steps": int(np.sum(blocked > 0)),
            "final_too_close": int(np.sum(final < limit)),
            "min_final_separation_m": float(np.min(final))}
