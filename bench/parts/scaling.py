"""Scaling tables: how each cost grows, measured against its complexity.

    python bench/parts/scaling.py --build BUILD [--out bench/results/scaling.json]

Run it with the Python that has uavrelay installed (the repository's .venv):
the memory part trains in subprocesses of that interpreter. It measures

1. the environment step against users N (15..200) and UAVs U (1..4), at
   G = 32 cells per side, pca_stack, Bullington, one thread:
   BUILD/bench/env_bench, BM_EnvStepScaling (Google Benchmark);
2. one E-TD3 update (batch 100, Table 1 networks) against the map size
   G = 8..48 (the E-TD3 stack G x 4 ceil(0.22 G)), with its counted GEMM FLOP:
   BUILD/bench/etd3_update_bench, BM_Etd3UpdateScaling;
3. the replay memory's bytes per transition against the naive layout (s and
   s' as full stacks), from the C++ class: BM_ReplayBytes of the same program;
4. the peak resident memory of short E-TD3 training runs on configs/quick.yaml
   against agent.replay_capacity, each run in its own subprocess (VmRSS and
   VmHWM from /proc/self/status in the child, ru_maxrss from wait4 in the
   parent), next to the prediction from the replay's layout and the
   networks' parameter count;

fits the exponents (least squares of log time against log size,
bench/common.py's fit_exponent) and prints the markdown tables (render). Part
4 is bench/parts/scaling_memory.py. The Google Benchmark JSON goes to
bench/results/scaling_env_bench.json and scaling_etd3_update_bench.json (not
the files the other parts write).
`python bench/run.py --build BUILD --parts scaling` runs it as a part of
`make bench` (run and render below; the targets table reads replay_ratio and
replay_note).
About 1.5-2.5 minutes on 2 cores.

Expected complexity (from the code; see EXPECTED below and docs/performance.md):
  step    O(U (G^2 L + N L) + N + G^2 k + fit), L ~ G the profile length in
          cells, k <= G the PCA components: per UAV a coverage map of G^2
          cells, each an O(G) terrain profile, plus one O(G) profile per user
          and UAV (the best-server power) and one backhaul profile per UAV;
          once per step whatever U, the coverage summary (G^2), the PCA
          compression of the G x G map (G^2 k) and, every fit_batch_maps
          steps, a partial fit (amortised O(G^3)); per user whatever U, O(1)
          (its position in the info and the observation). At fixed G:
          t = a + d N + U (b + c N), linear in N and in U with intercepts, so
          the log-log slope of the total is below 1 and the slope of the
          increments t - t(smallest) is 1.
  update  GEMM work A + B G^2: the convolutions and the first dense layer
          scale with the map cells, the other dense layers do not.
  memory  O(capacity): the replay allocates and zero-fills every slot up
          front (BytesPerTransition per slot, plus the prioritized replay's
          sum tree, 2 x 2 x 8 bytes per leaf, leaves = capacity rounded up
          to a power of two).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1]  # bench/
ROOT = BENCH.parent
sys.path.insert(0, str(BENCH))
import common  # noqa: E402  (bench/common.py)
from common import fit_exponent  # noqa: E402
from common import run_google_benchmark  # noqa: E402
from parts.scaling_memory import FLOATS_PER_PARAMETER, measure_memory  # noqa: E402
from parts.scaling_memory import parameters as _parameters  # noqa: E402

MIN_TIME = 0.1          # --benchmark_min_time, seconds (etd3_update_bench)
ENV_MIN_TIME = 0.2      # env_bench (BM_EnvStepScaling runs a fixed 500 steps per repetition)
REPETITIONS = 3         # Google Benchmark repetitions; the fastest is kept (shared machine)
ENV_REPETITIONS = 9
ENV_CELLS = 32
USERS = (15, 50, 100, 200)
UAVS = (1, 2, 3, 4)
UPDATE_CELLS = (8, 16, 24, 32, 48)
UPDATE_MAX_S = 1.0      # a map size whose update takes longer is left out of the fit
REPLAY_TARGET = 0.30    # docs/performance.md: E-TD3 bytes per transition <= 30% of naive
REPLAY_GRIDS_IN_USE = ("16", "32", "64")  # configs/quick.yaml, 32, the default grid

EXPECTED = {
    "step_users": "O(N): t = a + d N + U (b + c N); increments' exponent 1",
    "step_uavs": "O(U): t = (a + d N) + U (b + c N); increments' exponent 1",
    "update": "GEMM work A + B G^2 (counted FLOP); exponent of the FLOP count",
    "memory": "O(capacity): slope BytesPerTransition + sum tree bytes per slot",
}


# One compute thread for the benchmark programs: the environment's PCA calls
# OpenBLAS, which would otherwise start a thread per core.
THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
# The repetitions of all benchmarks of a run in random order, so that a burst
# of another process's load does not hit every repetition of one benchmark.
INTERLEAVE_ENV = {"BENCHMARK_ENABLE_RANDOM_INTERLEAVING": "true"}


TITLE = "## How the costs grow"
NEEDS_CPP = True


def part(ctx) -> tuple[dict, str]:
    """bench/run.py's part `scaling`: run(), then its block."""
    data = run(ctx.build)
    return data, render(data)


