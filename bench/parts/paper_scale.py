"""The paper's scale (configs/paper.yaml: 64 x 64 maps, the Table 1 networks):
one update of each algorithm, a short training run of each, and what the
paper's experiment (500 episodes, 100 runs per algorithm) costs.

Part `paper` of `make bench` (bench/run.py); alone:

    .venv/bin/python bench/parts/paper_scale.py --build build [--episodes 2]

1. **One update** (`BM_PaperUpdate/algo:A/threads:1` of
   bench/cpp/etd3_update_bench.cpp, one thread): TD3 on the raw 64 x 64 map,
   TD3-PCA on one compressed map 64 x k, E-TD3 on the stack 64 x 4k, each
   with its own defaults, k the components the preset's PCA keeps for 99.5 %
   of the variance (read from the environment: 43 on the synthetic terrain,
   not the paper's "about 22 %", 15). Set against two bounds measured in the
   same process: the GEMM work (counted layer by layer, GFLOP_per_update) at
   the sgemm rate of the critic's first dense layer at that size
   (`BM_PaperSgemm`) and of a 512^3 sgemm, and the bytes the update's passes
   over the parameters must move at least (a fused Adam, Polyak) at the
   memory bandwidth of a triad (`BM_StreamTriad`). bound = GEMM time at the
   better sgemm rate + parameter bytes at the triad rate: no implementation of
   the same update on this core can be faster than that.
2. **A training run**: `uavrelay train --config configs/paper.yaml --algo A
   --episodes 6 --set env.episode.steps=20 --set agent.warmup_steps=100`:
   five episodes of random actions (updates start once the replay holds a
   batch of 100), then one with an update per step, the
   per-episode wall times from the run's episodes.csv, per step. A
   500-episode run of the preset (100-step episodes; warm-up 1000 steps = 10
   episodes without updates, then 490 with an update per step) is
   extrapolated from those per-step times: it is not run, because it takes
   hours; the shorter episodes change what a step and an update cost by
   nothing but the episode resets.
3. **The cost of the paper's experiment**: 100 runs per algorithm on N
   machines like this one, one run per machine at a time (the runs use one
   compute thread; two runs side by side on the 2 cores were not measured at
   this scale), wall time ceil(100 / N) x the run's time.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
sys.path.insert(0, str(BENCH))
import common  # noqa: E402

ALGORITHMS = ("td3", "td3_pca", "etd3")
PAPER_EPISODES = 500
PAPER_WARMUP_STEPS = 1000  # agent.warmup_steps, the default
EPISODE_STEPS = 100        # configs/paper.yaml env.episode.steps
SHORT_STEPS = 20           # the measured runs' episodes, see the docstring
# The warm-up of the measured runs: updates start once it is over and the
# replay holds a batch (agent.batch_size 100).
SHORT_WARMUP_STEPS = 100
SHORT_EPISODES = SHORT_WARMUP_STEPS // SHORT_STEPS + 1
RUNS_PER_ALGORITHM = 100
MACHINES = (1, 2, 5, 10, 20, 50, 100)
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


TITLE = "## The paper's scale"
NEEDS_CPP = True


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `paper`: run(), then its block."""
    data = run(ctx.build)
    return data, render(data)


def run_google_benchmark(exe: Path, pattern: str, min_time: float, env: dict) -> dict:
    """{name: record} of the benchmarks of `exe` matching `pattern`, one thread."""
    cmd = [str(exe), f"--benchmark_filter={pattern}", "--benchmark_format=json",
           f"--benchmark_min_time={min_time}"]
    env = dict(ONE_THREAD, **env)
    print("$ " + " ".join(f"{k}={v}" for k, v in env.items()) + " " + " ".join(cmd),
          flush=True)
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, **env))
    if proc.returncode != 0:
        sys.exit(f"paper_scale.py: {' '.join(cmd)} failed (exit {proc.returncode}):\n"
                 f"{proc.stderr}")
    return {b["name"]: b for b in json.loads(proc.stdout)["benchmarks"]
            if b.get("run_type", "iteration") == "iteration"}


