"""Part `env` of bench/run.py: environment steps per second in C++.

First bench/parts/env_agreement.py (the vectorised kernels against the scalar
path over one episode; any difference stops the run), then
BUILD/bench/env_bench (bench/cpp/env_bench.cpp, Google Benchmark): every
(cells, observation, diffraction) row at one thread, VectorEnv on all cores,
and the target row (64 x 64, pca_stack, Bullington) on its own in three
settings with 5 repetitions each.
"""
from __future__ import annotations

import os
import sys

import common  # bench/common.py
from parts import env_agreement

TITLE = "## Environment steps"
NEEDS_CPP = True
# One thread for the target: OpenMP and OpenBLAS (the PCA's products) both.
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
ENV_TARGET_FILTER = "BM_EnvStep/cells:64/mode:2/method:2$"
ENV_TARGET = 2000.0
# The target row in three settings, 5 repetitions each (this VM's speed
# drifts by up to 25 % within minutes): best and median.
TARGET_SETTINGS = (("one thread, vectorised kernels (the target)", ONE_THREAD),
                   ("one thread, UAVRELAY_SIMD=off", dict(ONE_THREAD, UAVRELAY_SIMD="off")),
                   ("OpenBLAS's default threads", {"OMP_NUM_THREADS": "1"}))


def part(ctx) -> tuple[dict, str]:
    data = run(ctx.build, ctx.min_time)
    return data, ctx.measured("`bench/results/env_bench*.json`") + render(data)


def _env_rows(data: dict):
    step_rows, vec_rows = [], {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        fields = dict(part.split(":") for part in b["name"].split("/")[1:] if ":" in part)
        if b["name"].startswith("BM_EnvStep/"):
            mode, method = b.get("label", "/").split("/")
            step_rows.append((int(fields["cells"]), mode, method, b["steps_per_s"],
                              b["real_time"]))
        elif b["name"].startswith("BM_VectorEnvStep"):
            vec_rows.setdefault(int(fields["cells"]), {})[int(fields["envs"])] = \
                b["env_steps_per_s"]
    return step_rows, vec_rows


def _target_rows(build_dir, min_time=0.5) -> list[dict]:
    rows = []
    for k, (label, env) in enumerate(TARGET_SETTINGS):
        d = common.run_google_benchmark(build_dir, min_time, "env_bench",
                                        env=dict(env, BENCHMARK_REPETITIONS="5"),
                                        benchmark_filter=ENV_TARGET_FILTER,
                                        out_name=f"env_bench_target{k}.json")
        rates = sorted(r[3] for r in _env_rows(d)[0])
        rows.append({"setting": label, "env": env, "steps_per_s": rates[-1],
                     "median_steps_per_s": rates[len(rates) // 2], "repetitions": rates})
    return rows


def run(build_dir, min_time: float) -> dict:
    """Agreement, then env_bench (Google Benchmark); the part's results."""
    agreement = env_agreement.run()
    print("  " + env_agreement.describe(agreement), flush=True)
    if not agreement["passed"]:
        sys.exit("bench: the environment with SIMD differs from the scalar path; "
                 "nothing timed")
    data = common.run_google_benchmark(build_dir, min_time, "env_bench", env=ONE_THREAD,
                                       benchmark_filter="BM_EnvStep/")
    step_rows = _env_rows(data)[0]
    # VectorEnv on all cores (it makes OpenBLAS single-threaded itself).
    vec_rows = _env_rows(common.run_google_benchmark(build_dir, min_time, "env_bench",
                                                     benchmark_filter="BM_VectorEnvStep",
                                                     out_name="env_bench_vector.json"))[1]
    target_rows = _target_rows(build_dir)
    return {"agreement": agreement, "kernel": agreement["kernel"],
            "steps": [{"cells": c, "mode": m, "diffraction": d, "steps_per_s": r,
                       "us_per_step": us} for c, m, d, r, us in step_rows],
            "vector_env": {str(c): row for c, row in vec_rows.items()},
            "cores": os.cpu_count(),
            "target_settings": target_rows,
            "target_rate": target_rows[0]["steps_per_s"],
            "target_rate_median": target_rows[0]["median_steps_per_s"],
            "target_rate_scalar": target_rows[1]["steps_per_s"]}


def render(results: dict) -> str:
    """The `env` block: the step table, the target row, VectorEnv."""
    lines = [env_agreement.describe(results["agreement"]), "",
             "**Environment step** (`bench/cpp/env_bench.cpp`, one `Environment`, one thread: "
             "`OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`; 15 users, random actions; "
             f"default config otherwise; coverage kernel `{results['kernel']}`):", "",
             "| cells | observation | diffraction | steps/s | us/step |",
             "|---:|---|---|---:|---:|"]
    for s in results["steps"]:
        lines.append(f"| {s['cells']} | {s['mode']} | {s['diffraction']} | "
                     f"{s['steps_per_s']:,.0f} | {s['us_per_step']:.0f} |")
    lines += ["", "**The target row** (64 x 64, pca_stack, Bullington), run after the table, "
              "setting by setting, 5 repetitions of at least 0.5 s each "
              "(`BENCHMARK_REPETITIONS=5`):", "",
              "| setting | steps/s, best | median | all repetitions |", "|---|---:|---:|---|"]
    for r in results["target_settings"]:
        env_s = " ".join(f"{k}={v}" for k, v in r["env"].items())
        lines.append(f"| {r['setting']} (`{env_s}`) | {r['steps_per_s']:,.0f} | "
                     f"{r['median_steps_per_s']:,.0f} | " +
                     ", ".join(f"{x:,.0f}" for x in r["repetitions"]) + " |")
    rate, median = results["target_rate"], results["target_rate_median"]
    lines += ["", f"Target (>= {ENV_TARGET:,.0f} steps/s, one thread): "
              f"**{'met' if rate >= ENV_TARGET else 'not met'}** by the best repetition "
              f"({rate:,.0f} steps/s), **{'met' if median >= ENV_TARGET else 'not met'}** by "
              f"the median ({median:,.0f}); {results['target_rate_scalar']:,.0f} with the "
              "scalar path.", ""]
    lines += [f"**VectorEnv** (pca_stack, Bullington; {results.get('cores', os.cpu_count())} "
              "cores): environment steps per second, all environments together", "",
              "| cells | 1 env | 2 envs | 4 envs |", "|---:|---:|---:|---:|"]
    for cells, row in sorted(results["vector_env"].items(), key=lambda kv: int(kv[0])):
        rates = " | ".join(f"{row.get(n, row.get(str(n), float('nan'))):,.0f}"
                           for n in (1, 2, 4))
        lines.append(f"| {cells} | {rates} |")
    return "\n".join(lines) + "\n"
