"""The flight the moving-users studies share (foresight, lookahead, one_step,
predictive, residual): a decision rule flown on every scenario of a suite
from the scenario's seed, scored as the benchmark scores
(uavrelay.benchmark.mobility.step_measures: the share of scored steps within
3 dB of the per-step oracle), and that share's mean over scenarios."""
from __future__ import annotations

import numpy as np

from uavrelay.benchmark.episodes import run_policy
from uavrelay.benchmark.metrics import mean_interval
from uavrelay.benchmark.mobility import step_measures


def fly_suite(suite, envs, act_for):
    """Per scenario of ``suite``: (its share of scored steps within 3 dB,
    run_policy's result) flying ``act_for(env, scenario)``, an ``act(obs)``,
    on ``envs.for_scenario(scenario)`` (a ScenarioEnvs of the suite)."""
    flights = []
    for s in suite["scenarios"]:
        env = envs.for_scenario(s)
        r = run_policy(env, s["seed"], act_for(env, s))
        flights.append((step_measures(suite, s, r["step_powers_dbm"])["within_3db"], r))
    return flights


def zero_action(env, scenario):
    """``act(obs)`` of the zero action: with env.action.base, the base's own move."""
    zero = np.zeros(env.action_space.shape, np.float32)
    return lambda obs: zero


def share_text(shares):
    """'mean% [lo%, hi%]': the mean over scenarios [95% t-interval]."""
    m = mean_interval(shares, 0.0, 1.0)
    lo, hi = m["ci95"]
    return f"{m['mean']:.1%} [{lo:.1%}, {hi:.1%}]"