def _run_benchmark(build_dir: Path, program: str, pattern: str, repetitions: int,
                   min_time: float) -> dict:
    """bench/common.py's run_google_benchmark on the benchmarks matching `pattern`,
    with THREAD_ENV, INTERLEAVE_ENV and the repetitions (Google Benchmark reads
    every flag from a BENCHMARK_* environment variable too). The JSON goes to
    bench/results/scaling_PROGRAM.json, not to the PROGRAM.json of the other
    parts."""
    env = dict(THREAD_ENV, **INTERLEAVE_ENV, BENCHMARK_REPETITIONS=str(repetitions))
    return run_google_benchmark(build_dir, min_time, program, env=env,
                                benchmark_filter=pattern, out_name=f"scaling_{program}.json")


def _command(build_dir: Path, program: str, pattern: str, repetitions: int,
             min_time: float) -> str:
    """The shell command a _run_benchmark call amounts to (JSON options left out)."""
    env = " ".join(f"{k}={v}" for k, v in THREAD_ENV.items())
    return (f"{env} {build_dir / 'bench' / program} --benchmark_filter='{pattern}' "
            f"--benchmark_repetitions={repetitions} --benchmark_enable_random_interleaving=true "
            f"--benchmark_min_time={min_time:g}")


def _iterations(data: dict):
    """(benchmark, {arg: value}) per benchmark name: of its repetitions the one
    of least CPU time. The machine is shared and switches between a quiet and
    a busy state (seen here: clusters of repetitions about 25 % apart), and
    the repetitions are interleaved at random over the run, so every benchmark
    has some in the quiet state and the fastest is comparable across them (a
    median would fall in either cluster). All the benchmarks used here run on
    one thread: the CPU time leaves out the waits for a core."""
    reps: dict = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        reps.setdefault(b.get("run_name", b["name"]), []).append(b)
    for name, runs in reps.items():
        b = min(runs, key=lambda r: r["cpu_time"])
        yield b, dict(p.split(":", 1) for p in name.split("/")[1:] if ":" in p)


