"""Moving users in a suite: the per-step oracle, the tracking baseline and the
measures that follow a moving target.

The users move at the start of every step from the episode's random stream
only, so their trajectory for a reset seed does not depend on the actions:
the builder records it once by hovering (``trajectory``: the users'
positions at the reset and after each of the T moves, T + 1 entries) and
stores the oracle's answer for each entry (``per_step_oracle``: position,
weakest-user power). Answer k is the best position for the users after k
moves; the power a policy reaches after step k + 1 is scored against answer
k + 1 (the users it serves then). Baselines: ``hover``, ``oracle_flight``
(to answer 0) and ``tracking`` (at decision k, full speed per axis towards
answer k, the users' present positions), each with its power after every
step.

Only steps from ``settle_steps`` on are scored (step j for j >= settle, and
j >= 1), so the approach flight is not: by default per scenario the steps the
oracle flight needs to reach answer 0 from the start, ceil(max over axes of
distance / largest move), capped at T. Per scenario and policy: the share of
scored steps within 3 dB of the per-step oracle, their mean gap (dB) and the
time the weakest user spends below the coverage threshold (seconds = steps x
step duration, and as a share of the scored steps). Over a suite each is the
mean over scenarios with a 95% Student t interval over scenarios, clipped to
the measure's range ([0, 1] for the shares, >= 0 for the time).
"""
from __future__ import annotations

import math

import numpy as np

from .episodes import hover_action, oracle, run_policy
from .metrics import WITHIN_DB, mean_interval
from .setting import config_value, episode_record

# Tolerance of the trajectory check (metres).
TRAJECTORY_TOLERANCE_M = 1e-6


def suite_block(config, settle_steps=None):
    """The suite's mobility block: model, step duration, coverage threshold, settle rule."""
    if settle_steps is not None and (isinstance(settle_steps, bool)
                                     or not isinstance(settle_steps, int) or settle_steps < 0):
        raise ValueError(f"settle_steps: must be an integer >= 0 or None, got {settle_steps!r}")
    return {"model": config.get("env.users.mobility"),
            "step_duration_s": float(config_value(config, "env.episode.step_duration_s", 10.0)),
            "coverage_threshold_dbm": float(config.get("env.observation.coverage_threshold_dbm")),
            "settle_steps": settle_steps}


def move_scale(env):
    m = env.config
    return np.array([m.get("env.movement.max_horizontal_m"), m.get("env.movement.max_horizontal_m"),
                     m.get("env.movement.max_vertical_m")], dtype=float)


def settle_steps(start_xyz, target_xyz, scale, steps):
    """The steps a full-speed flight per axis needs from ``start_xyz`` to
    ``target_xyz`` ((n, 3) each), capped at ``steps``."""
    d = np.abs(np.asarray(target_xyz, float) - np.asarray(start_xyz, float)) / scale
    need = int(math.ceil(float(np.max(d)) - 1e-9)) if d.size else 0
    return min(max(need, 0), int(steps))


def tracking_action(env, answers_xyz):
    """Tracking: at decision k, full speed per axis towards ``answers_xyz[k]``."""
    targets = [np.asarray(a, dtype=float) for a in answers_xyz]
    scale = move_scale(env)
    state = {"k": 0}

    def act(obs):
        k = min(state["k"], len(targets) - 1)
        state["k"] += 1
        uavs = np.asarray(env.scenario["uavs"], dtype=float)
        return np.clip((targets[k] - uavs) / scale, -1.0, 1.0).astype(np.float32).reshape(-1)
    return act


def build_scenario(suite, env, scenario):
    """Store the trajectory, the per-step oracle, the settle steps and tracking."""
    seed = scenario["seed"]
    trajectory = run_policy(env, seed, hover_action(env))["users"]
    env.reset(seed=int(seed))
    answers = [oracle(env, seed, suite["oracle"], users=u, reset=False) for u in trajectory]
    scenario["trajectory"] = trajectory
    scenario["per_step_oracle"] = answers
    settle = suite["mobility"]["settle_steps"]
    if settle is None:
        settle = settle_steps(scenario["drawn"]["uavs"], answers[0]["uav_xyz"], move_scale(env),
                              len(trajectory) - 1)
    scenario["settle_steps"] = int(settle)
    flown = run_policy(env, seed, tracking_action(env, [a["uav_xyz"] for a in answers]))
    scenario["tracking"] = episode_record(suite, flown)


def check_trajectory(suite, scenario, users):
    """ValueError unless the users of a flown episode moved as the suite stores."""
    a, b = np.asarray(scenario["trajectory"], float), np.asarray(users, float)
    if a.shape != b.shape or not np.allclose(a, b, rtol=0.0, atol=TRAJECTORY_TOLERANCE_M):
        raise ValueError(f"suite {suite['name']} scenario {scenario['index']}: the users move "
                         "otherwise than the stored trajectory; rebuild the suite")


def step_measures(suite, scenario, powers):
    """The measures of one episode (``powers``: weakest-user power after each step)."""
    p = np.asarray(powers, dtype=float)
    steps = p.size
    ref = np.array([a["min_user_power_dbm"] for a in scenario["per_step_oracle"]], float)
    if ref.size != steps + 1:
        raise ValueError(f"suite {suite['name']} scenario {scenario['index']}: per_step_oracle "
                         f"has {ref.size} entries for an episode of {steps} steps (need "
                         f"{steps + 1})")
    first = min(max(int(scenario["settle_steps"]), 1), steps)
    gaps = ref[first:] - p[first - 1:]
    below = int(np.sum(p[first - 1:] < suite["mobility"]["coverage_threshold_dbm"]))
    return {"scored_from_step": first, "scored_steps": int(gaps.size),
            "step_gaps_db": gaps.tolist(), "within_3db": float(np.mean(gaps <= WITHIN_DB)),
            "mean_gap_db": float(np.mean(gaps)), "below_threshold_steps": below,
            "below_threshold_seconds": below * suite["mobility"]["step_duration_s"],
            "below_threshold_share": below / gaps.size}


# The measures and their ranges (a t-interval is clipped to them).
MEASURES = {"within_3db": (0.0, 1.0), "mean_gap_db": (None, None),
            "below_threshold_seconds": (0.0, None), "below_threshold_share": (0.0, 1.0)}


def summary(per_scenario):
    """Mean over scenarios with a 95% t-interval of each measure (clipped to the
    measure's range), and the step count."""
    out = {k: mean_interval([m[k] for m in per_scenario], *limits)
           for k, limits in MEASURES.items()}
    out["scored_steps"] = int(sum(m["scored_steps"] for m in per_scenario))
    return out
