#!/usr/bin/env python3
"""What a residual policy's correction does on a moving-users suite
(docs/generalisation.md, "Vehicles: what tracking's move misses"): per run,
its share of steps within 3 dB beside its base's (the same environment with
a zero action: the hint's planner), the scenarios on which it is better or
worse than the base by more than a point, and its actions: the mean of
|correction| per axis (in the action's range, before
env.action.residual_scale) and the mean correction per axis, whose
distance from zero is a bias the same in every state.

    .venv/bin/python bench/studies/residual.py --suite vehicles-validation runs/vehicle-{0..4}
"""
from __future__ import annotations

import argparse

import numpy as np

from flights import fly_suite, zero_action
from uavrelay.agent import Agent
from uavrelay.benchmark.scenarios import ScenarioEnvs, load_suite

POINT = 0.01  # a share more than this apart is better or worse


def shares_and_actions(suite, config, act=None):
    """Per scenario the share of steps within 3 dB flying ``act(obs)`` (or,
    if None, the zero action: the base), and every action ``act`` took."""
    actions = []

    def recorded(obs):
        a = np.asarray(act(obs), np.float32)
        actions.append(a)
        return a

    flights = fly_suite(suite, ScenarioEnvs(suite, config),
                        zero_action if act is None else (lambda env, s: recorded))
    return np.array([share for share, _ in flights]), np.array(actions)


def _axes(v):
    return "(" + ", ".join(f"{x:+.2f}" for x in v) + ")"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a moving-users suite with one relay")
    p.add_argument("runs", nargs="+", help="run folders of residual policies (env.action.base)")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    if "per_step_oracle" not in suite["scenarios"][0]:
        p.error(f"--suite: {args.suite} has no moving users")
    base_of = {}
    for run in args.runs:
        agent = Agent.load(run)
        if agent.config.get("env.action.base") != "oracle_hint":
            p.error(f"{run}: not a residual policy (env.action.base is not oracle_hint)")
        key = str(agent.config.with_overrides({"seed": 0}).to_dict()["env"])
        if key not in base_of:  # runs of one configuration share their base
            base_of[key] = shares_and_actions(suite, agent.config)[0]
        base = base_of[key]
        shares, actions = shares_and_actions(suite, agent.config, agent.act)
        d = shares - base
        print(f"{run}: {shares.mean():.1%} of steps within 3 dB, base {base.mean():.1%}; "
              f"better on {(d > POINT).sum()}, worse on {(d < -POINT).sum()} of {len(d)} "
              f"scenarios; |correction| {_axes(np.abs(actions).mean(0))}, "
              f"mean {_axes(actions.mean(0))} per axis")


if __name__ == "__main__":
    main()
