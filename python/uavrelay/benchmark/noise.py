"""Users known only roughly in a suite: the oracle given the noisy positions.

A noise suite fixes ``env.observation.user_noise_m`` (the standard deviation
of the error on each horizontal axis of the observed users' positions,
metres) and ``env.observation.user_noise_redraw`` (one error per episode or
a new one every step) for every policy it scores. Each scenario stores, beside the oracle
given the true positions (``best_position``), the noisy-input oracle
(``noisy_oracle``): best_position searched for the users the observation
shows at the reset, and the TRUE weakest-user power at its answer
(env.evaluate_power), plus the flight to that answer
(``noisy_oracle_flight``, a baseline).

Per policy: the mean gap to the true oracle (dB) and the mean of the
per-scenario difference between the policy's gap and the noisy-input
oracle's (= the noisy-input oracle's true power minus the policy's, dB; at
most 1 dB is the target), each with a 95% Student t interval over scenarios.
"""
from __future__ import annotations

import time

import numpy as np

from .episodes import oracle, oracle_flight_action, run_policy
from .metrics import mean_interval
from .setting import NOISE_KEY, NOISE_REDRAW_KEY, episode_record


def suite_block(config):
    return {"user_noise_m": float(config.get(NOISE_KEY)),
            "user_noise_redraw": config.get(NOISE_REDRAW_KEY)}


def build_scenario(suite, env, scenario):
    """Store the noisy-input oracle (with its true power) and its flight."""
    seed = scenario["seed"]
    _, info = env.reset(seed=int(seed))
    observed = np.asarray(info["scenario"]["observed_users"], dtype=float)
    answer = oracle(env, seed, suite["oracle"], users=observed, reset=False)
    t0 = time.perf_counter()
    true = env.evaluate_power(np.asarray(answer["uav_xyz"], dtype=float))
    answer["evaluate_seconds"] = time.perf_counter() - t0
    answer["searched_min_user_power_dbm"] = answer.pop("min_user_power_dbm")
    answer["min_user_power_dbm"] = float(true["min_user_power_dbm"])
    answer["observed_users"] = observed.tolist()
    scenario["noisy_oracle"] = answer
    flown = run_policy(env, seed, oracle_flight_action(env, answer["uav_xyz"]))
    scenario["noisy_oracle_flight"] = episode_record(suite, flown)


def summary(suite, entries):
    """A policy's gaps to the true and to the noisy-input oracle (``entries``: one per scenario)."""
    sc = suite["scenarios"]
    true = np.array([s["best_position"]["min_user_power_dbm"] for s in sc])
    noisy = np.array([s["noisy_oracle"]["min_user_power_dbm"] for s in sc])
    power = np.array([e["min_user_power_dbm"] for e in entries])
    return {"user_noise_m": suite["noise"]["user_noise_m"],
            "mean_gap_db": mean_interval(true - power),
            "noisy_oracle_mean_gap_db": mean_interval(true - noisy),
            "gap_minus_noisy_oracle_db": mean_interval(noisy - power)}
