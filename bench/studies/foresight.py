#!/usr/bin/env python3
"""What the lag of tracking costs on a moving-users suite (docs/generalisation.md,
"Moving users"): tracking flies at decision k toward the per-step oracle's
answer for the users' present positions; tracking with a lead of L steps flies
toward the answer for their positions L steps later (foresight no policy has).
The share of scored steps within 3 dB at each lead bounds what anticipation
can buy at the suite's relay speed.

    .venv/bin/python bench/studies/foresight.py --suite vehicles-validation --lead 0 1 2
"""
from __future__ import annotations

import argparse


import uavrelay
from uavrelay.benchmark.episodes import run_policy
from uavrelay.benchmark.metrics import mean_interval
from uavrelay.benchmark.mobility import step_measures, tracking_action
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite


def lead_shares(suite, lead):
    """Per scenario, the share of scored steps within 3 dB of tracking with ``lead``."""
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    shares = []
    for s in suite["scenarios"]:
        env = envs.for_scenario(s)
        answers = [a["uav_xyz"] for a in s["per_step_oracle"]]
        ahead = answers[lead:] + [answers[-1]] * lead
        r = run_policy(env, s["seed"], tracking_action(env, ahead))
        shares.append(step_measures(suite, s, r["step_powers_dbm"])["within_3db"])
    return shares


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite (name or file)")
    p.add_argument("--lead", type=int, nargs="+", default=[0, 1, 2])
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    if "per_step_oracle" not in suite["scenarios"][0]:
        p.error(f"--suite: {args.suite} has no moving users")
    print(f"suite {suite['name']}: tracking with a lead of L steps, share of scored steps "
          "within 3 dB (mean over scenarios [95% t-interval])")
    for lead in args.lead:
        m = mean_interval(lead_shares(suite, lead), 0.0, 1.0)
        print(f"lead {lead}: {100 * m['mean']:.1f}% [{100 * m['ci95'][0]:.1f}, "
              f"{100 * m['ci95'][1]:.1f}]")


if __name__ == "__main__":
    main()
