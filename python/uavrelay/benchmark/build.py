"""``build_suite``: draw a suite's scenarios and store the oracle's answers.

    uavrelay.benchmark.build_suite("layouts", "configs/quick.yaml", count=30,
                                   first_seed=10_000_000, out="layouts.json")

Scenario i is the configuration's environment (with
``env.scenario.redraw: per_episode``, so that each reset seed draws its own
users and BS) on terrain ``terrains[i % len(terrains)]`` (default: the
configuration's terrain), reset with seed ``first_seed + i``. For each the
builder stores the draw, the oracle's answer (``best_position``, timed), and
the final weakest-user power and return of hovering and of the oracle flight.
A configuration with moving users, several relays or noisy user positions
makes a suite of that setting (benchmark/setting.py): its ``setting`` field,
its parts' blocks, and each scenario's extra answers and baselines
(benchmark/mobility.py, relays.py, noise.py).
"""
from __future__ import annotations

from .. import _core
from . import mobility, noise, relays, setting
from .episodes import hover_action, oracle, oracle_flight_action, run_policy
from .scenarios import ScenarioEnvs, split_config
from .suite import FORMAT, VERSION, drawn, write_suite

PART_MODULES = {"mobility": mobility, "relays": relays, "noise": noise}

# The oracle's search on one thread, as a policy decides on one: its time is
# then comparable with the decision times (on a loaded 2-core machine the
# search on every core took 10x longer than on one: 68 ms against 6 ms).
ORACLE_DEFAULTS = {"grid_xy": 9, "grid_z": 5, "refinements": 3, "objective": "min_power",
                   "num_threads": 1}


def _config(config, overrides):
    if config is None:
        return _core.default_config(overrides=list(_as_set_list(overrides)))
    if isinstance(config, _core.Config):
        return config.with_overrides(dict(overrides or {}))
    if isinstance(config, dict):
        return _core.Config.from_any(config).with_overrides(dict(overrides or {}))
    return _core.load_config(str(config), overrides=list(_as_set_list(overrides)))


def _as_set_list(overrides):
    if not overrides:
        return []
    if isinstance(overrides, dict):
        import json

        return [f"{k}={json.dumps(v)}" for k, v in overrides.items()]
    return list(overrides)


def _oracle_settings(oracle_settings):
    settings = dict(ORACLE_DEFAULTS)
    unknown = sorted(set(oracle_settings or {}) - set(settings))
    if unknown:
        raise ValueError(f"oracle_settings: unknown key {unknown[0]!r} "
                         f"(known: {', '.join(settings)})")
    settings.update(oracle_settings or {})
    return settings


def _setting_blocks(doc, cfg, parts, settle_steps):
    """The setting's fields of the suite document (the oracle's method for relays)."""
    doc["setting"] = setting.name_of(parts)
    if "mobility" in parts and "noise" in parts:
        raise ValueError(f"{setting.NOISE_KEY}: a suite of moving users "
                         f"(env.users.mobility: {cfg.get('env.users.mobility')}) takes no "
                         f"observation noise, got {cfg.get(setting.NOISE_KEY)!r} (the noisy-input "
                         "oracle is stored for the reset's users only)")
    if "mobility" in parts:
        doc["mobility"] = mobility.suite_block(cfg, settle_steps)
    elif settle_steps is not None:
        raise ValueError(f"settle_steps: applies to moving users only (env.users.mobility: "
                         f"static), got {settle_steps!r}")
    if "relays" in parts:
        doc["relays"] = relays.suite_block(cfg)
        doc["reference"] = doc["relays"]["reference"]
        doc["oracle"]["method"] = doc["reference"]
    if "noise" in parts:
        doc["noise"] = noise.suite_block(cfg)
        doc["overrides"][setting.NOISE_KEY] = doc["noise"]["user_noise_m"]
        doc["overrides"][setting.NOISE_REDRAW_KEY] = doc["noise"]["user_noise_redraw"]


