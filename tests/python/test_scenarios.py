"""Scenario distributions, terrain pools, splits and map channels from Python."""
import numpy as np
import pytest

import uavrelay
from uavrelay import sample_data

SMALL = {"env.grid.cells": 8, "env.area_m": 8000.0, "env.users.count": 6,
         "env.users.max_spread_m": 3000.0, "env.episode.steps": 4,
         "env.observation.mode": "raw"}


def make(**extra):
    return uavrelay.UavRelayEnv(overrides={**SMALL, **extra})


def test_channels_stack_along_rows_in_the_observation_space():
    env = make(**{"env.observation.channels": ["coverage", "users", "bs", "terrain"]})
    assert env.map_channels == 4
    assert env.observation_space["map"].shape == (32, 8)
    assert env.observation_space["map"].dtype == np.float32
    obs, info = env.reset(seed=1)
    assert obs["map"].shape == (32, 8) and obs["map"].dtype == np.float32
    assert env.observation_space.contains(obs)
    assert obs["map"][8:16].sum() == pytest.approx(1.0, abs=1e-6)  # users: a density
    assert obs["map"][16:24].sum() == 1.0  # one BS cell
    # The first channel is the plain raw map.
    plain = make()
    plain_obs, _ = plain.reset(seed=1)
    np.testing.assert_array_equal(obs["map"][:8], plain_obs["map"])
    obs, *_ = env.step(np.zeros(3, dtype=np.float32))
    assert env.observation_space.contains(obs)


def test_centered_window_has_the_uav_in_the_middle():
    env = make(**{"env.observation.channels": ["uavs"], "env.observation.centered": True})
    assert env.observation_space["map"].shape == (15, 15)
    obs, _ = env.reset(seed=2)
    assert obs["map"][7, 7] == 1.0 and obs["map"].sum() == 1.0


def test_channels_need_the_raw_mode():
    with pytest.raises(ValueError, match=r"env.observation.channels: must be \[coverage\] unless"):
        make(**{"env.observation.mode": "pca", "env.observation.channels": ["users"]})


def test_drawn_users_fill_the_vector_cyclically():
    env = make(**{"env.users.min_count": 2, "env.scenario.redraw": "per_episode"})
    counts = set()
    for seed in range(30):
        obs, info = env.reset(seed=seed)
        users = np.asarray(info["scenario"]["users"])
        n = len(users)
        counts.add(n)
        assert len(info["user_power_dbm"]) == n
        slots = obs["vector"][6:].reshape(6, 3)
        for i in range(6):
            assert slots[i][0] == pytest.approx(users[i % n][0] / 8000.0, rel=1e-6)
    assert counts == {2, 3, 4, 5, 6}


def test_pool_member_and_heldout_terrain():
    env = make(**{"env.terrain.pool_size": 3, "env.scenario.redraw": "per_episode"})
    seen = set()
    for seed in range(20):
        env.reset(seed=seed)
        seen.add(env.unwrapped._env.terrain_index)
    assert seen == {0, 1, 2}
    heldout = make(**{"env.terrain.split": "heldout"})
    expected = uavrelay.Terrain.synthetic(8000.0, 8, seed=1_000_000)
    np.testing.assert_array_equal(heldout.unwrapped._env.terrain.elevation,
                                  expected.elevation)


def test_jacksboro_tiles_lie_on_their_side_of_the_split(tmp_path):
    dem = str(sample_data.write_jacksboro_geotiff(tmp_path / "jacksboro.tif"))
    box = uavrelay.Terrain.file_bounds(dem)
    width = box["max_x"] - box["min_x"]
    assert 25000 < width < 35000 and 25000 < box["max_y"] - box["min_y"] < 35000
    line = box["min_x"] + 0.6 * width
    common = {"env.terrain.source": "file", "env.terrain.dem_path": dem,
              "env.area_m": 10000.0, "env.terrain.pool_size": 3,
              "env.scenario.redraw": "per_episode"}
    for split in ("train", "heldout"):
        env = make(**common, **{"env.terrain.split": split})
        origins = set()
        for seed in range(12):
            env.reset(seed=seed)
            x0, y0 = env.unwrapped._env.terrain.origin
            origins.add(x0)
            if split == "train":
                assert box["min_x"] <= x0 and x0 + 10000.0 <= line
            else:
                assert line <= x0 and x0 + 10000.0 <= box["max_x"]
            assert box["min_y"] <= y0 - 10000.0 and y0 <= box["max_y"]
        assert len(origins) == 3
    with pytest.raises(ValueError, match="too small for one tile of env.area_m 15000 m"):
        make(**{**common, "env.terrain.split": "heldout", "env.area_m": 15000.0})


def test_vector_env_with_channels_pool_and_user_range():
    venv = uavrelay.VectorUavRelayEnv(num_envs=2, overrides={
        **SMALL, "env.observation.channels": ["coverage", "uavs"],
        "env.terrain.pool_size": 2, "env.users.min_count": 3,
        "env.scenario.redraw": "per_episode"})
    assert venv.single_observation_space["map"].shape == (16, 8)
    obs, infos = venv.reset(seed=4)
    assert obs["map"].shape == (2, 16, 8) and obs["map"].dtype == np.float32
    for _ in range(5):  # past the episode's end: the auto-reset redraws
        obs, rewards, term, trunc, infos = venv.step(np.zeros((2, 3), dtype=np.float32))
        assert (obs["map"][:, 8:].sum(axis=(1, 2)) == 1.0).all()  # one UAV cell each
        assert obs["vector"].shape == (2, 3 * (1 + 1 + 6))


def test_relative_vector_is_offsets_in_its_observation_space():
    env = make(**{"env.observation.vector": "relative"})
    assert env.observation_space["vector"].low.min() == -1.0
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    uav = np.asarray(info["scenario"]["uavs"][0], float)
    users = np.asarray(info["scenario"]["users"], float)
    power = np.asarray(info["user_power_dbm"], float)
    weakest = users[np.argmin(power)]
    v = obs["vector"]
    # [BS offset, UAV 0 absolute, users weakest first]: slot 2 is the weakest user.
    np.testing.assert_allclose(v[3:5], uav[:2] / 8000.0, rtol=1e-6)
    np.testing.assert_allclose(v[6:8], (weakest[:2] - uav[:2]) / 8000.0, rtol=1e-5, atol=1e-7)
    assert np.all(np.diff(v[8::3]) >= 0)  # powers ascending over the user slots
    obs, *_ = env.step(np.array([1.0, 1.0, 0.0], dtype=np.float32))
    assert env.observation_space.contains(obs)
