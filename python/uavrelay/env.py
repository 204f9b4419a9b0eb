"""``UavRelayEnv``: the relay environment with the Gymnasium contract.

    env = uavrelay.UavRelayEnv("configs/quick.yaml", overrides={"env.grid.cells": 32})
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The work happens in C++ (``uavrelay._core.Environment``,
cpp/include/uavrelay/env/env.hpp: state, action, rewards of eqs. 10-14). Observations are dicts
``{"map": float32 image, "vector": float32 positions in [0, 1]}`` (offsets in
[-1, 1] with ``env.observation.vector: relative``, docs/env.md); actions
are float arrays of shape ``(3 * n_uavs,)`` (or ``(n_uavs, 3)``) in
[-1, 1]. Episodes end by time limit: ``truncated``, never ``terminated``.
With ``env.observation.mode: raw`` the map stacks the channels of
``env.observation.channels`` along its rows: shape ``(C * H, W)``, channel c
in rows ``[c * H, (c + 1) * H)`` (``H = W = g``, or ``2g - 1`` with
``env.observation.centered``), every value in [0, 1]; ``C`` is
``env.unwrapped.map_channels`` (docs/env.md gives each channel's values).
``env.reset(options={"uav_xyz": [[x, y, z]]})`` starts the UAVs at the
given positions (metres; z above ground, in the configured height band)
instead of ``env.uavs.start``.
"""
from __future__ import annotations

import numpy as np

from . import _core, spaces
Config = _core.Config
_FLOAT32 = np.dtype(np.float32)


