"""The configuration of a suite's scenario, and the keys a run must share with it.

A scenario's environment is a base configuration (the run's, or the
defaults) with the suite's overrides and the scenario's terrain reference on
top. The suite fixes every ``env`` key except the observation and PCA ones,
which belong to the agent. Of the fixed keys, those that change the oracle's
answer or what a policy can do in an episode (the geometry, the radio model,
the episode length, the movement limits, the counts, heights and powers of
users, BS and UAVs) must already be the run's: a policy trained for another
area or radio model is not scored against answers computed for this one.
"""
from __future__ import annotations

import json

from .. import _core
from .suite import resolve_terrain

# The agent's keys: never fixed by a suite.
AGENT_PREFIXES = ("env.observation.", "env.pca.", "env.action.")
# The keys of a terrain reference (per scenario).
TERRAIN_REF_KEYS = ("env.terrain.source", "env.terrain.seed", "env.terrain.dem_path",
                    "env.terrain.forest_path", "env.terrain.center",
                    "env.terrain.center_is_lonlat", "env.terrain.pool_size",
                    "env.terrain.split", "env.terrain.heldout_fraction")
# Keys a run must share with the suite (or the suite's answers do not hold).
ANSWER_KEYS = ("env.area_m", "env.grid.cells", "env.episode.steps",
               "env.movement.max_horizontal_m", "env.movement.max_vertical_m",
               "env.users.count", "env.users.height_m", "env.bs.height_m", "env.bs.power_dbm",
               "env.uavs.count", "env.uavs.power_dbm", "env.uavs.min_height_m",
               "env.uavs.max_height_m")
ANSWER_PREFIXES = ("env.radio.",)


def flatten(tree, prefix=""):
    """A nested config dict as {dotted key: value}."""
    out = {}
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def split_config(config):
    """(suite overrides, terrain reference) of a resolved Config.

    The overrides are every ``env`` key but the agent's and the terrain
    reference's; a synthetic terrain without its own seed gets the run's
    ``seed`` written out, so the reference does not depend on the run. With a
    terrain pool or split the reference is the pool's keys (source, split,
    pool_size, the DEM), and each scenario's seed picks its pool member."""
    flat = flatten(config.to_dict()["env"], "env.")
    overrides = {k: v for k, v in flat.items()
                 if not k.startswith(AGENT_PREFIXES) and k not in TERRAIN_REF_KEYS}
    source = flat["env.terrain.source"]
    pooled = flat.get("env.terrain.split", "none") != "none" or flat.get("env.terrain.pool_size")
    if pooled:
        # A pool or a split: the reference is the pool's keys, and each reset
        # seed picks its member (the stored draw names the terrain it got).
        terrain = {k: flat[k] for k in TERRAIN_REF_KEYS if k in flat}
        # The members are drawn from env.terrain.seed or the run's seed unless
        # a synthetic split fixes them: written out, so that the reference
        # does not depend on the run's seed.
        fixed = source == "synthetic" and flat.get("env.terrain.split", "none") != "none"
        if not fixed and terrain.get("env.terrain.seed") is None:
            terrain["env.terrain.seed"] = int(config.seed)
    elif source == "synthetic":
        seed = flat["env.terrain.seed"]
        terrain = {"env.terrain.source": "synthetic",
                   "env.terrain.seed": int(config.seed if seed is None else seed)}
    else:
        terrain = {k: flat[k] for k in TERRAIN_REF_KEYS if k in flat and k != "env.terrain.seed"}
    return overrides, terrain


def _same(a, b):
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return (isinstance(a, (list, tuple)) and isinstance(b, (list, tuple))
                and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b)))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) \
            and not isinstance(a, bool) and not isinstance(b, bool):
        return float(a) == float(b)
    return a == b


def check_run_matches(suite, config):
    """ValueError naming the first answer key on which ``config`` differs from the suite."""
    for key, value in suite["overrides"].items():
        if key in ANSWER_KEYS or key.startswith(ANSWER_PREFIXES):
            have = config.get(key)
            if not _same(have, value):
                raise ValueError(f"suite {suite['name']}: {key}: the run has {have!r}, the "
                                 f"suite {value!r} (its oracle answers hold for its value "
                                 "only; benchmark a run of the suite's setting or build a suite "
                                 "for the run's)")


class ScenarioEnvs:
    """The environments of a suite's scenarios on a base config, one per terrain reference."""

    def __init__(self, suite, base_config=None):
        from ..env import UavRelayEnv

        self._make = UavRelayEnv
        base = _core.default_config() if base_config is None else base_config
        self.suite = suite
        self.config = base.with_overrides(dict(suite["overrides"]))
        self._envs = {}

    def for_scenario(self, scenario):
        key = json.dumps(scenario["terrain"], sort_keys=True)
        env = self._envs.get(key)
        if env is None:
            env = self._make(self.config.with_overrides(resolve_terrain(scenario["terrain"])))
            self._envs[key] = env
        return env


def load_suite(name_or_path, verify=True):
    """A suite document; with ``verify``, every stored draw is checked against
    what the environment draws now (ValueError naming the first stale scenario)."""
    from .suite import check_drawn, read_suite

    suite = read_suite(name_or_path)
    if verify:
        envs = ScenarioEnvs(suite, _core.default_config(
            overrides=["env.observation.mode=raw"]))
        for scenario in suite["scenarios"]:
            env = envs.for_scenario(scenario)
            _, info = env.reset(seed=int(scenario["seed"]))
            check_drawn(suite, scenario, env, info)
    return suite
