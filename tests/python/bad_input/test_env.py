"""Bad actions of UavRelayEnv and VectorUavRelayEnv, bad oracle arguments and
environment counts raise ValueError naming the argument; out-of-range actions
are clipped, and the environment stays usable.

The errors are those of docs/usage.md, "Python API"."""

import numpy as np
import pytest

import uavrelay

from .common import ENV_OVERRIDES, INF, NAN


BAD_ACTIONS = {
    "nan": [NAN, 0.0, 0.0],
    "inf": [INF, 0.0, 0.0],
    "minus_inf": [0.0, -INF, 0.0],
    "shape_2": [0.0, 0.0],
    "shape_4": [0.0, 0.0, 0.0, 0.0],
    "shape_2d": np.zeros((2, 3)),
    "empty": [],
    "strings": ["a", "b", "c"],
    "numeric_strings": ["0", "0", "0"],
    "objects": np.array([object()] * 3, dtype=object),
    "none": None,
    "complex": np.array([0.5 + 1j, 0j, 0j]),
    "scalar": 0.5,
}


@pytest.fixture(scope="module")
def env():
    e = uavrelay.UavRelayEnv(overrides=ENV_OVERRIDES)
    e.reset(seed=1)
    return e


@pytest.mark.parametrize("name", sorted(BAD_ACTIONS))
def test_bad_env_actions(env, name):
    with pytest.raises(ValueError) as info:
        env.step(BAD_ACTIONS[name])
    assert "action" in str(info.value), str(info.value)
    obs, reward, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
    assert np.isfinite(reward)
    assert obs["map"].shape[-2:] == (8, 8)


def test_env_out_of_range_action_is_clipped(env):
    _, reward, _, _, _ = env.step(np.array([1e30, -1e30, 1e300]))
    assert np.isfinite(reward)


@pytest.fixture(scope="module")
def vec_env():
    v = uavrelay.VectorUavRelayEnv(num_envs=2, overrides=ENV_OVERRIDES)
    v.reset(seed=1)
    return v


BAD_VEC_ACTIONS = {
    "nan": np.array([[0.0, 0.0, 0.0], [NAN, 0.0, 0.0]]),
    "inf": np.array([[INF, 0.0, 0.0], [0.0, 0.0, 0.0]]),
    "wrong_batch": np.zeros((3, 3)),
    "wrong_width": np.zeros((2, 2)),
    "flat": np.zeros(6),
    "shape_3d": np.zeros((2, 1, 3)),
    "strings": np.full((2, 3), "a"),
    "objects": np.full((2, 3), None, dtype=object),
    "complex": np.full((2, 3), 1j),
    "none": None,
}


@pytest.mark.parametrize("name", sorted(BAD_VEC_ACTIONS))
def test_bad_vector_env_actions(vec_env, name):
    with pytest.raises(ValueError) as info:
        vec_env.step(BAD_VEC_ACTIONS[name])
    assert "action" in str(info.value), str(info.value)
    _, rewards, _, _, _ = vec_env.step(np.zeros((2, 3), np.float32))
    assert np.all(np.isfinite(rewards))


@pytest.mark.parametrize("kwargs, words", [
    ({"grid_xy": 2 ** 31 - 1}, ["grid_xy"]),        # was std::bad_alloc
    ({"grid_xy": 1000, "grid_z": 1000}, ["grid_z", "10000000"]),
    ({"grid_xy": 1}, ["grid_xy"]),
    ({"grid_z": 0}, ["grid_z"]),
    ({"refinements": 2 ** 31 - 1}, ["refinements"]),  # never ended
    ({"refinements": -1}, ["refinements"]),
    ({"sweeps": 2 ** 31 - 1}, ["sweeps"]),
    ({"num_threads": 2 ** 31 - 1}, ["num_threads"]),
    ({"objective": "nope"}, ["objective"]),
])
def test_bad_oracle_arguments(env, kwargs, words):
    with pytest.raises(ValueError) as info:
        uavrelay.best_position(env, **kwargs)
    for word in words:
        assert word in str(info.value), str(info.value)
    assert np.isfinite(uavrelay.best_position(env, grid_xy=3, grid_z=2, refinements=0)["objective"])


@pytest.mark.parametrize("num_envs", [0, -1, 10 ** 12, "2", 2.5])
def test_bad_num_envs(num_envs):
    with pytest.raises((ValueError, TypeError)) as info:
        uavrelay.VectorUavRelayEnv(num_envs=num_envs, overrides=ENV_OVERRIDES)
    assert "num_envs" in str(info.value), str(info.value)
