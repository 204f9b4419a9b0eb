#!/usr/bin/env python3
"""Why a generalist ends short of the oracle (docs/learning.md, "The
generalist's observation"): fly a suite greedily and, for each scenario more
than 3 dB short at the episode's end, print the best gap along the episode,
the distance to the oracle's position, the heights, and the gap the policy's
final (x, y) would have at the oracle's height.

    .venv/bin/python bench/studies/generalist_gaps.py RUN [--suite validation]
"""
from __future__ import annotations

import argparse

import numpy as np

import uavrelay
from uavrelay.benchmark.scenarios import ScenarioEnvs
from uavrelay.benchmark.suite import read_suite


def fly(agent, env, scenario):
    obs, info = env.reset(seed=scenario["seed"])
    powers = []
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(agent.act(obs))
        powers.append(info["min_user_power_dbm"])
        done = terminated or truncated
    best = scenario["best_position"]
    target = np.asarray(best["uav_xyz"][0], float)
    uav = np.asarray(info["scenario"]["uavs"][0], float)
    at_best_z = env.evaluate_power([[uav[0], uav[1], target[2]]])["min_user_power_dbm"]
    ref = best["min_user_power_dbm"]
    return {"gap": ref - info["min_user_power_dbm"], "best_gap": ref - max(powers),
            "distance_m": float(np.hypot(*(uav[:2] - target[:2]))), "z": uav[2],
            "oracle_z": target[2], "gap_at_oracle_z": ref - at_best_z}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run")
    p.add_argument("--suite", default="validation")
    args = p.parse_args(argv)
    agent = uavrelay.Agent.load(args.run)
    suite = read_suite(args.suite)
    envs = ScenarioEnvs(suite, agent.config)
    rows = [fly(agent, envs.for_scenario(s), s) for s in suite["scenarios"]]
    short = [r for r in rows if r["gap"] > 3.0]
    print("| gap dB | best gap along the episode dB | distance to the oracle m | z m | "
          "oracle z m | gap at the oracle's z dB |")
    print("|---|---|---|---|---|---|")
    for r in short:
        print(f"| {r['gap']:.1f} | {r['best_gap']:.1f} | {r['distance_m']:.0f} | {r['z']:.0f} | "
              f"{r['oracle_z']:.0f} | {r['gap_at_oracle_z']:.1f} |")
    best = np.array([r["best_gap"] for r in short])
    at_z = np.array([r["gap_at_oracle_z"] for r in short])
    print(f"{len(short)} of {len(rows)} more than 3 dB short; of those, best step within 3 dB: "
          f"{int((best <= 3).sum())}, within 3 dB at the oracle's height: {int((at_z <= 3).sum())}")


if __name__ == "__main__":
    main()
