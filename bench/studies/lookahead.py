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
from flights import fly_suite, share_text, zero_action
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
    flights = fly_suite(suite, envs, zero_action)
    hint = [np.median(r["step_seconds"]) for _, r in flights]
    print(f"suite {suite['name']}: the lookahead planner {' '.join(args.set)}")
    print(f"share of scored steps within 3 dB: {share_text([f[0] for f in flights])} "
          f"(mean over {len(flights)} scenarios [95% t-interval]); "
          f"{1e3 * np.median(hint):.1f} ms per decision (median); "
          f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