def _check_action(action, size):
    """A float32 (size,) copy of ``action``; ValueError naming the problem."""
    a = np.asarray(action)
    if a.dtype == object or a.dtype.kind not in "fiu":
        raise ValueError(f"action: must be a numeric array, got dtype {a.dtype}")
    if a.shape not in ((size,), (size // 3, 3)):
        raise ValueError(f"action: must have shape ({size},) (3 values per UAV), "
                         f"got {a.shape}")
    a = a.reshape(size)
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"action[{i}]: must be finite, got {a[i]}")
    # Finite values beyond float32's range (1e300) are clipped like any value
    # outside [-1, 1], not turned into inf by the cast.
    return np.ascontiguousarray(_clip_float32(a), dtype=np.float32)


def _vector_low(config):
    """The vector part's lower bound: -1 for relative offsets, else 0."""
    return -1.0 if config.get("env.observation.vector") != "absolute" else 0.0


def _clip_float32(a):
    if a.dtype.kind == "f" and a.dtype.itemsize > 4:
        top = float(np.finfo(np.float32).max)
        return np.clip(a, -top, top)
    return a


class UavRelayEnv(spaces.env_base()):
    """The UAV relay environment of the paper (sections II-III, Table 2)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, config=None, overrides=None, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: must be None or 'rgb_array', got {render_mode!r}")
        config = Config.from_any(config)
        if overrides:
            config = config.with_overrides(overrides)
        self._setup(_core.Environment(config), render_mode)

    @classmethod
    def _from_core(cls, core_env, render_mode=None):
        """A UavRelayEnv around an existing ``_core.Environment`` (not copied).

        ``uavrelay.Agent.make_env`` uses it for an environment in a
        checkpoint's state (its PCA basis)."""
        if not isinstance(core_env, _core.Environment):
            raise TypeError(f"core_env: expected a uavrelay._core.Environment, "
                            f"got {type(core_env).__name__}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: must be None or 'rgb_array', got {render_mode!r}")
        env = cls.__new__(cls)
        env._setup(core_env, render_mode)
        return env

    def _setup(self, core_env, render_mode):
        self._env = core_env
        self.config = core_env.config
        self.render_mode = render_mode
        rows, cols = self._env.map_shape
        raw = self.config.get("env.observation.mode") == "raw"
        low, high = (0.0, 1.0) if raw else (-np.inf, np.inf)
        self.observation_space = spaces.Dict({
            "map": spaces.Box(low, high, shape=(rows, cols), dtype=np.float32),
            "vector": spaces.Box(_vector_low(self.config), 1.0, shape=(self._env.vector_size,),
                                 dtype=np.float32),
        })
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._env.action_size,),
                                       dtype=np.float32)
        self._action_size = self._env.action_size
        self._action_shapes = ((self._action_size,), (self._action_size // 3, 3))
        self._last_info = None

    @property
    def map_channels(self):
        """Channels stacked along the map's rows (1 unless raw mode has several)."""
        return self._env.map_channels

    # -- Gymnasium contract ---------------------------------------------------
    def reset(self, *, seed=None, options=None):
        start = None
        if options:
            unknown = sorted(set(options) - {"uav_xyz"})
            if unknown:
                raise ValueError(f"options: only 'uav_xyz' is supported, got {unknown}")
            start = options["uav_xyz"]
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"seed: must be a non-negative integer, got {seed!r}")
        # The core validates first (seed beyond 2**64: ValueError), so a
        # rejected reset leaves the spaces' generators as they were.
        m, v, info = self._env.reset(None if seed is None else int(seed), start)
        if seed is not None:
            self.action_space.seed(int(seed))
            self.observation_space.seed(int(seed) + 1)
        self._last_info = info
        return {"map": m, "vector": v}, info

    def step(self, action):
        # A float32 array of the action's shape (what action_space.sample()
        # and most agents give) goes to the core as it is: the core copies it
        # and rejects a non-finite value with the same ValueError
        # (action[i]: must be finite). Anything else is checked and converted
        # by _check_action first. (That check took about 2 us a step, as much
        # as a 16 x 16 step's binding; docs/performance.md, "Python API
        # overhead".)
        if not (type(action) is np.ndarray and action.dtype is _FLOAT32
                and action.shape in self._action_shapes):
            action = _check_action(action, self._action_size)
        m, v, reward, terminated, truncated, info = self._env.step(action)
        self._last_info = info
        return {"map": m, "vector": v}, reward, terminated, truncated, info

    def render(self):
        if self._last_info is None:
            raise RuntimeError("render: call reset() first")
        from .plotting import render_env_rgb

        return render_env_rgb(self)

    def close(self):
        self._env = None

    # -- the rest of the C++ environment -------------------------------------
    @property
    def unwrapped(self):
        return self

    @property
    def core(self):
        """The C++ environment (uavrelay._core.Environment)."""
        return self._env

    @property
    def terrain(self):
        return self._env.terrain

    @property
    def radio(self):
        return self._env.radio

    @property
    def coverage_map_dbm(self):
        """The last raw coverage map (dBm, best server)."""
        return self._env.coverage_map

    @property
    def scenario(self):
        return self._env.scenario

    def evaluate_power(self, uav_xyz, users=None):
        """Power terms (user powers, backhaul, r3) for UAVs at ``uav_xyz``;
        ``users`` ((m, 3)) replaces the scenario's users (a what-if)."""
        if users is not None:
            users = np.atleast_2d(np.asarray(users, dtype=float))
        return self._env.evaluate_power(np.atleast_2d(np.asarray(uav_xyz, dtype=float)),
                                        users=users)

    def __repr__(self):
        return (f"<UavRelayEnv {self._env.map_shape} map, {self._env.num_uavs} UAV(s), "
                f"observation '{self.config.get('env.observation.mode')}'>")


class VectorUavRelayEnv:
    """N environments stepped in parallel C++ threads (seeds seed + i).

    ``reset(seed=None) -> (obs, infos)`` and ``step(actions) -> (obs, rewards,
    terminated, truncated, infos)`` with batched arrays: ``obs["map"]`` is
    (N, H, W), ``obs["vector"]`` (N, V), ``actions`` (N, 3 * n_uavs). An
    environment whose episode ended is reset in the same step; its final
    observation is in ``infos[i]["final_observation"]``.
    """

    def __init__(self, config=None, num_envs=2, overrides=None, num_threads=0):
        self.config = Config.from_any(config)
        if overrides:
            self.config = self.config.with_overrides(overrides)
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) \
                or num_envs < 1:
            raise ValueError(f"num_envs: must be an integer >= 1, got {num_envs!r}")
        self._venv = _core.VectorEnvironment(self.config, int(num_envs), int(num_threads))
        self.num_envs = int(num_envs)
        rows, cols = self._venv.map_shape
        raw = self.config.get("env.observation.mode") == "raw"
        low, high = (0.0, 1.0) if raw else (-np.inf, np.inf)
        self.single_observation_space = spaces.Dict({
            "map": spaces.Box(low, high, shape=(rows, cols), dtype=np.float32),
            "vector": spaces.Box(_vector_low(self.config), 1.0, shape=(self._venv.vector_size,),
                                 dtype=np.float32),
        })
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self._venv.action_size,),
                                              dtype=np.float32)

    def reset(self, *, seed=None):
        maps, vectors, infos = self._venv.reset(None if seed is None else int(seed))
        return {"map": maps, "vector": vectors}, infos

    def step(self, actions):
        a = np.asarray(actions)
        n, size = self.num_envs, self._venv.action_size
        if a.dtype == object or a.dtype.kind not in "fiu":
            raise ValueError(f"actions: must be a numeric array, got dtype {a.dtype}")
        if a.shape != (n, size):
            raise ValueError(f"actions: must have shape ({n}, {size}), got {a.shape}")
        if not np.isfinite(a).all():
            i, j = np.argwhere(~np.isfinite(a))[0]
            raise ValueError(f"actions[{i}, {j}]: must be finite, got {a[i, j]}")
        a = np.ascontiguousarray(_clip_float32(a), dtype=np.float32)
        maps, vectors, rewards, terminated, truncated, infos = self._venv.step(a)
        return {"map": maps, "vector": vectors}, rewards, terminated, truncated, infos

    def close(self):
        self._venv = None


