#!/usr/bin/env python3
"""The best one-step move given the users' true next positions, on a
moving-users suite (docs/generalisation.md, "Vehicles: what tracking's move
misses"): before every step, among the moves of one step (5 x 5 horizontal
moves from -1 to 1 of the maximum, -1, 0, 1 of the vertical one, clipped to
the bounds) the one with the highest weakest-user power for the positions
the users will have after it (foresight no policy has), optionally with a
Gaussian error of ``--error`` metres per horizontal axis on them. What the
lookahead planner would keep if its prediction were exact (or this wrong).

    .venv/bin/python bench/studies/one_step.py --suite vehicles-validation --error 0 25 50 100
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import uavrelay
from flights import fly_suite, share_text
from uavrelay.benchmark.mobility import move_scale
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite


def best_move(env, trajectory, error, rng):
    """``act(obs)``: the best one-step move for the (perturbed) next positions."""
    area = env.core.terrain.size_m
    scale = move_scale(env)
    c = env.config
    lo, hi = c.get("env.uavs.min_height_m"), c.get("env.uavs.max_height_m")
    moves = [np.array([x, y, z]) for x in np.linspace(-1, 1, 5) for y in np.linspace(-1, 1, 5)
             for z in (-1.0, 0.0, 1.0)]
    state = {"step": 0}

    def act(obs):
        state["step"] += 1
        users = np.asarray(trajectory[state["step"]], float).copy()
        users[:, :2] = np.clip(users[:, :2] + rng.normal(0.0, error, users[:, :2].shape), 0, area)
        me = np.asarray(env.scenario["uavs"], float)[0]
        best, arg = -np.inf, me
        for m in moves:
            p = me + m * scale
            p[:2] = np.clip(p[:2], 0.0, area)
            p[2] = np.clip(p[2], lo, hi)
            weakest = env.evaluate_power(p[None, :], users=users)["user_power_dbm"].min()
            if weakest > best:
                best, arg = weakest, p
        return np.clip((arg - me) / scale, -1.0, 1.0).astype(np.float32)
    return act


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite with one relay")
    p.add_argument("--error", type=float, nargs="+", default=[0.0],
                   help="Gaussian error per horizontal axis on the next positions, m")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    if "per_step_oracle" not in suite["scenarios"][0]:
        p.error(f"--suite: {args.suite} has no moving users")
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    print(f"suite {suite['name']}: the best one-step move for the users' next positions, "
          "share of scored steps within 3 dB (mean over scenarios [95% t-interval])")
    for error in args.error:
        t0 = time.perf_counter()
        rng = np.random.default_rng(0)
        flights = fly_suite(suite, envs, lambda env, s: best_move(env, s["trajectory"], error, rng))
        print(f"error {error:g} m: {share_text([f[0] for f in flights])} "
              f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
