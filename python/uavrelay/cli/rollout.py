"""``uavrelay rollout``: episodes of the environment with a zero, random or
oracle policy, the return of each printed (and written as CSV)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import INT, SEED, UsageError, add_config_args, check_at_least, config_from_args


def add_parser(sub):
    ro = sub.add_parser("rollout", help="run episodes with a zero, random or oracle policy",
                        description="Episodes of the relay environment with a simple policy; "
                                    "prints the return per episode.")
    add_config_args(ro)
    ro.add_argument("--policy", default="random", choices=("zero", "random", "oracle"))
    ro.add_argument("--episodes", type=INT, default=1)
    ro.add_argument("--seed", type=SEED, default=0)
    ro.add_argument("--out", default=None, metavar="CSV", help="per-episode CSV")
    ro.add_argument("--render", default=None, metavar="PNG", help="picture of the last step")
    ro.set_defaults(func=run)


def policy(name, env, rng):
    """The action function of a named simple policy on ``env``."""
    import uavrelay

    if name == "zero":
        return lambda obs: np.zeros(env.action_space.shape, np.float32)
    if name == "random":
        return lambda obs: rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
    if name == "oracle":  # fly straight towards the oracle's position
        target = uavrelay.best_position(env)["uav_xyz"]
        limits = np.array([env.config.get("env.movement.max_horizontal_m")] * 2 +
                          [env.config.get("env.movement.max_vertical_m")])

        def act(obs):
            uavs = np.asarray(env.scenario["uavs"])
            return np.clip((target - uavs) / limits, -1, 1).astype(np.float32).ravel()
        return act
    raise UsageError(f"--policy: must be zero, random or oracle, got '{name}'")


def _episode(env, episode, policy_name, rng, seed):
    obs, info = env.reset(seed=seed + episode)
    act = policy(policy_name, env, rng)  # after reset: the oracle aims at this scenario
    total, steps, min_power = 0.0, 0, np.inf
    truncated = terminated = False
    while not (truncated or terminated):
        obs, reward, terminated, truncated, info = env.step(act(obs))
        total += reward
        steps += 1
        min_power = min(min_power, info["min_user_power_dbm"])
    return {"episode": episode, "steps": steps, "return": total,
            "mean_step_reward": total / steps, "r3_last": info["reward"]["r3"],
            "min_user_power_dbm": min_power,
            "final_min_user_power_dbm": info["min_user_power_dbm"]}


def _write_csv(path, rows):
    import csv

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def run(args) -> int:
    import uavrelay

    check_at_least("--episodes", args.episodes, 1)
    env = uavrelay.UavRelayEnv(config_from_args(args))
    rng = np.random.default_rng(args.seed)
    rows = []
    for episode in range(args.episodes):
        row = _episode(env, episode, args.policy, rng, args.seed)
        rows.append(row)
        print(f"episode {episode}: {row['steps']} steps, return {row['return']:.3f}, mean step "
              f"reward {row['mean_step_reward']:.4f}, final min user power "
              f"{row['final_min_user_power_dbm']:.1f} dBm")
    if args.out:
        _write_csv(args.out, rows)
        print(f"wrote {Path(args.out).resolve()}")
    if args.render:
        from ..plotting import pyplot

        pyplot().imsave(args.render, env.render())
        print(f"wrote {Path(args.render).resolve()}")
    return 0
