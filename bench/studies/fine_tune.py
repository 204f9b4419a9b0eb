#!/usr/bin/env python3
"""Fine-tuning study of docs/generalisation.md: episodes to 90% of the
oracle flight on a new fixed scenario, starting from a generalist (``--init``)
against TD3 and E-TD3 trained from scratch on the same scenario.

    .venv/bin/python bench/studies/fine_tune.py run --init runs/generalist \
        --seeds 5000-5009 --episodes 30 --out results/fine-tune
    .venv/bin/python bench/studies/fine_tune.py table results/fine-tune [more folders]

Scenario k is configs/generalist.yaml with one scenario drawn once from run
seed k (env.scenario.redraw per_run, splits none, terrain the synthetic seed
k: seeds 5000 and up are outside the training pool, seeds 0-255, and the
layout stream of split none is not the training split's), so no scenario was
trained on. Every arm evaluates its greedy policy after every episode
(train.eval_every 1); a run converges at the first evaluation after which
the moving average of 3 evaluations stays at or above 90% of the oracle
flight's return on that scenario (docs/analysis.md, "Convergence to the
oracle flight").

Arms: ``init`` (the generalist's networks, no warm-up, one environment, one
update per step), ``td3`` and ``etd3`` from scratch (warm-up of 1000 steps,
one environment, one update per step; E-TD3 with its PCA stack and the
convolutions of configs/quick.yaml, since the generalist's dense-only
networks would not see its map).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

import uavrelay
from uavrelay.analysis.baselines import oracle_convergence_episode

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "generalist.yaml"
SCENARIO = {"env.scenario.redraw": "per_run", "env.scenario.split": "none",
            "env.terrain.split": "none", "env.terrain.pool_size": 0,
            "train.num_envs": 1, "agent.updates_per_step": 1, "train.eval_every": 1,
            "train.eval_episodes": 1, "train.checkpoint_every": 0, "agent.threads": 1}
ARMS = {
    "init": ("td3", {"agent.warmup_steps": 0}),
    "td3": ("td3", {"agent.warmup_steps": 1000}),
    "etd3": ("etd3", {"agent.warmup_steps": 1000, "agent.conv_channels": [16, 32, 32],
                      "agent.conv_kernels": [4, 2, 1], "agent.conv_strides": [2, 1, 1],
                      "env.pca.fraction": 0.22, "env.pca.warmup_maps": 20,
                      "env.pca.fit_batch_maps": 20}),
}


def parse_seeds(text):
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def oracle_flight_return(run):
    """The oracle flight's and hovering's returns on the run's evaluation
    episode (its one scenario), as docs/analysis.md's baselines."""
    from uavrelay.analysis.baselines import _baselines_of_config

    doc = json.loads((Path(run) / "run.json").read_text())
    b = _baselines_of_config(doc["config_yaml"], 1)
    return float(b["oracle_flight"]), float(b["hover"])


def parse_sets(items):
    """--set KEY=VALUE strings as a dict, each value read as YAML."""
    import yaml

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set {item!r}: expected KEY=VALUE")
        out[key] = yaml.safe_load(value)
    return out


def run_arm(arm, seed, episodes, init, out, sets=None):
    algo, extra = ARMS[arm]
    folder = Path(out) / arm / f"seed-{seed}"
    overrides = dict(SCENARIO, **extra, **(sets or {}))
    t0 = time.perf_counter()
    df = uavrelay.train(str(CONFIG), algo=algo, seed=seed, episodes=episodes, out=folder,
                        progress=False, overrides=overrides,
                        init=init if arm == "init" else None)
    seconds = time.perf_counter() - t0
    flight, hover = oracle_flight_return(folder)
    ev = df.dropna(subset=["eval_return"])
    ep = oracle_convergence_episode(ev["episode"], ev["eval_return"], 0.9 * flight, 3)
    return {"arm": arm, "seed": seed, "episodes": episodes, "train_seconds": seconds,
            "oracle_flight": flight, "hover": hover,
            "first_eval_fraction": float(ev["eval_return"].iloc[0]) / flight,
            "final_fraction": float(ev["eval_return"].iloc[-1]) / flight,
            "convergence_episode": math.nan if ep is None else float(ep)}


def cmd_run(args):
    rows = []
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for seed in parse_seeds(args.seeds):
        for arm in args.arms.split(","):
            row = run_arm(arm, seed, args.episodes, os.path.abspath(args.init), out,
                          parse_sets(args.set))
            rows.append(row)
            print(json.dumps(row), flush=True)
    (out / "fine_tune.json").write_text(json.dumps(rows, indent=1))


def cmd_table(args):
    rows = [r for out in args.out for r in json.loads((Path(out) / "fine_tune.json").read_text())]
    print("| arm | runs | converged (90% of the oracle flight) | episodes to it, median [min-max]"
          " | within 10 episodes | first evaluation / oracle flight | train s per run |")
    print("|---|---|---|---|---|---|---|")
    for arm in ARMS:
        r = [x for x in rows if x["arm"] == arm]
        if not r:
            continue
        eps = np.array([x["convergence_episode"] for x in r], float)
        conv = eps[np.isfinite(eps)]
        within = int(np.sum(conv <= 10))
        med = f"{np.median(conv):.0f} [{conv.min():.0f}-{conv.max():.0f}]" if len(conv) else "-"
        first = np.mean([x["first_eval_fraction"] for x in r])
        secs = np.mean([x["train_seconds"] for x in r])
        print(f"| {arm} | {len(r)} | {len(conv)} | {med} | {within} of {len(r)} | "
              f"{first:.2f} | {secs:.0f} |")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--init", required=True, help="the generalist's run folder")
    r.add_argument("--seeds", default="5000-5009")
    r.add_argument("--episodes", type=int, default=30)
    r.add_argument("--arms", default="init,td3,etd3")
    r.add_argument("--out", required=True)
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="an override for every arm (repeatable)")
    t = sub.add_parser("table")
    t.add_argument("out", nargs="+", help="the folders of one or more `run`s")
    args = p.parse_args(argv)
    return cmd_run(args) if args.cmd == "run" else cmd_table(args)


if __name__ == "__main__":
    sys.exit(main())