def best_position(env, grid_xy=9, grid_z=5, refinements=3, sweeps=2, objective="min_power",
                  num_threads=0, method="sweep", users=None):
    """The scenario oracle: the best relay position(s) for env's scenario.

    Grid search (coarse, then ``refinements`` finer grids) for the best
    ``objective`` ("min_power", the weakest user's power, by default; "r3",
    the reward's power term; or "mean_power"); returns a dict with
    ``uav_xyz`` (n, 3), ``objective``, ``hover_reward`` (what hovering there
    earns per step), the power terms and the number of evaluations.

    ``method``: "sweep" (each UAV in turn, ``sweeps`` rounds) or "joint"
    (two UAVs: every pair of coarse-grid positions, exact on that grid,
    then the refinements). ``users`` ((m, 3)) searches for those user
    positions instead of the scenario's (e.g. ``env.scenario["observed_users"]``,
    the oracle given noisy positions); the returned powers are then for
    them: ``env.evaluate_power(r["uav_xyz"])`` gives the true ones.
    """
    core = env.core if isinstance(env, UavRelayEnv) else env
    if users is not None:
        users = np.atleast_2d(np.asarray(users, dtype=float))
    return _core.best_position(core, grid_xy=grid_xy, grid_z=grid_z, refinements=refinements,
                               sweeps=sweeps, objective=objective, num_threads=num_threads,
                               method=method, users=users)


BASELINE_POLICIES = tuple(_core.baseline_policies)


def baseline_returns(env, episodes=1, seed_offset=0, random_seed=0,
                     policies=BASELINE_POLICIES, grid_xy=9, grid_z=5, refinements=3):
    """Returns of the reference policies on ``env`` (cpp/include/uavrelay/env/baselines.hpp).

    ``env`` is a ``UavRelayEnv``, a ``_core.Environment``, or a config (path,
    dict or ``Config``) from which one is built. Policies: ``random``
    (uniform actions), ``hover`` (the zero action: stay at the start) and
    ``oracle_flight`` (fly to ``best_position``'s position at full speed per
    axis, then hover). Episode i resets with the trainer's evaluation seed i
    (plus ``seed_offset``), so the numbers compare with a run's
    ``eval_return``. The env is reset by this call.

    Returns ``{policy: {"return", "min_power_dbm", "episodes": [...]},
    "oracle": {"uav_xyz", "min_power_dbm", "hover_reward"}}`` (means over
    the episodes)."""
    if isinstance(env, UavRelayEnv):
        core = env.core
    elif isinstance(env, _core.Environment):
        core = env
    else:
        core = UavRelayEnv(env).core
    unknown = [p for p in policies if p not in BASELINE_POLICIES]
    if unknown:
        raise ValueError(f"policies: must be among {', '.join(BASELINE_POLICIES)}, "
                         f"got {unknown[0]!r}")
    return _core.baseline_returns(core, episodes=episodes, seed_offset=seed_offset,
                                  random_seed=random_seed, policies=list(policies),
                                  grid_xy=grid_xy, grid_z=grid_z, refinements=refinements)
