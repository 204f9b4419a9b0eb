"""Part `ab` of bench/run.py: the agent's update against the same written with torch::nn.

BUILD/bench/update_ab_bench (bench/cpp/update_ab_bench.cpp): the agent's
hand-written forward and backward passes against the same update written
with torch::nn modules, autograd and torch::optim::Adam, at 1 thread and at
2 threads with OMP_WAIT_POLICY=passive, each in a process with the tuned
malloc; renders the `ab` block of docs/performance.md.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import common  # bench/common.py

TITLE = "## E-TD3 update: hand-written backward passes against autograd (A/B)"
NEEDS_CPP = True
AB_SETTINGS = (("1 thread", 1, {"OMP_NUM_THREADS": "1"}),
               ("2 threads, OMP_WAIT_POLICY=passive", 2, {"OMP_WAIT_POLICY": "passive"}))


def part(ctx) -> tuple[dict, str]:
    runs = run(ctx.build, ctx.args.etd3_seconds, max(2, ctx.args.etd3_repeats))
    return runs, render(runs, ctx.measured("`bench/results/update_ab_*.json`"))


def run(build_dir: Path, seconds: float, repeats: int) -> dict:
    """BUILD/bench/update_ab_bench at each AB_SETTINGS; {setting: its JSON}."""
    exe = build_dir / "bench" / "update_ab_bench"
    if not exe.exists():
        sys.exit(f"bench: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target update_ab_bench")
    common.RESULTS.mkdir(parents=True, exist_ok=True)
    runs = {}
    for label, threads, extra in AB_SETTINGS:
        out = common.RESULTS / f"update_ab_{threads}.json"
        cmd = [str(exe), "--seconds", str(seconds), "--repeats", str(repeats),
               "--threads", str(threads), "--json", str(out)]
        print("$ " + " ".join(f"{k}={v}" for k, v in extra.items()) + " " + " ".join(cmd),
              flush=True)
        if subprocess.run(cmd, env={**os.environ, **extra}).returncode != 0:
            sys.exit("bench: update_ab_bench failed (see above)")
        runs[label] = json.loads(out.read_text())
    return runs


def render(runs: dict, header: str) -> str:
    L = [header, "| setting | map | agent (updates/s) | torch::nn reference | agent / reference |",
         "|---|---|---|---|---|"]
    for label, run in runs.items():
        for shape, r in run["shapes"].items():
            L.append(f"| {label} | {shape.replace('x', ' x ')} | {r['agent_updates_per_s']:.1f} | "
                     f"{r['torch_nn_updates_per_s']:.1f} | {r['ratio']:.2f}x |")
    return "\n".join(L) + "\n"