def _scenario(doc, envs, index, seed, terrain, parts):
    scenario = {"index": index, "seed": seed, "terrain": terrain}
    env = envs.for_scenario(scenario)
    _, info = env.reset(seed=scenario["seed"])
    scenario["drawn"] = drawn(env, info)
    scenario["best_position"] = oracle(env, scenario["seed"], doc["oracle"])
    hover = run_policy(env, scenario["seed"], hover_action(env))
    flight = run_policy(env, scenario["seed"],
                        oracle_flight_action(env, scenario["best_position"]["uav_xyz"]))
    scenario["hover"] = setting.episode_record(doc, hover)
    scenario["oracle_flight"] = setting.episode_record(doc, flight)
    for part in parts:
        PART_MODULES[part].build_scenario(doc, env, scenario)
    return scenario


def build_suite(name, config=None, overrides=None, count=30, first_seed=0, terrains=None,
                description="", oracle_settings=None, out=None, settle_steps=None):
    """A suite document of ``count`` scenarios (written to ``out`` if given).

    ``config``: a YAML path, a dict, a Config or None (the defaults);
    ``overrides``: a dict or a list of "KEY=VALUE" strings; ``terrains``: a
    list of terrain references (dicts of env.terrain keys; a DEM path may be
    ``<sample:NAME>``); ``oracle_settings``: best_position's grid_xy, grid_z,
    refinements, objective and num_threads (defaults 9, 5, 3, min_power, 1);
    ``settle_steps``: moving users only, the steps from which every
    scenario's episodes are scored (default: per scenario, the oracle
    flight's approach, benchmark/mobility.py).
    """
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count: must be an integer >= 1, got {count!r}")
    if isinstance(first_seed, bool) or not isinstance(first_seed, int) or first_seed < 0:
        raise ValueError(f"first_seed: must be an integer >= 0, got {first_seed!r}")
    cfg = _config(config, overrides)
    if cfg.get("env.scenario.redraw") != "per_episode":
        cfg = cfg.with_overrides({"env.scenario.redraw": "per_episode"})
    suite_overrides, own_terrain = split_config(cfg)
    terrains = [dict(t) for t in (terrains or [own_terrain])]
    settings = _oracle_settings(oracle_settings)
    doc = {"format": FORMAT, "version": VERSION, "name": str(name),
           "description": str(description), "overrides": suite_overrides,
           "oracle": settings, "scenarios": []}
    parts = setting.parts_of(cfg)
    _setting_blocks(doc, cfg, parts, settle_steps)
    # The stored flights' actions are moves: no agent's observation, hint or action base.
    envs = ScenarioEnvs(doc, cfg.with_overrides({"env.observation.mode": "raw",
                                                 **_default_values(PLAIN_MOVE_PREFIXES)}))
    for i in range(count):
        doc["scenarios"].append(_scenario(doc, envs, i, first_seed + i,
                                          terrains[i % len(terrains)], parts))
    if out is not None:
        doc["path"] = str(write_suite(doc, out))
    return doc


# The keys of an agent's hint and action base, which the stored flights
# (moves, not corrections) fly without: every one back at its default.
PLAIN_MOVE_PREFIXES = ("env.action.", "env.observation.oracle_hint")


def _default_values(prefixes):
    """{key: default} of every configuration key starting with one of ``prefixes``."""
    default = _core.default_config()
    return {k: default.get(k) for k in _core.config_keys() if k.startswith(prefixes)}


def terrain_refs(config, seeds=(), centers=()):
    """Terrain references for build_suite: synthetic terrain of each seed in
    ``seeds``, then a tile of the configuration's DEM at each (x, y) of
    ``centers`` (in the configuration's center_is_lonlat convention).
    Empty when neither is given (the configuration's own terrain)."""
    cfg = _config(config, None) if not isinstance(config, _core.Config) else config
    refs = [{"env.terrain.source": "synthetic", "env.terrain.seed": int(s)} for s in seeds]
    if centers:
        _, own = split_config(cfg)
        if own["env.terrain.source"] != "file":
            raise ValueError("dem centres: need env.terrain.source: file and "
                             "env.terrain.dem_path (a DEM file or <sample:NAME>), got source "
                             f"{own['env.terrain.source']!r}")
        for x, y in centers:
            refs.append(dict(own, **{"env.terrain.center": [float(x), float(y)]}))
    return refs
