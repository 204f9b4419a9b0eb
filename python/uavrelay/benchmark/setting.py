"""The setting of a suite: static users and one relay, or moving users, several
relays and noisy user positions, alone or combined.

A suite's setting follows from its configuration: ``mobility`` when
``env.users.mobility`` is not ``static``, ``relays`` when ``env.uavs.count``
is 2 or more, ``noise`` when ``env.observation.user_noise_m`` is above 0.
The name joins the parts present with ``+`` in that order (e.g.
``relays+noise``); with none it is ``static``. Each part adds its own
stored answers to the suite (benchmark/mobility.py, relays.py, noise.py) and
its own measures to the results; a static suite is the format of before,
and a suite without a ``setting`` field is static.
"""
from __future__ import annotations

PARTS = ("mobility", "relays", "noise")
# The observation noise keys: agent keys that a noise suite fixes.
NOISE_KEY = "env.observation.user_noise_m"
NOISE_REDRAW_KEY = "env.observation.user_noise_redraw"


def config_value(config, key, default):
    """``config.get(key)``, or ``default`` for a key this build does not know."""
    try:
        return config.get(key)
    except KeyError:
        return default


def parts_of(config):
    """The parts of the setting of a resolved Config, in the order of PARTS."""
    parts = []
    if config_value(config, "env.users.mobility", "static") != "static":
        parts.append("mobility")
    if int(config.get("env.uavs.count")) >= 2:
        parts.append("relays")
    if float(config_value(config, NOISE_KEY, 0.0)) > 0.0:
        parts.append("noise")
    return parts


def name_of(parts):
    return "+".join(parts) if parts else "static"


def suite_parts(suite):
    """The parts of a suite (or of a benchmark result block) as a list."""
    name = suite.get("setting", "static")
    return [] if name == "static" else name.split("+")


def has(suite, part):
    return part in suite_parts(suite)


def episode_record(suite, r):
    """The stored form of an episode ``r`` of run_policy: the final weakest-user
    power and the return, plus the weakest user's power after every step
    (mobility) and the separation holds, final UAV positions and the ground
    under them (relays)."""
    out = {"min_user_power_dbm": r["min_user_power_dbm"], "return": r["return"]}
    if has(suite, "mobility"):
        out["step_powers_dbm"] = list(r["step_powers_dbm"])
    if has(suite, "relays"):
        out["separation_blocked_steps"] = int(r["separation_blocked_steps"])
        out["final_uav_xyz"] = r["final_uav_xyz"]
        out["final_uav_ground_m"] = r["final_uav_ground_m"]
    return out


def record_extras(suite, record):
    """The setting's fields of a stored or flown episode record (a copy)."""
    keys = []
    if has(suite, "mobility"):
        keys.append("step_powers_dbm")
    if has(suite, "relays"):
        keys += ["separation_blocked_steps", "final_uav_xyz", "final_uav_ground_m"]
    return {k: record[k] for k in keys if k in record}


def final_reference_dbm(suite, scenario):
    """The oracle power a final weakest-user power is scored against: the
    scenario's answer, or for moving users the per-step oracle's answer for
    the users' last positions."""
    if has(suite, "mobility"):
        return scenario["per_step_oracle"][-1]["min_user_power_dbm"]
    return scenario["best_position"]["min_user_power_dbm"]
