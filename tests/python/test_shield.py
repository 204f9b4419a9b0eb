"""uavrelay.shield.separate: a team's joint action kept separated, so the
environment never has to hold a move."""
import numpy as np

import uavrelay
from uavrelay.shield import separate

TEAM = {"env.uavs.count": 3, "env.uavs.min_separation_m": 800.0,
        "env.observation.mode": "raw"}


def make_env():
    return uavrelay.UavRelayEnv(uavrelay.default_config(overrides=[
        f"{k}={v}" for k, v in TEAM.items()]))


def test_random_actions_through_the_shield_are_never_held():
    env, twin = make_env(), make_env()
    rng = np.random.default_rng(0)
    held_raw = 0
    for episode in range(3):
        env.reset(seed=episode)
        for _ in range(25):
            # Actions that pull the relays together: toward the team's centre.
            uavs = np.asarray(env.scenario["uavs"], float)
            pull = np.clip((uavs.mean(0) - uavs)[:, :2] / 500.0, -1, 1)
            a = np.concatenate([pull, rng.uniform(-1, 1, (3, 1))], axis=1)
            a[:, :2] += 0.3 * rng.standard_normal((3, 2))
            held_raw += int(would_hold(twin, episode, env.scenario["uavs"], a.reshape(-1)))
            _, _, _, _, info = env.step(separate(env, a.reshape(-1)))
            assert not info["separation_blocked"]
    assert held_raw > 0   # the actions did press the relays together


def would_hold(twin, seed, uav_xyz, action):
    """Whether the environment holds ``action`` from ``uav_xyz`` (static users:
    the twin reset to the same scenario with the relays there)."""
    twin.reset(seed=seed, options={"uav_xyz": np.asarray(uav_xyz, float)})
    _, _, _, _, info = twin.step(action)
    return bool(info["separation_blocked"])


def test_a_separated_action_passes_unchanged():
    env, twin = make_env(), make_env()
    env.reset(seed=5)
    a = np.zeros(9, dtype=np.float32)
    a[0] = 0.25
    assert not would_hold(twin, 5, env.scenario["uavs"], a)
    np.testing.assert_allclose(separate(env, a), a)


def test_one_relay_or_no_separation_is_left_alone():
    env = uavrelay.UavRelayEnv(uavrelay.default_config(overrides=["env.observation.mode=raw"]))
    env.reset(seed=0)
    a = np.array([2.0, -0.5, 0.1])
    np.testing.assert_allclose(separate(env, a), [1.0, -0.5, 0.1])
