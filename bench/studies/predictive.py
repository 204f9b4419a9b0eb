#!/usr/bin/env python3
"""A causal planner on a moving-users suite (docs/generalisation.md, "Moving
users"): at every decision it predicts the users' next ``--horizon`` steps
at constant velocity (their last step's displacement), searches the oracle
for each predicted step, and flies the first move of the grid path that
keeps the most predicted steps within 3 dB (the dynamic programme of
bench/studies/clairvoyant.py on the predicted trajectory, at the height of
the next step's predicted answer). Knows only the past, as a policy does;
scored as the benchmark scores (uavrelay.benchmark.mobility.step_measures).

    .venv/bin/python bench/studies/predictive.py --suite vehicles-validation --horizon 1 3 6
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import time
from pathlib import Path

import numpy as np

import uavrelay
from flights import fly_suite, share_text
from uavrelay.benchmark.metrics import WITHIN_DB
from uavrelay.benchmark.mobility import move_scale
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite
from uavrelay.env import best_position


def _clairvoyant():
    path = Path(__file__).with_name("clairvoyant.py")
    spec = importlib.util.spec_from_file_location("clairvoyant", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_reach_max = _clairvoyant()._reach_max


def planner(env, suite, horizon, spacing):
    """``act(obs)`` of the causal planner on ``env`` (reset by the caller)."""
    area = env.core.terrain.size_m
    scale = move_scale(env)
    r = int(math.floor(scale[0] / spacing + 1e-9))
    xy = np.arange(0.0, area + 1e-9, spacing)
    o = suite["oracle"]
    state = {"previous": None}

    def act(obs):
        users = np.asarray(env.scenario["observed_users"], float)
        prev = state["previous"]
        step = users - prev if prev is not None else np.zeros_like(users)
        state["previous"] = users.copy()
        hits, first = [], None
        for h in range(1, horizon + 1):
            guess = users + h * step
            guess[:, :2] = np.clip(guess[:, :2], 0.0, area)
            a = best_position(env, grid_xy=o["grid_xy"], grid_z=o["grid_z"],
                              refinements=o["refinements"], users=guess, num_threads=1)
            if first is None:
                first = np.asarray(a["uav_xyz"], float)[0]
                height = float(first[2])
            ref = a["min_user_power_dbm"] - WITHIN_DB
            grid = np.empty((1, len(xy), len(xy)), dtype=np.int64)
            for i, x in enumerate(xy):
                for j, y in enumerate(xy):
                    p = env.evaluate_power(np.array([[x, y, height]]), users=guess)
                    grid[0, i, j] = p["user_power_dbm"].min() >= ref
            hits.append(grid)
        value = hits[-1]
        for g in reversed(hits[:-1]):
            value = g + _reach_max(value, r)
        me = np.asarray(env.scenario["uavs"], float)[0]
        ok = (np.abs(xy - me[0]) <= scale[0] + 1e-9)[:, None] & \
             (np.abs(xy - me[1]) <= scale[1] + 1e-9)[None, :]
        v = np.where(ok, value[0], -1)
        if v.max() <= 0:   # no predicted hit within reach: toward the next answer
            target = first
        else:              # ties: the position nearest the next predicted answer
            best = np.flatnonzero(v == v.max())
            cand = np.array([[xy[b // len(xy)], xy[b % len(xy)]] for b in best])
            pick = cand[np.argmin(np.linalg.norm(cand - first[:2], axis=1))]
            target = np.array([pick[0], pick[1], height])
        return np.clip((target - me) / scale, -1.0, 1.0).astype(np.float32)
    return act


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite with one relay")
    p.add_argument("--horizon", type=int, nargs="+", default=[1, 3])
    p.add_argument("--spacing", type=float, default=500.0, help="horizontal grid spacing, m")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    print(f"suite {suite['name']}: the causal planner (constant-velocity prediction), share of "
          "scored steps within 3 dB (mean over scenarios [95% t-interval])")
    for horizon in args.horizon:
        t0 = time.perf_counter()

        def act_for(env, s):
            env.reset(seed=int(s["seed"]))  # the scenario's terrain before the planner reads it
            return planner(env, suite, horizon, args.spacing)

        flights = fly_suite(suite, envs, act_for)
        print(f"horizon {horizon}: {share_text([f[0] for f in flights])} "
              f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
