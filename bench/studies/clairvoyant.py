#!/usr/bin/env python3
"""What no policy can beat on a moving-users suite (docs/generalisation.md,
"Moving users"): a clairvoyant flight that knows the users' whole trajectory
and flies, by dynamic programming over a grid of positions, the path that
keeps the most scored steps within 3 dB of the per-step oracle.

The grid spaces positions ``--spacing`` metres apart horizontally and at
most env.movement.max_vertical_m apart in height (from min to max height),
and a step reaches every grid position within env.movement.max_horizontal_m
per axis (plus ``--slack`` cells, a relaxation toward the continuous
positions a policy can take) and one height level. The first step starts
from the scenario's start. Scores as the benchmark does (uavrelay.benchmark.
mobility.step_measures): step j >= settle_steps counts when the weakest
user's power after it is at most 3 dB below the per-step oracle's.

    .venv/bin/python bench/studies/clairvoyant.py --suite vehicles-validation --horizon 1 2 4 8
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

import uavrelay
from uavrelay.benchmark.metrics import WITHIN_DB, mean_interval
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite


def _grid(env, spacing):
    c = env.config
    area = env.core.terrain.size_m
    n_xy = int(math.floor(area / spacing)) + 1
    xy = np.linspace(0.0, (n_xy - 1) * spacing, n_xy)
    lo, hi = c.get("env.uavs.min_height_m"), c.get("env.uavs.max_height_m")
    n_z = int(math.ceil((hi - lo) / c.get("env.movement.max_vertical_m"))) + 1
    return xy, np.linspace(lo, hi, n_z)


def _hits(env, suite, scenario, xy, z, first):
    """hits[j, k, a, b]: after step j the relay at (xy[a], xy[b], z[k]) is within 3 dB."""
    traj = scenario["trajectory"]
    ref = [a["min_user_power_dbm"] for a in scenario["per_step_oracle"]]
    steps = len(traj) - 1
    hits = np.zeros((steps + 1, len(z), len(xy), len(xy)), dtype=np.int32)
    for j in range(first, steps + 1):
        users = np.asarray(traj[j], float)
        for k, h in enumerate(z):
            for a, x in enumerate(xy):
                for b, y in enumerate(xy):
                    p = env.evaluate_power(np.array([[x, y, h]]), users=users)
                    hits[j, k, a, b] = p["user_power_dbm"].min() >= ref[j] - WITHIN_DB
    return hits


def _reach_max(v, r):
    """Max of v (z, x, y) over +-1 height level and +-r cells per horizontal axis."""
    pad = np.pad(v, ((1, 1), (r, r), (r, r)), constant_values=-1)
    nz, nx, ny = v.shape
    out = np.full(v.shape, -1, dtype=v.dtype)
    for dz in range(3):
        for dx in range(2 * r + 1):
            for dy in range(2 * r + 1):
                out = np.maximum(out, pad[dz:dz + nz, dx:dx + nx, dy:dy + ny])
    return out


def best_shares(env, suite, scenario, spacing, slacks, horizons=()):
    """The clairvoyant flight's share of scored steps within 3 dB, per slack,
    then the receding-horizon flight's, per horizon (no slack)."""
    xy, z = _grid(env, spacing)
    steps = len(scenario["trajectory"]) - 1
    first = min(max(int(scenario["settle_steps"]), 1), steps)
    hits = _hits(env, suite, scenario, xy, z, first)
    return ([_flight(env, scenario, hits, xy, z, first, spacing, s) for s in slacks] +
            [_receding(env, scenario, hits, xy, z, first, spacing, h) for h in horizons])


def _receding(env, scenario, hits, xy, z, first, spacing, horizon):
    """Foresight of ``horizon`` steps: before every step, the first move of the
    path that keeps the most of the next ``horizon`` steps within 3 dB (ties:
    the position nearest the next step's per-step oracle answer); what a
    flight knowing the users' next ``horizon`` positions, and no further, keeps."""
    steps = hits.shape[0] - 1
    c = env.config
    h, dzmax = c.get("env.movement.max_horizontal_m"), c.get("env.movement.max_vertical_m")
    r = int(math.floor(h / spacing + 1e-9))
    start = np.asarray(scenario["drawn"]["uavs"], float)[0]
    ok_z = np.abs(z - start[2]) <= max(dzmax, 0.5 * (z[1] - z[0]) if len(z) > 1 else 0.0) + 1e-9
    mask = ok_z[:, None, None] & (np.abs(xy - start[0]) <= h + 1e-9)[None, :, None] & \
        (np.abs(xy - start[1]) <= h + 1e-9)[None, None, :]
    zz, xx, yy = np.meshgrid(z, xy, xy, indexing="ij")

    def far(j):
        t = np.asarray(scenario["per_step_oracle"][j]["uav_xyz"], float)[0]
        return (xx - t[0]) ** 2 + (yy - t[1]) ** 2 + (zz - t[2]) ** 2

    kept = receding_path_hits(hits, r, mask, horizon, far, first)
    return kept / (steps - first + 1)


