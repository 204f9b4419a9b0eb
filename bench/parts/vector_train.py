"""Training throughput with many environments: environment steps per second of
training, one core.

    python bench/parts/vector_train.py [--rounds 2] [--out bench/results/vector_train.json]

E-TD3 on configs/quick.yaml (16 x 16 maps, 50-step episodes) with one compute
thread everywhere (OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 in every measuring
process, agent.threads=1, train.env_threads=1), no evaluation
(train.eval_every=0) and no run folder. Settings:

  today     train.num_envs 1, agent.updates_per_step 1, the preset's networks
            (agent.dense [256, 128, 128], agent.conv_channels [16, 32, 32])
  N8 r      train.num_envs 8 with agent.updates_per_step r (0.25, 0.125), with
            the preset's networks and with smaller ones: agent.dense [256, 256]
            (conv [16, 32, 32] as the preset), and [128, 128] with conv
            [8, 16, 16].

Every setting runs in a fresh process: a warm-up of agent.warmup_steps = 400
transitions (8 episodes, no updates), then `rounds` x 8 episodes (400 x
`rounds` transitions) that are timed: steps per second = the transitions
after the warm-up over the wall time between the warm-up's last record and
the run's last (episodes.csv's total_steps and wall_time_s). The table shows
each setting's steps per second and its ratio to today's.

From a driver: `run(rounds) -> dict`, `render(dict) -> str` (bench/run.py,
part `vtrain`).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
CONFIG = ROOT / "configs" / "quick.yaml"
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
WARMUP_EPISODES = 8  # agent.warmup_steps = 8 x 50
# The preset's own networks (configs/quick.yaml: Table 1's shape at half
# the widths, dense [256, 128, 128], conv [16, 32, 32]), then smaller ones.
NETWORKS = {
    "preset nets": {},
    "dense 256-256, conv 16-32-32": {"agent.dense": [256, 256],
                                     "agent.conv_channels": [16, 32, 32]},
    "dense 128-128, conv 8-16-16": {"agent.dense": [128, 128],
                                    "agent.conv_channels": [8, 16, 16]},
}

TITLE = "## Training throughput: many environments"
NEEDS_CPP = False


def settings():
    """(name, overrides) of every measured setting, today's first."""
    today = {"train.num_envs": 1, "agent.updates_per_step": 1}
    out = [("today: 1 env, ratio 1, preset nets", today)]
    for ratio in (0.25, 0.125):
        for net, keys in NETWORKS.items():
            out.append((f"8 envs, ratio {ratio}, {net}",
                        {"train.num_envs": 8, "agent.updates_per_step": ratio, **keys}))
    return out


def measure(overrides: dict, rounds: int) -> dict:
    """One setting in this process (THREAD_ENV already set)."""
    import uavrelay
    from uavrelay import training

    n = int(overrides["train.num_envs"])
    keys = {"agent.threads": 1, "train.env_threads": 1, "train.eval_every": 0,
            "agent.warmup_steps": 50 * WARMUP_EPISODES, **overrides}
    episodes = WARMUP_EPISODES + 8 * rounds
    trainer = training.make_trainer(str(CONFIG), algo="etd3", seed=0, episodes=episodes,
                                    progress=False, overrides=keys)
    trainer.run()
    h = uavrelay.training.history_frame(trainer.history)
    start = h.iloc[WARMUP_EPISODES - 1]
    end = h.iloc[-1]
    steps = int(end["total_steps"] - start["total_steps"])
    seconds = float(end["wall_time_s"] - start["wall_time_s"])
    return {"num_envs": n, "overrides": overrides, "steps": steps, "seconds": seconds,
            "updates": int(end["updates"] - start["updates"]),
            "steps_per_s": steps / seconds}


def run(rounds: int = 2) -> dict:
    load_start = os.getloadavg()[0]
    rows = []
    for name, overrides in settings():
        cmd = [sys.executable, __file__, "--child", json.dumps(overrides),
               "--rounds", str(rounds)]
        print(f"  vector_train: {name}", flush=True)
        out = subprocess.run(cmd, env={**os.environ, **THREAD_ENV}, check=True,
                             capture_output=True, text=True).stdout
        row = json.loads(out.strip().splitlines()[-1])
        row["name"] = name
        rows.append(row)
    base = rows[0]["steps_per_s"]
    for row in rows:
        row["ratio_to_today"] = row["steps_per_s"] / base
    return {"config": "configs/quick.yaml", "algorithm": "etd3", "rounds": rounds,
            "warmup_episodes": WARMUP_EPISODES, "rows": rows,
            "loadavg": [load_start, os.getloadavg()[0]]}


def render(data: dict) -> str:
    lines = [f"E-TD3 on `{data['config']}`, one thread (OMP_NUM_THREADS=1, "
             "OPENBLAS_NUM_THREADS=1, agent.threads=1, train.env_threads=1), no evaluation; "
             f"after a warm-up of {data['warmup_episodes']} episodes (400 transitions) "
             f"{data['rounds']} x 8 episodes timed "
             f"(`python bench/parts/vector_train.py --rounds {data['rounds']}`); 1-minute "
             f"load average {data['loadavg'][0]:.1f} at the start, {data['loadavg'][1]:.1f} at "
             "the end (other work shares the 2 cores: compare rows, not runs).", "",
             "| setting | steps | updates | seconds | steps/s | x today |",
             "|---|---|---|---|---|---|"]
    for r in data["rows"]:
        lines.append(f"| {r['name']} | {r['steps']} | {r['updates']} | {r['seconds']:.1f} | "
                     f"{r['steps_per_s']:.1f} | {r['ratio_to_today']:.2f} |")
    return "\n".join(lines) + "\n"


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `vtrain`: run(), then its block."""
    data = run()
    return data, render(data)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--out", type=Path, default=BENCH / "results" / "vector_train.json")
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child is not None:
        print(json.dumps(measure(json.loads(args.child), args.rounds)))
        return 0
    data = run(args.rounds)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(render(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
