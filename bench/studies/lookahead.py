#!/usr/bin/env python3
"""The lookahead planner on a moving-users suite (docs/generalisation.md,
"Moving users"): the residual vehicle policy's base without its correction.
At every decision it flies to the oracle hint of configs/mobility-vehicle.yaml
(``env.observation.oracle_hint_search: reachable``, ``oracle_hint_lead: 1``,
32 futures, 90 m, ties to the nearest): the one-step move that keeps the
weakest user within 3 dB in the most of the sampled futures of the users
predicted one step ahead at constant velocity, of those the one nearest the
global answer for the prediction.
A zero action of the residual environment is exactly that flight. Knows only
the past, as a policy does; scored as the benchmark scores
(uavrelay.benchmark.mobility.step_measures).

    .venv/bin/python bench/studies/lookahead.py --suite vehicles-validation \\
        --set env.observation.oracle_hint_ties=power
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import uavrelay
from uavrelay.benchmark.episodes import run_policy
from uavrelay.benchmark.metrics import mean_interval
from uavrelay.benchmark.mobility import step_measures
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite

PLANNER = ["env.observation.mode=raw", "env.observation.oracle_hint=true",
           "env.observation.oracle_hint_lead=1", "env.observation.oracle_hint_search=reachable",
           "env.observation.oracle_hint_samples=32", "env.observation.oracle_hint_spread_m=90",
           "env.observation.oracle_hint_ties=nearest", "env.action.base=oracle_hint"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite with one relay")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="more overrides of the hint (after the planner's)")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    if "per_step_oracle" not in suite["scenarios"][0]:
        p.error(f"--suite: {args.suite} has no moving users")
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=PLANNER + args.set))
    t0 = time.perf_counter()
    shares, hint = [], []
    for s in suite["scenarios"]:
        env = envs.for_scenario(s)
        zero = np.zeros(env.action_space.shape, np.float32)
        r = run_policy(env, s["seed"], lambda obs: zero)
        shares.append(step_measures(suite, s, r["step_powers_dbm"])["within_3db"])
        hint.append(np.median(r["step_seconds"]))
    m = mean_interval(shares, 0.0, 1.0)
    lo, hi = m["ci95"]
    print(f"suite {suite['name']}: the lookahead planner {' '.join(args.set)}")
    print(f"share of scored steps within 3 dB: {m['mean']:.1%} [{lo:.1%}, {hi:.1%}] "
          f"(mean over {len(shares)} scenarios [95% t-interval]); "
          f"{1e3 * np.median(hint):.1f} ms per decision (median); "
          f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
