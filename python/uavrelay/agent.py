"""``uavrelay.Agent``: a trained agent loaded from a run folder or checkpoint.

    agent = uavrelay.Agent.load("runs/quick-etd3")
    env = agent.make_env()                    # the run's environment, checkpoint state
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(agent.act(obs))
    results = agent.evaluate(episodes=10)     # DataFrame; results.attrs: the means

The networks run in C++ (``uavrelay._rl.TrainedAgent``,
cpp/include/uavrelay/rl/trained_agent.hpp). Observations must be those of
the run's environment: for TD3-PCA and E-TD3 the PCA basis at the
checkpoint, which ``make_env()`` carries.
"""
from __future__ import annotations

import os

import numpy as np

from .env import UavRelayEnv
from ._rl_loader import loaded, require_rl, rl

# Per-episode columns of evaluate(), before the UAV positions.
EVALUATION_COLUMNS = ("episode", "seed", "steps", "return", "mean_reward", "min_user_power_dbm",
                      "mean_user_power_dbm", "coverage", "final_hover_reward",
                      "oracle_hover_reward", "oracle_fraction", "oracle_min_user_power_dbm",
                      "min_power_gap_db")


def _split_obs(obs):
    if isinstance(obs, dict):
        missing = {"map", "vector"} - set(obs)
        if missing:
            raise ValueError(f"obs: the dict needs keys 'map' and 'vector', missing "
                             f"{sorted(missing)}")
        return obs["map"], obs["vector"]
    if isinstance(obs, (tuple, list)) and len(obs) == 2:
        return obs[0], obs[1]
    raise TypeError("obs: expected the dict {'map': ..., 'vector': ...} UavRelayEnv returns or "
                    f"a (map, vector) tuple, got {type(obs).__name__}")


