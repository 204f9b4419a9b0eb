"""Part `etd3` of bench/run.py: one E-TD3 update, LibTorch (C++) against PyTorch.

Runs bench/references/etd3_update_torch.py --cpp BUILD/bench/etd3_update_bench
(bench/cpp/etd3_update_bench.cpp) at each thread setting (1 thread, 2 threads,
2 threads with OMP_WAIT_POLICY=passive), and renders the `etd3` block: the
updates/s of both sides, their GFLOP/s against sgemm, the target verdicts and
what bounds the update on this core (bench/common.py etd3_bounds).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import common  # bench/common.py

TITLE = "## E-TD3 update: LibTorch against PyTorch"
NEEDS_CPP = True
SCRIPT = common.BENCH / "references" / "etd3_update_torch.py"


def part(ctx) -> tuple[list, str]:
    t0 = time.perf_counter()
    configs = [c for c in ctx.args.etd3_threads.split(",") if c]
    runs = run(ctx.build, configs, ctx.args.etd3_seconds, ctx.args.etd3_repeats,
               ctx.args.etd3_shapes)
    return runs, render(runs, ctx.command, time.perf_counter() - t0)


# The target's map sizes (raw16 and raw32 have the stack's shape, so make bench
# times the stack only; pca16,pca32 are the TD3-PCA observations).
ETD3_SHAPES = "stack16,stack32"
# Python variants (bench/references/etd3_update_torch.py --variants); with more than one
# thread the literal Fujimoto code (plain) is left out to keep make bench short.
ETD3_VARIANTS = "plain,tuned,tuned+malloc"
ETD3_VARIANTS_MULTI = "tuned,tuned+malloc"
# What each shape of bench/cpp/etd3_update_bench.cpp is.
ETD3_OBSERVATION = {"raw": "raw map (TD3)", "pca": "compressed map (TD3-PCA)",
                    "stack": "E-TD3 stack of 4 compressed maps (= raw map's shape)"}
ETD3_TARGET = 1.5  # LibTorch updates/s over PyTorch's, at 16 x 16 and 32 x 32


def run(build_dir: Path, configs, seconds: float, repeats: int,
        shapes: str = ETD3_SHAPES) -> list[dict]:
    """bench/references/etd3_update_torch.py --cpp for each configuration ("1", "2", or
    "2:passive": 2 threads with OMP_WAIT_POLICY=passive for both sides) -> its JSONs."""
    exe = build_dir / "bench" / "etd3_update_bench"
    if not exe.exists():
        sys.exit(f"bench: {exe} not found; build it with "
                 f"cmake --build {build_dir} --target etd3_update_bench")
    common.RESULTS.mkdir(parents=True, exist_ok=True)
    runs = []
    for config in configs:
        threads, _, policy = config.partition(":")
        threads = int(threads)
        env = dict(os.environ)
        env.pop("OMP_WAIT_POLICY", None)
        if policy:
            env["OMP_WAIT_POLICY"] = policy
        out = common.RESULTS / (f"etd3_update_threads{threads}" +
                                (f"_{policy}" if policy else "") + ".json")
        cmd = [sys.executable, str(SCRIPT), "--threads", str(threads),
               "--seconds", f"{seconds:g}", "--repeats", str(repeats), "--shapes", shapes,
               "--variants", ETD3_VARIANTS if threads == 1 else ETD3_VARIANTS_MULTI,
               "--cpp", str(exe),
               "--json", str(out)]
        print("$ " + (f"OMP_WAIT_POLICY={policy} " if policy else "") + " ".join(cmd),
              flush=True)
        t0 = time.perf_counter()
        if subprocess.run(cmd, env=env).returncode != 0:
            sys.exit("bench: etd3_update_torch.py failed (see above)")
        print(f"  etd3 ({config}): {time.perf_counter() - t0:.1f} s -> {out}", flush=True)
        data = json.loads(out.read_text())
        data["policy"] = policy
        runs.append(data)
    return runs


ETD3_BUSY = 0.2  # cores taken by other processes above which a row is flagged


def _etd3_label(run: dict) -> str:
    t = run["threads"]
    label = f"{t} thread{'s' if t > 1 else ''}"
    return label + (f", OMP_WAIT_POLICY={run['policy']}" if run.get("policy") else "")


def render(runs: list[dict], command: str, total_s: float) -> str:
    """The `etd3` block: updates/s PyTorch against LibTorch, GFLOP/s against sgemm."""
    m = runs[0]["machine"]
    L = [f"Measured {m['date']} on {m['nproc']} cores ({m['cpu_model']}), commit "
         f"`{m['commit']}`" + (" (agent or benchmark sources differ from it)"
                               if m["agent_sources_modified"] else "") +
         f", Python {m['python']}, torch {m['torch']} (Debian's python3-torch; the C++ side "
         f"links the same libtorch). Command: `{command}`, {total_s:.0f} s for this part; "
         + (f"best of {runs[0]['repeats']} rounds, " if runs[0].get("repeats", 1) > 1
            else "one round, ") +
         f"at least {runs[0]['seconds']:g} s and 6 updates per side and shape. "
         "Raw data: `bench/results/etd3_update_threads*.json` (not committed).", ""]
    loads = []
    for run in runs:
        ld = run["machine"].get("load", {})
        if ld.get("other_cores") is not None:
            loads.append(f"{ld['other_cores']:.2f} cores on average during the "
                         f"{_etd3_label(run)} run ({ld['wall_s']:.0f} s)")
    if loads:
        L += ["Other processes took " + ", ".join(loads) +
              f" (from /proc/stat; 1-minute load average {m['loadavg']} at the start); "
              "the last column gives it per row.", ""]
    L += _table_lines(runs)
    L += render_bound(runs)
    for run in runs:
        L += _target_lines(run, m["nproc"])
    return "\n".join(L).rstrip() + "\n"


def _table_lines(runs: list[dict]) -> list[str]:
    """Updates/s of each side and shape, and the sgemm rates."""
    m = runs[0]["machine"]
    variants = []  # the union, in order
    for run in runs:
        variants += [v for v in run["variants"] if v not in variants]
    malloc = " ".join(f"{k}={v}" for k, v in m.get("malloc_env", {}).items())
    L = ["One update (batch 100, Table 1 networks, E-TD3 options): updates/s, higher is "
         "better. PyTorch `plain`: Fujimoto's TD3.py as written; `tuned`: Adam(foreach=True), "
         "foreach Polyak, Q1 frozen for the actor step; `+malloc`: the same in a process "
         f"with `{malloc}` (glibc keeps freed blocks; see below). Each Python measurement "
         "is a fresh process. Ratio: LibTorch over each PyTorch variant, measured seconds "
         "apart. GFLOP/s: LibTorch's GEMM work per second against the fastest sgemm of "
         "the same threads.", ""]
    head = ("| threads | map | observation | " +
            " | ".join(f"PyTorch {v}" for v in variants) + " | LibTorch | " +
            " | ".join(f"LibTorch / {v}" for v in variants) +
            " | GFLOP per update | LibTorch GFLOP/s | of sgemm peak | other processes "
            "(cores) |")
    L += [head, "|---|---|---|" + "---:|" * (2 * len(variants) + 5)]
    for run in runs:
        peak = max(run["sgemm_gflops"].values()) if run["sgemm_gflops"] else float("nan")
        for name, r in run["table"].items():
            kind = name.rstrip("0123456789")
            ratios = [r["libtorch"] / r[v] if v in r else None for v in variants]
            L.append(f"| {_etd3_label(run)} | {r['rows']} x {r['cols']} | "
                     f"{ETD3_OBSERVATION[kind]} | " +
                     " | ".join(f"{r[v]:.2f}" if v in r else "-" for v in variants) +
                     f" | **{r['libtorch']:.2f}** | " +
                     " | ".join(f"**{x:.2f}x**" if x is not None else "-" for x in ratios) +
                     f" | {r['gflop_per_update']:.2f} | {r['libtorch_gflops']:.1f} | "
                     f"{100 * r['libtorch_gflops'] / peak:.0f} % | "
                     f"{r.get('other_cores', float('nan')):.2f} |")
    L += ["", "sgemm (OpenBLAS `cblas_sgemm`, `BM_SgemmPeak`, M x K x N; the last two are "
          "the critic's first dense layer at 16 x 16 and 32 x 32; the best of the runs "
          "after each shape), GFLOP/s: " + "; ".join(
              f"{_etd3_label(run)}: " + ", ".join(
                  f"{k} {v:.1f}" for k, v in run["sgemm_gflops"].items()) for run in runs) +
          ".", ""]
    return L


def _target_lines(run: dict, nproc: int) -> list[str]:
    """The target verdicts of one thread setting."""
    vs = run["variants"]
    default = [v for v in vs if "+malloc" not in v]
    groups = [("PyTorch as written and run by default (" +
               ("the faster of " if len(default) > 1 else "") + ", ".join(default) + ")",
               default),
              ("PyTorch with the allocator setting (" +
               ", ".join(v for v in vs if "+malloc" in v) + ")",
               [v for v in vs if "+malloc" in v])]
    rows = {name: r for name, r in run["table"].items() if not name.startswith("pca")}
    if not rows:
        return []
    parts = []
    for title, group in groups:
        if not group:
            continue
        ratio = {f"{r['rows']}x{r['cols']}": min(r["libtorch"] / r[v] for v in group)
                 for r in rows.values()}
        ok = all(x >= ETD3_TARGET for x in ratio.values())
        parts.append(f"against {title}: **{'met' if ok else 'not met'}** (" +
                     ", ".join(f"{k}: {x:.2f}x" for k, x in ratio.items()) + ")")
    busy = max(r.get("other_cores", 0.0) for r in rows.values())
    line = (f"Target (LibTorch >= {ETD3_TARGET}x the updates/s of PyTorch at 16 x 16 "
            f"and 32 x 32), {_etd3_label(run)}: " + "; ".join(parts))
    if busy > ETD3_BUSY:
        line += (f". Other processes took up to {busy:.2f} of the {nproc} cores "
                 "during these rows" +
                 (f", so the {run['threads']} threads did not have {run['threads']} "
                  "cores" if run["threads"] > 1 and busy > 0.5 else ""))
    return [line + ".", ""]


def render_bound(runs: list[dict]) -> list[str]:
    L = []
    for run in runs:
        bounds = common.etd3_bounds(run)
        if not bounds or run["threads"] != 1 or run.get("policy"):
            continue
        vs = [v for v in run["variants"] if "plain" not in v]
        L += [f"**What bounds the update** ({_etd3_label(run)}): the counted GEMM work at the "
              f"best sgemm rate of the run ({max(run['sgemm_gflops'].values()):.1f} GFLOP/s) "
              "plus the bytes a fused Adam and Polyak must move over the parameters at the "
              f"triad bandwidth (`BM_StreamTriad`, {run['triad_gb_per_s']:.1f} GB/s): no "
              "implementation of the same update on this core is faster. The last columns: "
              "the speed-up over each PyTorch variant that even an update at the bound would "
              "have.", "",
              "| map | GEMM at peak (ms) | parameter bytes at triad (ms) | bound (ms) | "
              "LibTorch time / bound | " +
              " | ".join(f"bound's speed-up over {v}" for v in vs) + " |",
              "|---|---:|---:|---:|---:|" + "---:|" * len(vs)]
        for b in bounds.values():
            L.append(f"| {b['map']} | {1e3 * b['gemm_s']:.1f} | {1e3 * b['memory_s']:.1f} | "
                     f"{1e3 * b['bound_s']:.1f} | {b['libtorch_over_bound']:.2f}x | " +
                     " | ".join(f"{b['allowed'][v]:.2f}x" for v in vs) + " |")
        L.append("")
    return L
