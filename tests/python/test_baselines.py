"""uavrelay.baseline_returns and uavrelay.Agent.evaluate's baselines: the
random, hover and oracle-flight policies against episodes run by hand."""
import numpy as np
import pytest

import uavrelay

SMALL = {"env.grid.cells": 16, "env.area_m": 8000.0, "env.users.count": 4,
         "env.users.max_spread_m": 2000.0, "env.episode.steps": 12,
         "env.movement.max_horizontal_m": 1000.0, "env.reward.c2": 0.0,
         "env.reward.r3": "normalised_min", "env.observation.mode": "raw"}


def make_env(**extra):
    return uavrelay.UavRelayEnv(overrides={**SMALL, **extra})


def run_by_hand(env, seed, policy):
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, r, term, trunc, info = env.step(policy(env))
        total += r
        done = term or trunc
    return total, info


def test_hover_and_flight_equal_hand_run_episodes():
    env = make_env()
    b = uavrelay.baseline_returns(env, episodes=2)
    assert set(b) == set(uavrelay.BASELINE_POLICIES) | {"oracle"}
    for i in range(2):
        seed = b["hover"]["episodes"][i]["seed"]
        hover, _ = run_by_hand(make_env(), seed, lambda e: np.zeros(3, np.float32))
        assert b["hover"]["episodes"][i]["return"] == pytest.approx(hover, rel=1e-12)
        ref = make_env()
        ref.reset(seed=seed)
        target = uavrelay.best_position(ref)["uav_xyz"]
        flight, info = run_by_hand(ref, seed, lambda e: uavrelay._core.oracle_flight_action(
            e.core, target))
        assert b["oracle_flight"]["episodes"][i]["return"] == pytest.approx(flight, rel=1e-12)
        assert b["oracle_flight"]["episodes"][i]["min_power_dbm"] == pytest.approx(
            info["min_user_power_dbm"])
        assert b["oracle_flight"]["episodes"][i]["mean_r1"] == 1.0
    assert b["oracle_flight"]["return"] > b["hover"]["return"]
    assert b["oracle"]["uav_xyz"].shape == (1, 3)


def test_config_input_random_seed_and_policy_subset():
    a = uavrelay.baseline_returns({"env": {"grid": {"cells": 8}, "episode": {"steps": 5}}},
                                  policies=["random"], random_seed=1)
    assert set(a) == {"random", "oracle"}
    b = uavrelay.baseline_returns(make_env(), policies=["random"], random_seed=1)
    c = uavrelay.baseline_returns(make_env(), policies=["random"], random_seed=1)
    d = uavrelay.baseline_returns(make_env(), policies=["random"], random_seed=2)
    assert b["random"]["return"] == c["random"]["return"] != d["random"]["return"]


def test_bad_arguments_are_value_errors():
    env = make_env()
    with pytest.raises(ValueError, match="policies: must be among random, hover, oracle_flight"):
        uavrelay.baseline_returns(env, policies=["greedy"])
    with pytest.raises(ValueError, match="episodes: must be >= 1, got 0"):
        uavrelay.baseline_returns(env, episodes=0)
    with pytest.raises(ValueError, match="targets: must have one position per UAV"):
        uavrelay._core.oracle_flight_action(env.core, np.zeros((2, 3)))


def test_graded_r1_is_one_inside_and_falls_with_the_push():
    env = make_env(**{"env.reward.r1": "graded", "env.uavs.start_height_m": 290.0})
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0, 0, 0.2], np.float32))  # 296 m: inside
    assert info["reward"]["r1"] == 1.0
    _, _, _, _, info = env.step(np.array([0, 0, 0.5], np.float32))  # 311 m: 11 m past
    assert info["reward"]["r1"] == pytest.approx(1 - 11 / 30, abs=1e-6)
    env = make_env(**{"env.reward.r1": "overshoot", "env.uavs.start_height_m": 290.0})
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0, 0, 0.2], np.float32))
    assert info["reward"]["r1"] == 0.0
    _, r, _, _, info = env.step(np.array([0, 0, 0.5], np.float32))
    assert info["reward"]["r1"] == pytest.approx(-11 / 30, abs=1e-6)
    assert r == pytest.approx(info["reward"]["r1"] + info["reward"]["r3"], abs=1e-12)
    with pytest.raises(ValueError, match="env.reward.r1: must be one of step, graded, overshoot"):
        make_env(**{"env.reward.r1": "soft"})


@pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")
def test_agent_evaluate_reports_the_baselines(tmp_path, repo_root):
    from training_config import TINY, quick_yaml
    out = tmp_path / "run"
    uavrelay.train(quick_yaml(repo_root), algo="td3", seed=1, episodes=2, out=out,
                   progress=False, overrides=TINY)
    agent = uavrelay.Agent.load(out)
    df = agent.evaluate(episodes=2)
    ref = uavrelay.baseline_returns(agent.make_env(), episodes=2, random_seed=1)
    for policy in uavrelay.BASELINE_POLICIES:
        assert df.attrs["baselines"][policy]["return"] == pytest.approx(
            ref[policy]["return"], rel=1e-12)
    assert df.attrs["oracle_flight_fraction"] == pytest.approx(
        df.attrs["mean_return"] / ref["oracle_flight"]["return"])
    assert agent.evaluate(episodes=1, baselines=False).attrs["baselines"] == {}