class Agent:
    """A trained TD3 / TD3-PCA / E-TD3 policy (use ``Agent.load``).

    Attributes: ``config`` (the run's resolved uavrelay.Config),
    ``algorithm``, ``seed``, ``episodes_trained``, ``source`` (the checkpoint
    path), ``agent_options`` (dict), ``map_shape`` (channels stacked along
    the rows: (map_channels * H, W)), ``map_channels``, ``vector_size``,
    ``action_size``.
    """

    def __init__(self, core):
        if not (loaded() and isinstance(core, rl().TrainedAgent)):
            raise TypeError("Agent: use Agent.load(run_folder_or_checkpoint)")
        self._agent = core

    @classmethod
    def load(cls, run_folder_or_checkpoint, noise_seed=0):
        """Load a run folder (its checkpoint.bin) or a checkpoint file.

        uavrelay.Error naming the path for a missing, corrupt, truncated or
        foreign checkpoint. ``noise_seed`` seeds the noise of
        ``act(explore=True)``.
        """
        require_rl()
        path = os.fspath(run_folder_or_checkpoint)
        return cls(rl().TrainedAgent.load(path, int(noise_seed)))

    # -- acting -----------------------------------------------------------------
    def act(self, obs, explore=False):
        """The policy's action for ``obs``: float32 (action_size,) in [-1, 1].

        ``obs`` is the dict {"map", "vector"} UavRelayEnv returns or a
        (map, vector) tuple; a batch (n, rows, cols) and (n, vector_size), as
        VectorUavRelayEnv returns, gives (n, action_size). Deterministic
        unless ``explore`` (then the checkpoint's exploration noise is
        added). ValueError for another observation shape than the agent's.
        """
        m, v = _split_obs(obs)
        return self._agent.act(m, v, bool(explore))

    def __call__(self, obs):
        return self.act(obs)

    def reseed_noise(self, seed):
        """Restart the noise of act(explore=True) from ``seed``."""
        self._agent.reseed_noise(int(seed))

    def make_env(self, render_mode=None):
        """A UavRelayEnv of the run's configuration in the checkpoint's state."""
        return UavRelayEnv._from_core(self._agent.make_environment(), render_mode=render_mode)

    # -- evaluation ------------------------------------------------------------
    def evaluate(self, episodes=10, oracle=True, explore=False, seed_offset=0, baselines=True):
        """Run ``episodes`` episodes of the policy; a DataFrame, one row per episode.

        Episodes use the run's evaluation seeds (those of eval_return in
        episodes.csv; ``seed_offset`` shifts them to other scenarios).
        Columns: episode, seed, steps, return, mean_reward,
        min_user_power_dbm, mean_user_power_dbm, coverage (of the last
        step), final_hover_reward, and with ``oracle`` (the scenario oracle
        on each episode's last scenario) oracle_hover_reward,
        oracle_fraction (final / oracle hover reward),
        oracle_min_user_power_dbm, min_power_gap_db (NaN without oracle),
        then uav{i}_x, uav{i}_y, uav{i}_z (final positions, grid frame, z
        above ground) and oracle_uav{i}_x/y/z. ``attrs`` holds the summary:
        mean_return, mean_oracle_fraction, mean_min_power_gap_db, episodes,
        oracle, explore, source, algorithm, episodes_trained, and with
        ``baselines`` (uavrelay.baseline_returns over the same episodes)
        ``baselines`` ({"random", "hover", "oracle_flight": {"return",
        "min_power_dbm"}}) and ``oracle_flight_fraction`` (mean_return over
        the oracle flight's mean return).
        """
        import pandas as pd

        if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) \
                or episodes < 1:
            raise ValueError(f"episodes: must be an integer >= 1, got {episodes!r}")
        r = self._agent.evaluate(int(episodes), bool(oracle), bool(explore), int(seed_offset),
                                 bool(baselines))
        cols = r["episodes"]
        n = len(cols["seed"])
        data = {"episode": np.arange(n, dtype=np.int64)}
        for name in EVALUATION_COLUMNS[1:]:
            data[name] = np.asarray(cols[name])
        for prefix, key in (("", "final_uavs"), ("oracle_", "oracle_uavs")):
            xyz = np.asarray(r[key], dtype=float)
            uavs = xyz.shape[1] if xyz.ndim == 3 else 0
            if prefix and uavs == 0:  # no oracle: keep the columns, as NaN
                xyz = np.full((n, self.num_uavs, 3), np.nan)
                uavs = self.num_uavs
            for i in range(uavs):
                for j, axis in enumerate("xyz"):
                    data[f"{prefix}uav{i}_{axis}"] = xyz[:, i, j]
        df = pd.DataFrame(data)
        df.attrs.update({
            "mean_return": float(r["mean_return"]),
            "mean_oracle_fraction": float(r["mean_oracle_fraction"]),
            "mean_min_power_gap_db": float(r["mean_min_power_gap_db"]),
            "episodes": int(episodes), "oracle": bool(oracle), "explore": bool(explore),
            "source": self.source, "algorithm": self.algorithm,
            "episodes_trained": self.episodes_trained,
            "baselines": {k: dict(v) for k, v in r["baselines"].items()},
            "oracle_flight_fraction": float(r["oracle_flight_fraction"]),
        })
        return df

    # -- attributes --------------------------------------------------------------
    @property
    def config(self):
        return self._agent.config

    @property
    def algorithm(self):
        return self._agent.algorithm

    @property
    def seed(self):
        return self._agent.seed

    @property
    def episodes_trained(self):
        return self._agent.episodes_trained

    @property
    def source(self):
        return self._agent.source

    @property
    def agent_options(self):
        return self._agent.agent_options

    @property
    def map_shape(self):
        return self._agent.map_shape

    @property
    def map_channels(self):
        return self._agent.map_channels

    @property
    def vector_size(self):
        return self._agent.vector_size

    @property
    def action_size(self):
        return self._agent.action_size

    @property
    def num_uavs(self):
        return self._agent.action_size // 3

    def __repr__(self):
        return (f"<uavrelay.Agent {self.algorithm}, seed {self.seed}, "
                f"{self.episodes_trained} episodes, map {self.map_shape}, from {self.source!r}>")
