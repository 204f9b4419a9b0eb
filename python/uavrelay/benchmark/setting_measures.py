"""The measures a suite's setting adds to its benchmark results.

On top of the per-suite summary of every suite (benchmark/metrics.py), a
result block of a suite with a ``setting`` gets:

- ``setting`` (and ``reference``, the relays' oracle method);
- moving users: per scenario and policy a ``mobility`` entry (the scored
  steps' gaps to the per-step oracle and their measures,
  benchmark/mobility.py) and per policy ``summary[key]["mobility"]``, the
  mean over scenarios with a 95% t-interval; per scenario the per-step
  oracle's powers and the settle steps;
- several relays: per policy ``summary[key]["separation"]``, and for 2
  relays ``summary["sweep_vs_joint"]`` (benchmark/relays.py); per scenario
  the sweep's power;
- noisy positions: per policy ``summary[key]["noise"]`` (benchmark/noise.py);
  per scenario the noisy-input oracle's true power and position.
"""
from __future__ import annotations

from . import mobility, noise, relays
from .setting import has

# Every policy row a result block can have: flown (policy, baseline) or stored.
POLICY_KEYS = ("policy", "baseline", "hover", "oracle_flight", "tracking", "noisy_oracle_flight")


def stored_baselines(suite):
    """The stored baselines of a suite, in the order of its rows."""
    keys = ["hover", "oracle_flight"]
    if has(suite, "mobility"):
        keys.append("tracking")
    if has(suite, "noise"):
        keys.append("noisy_oracle_flight")
    return keys


def _rows(block):
    """{policy key: its per-scenario entries} of the policies the block holds."""
    rows = {}
    for key in POLICY_KEYS:
        if key in block["summary"] and all(key in s for s in block["scenarios"]):
            rows[key] = [s[key] for s in block["scenarios"]]
    return rows


def _scenario_references(suite, block):
    for s, row in zip(suite["scenarios"], block["scenarios"]):
        if has(suite, "mobility"):
            row["per_step_oracle_min_user_power_dbm"] = [
                a["min_user_power_dbm"] for a in s["per_step_oracle"]]
            row["settle_steps"] = s["settle_steps"]
        if has(suite, "relays") and "sweep" in s:
            row["sweep_min_user_power_dbm"] = s["sweep"]["min_user_power_dbm"]
        if has(suite, "noise"):
            row["noisy_oracle_min_user_power_dbm"] = s["noisy_oracle"]["min_user_power_dbm"]
            row["noisy_oracle_uav_xyz"] = s["noisy_oracle"]["uav_xyz"]


def add_setting_measures(suite, block):
    """Add the setting's fields and measures to a suite's result ``block`` (in place)."""
    block["setting"] = suite["setting"]
    if "reference" in suite:
        block["reference"] = suite["reference"]
    _scenario_references(suite, block)
    summary = block["summary"]
    for key, entries in _rows(block).items():
        if has(suite, "mobility"):
            per = []
            for s, e in zip(suite["scenarios"], entries):
                e["mobility"] = mobility.step_measures(suite, s, e["step_powers_dbm"])
                per.append(e["mobility"])
            summary[key]["mobility"] = mobility.summary(per)
        if has(suite, "relays"):
            summary[key]["separation"] = relays.separation(suite, entries)
        if has(suite, "noise"):
            summary[key]["noise"] = noise.summary(suite, entries)
    if has(suite, "relays"):
        sweep = relays.sweep_vs_joint(suite)
        if sweep is not None:
            summary["sweep_vs_joint"] = sweep
    return block
