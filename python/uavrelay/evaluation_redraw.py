"""Evaluation on redrawn scenarios: ``uavrelay.evaluate(run, redraw=True)``.

A run trained with ``env.scenario.redraw: per_run`` has one scenario (users
and BS drawn from the run's seed), so its evaluation episodes differ at most
in the UAV's start. Here the run's configuration gets
``env.scenario.redraw: per_episode``, so that each of the run's evaluation
seeds draws its own users and BS; the episodes, the scenario oracle and the
baselines (uavrelay.baseline_returns, on the same seeds) run on that
environment. The observation encoder is unchanged: the PCA warm-up maps are
coverage maps of the run's terrain, which do not depend on the users or the
BS, so its basis is the run's. The per-episode columns are those of
``Agent.evaluate`` (cpp/src/rl/trained_agent.cpp), computed the same way.
"""
from __future__ import annotations

import math

import numpy as np

from .env import UavRelayEnv, baseline_returns, best_position

_MASK64 = (1 << 64) - 1


def evaluation_seeds(agent, episodes, seed_offset=0):
    """The run's evaluation reset seeds (those of Agent.evaluate), as Python ints."""
    first = agent.evaluate(episodes=1, oracle=False, baselines=False, seed_offset=seed_offset)
    base = int(first["seed"].iloc[0])
    return [(base + i) & _MASK64 for i in range(episodes)]


def _in_bounds_r1(config):
    return 0.0 if config.get("env.reward.r1") == "overshoot" else 1.0


def _episode(env, agent, seed, oracle):
    cfg = env.config
    c1, c3 = cfg.get("env.reward.c1"), cfg.get("env.reward.c3")
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs))
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    e = {"seed": seed, "steps": steps, "return": total, "mean_reward": total / steps,
         "min_user_power_dbm": float(info["min_user_power_dbm"]),
         "mean_user_power_dbm": float(info["mean_user_power_dbm"]),
         "coverage": float(info["coverage"]["covered_fraction"]),
         "final_hover_reward": c1 * _in_bounds_r1(cfg) + c3 * float(info["r3"])
         - float(info["reward"]["penalty"]),
         "final_uavs": np.asarray(info["scenario"]["uavs"], float).tolist(),
         "oracle_hover_reward": math.nan, "oracle_fraction": math.nan,
         "oracle_min_user_power_dbm": math.nan, "min_power_gap_db": math.nan,
         "oracle_uavs": None}
    if oracle:
        by_reward = best_position(env, objective="r3")
        e["oracle_hover_reward"] = float(by_reward["hover_reward"])
        e["oracle_uavs"] = np.asarray(by_reward["uav_xyz"], float).tolist()
        if by_reward["hover_reward"] > 0:
            e["oracle_fraction"] = e["final_hover_reward"] / e["oracle_hover_reward"]
        strongest = best_position(env, objective="min_power")
        e["oracle_min_user_power_dbm"] = float(strongest["min_user_power_dbm"])
        e["min_power_gap_db"] = e["oracle_min_user_power_dbm"] - e["min_user_power_dbm"]
    return e


def evaluate_redrawn(agent, episodes, oracle=True, seed_offset=0):
    """(episodes, summary) of ``agent`` on ``episodes`` redrawn scenarios.

    The episodes are dicts of Agent.evaluate's columns (plus final_uavs and
    oracle_uavs); the summary holds mean_return, mean_oracle_fraction,
    mean_min_power_gap_db, oracle_flight_fraction and baselines, as
    Agent.evaluate's attrs (NaN where undefined)."""
    cfg = agent.config.with_overrides({"env.scenario.redraw": "per_episode"})
    env = UavRelayEnv(cfg)
    rows = []
    for i, seed in enumerate(evaluation_seeds(agent, episodes, seed_offset)):
        e = _episode(env, agent, seed, oracle)
        e["episode"] = i
        rows.append(e)
    fractions = [e["oracle_fraction"] for e in rows if math.isfinite(e["oracle_fraction"])]
    mean_return = float(np.mean([e["return"] for e in rows]))
    summary = {"mean_return": mean_return,
               "mean_oracle_fraction": float(np.mean(fractions)) if fractions else math.nan,
               "mean_min_power_gap_db": float(np.mean([e["min_power_gap_db"] for e in rows]))
               if oracle else math.nan,
               "oracle_flight_fraction": math.nan, "baselines": {}}
    if oracle:
        b = baseline_returns(UavRelayEnv(cfg), episodes=episodes, seed_offset=seed_offset,
                             random_seed=agent.seed)
        summary["baselines"] = {k: {"return": b[k]["return"],
                                    "min_power_dbm": b[k]["min_power_dbm"]}
                                for k in ("random", "hover", "oracle_flight")}
        flight = b["oracle_flight"]["return"]
        if flight > 0:
            summary["oracle_flight_fraction"] = mean_return / flight
    return rows, summary
