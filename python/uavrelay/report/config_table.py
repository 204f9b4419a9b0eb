"""The report's configuration tables: what the runs trained with, beside the paper's.

"As run" is read from each finished run's run.json (its resolved
configuration after every override, the agent's resolved options and the
training schedule), never from experiment.json's template, so `--episodes`,
`--seeds` and a variant's overrides show as they ran. "Paper" is
configs/paper.yaml (Tables 2 and 3 as printed, our choices where the paper
gives none; shipped as uavrelay/report/paper.yaml) and, for the agents,
``uavrelay.agent_options(paper, algorithm)``. A reward term whose weight is
0 reads "off".
"""
from __future__ import annotations

from pathlib import Path

from .. import _core

PAPER_YAML = Path(__file__).resolve().parent / "paper.yaml"
# Shown for every experiment (the reward's terms and weights too, below).
SUMMARY_KEYS = ("env.area_m", "env.grid.cells", "env.episode.steps", "env.users.count",
                "env.uavs.count", "env.terrain.source", "env.radio.diffraction",
                "env.scenario.redraw", "env.observation.mode", "env.pca.mode",
                "env.pca.n_components", "env.pca.fraction", "env.pca.variance")
TRAIN_KEYS = ("train.episodes", "train.eval_every", "train.eval_episodes", "train.num_envs")
# Each reward term and its weight (eq. 14: r = c1 r1 + c2 r2 + c3 r3).
TERMS = {"env.reward.r1": "env.reward.c1", "env.reward.r2": "env.reward.c2",
         "env.reward.r3": "env.reward.c3"}
REWARD_KEYS = ("env.reward.c1", "env.reward.c2", "env.reward.c3", "env.reward.r1",
               "env.reward.r2", "env.reward.r3")
# Table 3's keys, shown for every variant; any other agent key only where it
# differs from the paper's. The seed and thread count are the run's, not a setting.
TABLE3_KEYS = ("actor_lr", "critic_lr", "gamma", "batch_size")
NOT_SETTINGS = ("seed", "threads")


def fmt(value):
    """A configuration value as the tables print it."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return format(value, "g")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return str(value)


def paper_config():
    """configs/paper.yaml as a Config."""
    return _core.load_config(str(PAPER_YAML))


def _config_of(doc, cache):
    text = doc["config_yaml"]
    if text not in cache:
        cache[text] = _core.config_from_yaml(text)
    return cache[text]


def env_value(config, key):
    """``key`` of a Config as the table prints it: a term whose weight is 0
    reads "off (cN = 0)", and a zero weight "0 (rN off)"."""
    value = config.get(key)
    if key in TERMS and config.get(TERMS[key]) == 0:
        return f"off ({TERMS[key].rsplit('.', 1)[1]} = 0)"
    term = {c: r for r, c in TERMS.items()}.get(key)
    if term and value == 0:
        return f"0 ({term.rsplit('.', 1)[1]} off)"
    return fmt(value)


def run_value(doc, key, cache):
    """What one run (its run.json) trained with at ``key``: train.* from the
    resolved schedule ("not recorded" for an option younger than the run),
    everything else from the resolved configuration."""
    if key.startswith("train."):
        train = doc.get("train") or {}
        name = key.split(".", 1)[1]
        return fmt(train[name]) if name in train else "not recorded"
    return env_value(_config_of(doc, cache), key)


def _joined(values):
    """One value when every run agrees, else each variant's (or run's)."""
    distinct = list(dict.fromkeys(values.values()))
    if len(distinct) == 1:
        return distinct[0]
    by_variant = {}
    for (variant, seed), v in values.items():
        by_variant.setdefault(variant, {})[seed] = v
    parts = []
    for variant, seeds in by_variant.items():
        if len(set(seeds.values())) == 1:
            parts.append(f"{variant}: {next(iter(seeds.values()))}")
        else:
            parts += [f"{variant} seed {s}: {v}" for s, v in seeds.items()]
    return "; ".join(parts)


def _differs_from_paper(docs, key, paper, cache):
    return any(_config_of(d, cache).get(key) != paper.get(key) for d in docs.values())


def env_rows(docs, paper=None):
    """(key, as run, paper) rows: the summary keys, the training schedule, the
    reward's terms and weights, and every other reward key that differs from
    the paper's. ``docs``: {(variant, seed): run.json}."""
    paper = paper or paper_config()
    cache = {}
    seeds = sorted({seed for _, seed in docs})
    rows = [("seed (finished runs)", ", ".join(str(s) for s in seeds), "-")]
    other_reward = [k for k in _core.config_keys()
                    if k.startswith("env.reward.") and k not in REWARD_KEYS
                    and _differs_from_paper(docs, k, paper, cache)]
    for key in SUMMARY_KEYS + TRAIN_KEYS + REWARD_KEYS + tuple(other_reward):
        values = {k: run_value(d, key, cache) for k, d in docs.items()}
        if key == "env.observation.mode":  # each algorithm's own (agent_options' observation)
            paper_value = _joined({k: fmt(_core.agent_options(paper, d["algorithm"])
                                          ["observation"]) for k, d in docs.items()})
        else:
            paper_value = "-" if key.startswith("train.") else env_value(paper, key)
        rows.append((f"`{key}`", _joined(values), paper_value))
    return rows


def agent_rows(docs, paper=None):
    """(variant, key, as run, paper) rows: Table 3's keys for every variant,
    and every other agent option whose resolved value differs from the
    paper's for the variant's algorithm."""
    paper = paper or paper_config()
    rows = []
    by_variant = {}
    for (variant, seed), d in docs.items():
        by_variant.setdefault(variant, {})[seed] = d
    for variant, runs in by_variant.items():
        algorithm = next(iter(runs.values()))["algorithm"]
        reference = _core.agent_options(paper, algorithm)
        keys = [k for k in next(iter(runs.values()))["agent"] if k not in NOT_SETTINGS]
        for key in keys:
            values = {(variant, s): fmt(d["agent"][key]) for s, d in runs.items()}
            shown = _joined(values)
            want = fmt(reference.get(key))
            if key in TABLE3_KEYS or any(v != want for v in values.values()):
                rows.append((variant, f"`agent.{key}`", shown, want))
    return rows