def preset_components() -> int:
    """The PCA components configs/paper.yaml's environment keeps (99.5 % of
    the variance of its warm-up maps): the width of one compressed map."""
    import uavrelay

    env = uavrelay.UavRelayEnv(str(ROOT / "configs" / "paper.yaml"))
    env.reset(seed=0)
    rows, cols = env.observation_space["map"].shape
    return cols // env.config.get("env.pca.stack_depth")


def measure_updates(build_dir: Path, min_time: float, components: int) -> dict:
    exe = build_dir / "bench" / "etd3_update_bench"
    if not exe.exists():
        sys.exit(f"paper_scale.py: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target etd3_update_bench")
    t0 = time.perf_counter()
    records = run_google_benchmark(
        exe, "^BM_PaperUpdate/|^BM_PaperSgemm/|^BM_SgemmPeak/512x512x512/threads:1|"
             "^BM_StreamTriad", min_time, {"UAVRELAY_BENCH_PAPER_K": str(components)})
    seconds = time.perf_counter() - t0

    def one(prefix):
        return next(v for k, v in records.items() if k.startswith(prefix))

    sgemm512 = one("BM_SgemmPeak/512x512x512/threads:1")["GFLOP_per_s"]
    triad = one("BM_StreamTriad")["GB_per_s"]
    rows = {}
    for algo in ALGORITHMS:
        r = one(f"BM_PaperUpdate/algo:{algo}/")
        dense = next(v for k, v in records.items()
                     if k.startswith("BM_PaperSgemm/") and f"/algo:{algo}/" in k)
        s_update = 1.0 / r["updates_per_s"]
        gflop = r["GFLOP_per_update"]
        peak = dense["GFLOP_per_s"]  # the sgemm "at that size"
        param_bytes = r["adam_bytes"] + r["polyak_bytes"]
        gemm_s = gflop / max(peak, sgemm512)
        memory_s = param_bytes * 1e-9 / triad
        rows[algo] = {
            "map": f"{int(r['map_rows'])} x {int(r['map_cols'])}",
            "parameters": r["parameters"], "s_per_update": s_update,
            "iterations": r["iterations"], "gflop_per_update": gflop,
            "gflops": r["GFLOP_per_s"], "sgemm_dense1": dense["GFLOP_per_s"],
            "sgemm_dense1_shape": dense["name"].split("/")[1],
            "fraction_of_peak": r["GFLOP_per_s"] / peak,
            "fraction_of_512": r["GFLOP_per_s"] / sgemm512,
            "param_bytes": param_bytes, "bound_gemm_s": gemm_s, "bound_memory_s": memory_s,
            "bound_s": gemm_s + memory_s, "fraction_of_bound": (gemm_s + memory_s) / s_update}
    return {"command": f"{' '.join(f'{k}={v}' for k, v in ONE_THREAD.items())} "
                       f"UAVRELAY_BENCH_PAPER_K={components} {exe} "
                       f"--benchmark_filter='^BM_PaperUpdate/|^BM_PaperSgemm/|"
                       f"^BM_SgemmPeak/512x512x512/threads:1|^BM_StreamTriad' "
                       f"--benchmark_min_time={min_time:g}",
            "seconds": seconds, "sgemm_512": sgemm512, "triad_gb_per_s": triad,
            "components": components, "rows": rows}


def _uavrelay_cli() -> list[str]:
    exe = Path(sys.executable).parent / "uavrelay"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "uavrelay"]


