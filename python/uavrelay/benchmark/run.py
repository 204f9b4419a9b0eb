"""``uavrelay.benchmark(agent, suite)``: a policy on a suite's scenarios, beside the baselines.

    doc = uavrelay.benchmark("runs/generalist", ["layouts", "terrain"])
    doc["suites"][0]["summary"]["policy"]["within_3db"]

For each scenario the agent's configuration gets the suite's overrides and
the scenario's terrain, the environment is reset with the scenario's seed
(its draw is checked against the stored one), and the policy flies one
greedy episode. The oracle's answer, hovering and the oracle flight are read
from the suite, so no search is redone. A ``baseline`` (another run, e.g. a
policy trained on one scenario) flies the same scenarios. A suite of moving
users, several relays or noisy positions adds its stored baselines
(``tracking``, ``noisy_oracle_flight``) and its measures
(benchmark/setting_measures.py).
"""
from __future__ import annotations

import os

import numpy as np

from . import mobility, setting
from .episodes import run_policy
from .metrics import summarize
from .scenarios import ScenarioEnvs, check_run_matches
from .setting_measures import add_setting_measures, stored_baselines
from .suite import check_drawn, read_suite

FORMAT = "uavrelay-benchmark"
VERSION = 1


def _agent(agent):
    from ..agent import Agent
    from ..per_relay import PerRelayPolicy

    if isinstance(agent, (Agent, PerRelayPolicy)):
        return agent
    if isinstance(agent, (str, os.PathLike)):
        return Agent.load(agent)
    raise TypeError(f"agent: expected a uavrelay.Agent, a PerRelayPolicy or a run folder, "
                    f"got {type(agent).__name__}")


def _config(agent, suite):
    """The configuration ``agent`` flies ``suite`` with (a team policy takes the
    suite's relay count)."""
    return agent.config_for(suite) if hasattr(agent, "config_for") else agent.config


def _fly(agent, suite):
    """Per-scenario results of ``agent`` on ``suite`` (draws checked)."""
    config = _config(agent, suite)
    check_run_matches(suite, config)
    envs = ScenarioEnvs(suite, config)
    rows = []
    for scenario in suite["scenarios"]:
        env = envs.for_scenario(scenario)
        act = agent.bind(env) if hasattr(agent, "bind") else agent.act
        r = run_policy(env, scenario["seed"], act)
        check_drawn(suite, scenario, env, r["first_info"])
        if setting.has(suite, "mobility"):
            mobility.check_trajectory(suite, scenario, r["users"])
        rows.append(r)
    return rows


def _policy_entry(suite, scenario, r):
    best = setting.final_reference_dbm(suite, scenario)
    return {"min_user_power_dbm": r["min_user_power_dbm"],
            "gap_db": best - r["min_user_power_dbm"], "return": r["return"],
            "steps": r["steps"], "decision_seconds_per_step": float(np.median(r["step_seconds"])),
            "decision_seconds_per_episode": r["episode_seconds"],
            **setting.record_extras(suite, r)}


def _summary(suite, entries, timed):
    sc = suite["scenarios"]
    hover = np.array([s["hover"]["min_user_power_dbm"] for s in sc])
    flight_returns = np.array([s["oracle_flight"]["return"] for s in sc])
    best = np.array([setting.final_reference_dbm(suite, s) for s in sc])
    power = np.array([e["min_user_power_dbm"] for e in entries])
    kwargs = {}
    if timed:
        kwargs = {"step_seconds": [t for e in entries for t in e.pop("_step_seconds")],
                  "episode_seconds": [e["decision_seconds_per_episode"] for e in entries],
                  "oracle_seconds": [s["best_position"]["seconds"] for s in sc]}
    return summarize(best - power, power, hover, [e["return"] for e in entries],
                     flight_returns, **kwargs)


def _stored_policy(suite, key):
    """Entries of a stored baseline (hover, oracle_flight, ...) of the suite."""
    out = []
    for s in suite["scenarios"]:
        p = s[key]["min_user_power_dbm"]
        out.append({"min_user_power_dbm": p, "return": s[key]["return"],
                    "gap_db": setting.final_reference_dbm(suite, s) - p,
                    **setting.record_extras(suite, s[key])})
    return out


def _policy_block(agent, suite):
    entries = []
    for scenario, r in zip(suite["scenarios"], _fly(agent, suite)):
        e = _policy_entry(suite, scenario, r)
        e["_step_seconds"] = r["step_seconds"]
        entries.append(e)
    summary = _summary(suite, entries, timed=True)
    return entries, summary


def benchmark_suite(agent, suite, baseline=None):
    """The result block of one suite (a name, path or suite dict)."""
    agent = _agent(agent)
    suite = suite if isinstance(suite, dict) else read_suite(suite)
    entries, summary = _policy_block(agent, suite)
    summaries = {"policy": summary}
    policies = {key: _stored_policy(suite, key) for key in stored_baselines(suite)}
    for key, rows in policies.items():
        summaries[key] = _summary(suite, rows, timed=False)
    base_entries = None
    if baseline is not None:
        base_entries, summaries["baseline"] = _policy_block(_agent(baseline), suite)
    scenarios = []
    for i, s in enumerate(suite["scenarios"]):
        row = {"index": s["index"], "seed": s["seed"], "terrain": s["terrain"],
               "oracle_min_user_power_dbm": s["best_position"]["min_user_power_dbm"],
               "oracle_uav_xyz": s["best_position"]["uav_xyz"],
               "oracle_seconds": s["best_position"]["seconds"],
               "policy": entries[i], **{k: rows[i] for k, rows in policies.items()}}
        if base_entries is not None:
            row["baseline"] = base_entries[i]
        scenarios.append(row)
    block = {"name": suite["name"], "description": suite.get("description", ""),
             "path": suite.get("path"), "scenarios": scenarios, "summary": summaries}
    if "setting" in suite:
        add_setting_measures(suite, block)
    return block


def _describe(agent):
    return {"source": agent.source, "algorithm": agent.algorithm, "seed": int(agent.seed),
            "episodes_trained": int(agent.episodes_trained)}


def benchmark(agent, suites, baseline=None):
    """Benchmark ``agent`` (a uavrelay.Agent or a run folder) on ``suites``.

    ``suites``: a shipped suite's name, a suite file, or a list of them.
    ``baseline``: another Agent or run folder flown on the same scenarios.
    Returns a JSON-ready dict: format, version, agent, baseline, and suites
    (per suite: name, description, path, scenarios (one entry per scenario:
    seed, terrain, the oracle's answer and the policy's, hovering's, the
    oracle flight's and the baseline's power, gap and return) and summary
    (per policy: uavrelay.benchmark.metrics.summarize)).

    ValueError for an unknown suite, a stale suite ("the environment draws
    another scenario; rebuild the suite") or a run whose configuration
    differs from a suite's on a key that changes the answer (named).
    """
    agent = _agent(agent)
    base = None if baseline is None else _agent(baseline)
    names = [suites] if isinstance(suites, (str, os.PathLike, dict)) else list(suites)
    if not names:
        raise ValueError("suites: give at least one suite")
    loaded = [s if isinstance(s, dict) else read_suite(s) for s in names]
    for s in loaded:  # every mismatch before any episode
        check_run_matches(s, _config(agent, s))
        if base is not None:
            check_run_matches(s, _config(base, s))
    return {"format": FORMAT, "version": VERSION, "agent": _describe(agent),
            "baseline": None if base is None else _describe(base),
            "suites": [benchmark_suite(agent, s, base) for s in loaded]}
