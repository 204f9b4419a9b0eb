"""One episode of a scenario: a policy's greedy flight, hovering, the oracle flight.

Every episode resets the scenario's environment with the scenario's seed and
runs to the time limit. The result is the weakest user's power at the last
step (dBm) and the episode return; a policy's episode also times each
decision: the policy's call, plus the search of the oracle hint its
observation holds (``info["hint_seconds"]``, 0 without one), not the rest of
the environment's step. The trace of
the episode is kept too: the weakest user's power after every step, the
users' positions at the reset and after every step, the steps on which the
environment held a UAV to keep the relays' minimum separation, and the UAVs'
final positions.
"""
from __future__ import annotations

import time

import numpy as np


def run_policy(env, seed, act):
    """A greedy episode of ``act(obs) -> action``: power, return, steps and decision times."""
    obs, info = env.reset(seed=int(seed))
    first = info
    total, steps, seconds = 0.0, 0, []
    powers, blocked = [], 0
    users = [np.asarray(env.scenario["users"], float).tolist()]
    while True:
        t0 = time.perf_counter()
        action = act(obs)
        seconds.append(time.perf_counter() - t0 + float(info.get("hint_seconds", 0.0)))
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        powers.append(float(info["min_user_power_dbm"]))
        blocked += int(bool(info.get("separation_blocked", False)))
        users.append(np.asarray(env.scenario["users"], float).tolist())
        if terminated or truncated:
            break
    return {"first_info": first, "min_user_power_dbm": float(info["min_user_power_dbm"]),
            "return": total, "steps": steps, "step_seconds": seconds,
            "episode_seconds": float(sum(seconds)), "step_powers_dbm": powers,
            "users": users, "separation_blocked_steps": blocked,
            "final_uav_xyz": np.asarray(env.scenario["uavs"], float).tolist(),
            "final_uav_ground_m": _ground(env, env.scenario["uavs"])}


def _ground(env, uav_xyz):
    """The terrain's height under each UAV (m above sea level)."""
    terrain = env.core.terrain
    return [float(terrain.ground_at(float(x), float(y))) for x, y, _ in np.asarray(uav_xyz)]


def hover_action(env):
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    return lambda obs: zero


def oracle_flight_action(env, targets):
    """The oracle flight (as uavrelay.baseline_returns' ``oracle_flight``): full
    speed per axis towards ``targets`` (n, 3), then hover."""
    targets = np.asarray(targets, dtype=float)
    m = env.config
    scale = np.array([m.get("env.movement.max_horizontal_m"),
                      m.get("env.movement.max_horizontal_m"),
                      m.get("env.movement.max_vertical_m")], dtype=float)

    def act(obs):
        uavs = np.asarray(env.scenario["uavs"], dtype=float)
        return np.clip((targets - uavs) / scale, -1.0, 1.0).astype(np.float32).reshape(-1)
    return act


def oracle(env, seed, settings, users=None, reset=True):
    """The oracle's answer on the scenario of ``seed``, timed (the env is reset
    unless ``reset`` is False). ``settings["method"]``, when present, is
    best_position's method; ``users`` ((m, 3)) searches for those user
    positions instead of the scenario's (the powers are then for those)."""
    from ..env import best_position

    if reset:
        env.reset(seed=int(seed))
    kwargs = {}
    if "method" in settings:
        kwargs["method"] = settings["method"]
    if users is not None:
        kwargs["users"] = np.asarray(users, dtype=float)
    t0 = time.perf_counter()
    r = best_position(env, grid_xy=settings["grid_xy"], grid_z=settings["grid_z"],
                      refinements=settings["refinements"], objective=settings["objective"],
                      num_threads=settings.get("num_threads", 1), **kwargs)
    seconds = time.perf_counter() - t0
    return {"uav_xyz": np.asarray(r["uav_xyz"], float).tolist(),
            "min_user_power_dbm": float(r["min_user_power_dbm"]),
            "evaluations": int(r["evaluations"]), "seconds": seconds}