def receding_path_hits(hits, r, start_mask, horizon, far, first=1):
    """The hits (from step ``first``) of the receding-horizon flight on
    ``hits`` (as best_path_hits'): before step j, the first move of the best
    path over steps j..j+horizon-1, ties by the smallest ``far(j)`` (z, x, y)."""
    steps = hits.shape[0] - 1
    mask, kept = start_mask, 0
    for j in range(1, steps + 1):
        last = min(j + horizon - 1, steps)
        value = np.array(hits[last], dtype=np.int64)
        for i in range(last - 1, j - 1, -1):
            value = hits[i] + _reach_max(value, r)
        score = np.where(mask, value * 1e12 - far(j), -np.inf)
        at = np.unravel_index(int(np.argmax(score)), score.shape)
        kept += int(hits[j][at]) if j >= first else 0
        mask = np.zeros_like(mask)
        mask[max(at[0] - 1, 0):at[0] + 2, max(at[1] - r, 0):at[1] + r + 1,
             max(at[2] - r, 0):at[2] + r + 1] = True
    return kept


def best_path_hits(hits, r, start_mask):
    """The most hits a path can collect: ``hits`` (steps + 1, z, x, y), entry
    j the hits after step j (entry 0 unused); a step moves at most one height
    level and ``r`` cells per horizontal axis; the first step's positions
    are those of ``start_mask`` (z, x, y)."""
    steps = hits.shape[0] - 1
    value = np.array(hits[steps], dtype=np.int64)
    for j in range(steps - 1, 0, -1):
        value = hits[j] + _reach_max(value, r)
    return int(value[start_mask].max())


def _flight(env, scenario, hits, xy, z, first, spacing, slack):
    steps = hits.shape[0] - 1
    c = env.config
    h, dzmax = c.get("env.movement.max_horizontal_m"), c.get("env.movement.max_vertical_m")
    r = int(math.floor(h / spacing + 1e-9)) + slack
    start = np.asarray(scenario["drawn"]["uavs"], float)[0]
    reach_xy = h + slack * spacing + 1e-9
    ok_x = np.abs(xy - start[0]) <= reach_xy
    ok_y = np.abs(xy - start[1]) <= reach_xy
    ok_z = np.abs(z - start[2]) <= max(dzmax, 0.5 * (z[1] - z[0]) if len(z) > 1 else 0.0) + 1e-9
    mask = ok_z[:, None, None] & ok_x[None, :, None] & ok_y[None, None, :]
    return best_path_hits(hits, r, mask) / (steps - first + 1)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite with one relay")
    p.add_argument("--spacing", type=float, default=250.0, help="horizontal grid spacing, m")
    p.add_argument("--slack", type=int, nargs="+", default=[0, 1],
                   help="extra cells a step may reach (relaxations; one result each)")
    p.add_argument("--horizon", type=int, nargs="*", default=[],
                   help="also the receding-horizon flight that knows only the next H steps")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    t0 = time.perf_counter()
    shares = {s: [] for s in args.slack}
    receding = {h: [] for h in args.horizon}
    for scenario in suite["scenarios"]:
        env = envs.for_scenario(scenario)
        env.reset(seed=int(scenario["seed"]))
        found = best_shares(env, suite, scenario, args.spacing, args.slack, args.horizon)
        for s, share in zip(args.slack, found):
            shares[s].append(share)
        for h, share in zip(args.horizon, found[len(args.slack):]):
            receding[h].append(share)
    print(f"suite {suite['name']}: the clairvoyant flight on a {args.spacing:g} m grid, share of "
          "scored steps within 3 dB (mean over scenarios [95% t-interval])")
    for s in args.slack:
        m = mean_interval(shares[s], 0.0, 1.0)
        lo, hi = m["ci95"]
        print(f"slack {s} cell(s): {m['mean']:.1%} [{lo:.1%}, {hi:.1%}]")
    for h in args.horizon:
        m = mean_interval(receding[h], 0.0, 1.0)
        lo, hi = m["ci95"]
        print(f"foresight of {h} step(s), receding: {m['mean']:.1%} [{lo:.1%}, {hi:.1%}]")
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