def measure_run(algo: str, episodes: int) -> dict:
    """A short training run of the paper preset; per-episode wall times."""
    with tempfile.TemporaryDirectory(prefix="paper_scale_") as tmp:
        out = Path(tmp) / algo
        cmd = _uavrelay_cli() + ["train", "--config", str(ROOT / "configs" / "paper.yaml"),
                                 "--algo", algo, "--seed", "0", "--episodes", str(episodes),
                                 "--set", f"env.episode.steps={SHORT_STEPS}",
                                 "--set", f"agent.warmup_steps={SHORT_WARMUP_STEPS}",
                                 "--out", str(out)]
        print("$ " + " ".join(cmd), flush=True)
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            sys.exit(f"paper_scale.py: {' '.join(cmd)} failed (exit {proc.returncode}):\n"
                     f"{proc.stderr}")
        with open(out / "episodes.csv") as f:
            episodes_rows = list(csv.DictReader(f))
    times = [float(r["wall_time_s"]) for r in episodes_rows]
    updates = [int(float(r["updates"])) for r in episodes_rows]
    steps = [int(float(r["steps"])) for r in episodes_rows]
    per_episode = [t - (times[i - 1] if i else 0.0) for i, t in enumerate(times)]
    new_updates = [u - (updates[i - 1] if i else 0) for i, u in enumerate(updates)]
    warm = [s for s, u in zip(per_episode, new_updates) if u == 0]
    learn = [(s, u, n) for s, u, n in zip(per_episode, new_updates, steps) if u > 0]
    if not warm or not learn:
        sys.exit(f"paper_scale.py: {algo}: needs an episode without and one with updates, "
                 f"got updates per episode {new_updates}")
    # Per step, then scaled to the preset's 100-step episodes.
    warm_step_s = sum(warm) / (len(warm) * SHORT_STEPS)
    learn_step_s = sum(s for s, _, _ in learn) / sum(n for _, _, n in learn)
    updates_per_step = sum(u for _, u, _ in learn) / sum(n for _, _, n in learn)
    warm_s = warm_step_s * EPISODE_STEPS
    learn_s = learn_step_s * EPISODE_STEPS
    updates_per_episode = updates_per_step * EPISODE_STEPS
    warm_episodes = PAPER_WARMUP_STEPS // EPISODE_STEPS
    run_s = warm_episodes * warm_s + (PAPER_EPISODES - warm_episodes) * learn_s
    shown = " ".join(cmd[len(_uavrelay_cli()):]).replace(str(ROOT) + "/", "")
    return {"command": shown, "wall_s": wall,
            "episode_seconds": per_episode, "episode_updates": new_updates,
            "warm_episode_s": warm_s, "learn_episode_s": learn_s,
            "updates_per_learn_episode": updates_per_episode,
            "run_500_s_extrapolated": run_s}


def run(build_dir: Path, episodes: int = SHORT_EPISODES, min_time: float = 3.0) -> dict:
    t0 = time.perf_counter()
    data = {"machine": common.machine(), "build": str(build_dir)}
    data["components"] = preset_components()
    data["update"] = measure_updates(build_dir, min_time, data["components"])
    data["runs"] = {algo: measure_run(algo, episodes) for algo in ALGORITHMS}
    data["total_s"] = time.perf_counter() - t0
    data["loadavg_end"] = common.loadavg()
    return data


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.1f} h" if seconds >= 3600 else f"{seconds / 60:.0f} min"


