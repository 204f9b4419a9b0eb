#!/usr/bin/env python3
"""The group oracle on a several-relays suite (docs/generalisation.md,
"Several relays"): the users split by k-means into one group per relay
(uavrelay.partition, as the group view of uavrelay.PerRelayPolicy), the
one-relay oracle (best_position) for each group alone, and the team's
weakest-user power at those positions, against the suite's reference (the
joint oracle for two relays, the sweep for three or more). It bounds what
the group view can reach with perfect per-group flights, and is itself a
search a user could pick: one single-relay search per group.

    .venv/bin/python bench/studies/group_oracle.py --suite relays-validation
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from uavrelay.benchmark.metrics import WITHIN_DB
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite
from uavrelay.env import best_position
from uavrelay.partition import kmeans


def one_relay_suite(suite):
    """The suite's environments with one relay (the same draws of BS and users)."""
    one = dict(suite, overrides=dict(suite["overrides"]))
    one["overrides"]["env.uavs.count"] = 1
    one["overrides"]["env.uavs.min_separation_m"] = 0.0
    return one


def group_answer(team_env, one_env, oracle):
    """The group oracle's positions (n, 3), power (dBm) and search seconds."""
    users = np.asarray(team_env.scenario["users"], float)
    n = team_env.core.num_uavs
    labels, _ = kmeans(users[:, :2], n)
    t0 = time.perf_counter()
    positions = []
    for k in range(n):
        group = users[labels == k]
        r = best_position(one_env, grid_xy=oracle["grid_xy"], grid_z=oracle["grid_z"],
                          refinements=oracle["refinements"], users=group, num_threads=1)
        positions.append(np.asarray(r["uav_xyz"], float)[0])
    seconds = time.perf_counter() - t0
    power = float(np.min(team_env.evaluate_power(np.array(positions))["user_power_dbm"]))
    return np.array(positions), power, seconds


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a suite with two or more relays")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    teams, ones = ScenarioEnvs(suite), ScenarioEnvs(one_relay_suite(suite))
    gaps, seconds, close = [], [], 0
    limit = float(suite["overrides"].get("env.uavs.min_separation_m", 0.0))
    for s in suite["scenarios"]:
        team, one = teams.for_scenario(s), ones.for_scenario(s)
        team.reset(seed=int(s["seed"]))
        one.reset(seed=int(s["seed"]))
        if not np.allclose(team.scenario["bs"], one.scenario["bs"]):
            raise ValueError(f"scenario {s['index']}: the one-relay draw differs")
        xyz, power, sec = group_answer(team, one, suite["oracle"])
        gaps.append(s["best_position"]["min_user_power_dbm"] - power)
        seconds.append(sec)
        d = np.linalg.norm(xyz[:, None, :2] - xyz[None, :, :2], axis=-1)
        close += int(np.min(d[np.triu_indices(len(xyz), 1)]) < limit)
    g = np.array(gaps)
    print(f"suite {suite['name']}: the group oracle against the suite's reference "
          f"({len(g)} scenarios)")
    print(f"within {WITHIN_DB:g} dB: {np.mean(g <= WITHIN_DB):.0%}; gap median {np.median(g):.2f}, "
          f"p90 {np.percentile(g, 90):.2f}, max {np.max(g):.2f} dB; "
          f"search {1e3 * np.median(seconds):.1f} ms (median, one thread); "
          f"pairs closer than {limit:g} m (horizontally): {close}")


if __name__ == "__main__":
    main()
