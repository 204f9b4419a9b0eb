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
from flights import fly_suite, share_text
from uavrelay.benchmark.mobility import tracking_action
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite


def lead_shares(suite, lead):
    """Per scenario, the share of scored steps within 3 dB of tracking with ``lead``."""
    envs = ScenarioEnvs(suite, uavrelay.default_config(overrides=["env.observation.mode=raw"]))

    def act_for(env, s):
        answers = [a["uav_xyz"] for a in s["per_step_oracle"]]
        return tracking_action(env, answers[lead:] + [answers[-1]] * lead)

    return [share for share, _ in fly_suite(suite, envs, act_for)]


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
        print(f"lead {lead}: {share_text(lead_shares(suite, lead))}")


if __name__ == "__main__":
    main()