def render(data: dict) -> str:
    m = data["machine"]
    u = data["update"]
    L = [f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{m['commit']}`, {data['total_s']:.0f} s in all (1-minute load average "
         f"{m['loadavg_start']:.2f} at the start, {data['loadavg_end']:.2f} at the end). "
         "Raw data: `bench/results.json` (part `paper`).", "",
         f"**One update at the paper's scale** (`{u['command']}`, one thread; "
         f"{u['seconds']:.0f} s; k = {u['components']} components per compressed map, as the "
         f"preset's PCA keeps them). sgemm 512^3: {u['sgemm_512']:.1f} GFLOP/s; triad "
         f"bandwidth {u['triad_gb_per_s']:.1f} GB/s. Of sgemm peak: against the sgemm of the "
         "critic's first dense layer at this size. Bound: the counted GEMM work at the "
         "better of the two sgemm rates plus the parameter bytes (fused Adam, Polyak) at the "
         "triad bandwidth.", "",
         "| algorithm | map | parameters | s per update | GFLOP per update | GFLOP/s | "
         "sgemm, critic dense-1 (GFLOP/s) | of sgemm peak | parameter bytes per update (MB) | "
         "bound (s): GEMM + memory | update time / bound |",
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for algo, r in u["rows"].items():
        L.append(f"| {algo} | {r['map']} | {r['parameters']:,.0f} | **{r['s_per_update']:.3f}** "
                 f"| {r['gflop_per_update']:.1f} | {r['gflops']:.1f} | {r['sgemm_dense1']:.1f} "
                 f"({r['sgemm_dense1_shape']}) | **{100 * r['fraction_of_peak']:.0f} %** | "
                 f"{r['param_bytes'] * 1e-6:.0f} | {r['bound_s']:.3f}: {r['bound_gemm_s']:.3f} + "
                 f"{r['bound_memory_s']:.3f} | {1 / r['fraction_of_bound']:.2f}x |")
    L += ["", "**Training runs of the paper preset** (`uavrelay train --config "
          "configs/paper.yaml`, one compute thread, the trainer's defaults; 20-step episodes "
          "and a 100-step warm-up, so that the sixth episode updates at every step; the "
          "per-episode wall times of episodes.csv, per step, scaled to 100-step episodes). "
          "The 500-episode time is extrapolated from them (10 warm-up episodes of the preset's "
          "1000 steps, 490 learning episodes), not measured:", "",
          "| algorithm | command | episode without updates (s) | episode with updates (s) | "
          "updates in it | 500-episode run, extrapolated |",
          "|---|---|---:|---:|---:|---:|"]
    for algo, r in data["runs"].items():
        L.append(f"| {algo} | `uavrelay {r['command'].split(' --out ')[0]}` | "
                 f"{r['warm_episode_s']:.1f} | {r['learn_episode_s']:.1f} | "
                 f"{r['updates_per_learn_episode']:.0f} | "
                 f"**{_hours(r['run_500_s_extrapolated'])}** |")
    L += ["", f"**The paper's experiment**, {RUNS_PER_ALGORITHM} runs of 500 episodes per "
          "algorithm on N machines like this one, one run per machine at a time: wall time "
          f"ceil({RUNS_PER_ALGORITHM} / N) x the run's time; machine-hours "
          f"{RUNS_PER_ALGORITHM} x the run's time whatever N.", "",
          "| algorithm | machine-hours | " + " | ".join(f"N = {n}" for n in MACHINES) + " |",
          "|---|---:|" + "---:|" * len(MACHINES)]
    total = {n: 0.0 for n in MACHINES}
    for algo, r in data["runs"].items():
        t = r["run_500_s_extrapolated"]
        cells = []
        for n in MACHINES:
            wall = math.ceil(RUNS_PER_ALGORITHM / n) * t
            total[n] += wall
            cells.append(_hours(wall))
        L.append(f"| {algo} | {RUNS_PER_ALGORITHM * t / 3600:,.0f} | " + " | ".join(cells) + " |")
    L.append(f"| all three, one after the other | "
             f"{sum(RUNS_PER_ALGORITHM * r['run_500_s_extrapolated'] for r in data['runs'].values()) / 3600:,.0f} | "  # noqa: E501
             + " | ".join(_hours(total[n]) for n in MACHINES) + " |")
    L.append("")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", required=True, type=Path)
    parser.add_argument("--episodes", type=int, default=SHORT_EPISODES,
                        help="episodes per training run (20 steps each; the first "
                             f"{SHORT_EPISODES - 1} without updates)")
    parser.add_argument("--min-time", type=float, default=3.0,
                        help="--benchmark_min_time of the update benchmarks, seconds")
    parser.add_argument("--out", type=Path, default=None, help="write the JSON here")
    args = parser.parse_args(argv)
    data = run(args.build, args.episodes, args.min_time)
    if args.out:
        args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(render(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