def _spread(data: dict) -> float:
    """Median over the benchmarks of (slowest / fastest repetition - 1)."""
    reps: dict = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") == "iteration":
            reps.setdefault(b.get("run_name", b["name"]), []).append(b["cpu_time"])
    ratios = sorted(max(v) / min(v) - 1.0 for v in reps.values() if len(v) > 1)
    return ratios[len(ratios) // 2] if ratios else float("nan")


def _ms(b: dict, key: str = "cpu_time") -> float:
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    return b[key] * scale[b.get("time_unit", "ns")]


def _increment_exponent(xs, ts):
    """Slope of log(t - t0) against log(x - x0) over the points after the first
    (x0, t0 the first): 1 for t = a + b x whatever a is."""
    pts = [(x - xs[0], t - ts[0]) for x, t in zip(xs[1:], ts[1:])]
    if len(pts) < 2 or any(dt <= 0 for _, dt in pts):
        return float("nan")
    return fit_exponent([p[0] for p in pts], [p[1] for p in pts])


def _lstsq(rows, ys):
    """Ordinary least squares by the normal equations (small, well-posed)."""
    n = len(rows[0])
    a = [[sum(r[i] * r[j] for r in rows) for j in range(n)] for i in range(n)]
    b = [sum(r[i] * y for r, y in zip(rows, ys)) for i in range(n)]
    for i in range(n):  # Gauss-Jordan with partial pivoting
        p = max(range(i, n), key=lambda k: abs(a[k][i]))
        a[i], a[p], b[i], b[p] = a[p], a[i], b[p], b[i]
        for k in range(n):
            if k != i:
                f = a[k][i] / a[i][i]
                a[k] = [x - f * y for x, y in zip(a[k], a[i])]
                b[k] -= f * b[i]
    return [b[i] / a[i][i] for i in range(n)]


# ---- 1. environment step ------------------------------------------------------

def measure_env(build_dir: Path) -> dict:
    data = _run_benchmark(build_dir, "env_bench", "^BM_EnvStepScaling/", ENV_REPETITIONS,
                          ENV_MIN_TIME)
    us = {}  # {U: {N: CPU us per step}}
    real = {}
    for b, f in _iterations(data):
        us.setdefault(int(f["uavs"]), {})[int(f["users"])] = _ms(b) * 1e3
        real.setdefault(str(f["uavs"]), {})[str(f["users"])] = _ms(b, "real_time") * 1e3
    # t = a + d N + U (b + c N) (the model of the module docstring), all 16 points.
    rows, ys = [], []
    for u, row in us.items():
        for n, t in row.items():
            rows.append((1.0, n, u, u * n))
            ys.append(t)
    a, d, b, c = _lstsq(rows, ys)

    def model(u, n):
        return a + d * n + u * (b + c * n)
    resid = [abs(y - model(r[2], r[1])) / y for r, y in zip(rows, ys)]

    def linear_slope(xs, ts):
        mx, mt = sum(xs) / len(xs), sum(ts) / len(ts)
        return (sum((x - mx) * (t - mt) for x, t in zip(xs, ts)) /
                sum((x - mx) ** 2 for x in xs))
    users_fit = {}
    for u in sorted(us):
        ns = sorted(us[u])
        ts = [us[u][n] for n in ns]
        users_fit[u] = {"exponent": fit_exponent(ns, ts),
                        "us_per_user": linear_slope(ns, ts),
                        "increment_exponent": _increment_exponent(ns, ts),
                        "model_exponent": fit_exponent(ns, [model(u, n) for n in ns])}
    uavs_fit = {}
    for n in USERS:
        uu = sorted(u for u in us if n in us[u])
        ts = [us[u][n] for u in uu]
        uavs_fit[n] = {"exponent": fit_exponent(uu, ts),
                       "us_per_uav": linear_slope(uu, ts),
                       "increment_exponent": _increment_exponent(uu, ts),
                       "model_exponent": fit_exponent(uu, [model(u, n) for u in uu])}
    # The per-user cost grows with U (each user is served by every UAV's link),
    # the per-UAV cost with N: both exponents 1 for t = a + U (b + c N).
    uu = sorted(users_fit)
    per_user = [users_fit[u]["us_per_user"] for u in uu]
    nn = sorted(uavs_fit)
    per_uav = [uavs_fit[n]["us_per_uav"] for n in nn]
    cross = {"per_user_increment_exponent_in_u": _increment_exponent(uu, per_user),
             "per_uav_increment_exponent_in_n": _increment_exponent(nn, per_uav)}
    return {"command": _command(build_dir, "env_bench", "^BM_EnvStepScaling/",
                                ENV_REPETITIONS, ENV_MIN_TIME),
            "cells": ENV_CELLS, "us_per_step": {str(u): {str(n): t for n, t in r.items()}
                                                for u, r in sorted(us.items())},
            "real_us_per_step": real,
            "spread": _spread(data),
            "model": {"a_us": a, "d_us_per_user": d, "b_us_per_uav": b, "c_us_per_uav_user": c,
                      "b_over_c": b / c if c else float("nan"),
                      "max_rel_residual": max(resid)},
            "users_fit": {str(k): v for k, v in users_fit.items()},
            "cross": cross,
            "uavs_fit": {str(k): v for k, v in uavs_fit.items()},
            "context": data.get("context", {})}


# ---- 2, 3. E-TD3 update and replay bytes ----------------------------------------

def measure_update(build_dir: Path) -> tuple[dict, dict]:
    data = _run_benchmark(build_dir, "etd3_update_bench",
                          "^(BM_Etd3UpdateScaling/|BM_ReplayBytes/)", REPETITIONS, MIN_TIME)
    update, replay = {}, {}
    for b, f in _iterations(data):
        g = int(f["cells"])
        if b["name"].startswith("BM_Etd3UpdateScaling/"):
            update[g] = {"ms": _ms(b), "real_ms": _ms(b, "real_time"),
                         "rows": int(b["map_rows"]), "cols": int(b["map_cols"]),
                         "gflop": b["GFLOP_per_update"], "parameters": int(b["parameters"]),
                         "gflop_per_s": b["GFLOP_per_s"]}
        else:
            replay[g] = {k: b[k] for k in (
                "frame_cols", "bytes_per_transition", "naive_bytes_per_transition",
                "bytes_ratio", "bytes_ratio_with_starts", "rss_bytes_per_slot_uniform",
                "rss_bytes_per_slot_prioritized")}
            replay[g]["sample_us"] = _ms(b) * 1e3
    fit_cells = [g for g in sorted(update) if update[g]["ms"] <= UPDATE_MAX_S * 1e3]
    result = {"rows": {str(g): r for g, r in sorted(update.items())}, "fit_cells": fit_cells,
              "spread": _spread({"benchmarks": [b for b in data["benchmarks"]
                                                if b["name"].startswith("BM_Etd3Update")]}),
              "command": _command(build_dir, "etd3_update_bench", "^BM_Etd3UpdateScaling/",
                                  REPETITIONS, MIN_TIME)}
    if len(fit_cells) >= 2:
        result["exponent"] = fit_exponent(fit_cells, [update[g]["ms"] for g in fit_cells])
        result["flop_exponent"] = fit_exponent(fit_cells, [update[g]["gflop"] for g in fit_cells])
        big = [g for g in fit_cells if g >= 24]
        if len(big) >= 2:
            result["exponent_large"] = fit_exponent(big, [update[g]["ms"] for g in big])
            result["flop_exponent_large"] = fit_exponent(big, [update[g]["gflop"] for g in big])
            result["large_cells"] = big
    for g, r in replay.items():
        r["met"] = r["bytes_ratio"] <= REPLAY_TARGET
        r["met_with_starts"] = r["bytes_ratio_with_starts"] <= REPLAY_TARGET
    return result, {"target": REPLAY_TARGET,
                    "command": _command(build_dir, "etd3_update_bench", "^BM_ReplayBytes/",
                                        REPETITIONS, MIN_TIME),
                    "rows": {str(g): r for g, r in sorted(replay.items())}}


# ---- driver -------------------------------------------------------------------

def run(build_dir: Path) -> dict:
    """Measures the four parts; returns a JSON-serialisable dict (see render)."""
    t0 = time.perf_counter()
    data = {"machine": common.machine(), "build": str(build_dir), "min_time": MIN_TIME,
            "repetitions": REPETITIONS, "env_min_time": ENV_MIN_TIME,
            "env_repetitions": ENV_REPETITIONS}
    data["env"] = measure_env(build_dir)
    data["update"], data["replay"] = measure_update(build_dir)
    # The parameter formula of _parameters against the C++ agent's count.
    check = {}
    table1 = {"conv_channels": [32, 64, 64], "conv_kernels": [4, 2, 1],
              "conv_strides": [2, 1, 1], "dense": [512, 256, 256]}
    for g, r in data["update"]["rows"].items():
        check[g] = {"cpp": r["parameters"], "python": _parameters(table1, r["rows"], r["cols"],
                                                                  51, 3)}
    data["memory"] = measure_memory(data["replay"], check)
    data["expected"] = EXPECTED
    # For bench/targets.py: the largest BytesRatio over the grids in use
    # (configs/quick.yaml's 16, 32, the default 64).
    rows = data["replay"]["rows"]
    used = [g for g in REPLAY_GRIDS_IN_USE if g in rows]
    if used:
        worst = max(used, key=lambda g: rows[g]["bytes_ratio"])
        data["replay_ratio"] = rows[worst]["bytes_ratio"]
        data["replay_note"] = (
            "BytesRatio at G = " + ", ".join(
                f"{g}: {100 * rows[g]['bytes_ratio']:.1f}%" for g in used) +
            f" (largest at {worst} x {worst}); with the start slots of 100-step episodes "
            f"{100 * rows[worst]['bytes_ratio_with_starts']:.1f}%" +
            "".join(f"; not met at {g} x {g} ({100 * r['bytes_ratio']:.1f}%)"
                    for g, r in rows.items() if g not in used and not r["met"]))
    data["total_s"] = time.perf_counter() - t0
    data["machine"]["loadavg_end"] = os.getloadavg()[0]
    return _no_nan(data)


def _no_nan(x):
    """NaN (a fit without enough positive points) as None, for strict JSON."""
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, dict):
        return {k: _no_nan(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_no_nan(v) for v in x]
    return x


def _f(x, fmt=".2f"):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _param_check(mem: dict) -> str:
    check = mem.get("check_parameters") or {}
    if not check:
        return "not checked against"
    return "equal to" if all(v["cpp"] == v["python"] for v in check.values()) else \
        "DIFFERENT from"


def render(data: dict) -> str:
    """Markdown: one block per table (command, fitted and expected exponents) and
    the replay bytes-ratio line."""
    m = data["machine"]
    build = data["build"]
    L = [f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{m['commit']}`; `python bench/parts/scaling.py --build {build}`, "
         f"{data['total_s']:.0f} s in all (1-minute load average {m['loadavg_start']:.2f} at "
         f"the start, {m.get('loadavg_end', float('nan')):.2f} at the end; the machine is "
         f"shared). Google Benchmark `--benchmark_min_time={data['env_min_time']:g}` and "
         f"{data['env_repetitions']} repetitions for env_bench, "
         f"`{data['min_time']:g}` and {data['repetitions']} for etd3_update_bench, the "
         f"repetitions interleaved at random over the run, the one of least CPU time kept "
         f"(every benchmark here runs on one thread, so the CPU time leaves out the waits "
         f"for a core on this shared machine; the real times are in the JSON; slowest over "
         f"fastest repetition, median over the benchmarks: env_bench "
         f"+{100 * (data['env'].get('spread') or 0):.0f} %, etd3_update_bench "
         f"+{100 * (data['update'].get('spread') or 0):.0f} %); one compute "
         f"thread "
         f"(`OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1`). Raw data: "
         f"`bench/results/scaling.json` (or `bench/results.json` through bench/run.py), "
         f"`bench/results/scaling_*.json` (not committed).", ""]
    L += _env_lines(data)
    L += _update_lines(data)
    L += _memory_lines(data)
    L += _replay_lines(data)
    L += [f"Script time: {data['total_s']:.0f} s."]
    return "\n".join(L).rstrip() + "\n"


def _env_lines(data: dict) -> list[str]:
    """The environment step against users and UAVs."""
    e = data["env"]
    mod = e["model"]
    L = [f"**Environment step against users and UAVs** (`{e['command']}`; "
         "BM_EnvStepScaling: one `Environment`, one thread, "
         f"{e['cells']} x {e['cells']} cells, pca_stack, Bullington, random actions, "
         "100-step episodes, resets not timed): "
         "CPU us per step", "",
         "| UAVs \\ users | " + " | ".join(str(n) for n in USERS) +
         " | us per user (slope) | exponent in N | increments' exponent in N "
         "(expected 1) |",
         "|---:|" + "---:|" * (len(USERS) + 3)]
    for u, row in e["us_per_step"].items():
        fit = e["users_fit"][u]
        L.append(f"| {u} | " + " | ".join(_f(row.get(str(n)), ".0f") for n in USERS) +
                 f" | {_f(fit['us_per_user'], '.3f')} | {_f(fit['exponent'])} (model "
                 f"{_f(fit['model_exponent'])}) | {_f(fit['increment_exponent'])} |")
    L.append("| us per UAV (slope) | " + " | ".join(
        _f(e["uavs_fit"][str(n)]["us_per_uav"], ".1f") for n in USERS) + " | | | |")
    L.append("| exponent in U | " + " | ".join(
        _f(e["uavs_fit"][str(n)]["exponent"]) for n in USERS) + " | | | |")
    L.append("| increments' exponent in U (expected 1) | " + " | ".join(
        _f(e["uavs_fit"][str(n)]["increment_exponent"]) for n in USERS) + " | | | |")
    cross = e.get("cross", {})
    link_cells = e["cells"] ** 2 / mod["b_over_c"] if mod.get("b_over_c") else None
    L += ["", f"Expected: O(U (G^2 L + N L) + N + G^2 k + fit) per step (L ~ G the profile "
          f"length in cells, k <= G the PCA components), i.e. at fixed G "
          f"t = a + d N + U (b + c N). Least squares over the 16 points: "
          f"a = {mod['a_us']:.0f} us (once per step whatever U and N: the coverage summary "
          f"over the G^2 cells, the PCA compression and amortised partial fits), "
          f"d = {_f(mod.get('d_us_per_user'), '.3f')} us per user whatever U (its "
          f"position copied into the step's info and the observation vector, the best-server "
          f"bookkeeping), b = {mod['b_us_per_uav']:.0f} us per UAV (its coverage map and "
          f"backhaul link), c = {mod['c_us_per_uav_user']:.3f} us per UAV and user (one link "
          f"profile, two distances); largest relative residual "
          f"{100 * mod['max_rel_residual']:.1f} %. b / c = {_f(mod['b_over_c'], '.0f')}: a "
          f"UAV's coverage map of {e['cells'] ** 2} cells costs as much as that many user "
          f"links, so one user link costs about {_f(link_cells, '.1f')} coverage "
          f"cells (the coverage map's rows go through the vectorised row kernel "
          f"where the CPU has AVX2, the user links through the scalar ChannelGainUnchecked). "
          f"Increments' exponent of the us per user "
          f"(slope) against U: {_f(cross.get('per_user_increment_exponent_in_u'))} "
          f"(expected 1: c per UAV on top of d); of the us per UAV against N: "
          f"{_f(cross.get('per_uav_increment_exponent_in_n'))} (expected 1: b + c N). "
          "Exponent: least-squares slope of log(time) against "
          "log(size) (the intercepts keep it below 1; \"model\" is the same slope of the "
          "fitted t); increments' exponent: the slope of log(t - t_first) against "
          "log(size - size_first), 1 for any cost linear in the size (the noisiest of "
          "these numbers: differences of a few us); slope: us per added user or UAV, "
          "least squares.", ""]
    return L


def _update_lines(data: dict) -> list[str]:
    """The E-TD3 update against the map size."""
    up = data["update"]
    L = [f"**E-TD3 update against map size** (`{up['command']}`; "
         "BM_Etd3UpdateScaling: batch 100, Table 1 networks, E-TD3 "
         "options, 1 thread, the stack G x 4 ceil(0.22 G)):", "",
         "| G | map | parameters | GFLOP per update (GEMM, counted) | CPU ms per update | "
         "GFLOP/s |", "|---:|---|---:|---:|---:|---:|"]
    for g, r in up["rows"].items():
        L.append(f"| {g} | {r['rows']} x {r['cols']} | {r['parameters']:,} | "
                 f"{r['gflop']:.3f} | {r['ms']:.1f} | {r['gflop'] / r['ms'] * 1e3:.1f} |")
    fc = up["fit_cells"]
    line = (f"Exponent over G = {', '.join(map(str, fc))}: measured "
            f"**{_f(up.get('exponent'))}**, expected {_f(up.get('flop_exponent'))} (the "
            "counted GEMM FLOP's exponent: A + B G^2, the convolutions and the first dense "
            "layer grow with the cells, the other layers do not; 2 in the limit, above 2 at "
            "these sizes because the stride-2 4 x 4 convolution leaves G/2 - 1 outputs per "
            "side, which grows faster than G while G is small)")
    if "exponent_large" in up:
        line += (f"; over G = {', '.join(map(str, up['large_cells']))}: measured "
                 f"**{_f(up['exponent_large'])}**, expected {_f(up['flop_exponent_large'])}")
    left = [g for g in up["rows"] if int(g) not in fc]
    if left:
        line += f". Left out of the fit (over {UPDATE_MAX_S:g} s per update): G = {', '.join(left)}"
    L += ["", line + ".", ""]
    return L


def _memory_lines(data: dict) -> list[str]:
    """Peak memory of a training run against the replay capacity."""
    build = data["build"]
    mem = data["memory"]
    L = [f"**Peak memory of a training run against replay capacity** (E-TD3, "
         f"`{mem['config']}`, {mem['episodes']} episodes of 50 steps, "
         f"agent.warmup_steps={mem['warmup_steps']} so the last 50 steps update once "
         f"each; `python bench/parts/scaling.py --build {build}`: every capacity in its own "
         "process, `uavrelay.training.make_trainer(config, algo=\"etd3\", overrides={"
         "\"agent.replay_capacity\": C, ...}).run()`). MiB; RSS from /proc/self/status "
         "in the child: after `import uavrelay`, after building the trainer, and the peak "
         "(VmHWM) at the end:", "",
         "| capacity | replay predicted | RSS imported | RSS built | built - imported | "
         "peak (VmHWM) | peak (wait4 ru_maxrss) | peak - built | peak predicted | "
         "peak / predicted |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    mib = 2.0 ** 20
    for r in mem["runs"]:
        L.append(f"| {r['capacity']:,} | {r['replay_bytes_predicted'] / mib:.1f} | "
                 f"{r['rss_imported'] / mib:.1f} | {r['rss_built'] / mib:.1f} | "
                 f"{r['built_minus_imported'] / mib:.1f} | {r['hwm_end'] / mib:.1f} | "
                 f"{r['ru_maxrss'] / mib:.1f} | {(r['hwm_end'] - r['rss_built']) / mib:.1f} | "
                 f"{r['peak_predicted'] / mib:.1f} | {r['hwm_end'] / r['peak_predicted']:.3f} |")
    L += ["", f"Prediction: capacity x ({mem['bytes_per_transition']:.0f} B, "
          f"BytesPerTransition of the {mem['map'][0]} x {mem['map'][1] // 4} frames, + "
          f"{mem['sum_tree_bytes_per_slot']} B of sum tree at a power-of-two capacity) + "
          f"{FLOATS_PER_PARAMETER} floats per network parameter ({mem['parameters']:,} "
          f"parameters in the actor and both critics: weights, targets, gradients, Adam's "
          f"two moments; {mem['network_bytes'] / mib:.1f} MiB; the count from the layer "
          f"shapes, {_param_check(mem)} the C++ agent's parameter_count at the Table 1 "
          f"widths for every G of the update table) + the RSS after the import; "
          "it leaves out what the run allocates after construction (peak - built: the "
          "updates' activations and buffers, OpenBLAS's work buffer, the environment's "
          "steps), the same at every capacity. "
          f"Least-squares slope of the peak against capacity: "
          f"**{mem['peak_slope']:.0f} B per slot** (intercept "
          f"{mem['peak_intercept'] / mib:.1f} MiB), of the RSS the trainer's construction "
          f"adds: {mem['built_slope']:.0f} B per slot; expected "
          f"{mem['predicted_slope']:.0f} B ({mem['bytes_per_transition']:.0f} + "
          f"{mem['sum_tree_bytes_per_slot']}): ratio "
          f"{mem['peak_slope'] / mem['predicted_slope']:.3f}. "
          f"The slots are touched at allocation (std::vector::assign zero-fills them), so "
          f"the RSS grows with the capacity before any transition is stored. Exponent of "
          f"(peak - intercept) against capacity over "
          f"{', '.join(f'{c:,}' for c in mem.get('exponent_capacities', []))} (replay >= 2 "
          f"MiB): {_f(mem['exponent_above_intercept'])} (expected 1: O(capacity)).", ""]
    return L


def _replay_lines(data: dict) -> list[str]:
    """Replay bytes per transition, and the replay target."""
    rp = data["replay"]
    L = [f"**Replay bytes per transition** (`{rp['command']}`; "
         "BM_ReplayBytes: uavrelay::ReplayMemory's "
         "BytesPerTransition, NaiveBytesPerTransition and BytesRatio; E-TD3 stack of 4 "
         "frames G x ceil(0.22 G), 15 users, 1 UAV; resident bytes per slot measured "
         "around the constructor, 20,000 slots):", "",
         "| G | frame | bytes per transition | naive (s, a, r, s', done), full stacks | "
         "ratio | with 100-step episodes' start slots | RSS per slot, uniform | "
         "RSS per slot, prioritized | Sample(100), us |",
         "|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for g, r in rp["rows"].items():
        L.append(f"| {g} | {g} x {int(r['frame_cols'])} | {r['bytes_per_transition']:.0f} | "
                 f"{r['naive_bytes_per_transition']:.0f} | {100 * r['bytes_ratio']:.1f} % | "
                 f"{100 * r['bytes_ratio_with_starts']:.1f} % | "
                 f"{r['rss_bytes_per_slot_uniform']:.0f} | "
                 f"{r['rss_bytes_per_slot_prioritized']:.0f} | {r['sample_us']:.0f} |")
    not_met = [g for g, r in rp["rows"].items() if not r["met_with_starts"]]
    used = [g for g in REPLAY_GRIDS_IN_USE if g in rp["rows"]]
    verdict = all(rp["rows"][g]["met_with_starts"] for g in used)
    line = (f"Target (replay memory per transition, E-TD3 vs naive with full stacks, "
            f"<= {100 * rp['target']:.0f} %): **{'met' if verdict else 'not met'}** at the "
            f"grids in use (G = {', '.join(used)}: " + ", ".join(
                f"{100 * rp['rows'][g]['bytes_ratio']:.1f} %" for g in used) + ")")
    if not_met:
        line += (f"; not met at G = {', '.join(not_met)} (small frames: the vector, "
                 "action, reward and flags, the same at every G, are most of a slot)")
    L += ["", line + ".", ""]
    return L


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Scaling tables of docs/performance.md.")
    ap.add_argument("--build", required=True, type=Path,
                    help="CMake build tree with bench/env_bench and bench/etd3_update_bench")
    ap.add_argument("--out", type=Path, default=BENCH / "results" / "scaling.json")
    args = ap.parse_args(argv)
    data = run(args.build)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"  -> {args.out}", flush=True)
    print(render(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
