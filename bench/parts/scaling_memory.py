"""Part 4 of bench/parts/scaling.py: the peak resident memory of short E-TD3
training runs on configs/quick.yaml against agent.replay_capacity, each run
in its own subprocess (VmRSS and VmHWM from /proc/self/status in the child,
ru_maxrss from wait4 in the parent), next to the prediction from the
replay's layout (bench/parts/scaling.py measure_update, BM_ReplayBytes) and
the networks' parameter count.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import fit_exponent

ROOT = Path(__file__).resolve().parents[2]

# Powers of two, so the sum tree is exactly 32 bytes per slot at every capacity.
CAPACITIES = (1024, 8192, 32768, 131072)
MEMORY_EPISODES = 3     # 150 steps of 50 ...
MEMORY_WARMUP = 100     # ... the last 50 with one update each
QUICK = ROOT / "configs" / "quick.yaml"
QUICK_CELLS = 16        # env.grid.cells of configs/quick.yaml (its 22% -> k = 4)
SUM_TREE_BYTES_PER_LEAF = 2 * 2 * 8  # sum_ and max_, 2 * leaves doubles each
# Floats the agent holds per network parameter: the parameters, their targets,
# gradients and Adam's two moments.
FLOATS_PER_PARAMETER = 5


CHILD = r"""
import json, sys, time
def status(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
import uavrelay
from uavrelay import training
args = json.loads(sys.argv[1])
out = {"rss_imported": status("VmRSS"), "hwm_imported": status("VmHWM")}
t0 = time.perf_counter()
trainer = training.make_trainer(args["config"], algo="etd3", seed=0, episodes=args["episodes"],
                                out=None, progress=False, overrides=args["overrides"])
out["rss_built"] = status("VmRSS")
out["build_s"] = time.perf_counter() - t0
t0 = time.perf_counter()
trainer.run()
out["run_s"] = time.perf_counter() - t0
out["rss_end"] = status("VmRSS")
out["hwm_end"] = status("VmHWM")
out["total_steps"] = int(trainer.total_steps)
out["updates"] = int(trainer.history["updates"][-1])
out["agent_options"] = trainer.agent_options
print("SCALING-CHILD " + json.dumps(out))
"""


def parameters(opts: dict, rows: int, cols: int, vector: int, action: int) -> int:
    """Parameters of the actor and the two critics (Td3Agent::parameter_count),
    from the layer shapes as cpp/src/rl/networks.cpp builds them (a dimension
    smaller than a kernel is zero-padded by ceil((k - n) / 2) per side)."""
    def net(extra: int, out: int) -> int:
        h, w, c, p = rows, cols, 1, 0
        for ch, k, s in zip(opts["conv_channels"], opts["conv_kernels"], opts["conv_strides"]):
            ph = max(0, -(-(k - h) // 2))
            pw = max(0, -(-(k - w) // 2))
            h = (h + 2 * ph - k) // s + 1
            w = (w + 2 * pw - k) // s + 1
            p += k * k * c * ch + ch
            c = ch
        width = h * w * c + vector + extra
        for d in opts["dense"]:
            p += width * d + d
            width = d
        return p + width * out + out
    return net(0, action) + 2 * net(action, 1)


def _python_for_children() -> str:
    """This interpreter when it has uavrelay, else the repository's .venv."""
    probe = subprocess.run([sys.executable, "-c", "import uavrelay"], capture_output=True)
    if probe.returncode == 0:
        return sys.executable
    venv = ROOT / ".venv" / "bin" / "python"
    if venv.exists():
        return str(venv)
    sys.exit("scaling.py: uavrelay is not importable; run with the .venv Python")


def measure_memory(replay: dict, check_parameters: dict | None = None) -> dict:
    python = _python_for_children()
    slot = replay["rows"].get(str(QUICK_CELLS))
    if slot is None:
        sys.exit(f"scaling.py: BM_ReplayBytes/cells:{QUICK_CELLS} missing")
    runs = []
    for cap in CAPACITIES:
        args = {"config": str(QUICK), "episodes": MEMORY_EPISODES,
                "overrides": {"agent.replay_capacity": cap,
                              "agent.warmup_steps": MEMORY_WARMUP,
                              "train.eval_every": 0}}
        cmd = [python, "-c", CHILD, json.dumps(args)]
        print(f"$ {python} -c CHILD '{json.dumps(args)}'", flush=True)
        t0 = time.perf_counter()
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True, cwd=ROOT)
            _, status, usage = os.wait4(proc.pid, 0)  # this child's own ru_maxrss
            proc.returncode = os.waitstatus_to_exitcode(status)
            out.seek(0)
            err.seek(0)
            stdout, stderr = out.read(), err.read()
        if proc.returncode != 0:
            sys.stderr.write(stderr)
            sys.exit(f"scaling.py: training child failed (exit {proc.returncode})")
        line = next(s for s in stdout.splitlines() if s.startswith("SCALING-CHILD "))
        r = json.loads(line.split(" ", 1)[1])
        r["capacity"] = cap
        r["ru_maxrss"] = usage.ru_maxrss * 1024  # KiB on Linux
        r["wall_s"] = time.perf_counter() - t0
        print(f"  capacity {cap}: peak {r['hwm_end'] / 2**20:.1f} MiB, "
              f"{r['wall_s']:.1f} s", flush=True)
        runs.append(r)
    opts = runs[0]["agent_options"]
    rows, cols = QUICK_CELLS, 4 * int(slot["frame_cols"])
    params = parameters(opts, rows, cols, 51, 3)
    net_bytes = FLOATS_PER_PARAMETER * 4 * params
    bpt = slot["bytes_per_transition"]
    for r in runs:
        leaves = 1 << (r["capacity"] - 1).bit_length()
        r["replay_bytes_predicted"] = r["capacity"] * bpt + SUM_TREE_BYTES_PER_LEAF * leaves
        r["built_minus_imported"] = r["rss_built"] - r["rss_imported"]
        r["peak_predicted"] = r["rss_imported"] + net_bytes + r["replay_bytes_predicted"]
    caps = [r["capacity"] for r in runs]

    def slope(ys):
        mx, my = sum(caps) / len(caps), sum(ys) / len(ys)
        s = sum((x - mx) * (y - my) for x, y in zip(caps, ys)) / sum((x - mx) ** 2 for x in caps)
        return s, my - s * mx
    peak_slope, peak_icpt = slope([r["hwm_end"] for r in runs])
    built_slope, built_icpt = slope([r["built_minus_imported"] for r in runs])
    pred_slope, _ = slope([r["replay_bytes_predicted"] for r in runs])
    # The exponent of the capacity-dependent part, over the capacities whose
    # replay is well above the run-to-run noise of the peak (~0.3 MiB).
    big = [r for r in runs if r["replay_bytes_predicted"] >= 2 ** 21]
    parts = [r["hwm_end"] - peak_icpt for r in big]
    return {"config": str(QUICK.relative_to(ROOT)), "episodes": MEMORY_EPISODES,
            "warmup_steps": MEMORY_WARMUP, "python": python, "runs": runs,
            "map": [rows, cols], "parameters": params, "network_bytes": net_bytes,
            "bytes_per_transition": bpt, "sum_tree_bytes_per_slot": SUM_TREE_BYTES_PER_LEAF,
            "predicted_slope": pred_slope, "peak_slope": peak_slope,
            "peak_intercept": peak_icpt, "built_slope": built_slope,
            "built_intercept": built_icpt,
            "exponent_above_intercept": (fit_exponent([r["capacity"] for r in big], parts)
                                         if len(big) >= 2 and all(p > 0 for p in parts)
                                         else float("nan")),
            "exponent_capacities": [r["capacity"] for r in big],
            "check_parameters": check_parameters}
